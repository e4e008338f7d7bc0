"""ROSCO's filtered above-rated loop (fowt_tune.core.rosco_loop / rosco_stability)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.inputs.case import load_case
from fowt_tune.core.rosco_loop import (
    LoopSettings,
    build_loop,
    gains_from_discon,
    hpf_block,
    loop_modes,
    lpf1_block,
    lpf2_block,
    notch_block,
    pade_block,
    series,
    frequency_response,
)
from fowt_tune.core.rosco_stability import stable_k_beta_interval
from fowt_tune.readers.discon import read_discon
from fowt_tune.core.model import Gains
from fowt_tune.core.plant import plant_from_inputs
from fowt_tune.tuning.inputs import above_rated_rows, load_operating_points

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "tests" / "data" / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
CP_CASE = ROOT / "examples" / "iea15_volturnus" / "case_cp_surface.yaml"


def _above(case_path):
    case = load_case(case_path)
    pts = load_operating_points(case)
    ab = above_rated_rows(pts, case.turbine)
    return plant_from_inputs(pts, case.turbine, case.platform).take(ab), pts.wind_speed[ab], \
        pts.pitch[ab]


@pytest.fixture(scope="module")
def shipped():
    return read_discon(SHIPPED)


def test_ideal_loop_is_the_papers_matrix(shipped):
    """With every block off, build_loop is the paper's 4 x 4 matrix A0 + Bc·K0 (method.md
    §2, printed in tests/core/test_model.py), whose characteristic polynomial is the
    corrected eq. (10) of method.md §3."""
    from fowt_tune.core.model import state_matrices
    from tests.conftest import characteristic_polynomial_closed_form

    plant, v, pitch = _above(CASE)
    k_P, k_I, k_beta = gains_from_discon(shipped, pitch, v)
    k_tau = np.linspace(0, 1e6, len(v))
    loop = build_loop(plant, k_P, k_I, k_beta, k_tau)
    assert loop.A.shape == (len(v), 4, 4)
    A0, Bc, _ = state_matrices(plant)
    K0 = np.zeros((len(v), 2, 4))
    K0[:, 0, 0], K0[:, 0, 1], K0[:, 0, 3], K0[:, 1, 3] = k_I, k_P, k_beta, k_tau
    np.testing.assert_allclose(loop.A, A0 + Bc @ K0, rtol=1e-14, atol=0)
    closed = characteristic_polynomial_closed_form(plant, Gains(k_P, k_I, k_beta, k_tau))
    for i in range(len(v)):
        np.testing.assert_allclose(np.poly(loop.A[i]), closed[i], rtol=1e-8,
                                   atol=1e-12 * np.abs(closed[i]).max())


def test_settings_from_the_shipped_file(shipped):
    s = LoopSettings.from_discon(shipped)
    assert (s.F_LPFType, s.F_LPFCornerFreq, s.F_LPFDamping) == (2, 1.0081, 0.7)
    assert s.F_FlCornerFreq == (0.213, 1.0) and s.F_FlHighPassFreq == 0.01042
    assert s.F_TwrTopNotch_Ind == (1,) and s.F_GenSpdNotch_Ind == ()
    assert (s.PA_Mode, s.PA_CornerFreq, s.PA_Damping) == (2, 1.5708, 0.707)
    loop = build_loop(_above(CASE)[0], 0.1, 0.01, 1.0, settings=s)
    assert loop.states == ("theta", "omega", "phi", "phidot", "spd_lpf2", "spd_lpf2_rate",
                           "fl_lpf2", "fl_lpf2_rate", "fl_hpf", "fl_notch1_a", "fl_notch1_b",
                           "pa_lpf2", "pa_lpf2_rate")


@pytest.mark.parametrize("w", [0.05, 0.213, 1.0, 3.355, 7.0])
def test_filter_blocks_match_their_closed_forms(w):
    s = 1j * w
    cases = [
        (lpf1_block(0.8, "x"), 0.8 / (s + 0.8)),
        (lpf2_block(0.213, 0.7, "x"), 0.213**2 / (s * s + 2 * 0.7 * 0.213 * s + 0.213**2)),
        (hpf_block(0.0104, "x"), s / (s + 0.0104)),
        (notch_block(3.355, 0.0, 0.25, "x"), (s * s + 3.355**2)
         / (s * s + 2 * 0.25 * 3.355 * s + 3.355**2)),
        (pade_block(0.005), (1 - s * 0.0025) / (1 + s * 0.0025)),
    ]
    for blk, expected in cases:
        assert blk.response(w)[0] == pytest.approx(expected, rel=1e-12, abs=1e-14)
    chain = series(*(c[0] for c in cases))
    assert chain.response(w)[0] == pytest.approx(np.prod([c[1] for c in cases]), rel=1e-10)


def test_rosco_tustin_lpf2_matches_the_continuous_filter():
    """ROSCO's SecLPFilter difference equation (Filters.f90), run on a sine at DT = 0.01 s,
    has the continuous filter's gain and phase at the platform frequency (warping ~1e-6)."""
    dt, wc, z, w = 0.01, 0.213, 1.0, 0.2
    a2 = dt**2 * wc**2 + 4 + 4 * z * wc * dt
    a1 = 2 * dt**2 * wc**2 - 8
    a0 = dt**2 * wc**2 + 4 - 4 * z * wc * dt
    b2, b1, b0 = dt**2 * wc**2, 2 * dt**2 * wc**2, dt**2 * wc**2
    n = int(600 / dt)
    t = np.arange(n) * dt
    u = np.sin(w * t)
    y = np.zeros(n)
    for k in range(2, n):
        y[k] = (b2 * u[k] + b1 * u[k - 1] + b0 * u[k - 2] - a1 * y[k - 1] - a0 * y[k - 2]) / a2
    tail = t > 300
    basis = np.stack([np.sin(w * t[tail]), np.cos(w * t[tail])], 1)
    c, *_ = np.linalg.lstsq(basis, y[tail], rcond=None)
    h = lpf2_block(wc, z, "x").response(w)[0]
    assert complex(c[0], c[1]) == pytest.approx(h, abs=2e-4)


