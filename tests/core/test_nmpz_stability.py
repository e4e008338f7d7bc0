"""NMPZ conditions against state-space zeros; stability interval and the coupled strategy."""

import numpy as np
import pandas as pd
import pytest
from scipy import signal

from fowt_tune.core import laws, nmpz
from fowt_tune.core.model import Gains, state_matrices
from fowt_tune.core.rosco_loop import loop_modes
from fowt_tune.core.plant import Plant
from fowt_tune.core.rosco_loop import build_loop
from fowt_tune.core.rosco_stability import stable_k_beta_interval

from tests.conftest import (EXAMPLE_TABLE, IEA15, PAPER_NMPZ_CASES, paper_matrix,
                            random_plant)


def _state_space_zeros(plant, gains, output):
    """Non-origin zeros of beta_ol -> state `output` of the closed loop, via ss2tf."""
    A = paper_matrix(plant, gains)
    _, Bc, _ = state_matrices(plant)
    C = np.zeros((1, 4))
    C[0, output] = 1.0
    num, _ = signal.ss2tf(A, Bc[:, [0]], C, np.zeros((1, 1)))
    num = num[0]
    significant = np.abs(num) > 1e-9 * np.abs(num).max()  # ss2tf leaves round-off leaders
    num = num[np.argmax(significant):]
    num = num / num[0]
    roots = np.roots(num)
    scale = max(1.0, np.abs(roots).max())
    return roots[np.abs(roots) > 1e-9 * scale]  # drop the zero at the origin


def _random_gains(rng, plant):
    return Gains(k_P=rng.uniform(0, 2), k_I=rng.uniform(0, 0.3), k_beta=rng.uniform(-3, 6),
                 k_tau_g=float(laws.torque_compensation_gain(plant, rng.uniform(0, 1))))


def test_phi_and_omega_zeros_match_state_space(rng):
    plants = random_plant(rng, 60)
    for i in range(60):
        p = plants.take(i)
        g = _random_gains(rng, p)
        z_phi = _state_space_zeros(p, g, 2)
        assert z_phi.size == 1
        assert z_phi[0].real == pytest.approx(float(nmpz.phi_zero(p)), rel=1e-6)
        z_omega = _state_space_zeros(p, g, 1)
        ours = nmpz.omega_zeros(p, g.k_tau_g)
        assert z_omega.size == 2
        for z in ours:  # each of ours matches one state-space zero
            assert np.abs(z_omega - z).min() <= 1e-6 * abs(z) + 1e-9
        assert (z_phi.real > 0).any() == bool(nmpz.phi_zero(p) > 0)
        assert (z_omega.real > 0).any() == bool(ours.real.max() > 0)


def test_printed_conditions_agree_with_zeros(rng):
    """eq:cond_nmpz and eq:cond_nmpz2 as printed give the same verdicts as the zeros."""
    p = random_plant(rng, 2000)
    k_tau = laws.torque_compensation_gain(p, rng.uniform(0, 1, 2000))
    cond1 = p.dTa_dOmega / p.dTa_dbeta < p.dFa_dOmega / p.dFa_dbeta
    cond2 = p.h_t**2 * (p.dFa_dV - (p.dTa_dV + k_tau * p.N_g / p.h_t) * p.dFa_dbeta
                        / p.dTa_dbeta) < -p.D_t
    assert cond1.any() and (~cond1).any() and cond2.any() and (~cond2).any()
    np.testing.assert_array_equal(nmpz.phi_zero(p) > 0, cond1)
    np.testing.assert_array_equal(nmpz.omega_zeros(p, k_tau)[..., 0].real > 0, cond2)


@pytest.mark.parametrize("D_t", [0.0, 1e8, 1e9])
def test_papers_three_sets_give_the_stated_verdicts(D_t):
    sets = pd.read_csv(PAPER_NMPZ_CASES, comment="#")
    kN = {"dTa_dV": 1e3, "dFa_dV": 1e3, "dTa_dOmega": 1e3, "dFa_dOmega": 1e3,
          "dTa_dbeta": 1e3, "dFa_dbeta": 1e3}
    p = Plant(**{**IEA15, "D_t": D_t}, **{k: sets[k].to_numpy() * f for k, f in kN.items()})
    phi = nmpz.phi_zero(p) > 0
    omega = nmpz.omega_zeros(p, 0.0)[..., 0].real > 0
    for i, row in sets.iterrows():
        if isinstance(row.phi_nmpz, (bool, np.bool_)) or str(row.phi_nmpz) in ("True", "False"):
            assert phi[i] == (str(row.phi_nmpz) == "True"), row.case
        if str(row.omega_nmpz) in ("True", "False"):
            assert omega[i] == (str(row.omega_nmpz) == "True"), row.case


