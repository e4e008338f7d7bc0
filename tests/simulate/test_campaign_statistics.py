"""Statistics of the OpenFAST campaign (examples/iea15_volturnus/openfast) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fowt_tune.simulate.decay import fit_damped_oscillation
from fowt_tune.simulate.stats import pitch_travel


@pytest.mark.parametrize("amp, freq, periods", [(0.1, 0.1, 20), (math.radians(3.0), 0.37, 7)])
def test_pitch_travel_of_a_sine_is_4_A_f_T(amp, freq, periods):
    # a sine of amplitude A travels 4A per period: 4·A·f per second
    t = np.linspace(0.0, periods / freq, 200 * periods + 1)
    beta = 0.2 + amp * np.sin(2 * math.pi * freq * t)
    assert pitch_travel(t, beta, per=1.0) * t[-1] == pytest.approx(4 * amp * freq * t[-1],
                                                                   rel=1e-4)
    assert pitch_travel(t, beta) == pytest.approx(4 * amp * freq * 3600.0, rel=1e-4)


def test_pitch_travel_of_a_ramp_is_its_rise():
    t = np.linspace(0.0, 100.0, 1001)
    assert pitch_travel(t, 0.01 * t, per=100.0) == pytest.approx(1.0)
    assert pitch_travel(t, -0.01 * t, per=100.0) == pytest.approx(1.0)   # |dβ|


def test_pitch_travel_needs_two_samples():
    with pytest.raises(ValueError):
        pitch_travel([0.0], [1.0])


@pytest.mark.parametrize("zeta, nu", [(0.08, 0.21), (0.25, 0.2), (0.02, 0.6), (-0.01, 0.2)])
def test_decay_fit_recovers_a_damped_sinusoid(zeta, nu):
    # y = c + d·t + exp(-ζνt)(a cos ν_d t + b sin ν_d t), ν_d = ν sqrt(1-ζ²)
    t = np.arange(0.0, 200.0, 0.05)
    wd = nu * math.sqrt(1 - zeta ** 2)
    y = 0.04 + 1e-5 * t + math.radians(2) * np.exp(-zeta * nu * t) * np.cos(wd * t + 0.4)
    z, n = fit_damped_oscillation(t, y)
    assert z == pytest.approx(zeta, abs=1e-6)
    assert n == pytest.approx(nu, rel=1e-6)


def test_decay_fit_log_decrement():
    # the log decrement between successive peaks is 2πζ/sqrt(1-ζ²)
    zeta, nu = 0.1, 0.3
    t = np.arange(0.0, 150.0, 0.01)
    y = np.exp(-zeta * nu * t) * np.cos(nu * math.sqrt(1 - zeta ** 2) * t)
    z, _ = fit_damped_oscillation(t, y)
    delta = 2 * math.pi * z / math.sqrt(1 - z ** 2)
    period = 2 * math.pi / (nu * math.sqrt(1 - zeta ** 2))
    k = int(period / 0.01)
    i = np.argmax(y[k // 2: 3 * k // 2]) + k // 2                   # second peak
    j = np.argmax(y[i + k // 2: i + 3 * k // 2]) + i + k // 2       # third
    assert delta == pytest.approx(math.log(y[i] / y[j]), rel=1e-3)
