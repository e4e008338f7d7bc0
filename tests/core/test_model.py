"""State-space matrices and the characteristic polynomial (method.md §2–§3)."""

import numpy as np

from fowt_tune.core.model import Gains, state_matrices
from fowt_tune.core.plant import plant_from_inputs
from fowt_tune.inputs.table import OperatingPoints

from tests.conftest import characteristic_polynomial_closed_form, paper_matrix, random_plant


def _random_gains(rng, n):
    return Gains(k_P=rng.uniform(-1, 3, n), k_I=rng.uniform(0, 1, n),
                 k_beta=rng.uniform(-5, 10, n), k_tau_g=rng.uniform(-1e9, 1e9, n) / 50.0)


def test_matrices_match_the_printed_equations(rng):
    p = random_plant(rng, 5)
    A0, Bc, Bd = state_matrices(p)
    for i in range(5):
        P = p.take(i)
        a = P.N_g / P.J_r
        printed_A0 = [[0, 1, 0, 0],
                      [0, a * P.dTa_dOmega, 0, -P.h_t * a * P.dTa_dV],
                      [0, 0, 0, 1],
                      [0, P.h_t / P.J_t * P.dFa_dOmega, -P.K_t / P.J_t,
                       -(P.D_t + P.h_t**2 * P.dFa_dV) / P.J_t]]
        printed_Bc = [[0, 0], [a * P.dTa_dbeta, -P.N_g**2 / P.J_r], [0, 0],
                      [P.h_t / P.J_t * P.dFa_dbeta, 0]]
        printed_Bd = [[0, 0], [a * P.dTa_dV, 0], [0, 0],
                      [P.h_t / P.J_t * P.dFa_dV, P.dTaw_dw / P.J_t]]
        np.testing.assert_allclose(A0[i], printed_A0, rtol=1e-14, atol=0)
        np.testing.assert_allclose(Bc[i], printed_Bc, rtol=1e-14, atol=0)
        np.testing.assert_allclose(Bd[i], printed_Bd, rtol=1e-14, atol=0)


def test_closed_loop_matches_eq4matrix(rng):
    p, g = random_plant(rng, 5), _random_gains(rng, 5)
    A = paper_matrix(p, g)
    for i in range(5):
        P = p.take(i)
        kP, kI, kb, kt = g.k_P[i], g.k_I[i], g.k_beta[i], g.k_tau_g[i]
        a = P.N_g / P.J_r
        printed = [[0, 1, 0, 0],
                   [kI * a * P.dTa_dbeta, a * (P.dTa_dOmega + kP * P.dTa_dbeta), 0,
                    a * (-P.h_t * P.dTa_dV + kb * P.dTa_dbeta - kt * P.N_g)],
                   [0, 0, 0, 1],
                   [kI * P.h_t / P.J_t * P.dFa_dbeta,
                    P.h_t / P.J_t * (P.dFa_dOmega + kP * P.dFa_dbeta), -P.K_t / P.J_t,
                    (-P.D_t - P.h_t**2 * P.dFa_dV + kb * P.h_t * P.dFa_dbeta) / P.J_t]]
        np.testing.assert_allclose(A[i], printed, rtol=1e-13, atol=0)


def test_np_poly_equals_corrected_closed_form(rng):
    p, g = random_plant(rng, 200), _random_gains(rng, 200)
    A = paper_matrix(p, g)
    closed = characteristic_polynomial_closed_form(p, g)
    for i in range(200):
        reference = np.poly(A[i])
        scale = np.abs(reference) + 1e-12 * np.abs(reference).max()
        assert np.all(np.abs(closed[i] - reference) <= 1e-8 * scale), i


def test_papers_printed_eq10_is_wrong(rng):
    """The notes (§3) say the paper's eq10 coupling term is misprinted: check it differs."""
    p, g = random_plant(rng, 20), _random_gains(rng, 20)
    A = paper_matrix(p, g)
    a = p.a
    rot = np.stack([np.ones(20), -a * (p.dTa_dOmega + p.dTa_dbeta * g.k_P),
                    -a * p.dTa_dbeta * g.k_I], -1)
    plt_ = np.stack([np.ones(20), (p.D_t + p.h_t**2 * p.dFa_dV - g.k_beta * p.h_t
                                   * p.dFa_dbeta) / p.J_t, p.K_t / p.J_t], -1)
    misprinted = np.array([np.polymul(rot[i], plt_[i]) for i in range(20)])
    c = p.N_g * p.h_t / (p.J_r * p.J_t)
    # eq10 as printed: s·[(k_P s + k_I)·dFa/dbeta·h_t·dTa/dV
    #                    + (J_r/N_g·dFa/dbeta·(k_P s + k_I) + dFa/dOmega)(k_beta·dTa/dbeta + k_tau_g·N_g)]
    w = g.k_beta * p.dTa_dbeta + g.k_tau_g * p.N_g
    misprinted[:, 2] += c * (g.k_P * p.dFa_dbeta * p.h_t * p.dTa_dV
                             + p.J_r / p.N_g * p.dFa_dbeta * g.k_P * w)
    misprinted[:, 3] += c * (g.k_I * p.dFa_dbeta * p.h_t * p.dTa_dV
                             + (p.J_r / p.N_g * p.dFa_dbeta * g.k_I + p.dFa_dOmega) * w)
    exact = np.array([np.poly(A[i]) for i in range(20)])
    assert not np.allclose(misprinted, exact, rtol=1e-3)


def test_gearbox_conversion_divides_speed_derivatives_by_N_g():
    pts = OperatingPoints.from_columns(dict(
        wind_speed=[12.0], pitch=[0.1], dTa_dOmega=[-2e7], dTa_dV=[4e6], dTa_dbeta=[-1e8],
        dFa_dOmega=[1e6], dFa_dV=[2e5], dFa_dbeta=[-1e7]))

    class T:
        rotor_inertia, gearbox_ratio, hub_height = 3e8, 50.0, 150.0

    class P:
        pitch_inertia, pitch_damping, pitch_stiffness = 5e10, 0.0, 3e9

    plant = plant_from_inputs(pts, T, P)
    assert plant.dTa_dOmega[0] == -2e7 / 50.0
    assert plant.dFa_dOmega[0] == 1e6 / 50.0
    assert plant.dTa_dV[0] == 4e6 and plant.dTa_dbeta[0] == -1e8
    # the rotor pole a·dTa/dOmega_gen equals dTa/dOmega_rot / J_r whatever N_g
    A0, _, _ = state_matrices(plant)
    np.testing.assert_allclose(A0[0, 1, 1], -2e7 / 3e8, rtol=1e-15)
