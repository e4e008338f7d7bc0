"""The one spectral predictor (fowt_tune.tuning.predict.predict_plant) on the 2-DOF plant as
a FullPlant and on the full-order plant, against independent derivations: the Lyapunov
variance, python-control's sensitivity, the closed loop's own eigen-decomposition."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.core.full_loop import close_loop, frequency_response, plant_response
from fowt_tune.core.full_plant import Structure
from fowt_tune.inputs.case import load_case
from fowt_tune.readers.discon import read_discon
from fowt_tune.tuning import predict as P

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
TOWER = Structure(tower_base_height=15.0, rna_mass=1.017e6, tower_mass=1.263e6,
                  tower_cm_height=71.0)


@pytest.fixture(scope="module")
def case():
    return load_case(EXAMPLE / "case.yaml")


@pytest.fixture(scope="module")
def rosco():
    return read_discon(ROSCO_FILE)


@pytest.fixture(scope="module")
def two_dof(case):
    return P.case_two_dof_plant(case, structure=TOWER)


class _Flat:
    """A flat one-sided wind spectrum S0 and no sea (an Environment's interface)."""

    def __init__(self, n, s0):
        self.n, self.s0 = n, s0

    def wind_psd(self, w, rotor_speed=None):
        return np.full((self.n, len(w)), self.s0)

    def wave_psd(self, w):
        return np.zeros((self.n, len(w)))


def _loop(core, values, wind_speed, pitch, gen_speed):
    from fowt_tune.core.rosco_loop import LoopSettings, build_loop, gains_from_discon

    k_P, k_I, k_beta = gains_from_discon(values, pitch, wind_speed)
    loop = build_loop(core, k_P, k_I, k_beta, settings=LoopSettings.from_discon(values),
                      gen_speed=gen_speed)
    return loop, np.asarray(k_P), np.asarray(k_I)


def test_white_noise_variance_equals_the_lyapunov_solution(two_dof, rosco):
    """The 2-DOF plant as a FullPlant in the one predictor: a flat wind spectrum S0 gives
    var(phi) = pi·S0·P_phiphi with A·P + P·A^T + b·b^T = 0 of build_loop's 2-DOF loop."""
    from scipy.linalg import solve_continuous_lyapunov

    plant, core = two_dof
    keep = [5, 9]
    sub, core = plant.take(keep), core.take(keep)
    w = np.unique(np.concatenate([np.linspace(1e-4, 4.0, 16_000),
                                  np.geomspace(4.0, 4000.0, 6_000)]))
    s0 = 1.0
    table = P.predict_plant(sub, [rosco], _Flat(len(keep), s0), w=w)
    got = table.values["platform_pitch_std"][0] ** 2
    loop, _, _ = _loop(core, rosco, sub.wind_speed, sub.op["pitch"], sub.op["gen_speed"])
    for i in range(len(keep)):
        b = loop.B[i][:, 1:2]
        Pm = solve_continuous_lyapunov(loop.A[i], -b @ b.T)
        assert got[i] == pytest.approx(math.pi * s0 * Pm[2, 2], rel=2e-3)
    assert table.stable.all()


def test_speed_loop_sensitivity_against_python_control(two_dof, rosco):
    """Ms = max |1/(1 − L)|, L the PI times the plant with the floating loop closed
    (positive feedback in our convention: beta = +k_P·omega_f + k_I·theta), built with
    python-control from build_loop's loop with the PI's row taken out."""
    import control

    plant, core = two_dof
    w = np.geomspace(0.02, 5.0, 60)
    i = 3
    loop, k_P, k_I = _loop(core, rosco, plant.wind_speed, plant.op["pitch"],
                           plant.op["gen_speed"])
    A = loop.A[i]
    wf = A[0, :].copy()
    b = loop.B[i][:, 0]
    k_pi = k_P[i] * wf + k_I[i] * np.eye(len(wf))[0]
    L = control.ss(A - np.outer(b, k_pi), b[:, None], k_pi[None, :], 0.0)
    expected = np.abs(1.0 / (1.0 - control.frequency_response(L, w).complex.ravel())).max()
    table = P.predict_plant(plant.take([i]), [rosco], _Flat(1, 1.0), w=w)
    assert table.values["speed_loop_ms"][0, 0] == pytest.approx(expected, rel=1e-7)


def test_two_dof_tower_moment_is_the_simulators_linearised(two_dof):
    """The 2-DOF plant's tower-base moment row is the 2-DOF simulator's moment
    (simulate.model.FowtModel.tower_base_moment) at a small state, with the thrust
    perturbation and the platform acceleration of the same plant."""
    from fowt_tune.core.full_plant import INPUTS
    from fowt_tune.simulate.model import FowtModel

    plant, core = two_dof
    model = FowtModel.from_case(load_case(EXAMPLE / "case.yaml"), structure=TOWER)
    rng = np.random.default_rng(3)
    i = 4
    x = rng.standard_normal(3) * np.array([0.01, 1e-4, 1e-4])
    u = np.zeros(len(INPUTS))
    u[INPUTS.index("wind")], u[INPUTS.index("pitch")] = 0.3, 1e-3
    y = plant.C[i] @ x + plant.D[i] @ u
    m = plant.output("tower_base_moment")
    h = float(core.h_t[i])
    thrust = (core.dFa_dV[i] * (u[INPUTS.index("wind")] - h * x[2])
              + core.dFa_dbeta[i] * u[INPUTS.index("pitch")] + core.dFa_dOmega[i] * x[0])
    acc = plant.A[i, 2] @ x + plant.B[i, 2] @ u
    expected = model.tower_base_moment(thrust, x[1], acc) - model.tower_base_moment(0, 0, 0)
    assert y[m] == pytest.approx(float(expected), rel=1e-6)


def test_the_responses_are_the_closed_loops_own_with_the_drag(case, rosco):
    """feedback closures of the open plant's response (the predictor) give the responses of
    the closed loop's own eigen-decomposition (close_loop + frequency_response), around the
    full-order plant with the drag linearized at the converged velocities."""
    from fowt_tune.inputs.plant_model import read_plant_model

    plant = read_plant_model(EXAMPLE / "plant_model.npz")
    plant = plant.take([list(plant.wind_speed).index(16.0)])
    env = P.environment(case, plant.wind_speed)
    w = P.frequency_grid()
    table = P.predict_plant(plant, [rosco], env, w=w, modes=False)
    [(_, ctrl)] = P._controllers(plant, [rosco])
    factor = P._wave_columns(plant, w)
    Sv, Se = env.wind_psd(w, plant.op["rotor_speed"]), env.wave_psd(w)
    outs = ("platform_pitch", "rotor_speed", "blade_pitch", "tower_base_moment")
    vel = tuple(v for _, v, _ in P.PLATFORM_DOFS)
    sigma = np.zeros((1, 1, 3))
    for _ in range(P.DRAG_ITERATIONS):                         # the same fixed point
        loop = close_loop(P._with_drag(plant, sigma), ctrl)
        H = frequency_response(loop, w, outputs=outs + vel)
        psd = (np.abs(H[..., 0]) ** 2 * Sv[..., None]
               + np.abs((H * factor[:, None, :]).sum(axis=-1)) ** 2 * Se[..., None])
        sigma = np.sqrt(np.trapezoid(psd[..., 4:], w, axis=-2))
    std = np.sqrt(np.trapezoid(psd[..., :4], w, axis=-2))[0, 0]
    for k, key in enumerate(("platform_pitch_std", "rotor_speed_std", "blade_pitch_std",
                             "tower_base_moment_std")):
        assert table.values[key][0, 0] == pytest.approx(std[k], rel=1e-6), key
    assert table.stable.all() and (table.max_real < 0).all()


def test_plant_response_is_the_resolvent(two_dof):
    plant, _ = two_dof
    w = np.array([0.05, 0.3, 2.0])
    r = plant_response(plant.take([0]), w)
    M = 1j * w[:, None, None] * np.eye(3) - plant.A[0]
    ref = plant.C[0] @ np.linalg.solve(M, np.broadcast_to(plant.B[0], (3,) + plant.B[0].shape)
                                       .astype(complex)) + plant.D[0]
    np.testing.assert_allclose(r.H[0], ref, rtol=1e-10, atol=1e-14 * np.abs(ref).max())


def test_rosco_file_predictions_are_plausible_on_both_plants(case, rosco, two_dof):
    """ROSCO's file at 18 m/s: platform-pitch and rotor-speed std of the order OpenFAST
    flies (0.71 deg, 0.48 rpm, campaign README), not a regression snapshot."""
    plant, _ = two_dof
    i = list(plant.wind_speed).index(18.0)
    for sub in (plant.take([i]), None):
        if sub is None:
            from fowt_tune.inputs.plant_model import read_plant_model

            full = read_plant_model(EXAMPLE / "plant_model.npz")
            sub = full.take([list(full.wind_speed).index(18.0)])
        t = P.predict_plant(sub, [rosco], P.environment(case, sub.wind_speed))
        assert t.stable.all()
        assert 0.3 < math.degrees(t.values["platform_pitch_std"][0, 0]) < 1.5
        assert 0.2 < t.values["rotor_speed_std"][0, 0] * 30 / math.pi < 1.0
        assert t.values["rotor_speed_max"][0, 0] > sub.op["rotor_speed"][0]


def test_a_case_without_a_plant_model_is_predicted_on_its_two_dof_plant(case, rosco,
                                                                      two_dof):
    """case_predictions (``fowt-tune predict``) falls back to the case's 2-DOF plant: the
    same table as predict_plant on case_two_dof_plant, with a note."""
    import dataclasses

    bare = dataclasses.replace(case, plant_model=None)
    table = P.case_predictions(bare, [rosco], wind_speeds=[18.0])
    plant, _ = P.case_two_dof_plant(bare)
    i = list(plant.wind_speed).index(18.0)
    direct = P.predict_plant(plant.take([i]), [rosco], P.environment(bare, [18.0]))
    assert table.model == "2-DOF" and any("2-DOF" in n for n in table.notes)
    np.testing.assert_allclose(table.values["tower_del_m4"], direct.values["tower_del_m4"],
                               rtol=1e-12)


def test_small_solves_and_products_are_numpys():
    """solve_small (Cramer up to 3x3, LAPACK beyond) and multiply_small on frequency-last
    stacks against numpy.linalg.solve and matmul per frequency, with a feedback constant in
    frequency (last axis 1) broadcasting."""
    from fowt_tune.core.full_loop import multiply_small, solve_small

    rng = np.random.default_rng(3)
    for k in (1, 2, 3, 4):
        M = rng.standard_normal((2, k, k, 5)) + 1j * rng.standard_normal((2, k, k, 5))
        b = rng.standard_normal((2, k, 3, 1)) + 1j * rng.standard_normal((2, k, 3, 1))
        x = solve_small(M, b)
        ref = np.linalg.solve(np.moveaxis(M, -1, -3),
                              np.broadcast_to(np.moveaxis(b, -1, -3), (2, 5, k, 3)))
        np.testing.assert_allclose(np.moveaxis(x, -1, -3), ref, rtol=1e-10, atol=1e-12)
        a = rng.standard_normal((4, k, 5)) + 0j
        np.testing.assert_allclose(
            np.moveaxis(multiply_small(a, M), -1, -3),
            np.moveaxis(a, -1, -3) @ np.moveaxis(M, -1, -3), rtol=1e-12)


def test_closing_part_of_a_feedback_is_that_part_of_the_whole(case):
    """close_feedback's rows/columns are the same entries of the full closure, and the
    full closure is the closed loop's own response: (I - H K)^-1 H for sensors = inputs."""
    from fowt_tune.core.full_loop import close_feedback

    rng = np.random.default_rng(4)
    H = rng.standard_normal((6, 5, 7)) + 1j * rng.standard_normal((6, 5, 7))
    K = rng.standard_normal((2, 2, 7)) * 0.3 + 0j
    full = close_feedback(H, K, [1, 4], [0, 3])
    part = close_feedback(H, K, [1, 4], [0, 3], rows=[5, 0, 1], columns=range(2, 5))
    np.testing.assert_allclose(part, full[[5, 0, 1]][:, 2:5], rtol=1e-12)
    # square: sensors and inputs the same 2 indices of a 2x2 system -> (I - H K)^-1 H
    h = H[:2, :2]
    ref = np.stack([np.linalg.solve(np.eye(2) - h[..., f] @ K[..., f], h[..., f])
                    for f in range(7)], axis=-1)
    np.testing.assert_allclose(close_feedback(h, K, [0, 1], [0, 1]), ref, rtol=1e-10)


def test_sensitivity_bandwidth_of_a_first_order_loop_is_its_corner():
    """|S| = w/sqrt(w² + a²) (S = s/(s + a), an integrator loop of gain a) reaches 1/√2
    at w = a exactly; a loop above the level from the first frequency gives w[0], one that
    never reaches it w[-1]."""
    w = np.geomspace(1e-3, 10.0, 400)
    a = np.array([[0.05], [0.3]])
    mag = w / np.sqrt(w**2 + a**2)
    np.testing.assert_allclose(P.sensitivity_bandwidth(mag, w), a[:, 0], rtol=2e-3)
    assert P.sensitivity_bandwidth(np.ones_like(w), w) == w[0]
    assert P.sensitivity_bandwidth(np.full_like(w, 0.1), w) == w[-1]


def test_the_bandwidth_constraint_excludes_the_file_that_flew_into_region_2(case, rosco):
    """The 2-DOF-chosen file (examples/iea15_volturnus/optimize/DISCON.IN) flew into region
    2 at 14 m/s (rotor speed down to 69 % of rated, power -17 %; the example README's
    table); the full-order-chosen file did not. On the full-order plant the speed-loop
    bandwidth constraint fails for the first at 14 m/s and holds for the second."""
    from fowt_tune.inputs.plant_model import read_plant_model
    from fowt_tune.tuning import optimize as opt

    full = read_plant_model(EXAMPLE / "plant_model.npz")
    sub = full.take([list(full.wind_speed).index(14.0)])
    files = [rosco, read_discon(EXAMPLE / "optimize" / "DISCON.IN"),
             read_discon(EXAMPLE / "optimize" / "full_order" / "DISCON.IN")]
    t = P.predict_plant(sub, files, P.environment(case, sub.wind_speed), modes=False,
                        still_water=False)
    ratio = t.values["speed_loop_bandwidth"][:, 0] / t.values["speed_loop_bandwidth"][0, 0]
    assert ratio[1] < opt.BANDWIDTH_OF_BASELINE < ratio[2]
