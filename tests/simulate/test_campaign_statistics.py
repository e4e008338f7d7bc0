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


def test_campaign_flights_record_their_provenance(tmp_path, monkeypatch):
    # every OpenFAST row of the campaign carries the build that flew it and the file flown
    import hashlib
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    monkeypatch.syspath_prepend(str(root))
    from benchmarks.bench_openfast_campaign import flight_provenance
    from fowt_tune.simulate.openfast_runs import FlightSetup

    exes = {}
    for name, banner in (("openfast", "OpenFAST-v5.0.0"), ("turbsim", "TurbSim-v5.0.0")):
        exe = tmp_path / f"fake_{name}"
        exe.write_text(f"#!/bin/sh\necho ' {banner}'\n")
        exe.chmod(0o755)
        exes[name] = exe
    discon = tmp_path / "DISCON.IN"
    discon.write_text("! a tuning\n")
    setup = FlightSetup(model="m.fst", openfast=str(exes["openfast"]),
                        turbsim=str(exes["turbsim"]))
    row = flight_provenance(setup, str(discon), turbulent=True)
    sha = {k: hashlib.sha256(p.read_bytes()).hexdigest() for k, p in exes.items()}
    assert row["openfast_version"] == row["turbsim_version"] == "v5.0.0"
    assert (row["openfast_sha256"], row["turbsim_sha256"]) == (sha["openfast"], sha["turbsim"])
    assert row["discon_sha256"] == hashlib.sha256(b"! a tuning\n").hexdigest()
    head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    assert row["commit"].split("+")[0] == (head or "unknown")
    assert row["rosco_version"] and row["numpy_version"]
    steady = flight_provenance(setup, str(discon), turbulent=False)
    assert steady["turbsim_version"] == steady["turbsim_sha256"] == ""
    assert sys.modules["benchmarks.bench_openfast_campaign"].SEA[12.0] == (1.84, 7.44)