def test_pitch_to_phi_transfer_matches_the_hand_elimination():
    """beta→phi from C(jwI−A)⁻¹B equals the open-loop transfer eliminated by hand."""
    p = _above(CASE)[0].take(0)
    loop = build_loop(p, 0.0, 0.0, 0.0)
    w = 0.3
    s = 1j * w
    h = frequency_response(loop.A, loop.B[..., :1], loop.C[:1], [w])[0, 0, 0]
    a = p.N_g / p.J_r
    # eliminate omega from r·omega = c13·s·phi + a·dTa/dbeta·beta and
    # pl·phi = c31·omega + h_t/J_t·dFa/dbeta·beta (method.md §2 rows 1 and 3)
    r = s - a * p.dTa_dOmega
    pl = s * s + (p.D_t + p.h_t**2 * p.dFa_dV) / p.J_t * s + p.K_t / p.J_t
    c13, c31 = -p.h_t * a * p.dTa_dV, p.h_t / p.J_t * p.dFa_dOmega
    expected = (c31 * a * p.dTa_dbeta + r * p.h_t / p.J_t * p.dFa_dbeta) / (pl * r
                                                                          - c31 * c13 * s)
    assert h == pytest.approx(expected, rel=1e-9)


def test_constant_power_adds_the_torque_slope():
    plant = _above(CASE)[0].take(3)
    s0 = LoopSettings.ideal()
    s1 = s0.replace(VS_ConstPower=1, VS_RtPwr=15e6, VS_GenEff=95.756, PC_RefSpd=0.79168)
    d = build_loop(plant, 0.5, 0.1, 2.0, settings=s1).A - build_loop(plant, 0.5, 0.1, 2.0,
                                                                      settings=s0).A
    slope = -15e6 / 0.95756 / 0.79168**2                  # dTg/dOmega_g of P/(eta·Omega)
    assert d[1, 1] == pytest.approx(-plant.N_g * plant.a * slope, rel=1e-12)
    d[1, 1] = 0.0
    assert not d.any()