def test_m_tau_g_min_removes_the_omega_nmpz(rng):
    p = random_plant(rng, 400)
    m_min = nmpz.m_tau_g_min(p)
    has = nmpz.omega_zeros(p, 0.0)[..., 0].real > 0
    assert has.any()
    np.testing.assert_array_equal(m_min[~has], 0.0)
    idx = np.flatnonzero(has & np.isfinite(m_min))
    for i in idx[:40]:
        q = p.take(i)
        at = float(laws.torque_compensation_gain(q, m_min[i] * (1 + 1e-9)))
        before = float(laws.torque_compensation_gain(q, m_min[i] * (1 - 1e-6)))
        g = Gains(k_P=0.5, k_I=0.1, k_tau_g=at)
        assert _state_space_zeros(q, g, 1).real.max() <= 1e-7
        assert _state_space_zeros(q, g.replace(k_tau_g=before), 1).real.max() > 0


def test_stable_interval_bounds_are_where_eigenvalues_cross(rng):
    plants = random_plant(rng, 30)
    k_P, k_I = laws.speed_pi_gains(plants, 0.8, rng.uniform(0.02, 0.3, 30))
    gains = Gains(k_P=k_P, k_I=k_I, k_beta=np.zeros(30), k_tau_g=np.zeros(30))
    chosen = laws.k_beta_zeta(plants, 0.3)
    lo, hi = stable_k_beta_interval(build_loop(plants, k_P, k_I, 0.0), 0.0, chosen)
    checked = 0
    for i in range(30):
        p, g = plants.take(i), Gains(k_P=k_P[i], k_I=k_I[i])

        def max_re(k):
            return np.linalg.eigvals(paper_matrix(p, g.replace(k_beta=k))).real.max()

        if np.isnan(lo[i]):
            ks = np.linspace(-100, 100, 201)
            assert all(max_re(k) >= -1e-12 for k in ks)
            continue
        for bound, inward in ((lo[i], 1), (hi[i], -1)):
            if not np.isfinite(bound):
                continue
            step = 1e-6 * (1 + abs(bound))
            assert max_re(bound + inward * step) < 0
            assert max_re(bound - inward * step) > 0
            checked += 1
    assert checked >= 10


def test_coupled_strategy_reaches_its_target_where_reachable():
    """The coupled k_beta on the paper's loop (schedule.coupled_k_beta, the design of
    fowt_tune.tuning.floating_design with no filter): the target where reached, stable."""
    from fowt_tune.tuning.schedule import coupled_k_beta

    t = pd.read_csv(EXAMPLE_TABLE, comment="#")
    t = t[t.wind_speed >= 11]
    p = Plant(**IEA15, dTa_dOmega=t.dTa_dOmega, dTa_dV=t.dTa_dV, dTa_dbeta=t.dTa_dbeta,
              dFa_dOmega=t.dFa_dOmega, dFa_dV=t.dFa_dV, dFa_dbeta=t.dFa_dbeta)
    n = len(t)
    for nu_rot, expect_all in ((0.05, True), (0.2, False)):
        k_P, k_I = laws.speed_pi_gains(p, 1.0, nu_rot)
        gains = Gains(k_P=k_P, k_I=k_I, k_beta=np.zeros(n), k_tau_g=np.zeros(n))
        k, ok = coupled_k_beta(p, k_P, k_I, np.full(n, 0.25))
        modes = loop_modes(paper_matrix(p, gains.replace(k_beta=np.nan_to_num(k))))
        assert ok.all() == expect_all
        np.testing.assert_allclose(modes.zeta_plt[ok], 0.25, atol=1e-6)
        assert modes.stable[ok].all()
        if not expect_all:
            assert not ok[0]  # 11 m/s: no stable k_beta reaches 0.25 with the fast PI
