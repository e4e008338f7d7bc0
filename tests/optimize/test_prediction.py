"""The predictions of fowt_tune.tuning.prediction against independent derivations."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.inputs.case import load_case
from fowt_tune.readers.discon import read_discon
from fowt_tune.tuning import prediction as pr

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"


@pytest.fixture(scope="module")
def case():
    return load_case(EXAMPLE / "case.yaml")


@pytest.fixture(scope="module")
def context(case):
    return pr.prediction_context(case)


@pytest.fixture(scope="module")
def rosco(context):
    return read_discon(ROSCO_FILE)


def _loop(context, values):
    from fowt_tune.core.rosco_loop import LoopSettings, build_loop, gains_from_discon

    settings = LoopSettings.from_discon(values)
    k_P, k_I, k_beta = gains_from_discon(values, context.pitch, context.wind_speed)
    loop = build_loop(context.plant, k_P, k_I, k_beta, settings=settings,
                      gen_speed=context.rotor_speed * context.gearbox_ratio)
    return loop, settings, np.asarray(k_P), np.asarray(k_I), np.asarray(k_beta)


def test_white_noise_variance_equals_the_lyapunov_solution(context, rosco):
    """A flat wind spectrum S0: var(phi) = pi·S0·C·P·C^T with A·P + P·A^T + b·b^T = 0."""
    from scipy.linalg import solve_continuous_lyapunov

    w = np.linspace(1e-4, 400.0, 400_000)
    s0 = 1.0
    flat = dataclasses.replace(context, w=w, wind_psd=np.full((len(context.wind_speed), len(w)),
                                                               s0),
                               wave_psd=None, power=None)
    keep = [5, 9]
    flat = dataclasses.replace(flat, wind_speed=flat.wind_speed[keep], pitch=flat.pitch[keep],
                               rotor_speed=flat.rotor_speed[keep],
                               plant=flat.plant.take(keep), wind_psd=flat.wind_psd[keep])
    got = pr.predict(flat, rosco)["platform_pitch_std"] ** 2
    loop, *_ = _loop(flat, rosco)
    for i in range(len(keep)):
        b = loop.B[i][:, 1:2]
        P = solve_continuous_lyapunov(loop.A[i], -b @ b.T)
        assert got[i] == pytest.approx(math.pi * s0 * P[2, 2], rel=2e-3)


def test_speed_loop_sensitivity_against_python_control(context, rosco):
    """|S| = |1/(1 − L)|, L the PI times the plant with the floating loop closed (positive
    feedback in our convention: beta = +k_P·omega_f + k_I·theta), built with python-control
    from the loop with the PI's row removed."""
    import control

    loop, settings, k_P, k_I, k_beta = _loop(context, rosco)
    w = np.geomspace(0.02, 5.0, 60)
    i = 3
    A = loop.A[i]
    wf = A[0, :].copy()
    b = loop.B[i][:, 0]
    k_pi = k_P[i] * wf + k_I[i] * np.eye(len(wf))[0]
    a_open = A - np.outer(b, k_pi)          # the PI's feedback taken out
    L = control.ss(a_open, b[:, None], k_pi[None, :], 0.0)
    resp = control.frequency_response(L, w)
    expected = np.abs(1.0 / (1.0 - resp.complex.ravel()))
    got = pr.speed_loop_sensitivity(loop.A[i:i + 1], b[None], k_pi[None], w)[0]
    np.testing.assert_allclose(got, expected, rtol=1e-7)


def test_ms_is_the_peak_over_the_grid(context, rosco):
    loop, settings, k_P, k_I, _ = _loop(context, rosco)
    got = pr.predict(context, rosco)["ms"]
    wf = loop.A[:, 0, :]
    k_pi = k_P[:, None] * wf + k_I[:, None] * np.eye(wf.shape[-1])[0]
    direct = pr.speed_loop_sensitivity(loop.A, loop.B[:, :, 0], k_pi, context.w).max(axis=1)
    np.testing.assert_allclose(got, direct, rtol=1e-8)


def test_mean_power_without_turbulence_is_the_steady_power(case, context, rosco):
    """sigma -> 0: rated power where the pitch is free; the Cp power where the peak-shaving
    floor holds the pitch above the steady pitch (closed form on the Cp surface)."""
    from fowt_tune.readers.cp_surface import read_cp_surface
    from fowt_tune.aero.rotor import surface_spline

    calm = pr._power_model(case, context.wind_speed, np.full(len(context.wind_speed), 1e-6))
    still = dataclasses.replace(context, power=calm)
    power = pr.mean_power(still, {"PS_Mode": 0, "PC_FinePit": 0.0})
    np.testing.assert_allclose(power, case.turbine.rated_power, rtol=1e-9)
    floor = {"PS_Mode": 1, "PS_WindSpeeds": [3.0, 25.0], "PS_BldPitchMin": [0.3, 0.3],
             "PC_FinePit": 0.0}
    t = case.turbine
    surface = read_cp_surface(case.performance_file)
    v = context.wind_speed
    tsr = t.rated_rotor_speed * t.rotor_radius / v
    cp = surface_spline(surface, surface.cp).ev(np.full(len(v), 0.3), tsr)
    steady = np.minimum(t.rated_power, t.generator_efficiency * 0.5 * t.air_density * math.pi
                        * t.rotor_radius**2 * v**3 * cp)
    np.testing.assert_allclose(pr.mean_power(still, floor), steady, rtol=1e-6)
    assert (steady < t.rated_power).any()


def test_turbulence_costs_power_near_rated(context):
    power = pr.mean_power(context, {"PS_Mode": 0, "PC_FinePit": 0.0})
    assert power[0] < power[-1] <= 15e6 * (1 + 1e-12)


def test_rosco_file_predictions_are_finite_and_plausible(context, rosco):
    """ROSCO's file at 18 m/s: platform-pitch and rotor-speed std of the order OpenFAST
    flies (0.71 deg, 0.48 rpm, campaign README), not a regression snapshot."""
    p = pr.predict(context, rosco)
    i = list(context.wind_speed).index(18.0)
    assert p["stable"].all()
    assert 0.3 < math.degrees(p["platform_pitch_std"][i]) < 1.5
    assert 0.2 < p["rotor_speed_std"][i] * 30 / math.pi < 1.0
    assert p["rotor_speed_max"][i] > context.rotor_speed[i]


def test_mean_absolute_rate_against_a_gaussian_record():
    from fowt_tune.core.spectra import psd_moments

    w = np.linspace(0.005, 4.0, 4000)
    psd = 1e-3 / ((0.04 - w**2) ** 2 + (0.04 * w) ** 2) + 3 * np.exp(-0.5 * ((w - 0.8) / 0.08)
                                                                      ** 2)
    dt, n = 0.05, int(20 * 3600 / 0.05)
    wk = 2 * np.pi * np.fft.rfftfreq(n, dt)
    amp = np.sqrt(2 * np.interp(wk, w, psd, left=0, right=0) * (wk[1] - wk[0]))
    phase = np.random.default_rng(3).uniform(0, 2 * np.pi, len(wk))
    x = np.fft.irfft(amp * np.exp(1j * phase) * n / 2, n)
    rate = np.mean(np.abs(np.diff(x))) / dt
    assert pr.mean_absolute_rate(psd_moments(psd, w)[2]) == pytest.approx(rate, rel=0.03)