def test_agrees_with_the_numerical_linearisation_of_the_simulation_model(shipped):
    """linear_closed_loop (tests/simulate/linear_loop.py: Jacobian of the nonlinear model, 1st-order speed
    low-pass, LPF2×HPF, the model's actuator) against build_loop with the same blocks."""
    from fowt_tune.simulate.decay import plant_at
    from fowt_tune.simulate.model import FowtModel
    from tests.simulate.linear_loop import linear_closed_loop
    from fowt_tune.simulate.run import initial_state

    model = FowtModel.from_case(load_case(CP_CASE))
    for v in (12.0, 14.0, 18.0):
        point = initial_state(model, shipped, v)
        s = LoopSettings.from_discon(shipped, actuator_bandwidth=model.actuator_bandwidth)
        s = s.replace(F_LPFType=1, F_TwrTopNotch_Ind=(), PA_Mode=0)
        k_P, k_I, k_beta = gains_from_discon(shipped, point.pitch, v)
        loop = build_loop(plant_at(model, point), k_P, k_I, k_beta, settings=s)
        lam_ref = np.sort_complex(np.linalg.eigvals(linear_closed_loop(model, point,
                                                                       shipped)[0]))
        lam = np.sort_complex(np.linalg.eigvals(loop.A))
        np.testing.assert_allclose(lam, lam_ref, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("which", ["ideal", "shipped"])
def test_stable_interval_bounds_are_where_eigenvalues_cross(shipped, which):
    plant, v, pitch = _above(CP_CASE)
    k_P, k_I, k_beta = gains_from_discon(shipped, pitch, v)
    s = LoopSettings.ideal() if which == "ideal" else LoopSettings.from_discon(shipped)
    loop = build_loop(plant, k_P, k_I, k_beta, settings=s)
    lo, hi = stable_k_beta_interval(loop, k_beta)
    grid = np.linspace(-60.0, 160.0, 2201)
    for i in range(len(v)):
        A = loop.A[i] + (grid - k_beta[i])[:, None, None] * (loop.b_k[i][:, None] * loop.c_k)
        stable = np.linalg.eigvals(A).real.max(-1) < 0
        if np.isnan(lo[i]):
            assert not stable.any()
            continue
        for bound in (lo[i], hi[i]):
            if np.isfinite(bound):
                mr = [np.linalg.eigvals(loop.A[i] + (bound + e - k_beta[i])
                                        * np.outer(loop.b_k[i], loop.c_k)).real.max()
                      for e in (-1e-6, 1e-6)]
                assert mr[0] * mr[1] < 0, (v[i], bound, mr)
        # brute force: the stable grid run containing k_beta (or nearest) equals [lo, hi]
        inside = (grid > lo[i]) & (grid < hi[i])
        assert stable[inside].all()
        step = grid[1] - grid[0]
        for bound, side in ((lo[i], -1), (hi[i], 1)):
            if np.isfinite(bound) and grid[0] < bound + side * step < grid[-1]:
                j = np.searchsorted(grid, bound + side * step)
                assert not stable[j] or not stable[max(j - 1, 0)]


def _shipped_copy(tmp_path):
    perf = (ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt").resolve()
    dst = tmp_path / "DISCON.IN"
    dst.write_text(re.sub(r'^"[^"]*"(\s+! PerfFileName)', f'"{perf}"\\1', SHIPPED.read_text(),
                          flags=re.MULTILINE))
    return dst


@pytest.mark.parametrize("wind", [12.0, 14.0])
def test_free_decay_of_the_shipped_file_matches_the_loop_model(tmp_path, wind):
    """ROSCO's shipped IEA-15/VolturnUS-S file flown by libdiscon in the 2-DOF model: the
    platform damping fitted to a 100 s free decay (0.1° offset) is the filtered loop's within
    0.01 (the paper's loop says −0.054 / −0.003: unstable / undamped). Measured (300 s,
    benchmarks/bench_real_loop.py): 12 m/s lin 0.0141 sim 0.0139."""
    from fowt_tune.rosco.runner import library_path
    from fowt_tune.simulate.decay import free_decay
    from fowt_tune.simulate.model import FowtModel

    try:
        library_path()
    except FileNotFoundError:  # pragma: no cover
        pytest.fail("ROSCO's libdiscon is not installed")
    model = FowtModel.from_case(load_case(CP_CASE))
    r = free_decay(model, _shipped_copy(tmp_path), wind, duration=100.0,
                   phi_offset=math.radians(0.1))
    assert r["ok"], r["error"]
    assert r["zeta_sim"] == pytest.approx(r["zeta_lin"], abs=0.01)
    assert r["nu_sim"] == pytest.approx(r["nu_lin"], rel=0.02)
    assert r["zeta_ideal"] < r["zeta_lin"] - 0.05


def test_floating_design_reaches_the_target_or_the_best_reachable(shipped):
    """ROSCO's default PI (nu_rot 0.2, zeta_rot 1) with the shipped file's other filters:
    one floating-feedback filter for all points, k_beta per point. Where reported reachable
    the filtered loop's platform damping is the target (1e-4) and stable; elsewhere no k_beta
    of a fine brute-force scan of the chosen filter's stable interval does better than the
    reported best by more than the scan's resolution."""
    from fowt_tune.core.laws import speed_pi_gains
    from fowt_tune.tuning.floating_design import design_floating_feedback

    plant, v, _ = _above(CASE)
    pick = np.isin(v, (11.0, 14.0, 20.0))
    plant, v = plant.take(pick), v[pick]
    k_P, k_I = speed_pi_gains(plant, 1.0, 0.2)
    s = LoopSettings.from_discon(shipped)
    target = 0.25
    r = design_floating_feedback(plant, k_P, k_I, s, target, corners=(0.213, 0.4),
                                 dampings=(1.0,), samples=41)
    assert r.settings.F_FlCornerFreq in ((0.213, 1.0), (0.4, 1.0))
    loop = build_loop(plant, k_P, k_I, r.k_beta, settings=r.settings)
    modes = loop_modes(loop.A)
    assert r.reachable.any()
    for i in range(len(v)):
        assert modes.stable[i]
        np.testing.assert_allclose(modes.zeta_plt[i], r.zeta_plt[i], rtol=1e-9)
        if r.reachable[i]:
            assert abs(modes.zeta_plt[i] - target) <= 1e-4
        else:
            grid = np.linspace(r.k_beta_lo[i], r.k_beta_hi[i], 802)[1:-1]
            A = loop.A[i] + (grid - r.k_beta[i])[:, None, None] * np.outer(loop.b_k[i],
                                                                           loop.c_k)
            m = loop_modes(A)
            zmax = np.max(np.where(m.stable, m.zeta_plt, -np.inf))
            assert zmax <= r.zeta_plt[i] + 2e-3, (v[i], zmax, r.zeta_plt[i])
            assert zmax < target
    h = r.settings.floating_chain().response(plant.nu_plt)
    np.testing.assert_allclose(r.filter_phase, np.degrees(np.angle(h)))


def test_floating_design_ties_go_to_the_fixed_order(shipped):
    """Candidates are searched and tied in one fixed order (corner, then damping, ascending),
    whatever order they are given in: reversed grids give the same design bit for bit, and
    a filter given twice ties with itself (scores equal) and is chosen once."""
    from fowt_tune.core.laws import speed_pi_gains
    from fowt_tune.tuning.floating_design import design_floating_feedback

    plant, v, _ = _above(CASE)
    plant = plant.take(np.isin(v, (11.0, 14.0, 20.0)))
    k_P, k_I = speed_pi_gains(plant, 1.0, 0.2)
    args = (plant, k_P, k_I, LoopSettings.from_discon(shipped), 0.25)
    one = design_floating_feedback(*args, corners=(0.213, 0.4, 1.0), dampings=(0.7, 1.0),
                                   samples=41)
    two = design_floating_feedback(*args, corners=(1.0, 0.4, 0.213, 0.4),
                                   dampings=(1.0, 0.7), samples=41)
    assert one.settings == two.settings and one.scores == two.scores
    assert [(x["corner"], x["damping"]) for x in one.scores] == [
        (0.213, 0.7), (0.213, 1.0), (0.4, 0.7), (0.4, 1.0), (1.0, 0.7), (1.0, 1.0)]
    for name in ("k_beta", "reachable", "zeta_plt", "nu_plt", "zeta_rot", "nu_rot",
                 "k_beta_lo", "k_beta_hi", "filter_gain", "filter_phase"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name), err_msg=name)


def test_choice_breaks_ties_within_the_stated_tolerance():
    """_choose: keys within SCORE_TIE of the best are tied, part by part, and the first in
    the pool's order wins; a difference larger than the tolerance decides."""
    from fowt_tune.tuning.floating_design import SCORE_TIE, _choose

    keys = [(0.5, -2.0), (0.5 + 0.5 * SCORE_TIE, -3.0), (0.5 - 0.5 * SCORE_TIE, -1.0),
            (0.4, 0.0)]
    assert _choose(keys, range(4)) == 2           # tied on the score, least activity
    keys[2] = (0.5 - 0.5 * SCORE_TIE, -2.0 + 0.5 * SCORE_TIE)
    assert _choose(keys, range(4)) == 0           # tied on both: the first
    keys[1] = (0.5 + 2 * SCORE_TIE, -3.0)
    assert _choose(keys, range(4)) == 1           # a real difference in score decides
    assert _choose(keys, [3, 0]) == 0


def test_free_decay_of_a_committed_tuning_matches_the_loop_model():
    """schedules/iea15_zeta_0.25 at 14 m/s: its own filters (F_LPFType 1 at 1.58 rad/s,
    floating LPF2 at 1.10 rad/s) make the platform mode grow (filtered loop −0.057, paper's
    loop −0.041); the simulated growth from 0.02° (fitted while below 0.2°) has the filtered
    loop's rate within 0.01."""
    from fowt_tune.rosco.runner import library_path
    from fowt_tune.simulate.decay import free_decay
    from fowt_tune.simulate.model import FowtModel

    try:
        library_path()
    except FileNotFoundError:  # pragma: no cover
        pytest.fail("ROSCO's libdiscon is not installed")
    model = FowtModel.from_case(load_case(CP_CASE))
    r = free_decay(model, ROOT / "schedules" / "iea15_zeta_0.25" / "DISCON.IN", 14.0,
                   duration=100.0, phi_offset=math.radians(0.02))
    assert r["ok"], r["error"]
    assert r["zeta_lin"] < 0
    assert r["zeta_sim"] == pytest.approx(r["zeta_lin"], abs=0.01)
    assert r["nu_sim"] == pytest.approx(r["nu_lin"], rel=0.02)


def test_loop_analysis_of_the_shipped_file_on_the_openfast_case(shipped):
    """Issue 11's 'done' check: ROSCO's shipped file on examples/iea15_volturnus/case.yaml
    is stable at every above-rated point in the loop ROSCO runs, while the idealised loop
    reports it unstable at 11–14 m/s (−0.0004, −0.058, −0.019, −0.002)."""
    from fowt_tune.tuning.schedule import closed_loop_analysis

    plant, v, pitch = _above(CASE)
    k_P, k_I, k_beta = gains_from_discon(shipped, pitch, v)
    c = closed_loop_analysis(plant, Gains(k_P, k_I, k_beta, 0.0),
                             settings=LoopSettings.from_discon(shipped))
    assert c["stable"].all()
    assert (c["zeta_plt_coupled"] > 0).all()
    np.testing.assert_allclose(c["zeta_plt_ideal"][:4],
                               [-0.0004, -0.0576, -0.0189, -0.0016], atol=1e-4)
    assert (c["k_beta_stable_min"] < k_beta).all() and (k_beta < c["k_beta_stable_max"]).all()


@pytest.mark.parametrize("target", [0.05, 0.3, 0.6])
def test_damping_crossings_are_exact_and_complete(shipped, target):
    """damping_crossing_gains against the eigenvalues: at every returned k_beta some root
    of A + k·b·cᵀ has damping ``target`` (1e-8) at the returned |s|; and a dense k_beta
    scan of the stable interval finds no change of sign of Π(zeta_i − target) over the
    complex roots (Im > 0) that no returned crossing explains (inside the interval a pair
    leaving the real axis does so at zeta = 1, which changes no sign). Not 0.25: the
    shipped notch's poles have that damping at k_beta = 0 and barely move with it."""
    from fowt_tune.core.laws import speed_pi_gains
    from fowt_tune.core.rosco_stability import affine_polynomials, damping_crossing_gains

    plant, v, _ = _above(CASE)
    k_P, k_I = speed_pi_gains(plant, 1.0, 0.2)
    base = LoopSettings.from_discon(shipped)
    for corner in ((0.213, 1.0), (0.6, 0.5), (1.5, 0.7)):
        loop = build_loop(plant, k_P, k_I, 0.0, settings=base.replace(F_FlCornerFreq=corner))
        p0, p1 = affine_polynomials(loop, 0.0)
        k_cross, nu = damping_crossing_gains(p0, p1, target)
        lo, hi = stable_k_beta_interval(loop, 0.0)
        for i in range(len(v)):
            bc = np.outer(loop.b_k[i], loop.c_k)
            for k, n in zip(k_cross[i], nu[i]):
                if np.isfinite(k):
                    lam = np.linalg.eigvals(loop.A[i] + k * bc)
                    err = np.abs(-lam.real / np.abs(lam) - target) + np.abs(np.abs(lam) - n) / n
                    assert err.min() < 1e-8, (corner, v[i], k)
            if np.isnan(lo[i]):
                continue  # no stable k_beta: roots leave the real axis at zeta = -1 there
            a = lo[i] if np.isfinite(lo[i]) else -100.0
            b = hi[i] if np.isfinite(hi[i]) else 100.0
            grid = np.linspace(a, b, 1502)[1:-1]
            lam = np.linalg.eigvals(loop.A[i] + grid[:, None, None] * bc)
            with np.errstate(invalid="ignore", divide="ignore"):
                gap = -lam.real / np.abs(lam) - target
            factor = np.where(lam.imag > 1e-9, gap, 1.0)
            sign = np.sign(np.prod(factor, axis=-1))
            for j in np.flatnonzero(sign[1:] != sign[:-1]):
                # within a grid cell either side (a root at 1e-7 of the ray at a node)
                found = np.isfinite(k_cross[i]) & (k_cross[i] >= grid[max(j - 1, 0)]) \
                    & (k_cross[i] <= grid[min(j + 2, grid.size - 1)])
                assert found.any(), (corner, v[i], grid[j], grid[j + 1])
