"""Tuning laws checked against the eigenvalues of the state-space matrices."""

import numpy as np
import pytest

from fowt_tune.core import laws
from fowt_tune.core.convention import from_rosco, to_rosco
from fowt_tune.core.model import Gains
from fowt_tune.core.rosco_loop import loop_modes
from fowt_tune.core.plant import Plant

from tests.conftest import IEA15, paper_matrix, random_plant


def _pair_damping(roots):
    lam = roots[np.argmax(roots.imag)]
    return -lam.real / abs(lam), abs(lam)


def test_pi_gains_give_chi_rot_with_exact_zeta_and_nu(rng):
    p = random_plant(rng, 100)
    zeta = rng.uniform(0.3, 0.9, 100)  # underdamped, so the pair is complex
    nu = rng.uniform(0.02, 0.5, 100)
    k_P, k_I = laws.speed_pi_gains(p, zeta, nu)
    a = p.a
    for i in range(100):
        chi_rot = [1.0, -a[i] * (p.dTa_dOmega[i] + p.dTa_dbeta[i] * k_P[i]),
                   -a[i] * p.dTa_dbeta[i] * k_I[i]]
        z, w = _pair_damping(np.roots(chi_rot))
        assert z == pytest.approx(zeta[i], rel=1e-10)
        assert w == pytest.approx(nu[i], rel=1e-10)


def test_pi_loop_eigenvalues_when_platform_is_decoupled(rng):
    """With no aerodynamic coupling the rotor pair of eig(A) is exactly (zeta_rot, nu_rot)."""
    p = random_plant(rng, 30)
    p.dTa_dV[:] = 0.0
    p.dFa_dOmega[:] = 0.0
    p.dFa_dbeta[:] = 0.0
    k_P, k_I = laws.speed_pi_gains(p, 0.7, 0.2)
    modes = loop_modes(paper_matrix(p, Gains(k_P=k_P, k_I=k_I)))
    np.testing.assert_allclose(modes.zeta_rot, 0.7, rtol=1e-9)
    np.testing.assert_allclose(modes.nu_rot, 0.2, rtol=1e-9)
    np.testing.assert_allclose(modes.nu_plt, np.sqrt(p.K_t / p.J_t), rtol=1e-9)


def test_zeta_formula_is_exact_for_decoupled_platform(rng):
    """k_P = k_I = 0 and dFa/dOmega = 0: eig(A) gives exactly zeta_plt (eq:plt_dyn_param)."""
    p = random_plant(rng, 100)
    p.dFa_dOmega[:] = 0.0
    target = rng.uniform(-0.1, 0.6, 100)
    k_beta = laws.k_beta_zeta(p, target)
    k_tau_g = laws.torque_compensation_gain(p, rng.uniform(0, 1, 100))
    A = paper_matrix(p, Gains(k_beta=k_beta, k_tau_g=k_tau_g))
    for i in range(100):
        lam = np.linalg.eigvals(A[i])
        platform = lam[np.argmax(np.abs(lam.imag))]  # the only oscillatory pair
        assert -platform.real / abs(platform) == pytest.approx(target[i], abs=1e-9)
    modes = loop_modes(A)
    np.testing.assert_allclose(modes.zeta_plt, target, atol=1e-9)
    np.testing.assert_allclose(laws.decoupled_platform_damping(p, k_beta), target, atol=1e-12)


def test_zeta0_and_sign_of_k_beta():
    p = Plant(**IEA15, dTa_dOmega=-1.48e7, dTa_dV=4.478e6, dTa_dbeta=-6.209e7,
              dFa_dOmega=1.79e6, dFa_dV=1.85e5, dFa_dbeta=-6.757e6)
    zeta0 = laws.open_loop_platform_damping(p)
    assert zeta0 == pytest.approx(150.0**2 * 1.85e5 / (2 * np.sqrt(2.751e9 * 5.634e10)))
    assert laws.k_beta_zeta(p, zeta0 + 0.1) > 0 > laws.k_beta_zeta(p, zeta0 - 0.1)
    assert laws.k_beta_zeta(p, zeta0) == pytest.approx(0.0, abs=1e-12)


def test_rosco_strategy_matches_shipped_discon():
    """ROSCO's IEA-15 DISCON has Fl_Kp = -9.1984 at Fl_U = 11.277 m/s; our k_beta_rosco from
    the OpenFAST sensitivities, interpolated to that speed, gives Fl_Kp within 5 %."""
    import pandas as pd

    from tests.conftest import EXAMPLE_TABLE

    t = pd.read_csv(EXAMPLE_TABLE, comment="#")
    p = Plant(**IEA15, dTa_dOmega=t.dTa_dOmega, dTa_dV=t.dTa_dV, dTa_dbeta=t.dTa_dbeta,
              dFa_dOmega=t.dFa_dOmega, dFa_dV=t.dFa_dV, dFa_dbeta=t.dFa_dbeta)
    _, _, fl_kp = to_rosco(0, 0, laws.k_beta_rosco(p))
    assert np.interp(11.277, t.wind_speed, fl_kp) == pytest.approx(-9.1984, rel=0.05)
    assert (laws.k_beta_rosco(p) > 0).all()


def test_torque_compensation_and_its_limit():
    p = Plant(**{**IEA15, "N_g": 2.0}, dTa_dOmega=-1e7, dTa_dV=np.array([4e6, 6e6]),
              dTa_dbeta=-1e8, dFa_dOmega=0, dFa_dV=2e5, dFa_dbeta=-1e7)
    k = laws.torque_compensation_gain(p, 1.0)
    np.testing.assert_allclose(k, -150.0 / 2.0 * np.array([4e6, 6e6]))

    class Limit:
        max_torque_fraction, pitch_amplitude = 0.1, np.radians(2.0)

    rated = 1.9e7
    k_lim, limited = laws.limit_torque_compensation(k, p, rated, Limit)
    frac = laws.torque_compensation_fraction(k_lim, p, rated, Limit.pitch_amplitude)
    assert limited.all() and np.allclose(frac, 0.1)
    assert (np.sign(k_lim) == np.sign(k)).all()
    k_none, limited = laws.limit_torque_compensation(k, p, rated, None)
    assert not limited.any() and np.array_equal(k_none, k)


def test_rosco_sign_convention_round_trip():
    kp, ki, fl = to_rosco([1.5], [0.2], [3.0])
    assert kp[0] == -1.5 and ki[0] == -0.2 and fl[0] == -3.0
    back = from_rosco(kp, ki, fl)
    assert [b[0] for b in back] == [1.5, 0.2, 3.0]


def test_platform_mode_identified_by_eigenvector(rng):
    """Whether the rotor loop is faster or slower than the platform, the pair called
    'platform' is the one of chi_plt (weak coupling, so the truth is known)."""
    p = random_plant(rng, 40)
    p.dFa_dOmega[:] = 0.0
    p.dFa_dbeta *= 1e-3
    p.dTa_dV *= 1e-3
    nu_plt = np.sqrt(p.K_t / p.J_t)
    nu = np.where(np.arange(40) % 2 == 0, 3.0, 0.3) * nu_plt
    k_P, k_I = laws.speed_pi_gains(p, 0.5, nu)
    modes = loop_modes(paper_matrix(p, Gains(k_P=k_P, k_I=k_I)))
    assert (modes.platform_share > 0.9).all()
    np.testing.assert_allclose(modes.nu_plt, nu_plt, rtol=1e-3)
    np.testing.assert_allclose(modes.zeta_plt, laws.open_loop_platform_damping(p), atol=1e-3)
    np.testing.assert_allclose(modes.nu_rot, nu, rtol=1e-3)
    np.testing.assert_allclose(modes.zeta_rot, 0.5, atol=1e-3)


def test_iea15_coupled_mode_is_unstable_near_rated_with_fast_pi(example_result):
    """method.md §5: at 11 m/s, PI 0.2 rad/s / zeta 1 and k_beta = 0, zeta_plt ≈ -0.16."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.tuning.schedule import tune

    from tests.conftest import EXAMPLE_CASE

    ref = tune(load_case(EXAMPLE_CASE, {"control.k_beta_strategy": "none"})).frame
    row = ref[ref.wind_speed == 11.0].iloc[0]
    # the paper's (unfiltered) loop is kept in the *_ideal columns
    assert row.zeta_plt_ideal == pytest.approx(-0.16, abs=0.01)
    assert not row.stable_ideal
    slow = tune(load_case(EXAMPLE_CASE, {"control.nu_rot": 0.01, "control.zeta_plt": 0.25,
                                         "control.k_beta_strategy": "zeta"})).frame
    above = slow[slow.above_rated]
    assert (np.abs(above.zeta_plt_ideal - 0.25) < 0.03).all()
    assert above.stable_ideal.all()


def test_closed_form_participation_equals_numerical_eigenvectors(rng):
    """The paper's loop's closed-form participation (loop_modes' 4 x 4 path) against V and
    V^-1 from LAPACK."""
    from fowt_tune.core.rosco_loop import _paper_platform_share as participation_share

    p = random_plant(rng, 3000)
    k_P, k_I = laws.speed_pi_gains(p, rng.uniform(0.3, 1.2, 3000), rng.uniform(0.01, 0.5, 3000))
    k_tau = laws.torque_compensation_gain(p, rng.uniform(0, 1, 3000))
    A = paper_matrix(p, Gains(k_P=k_P, k_I=k_I, k_beta=rng.uniform(-5, 10, 3000),
                             k_tau_g=k_tau))
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    part = np.abs(V * np.swapaxes(W, -1, -2))
    reference = (part[:, 2, :] + part[:, 3, :]) / part.sum(axis=1)
    np.testing.assert_allclose(participation_share(A, lam), reference, atol=1e-10)
    # decoupled limits: one candidate eigenvector vanishes, the other must be used
    q = random_plant(rng, 50)
    q.dTa_dV[:] = 0.0
    q.dFa_dOmega[:] = 0.0
    q.dFa_dbeta[:] = 0.0
    A = paper_matrix(q, Gains(k_P=0.5, k_I=0.1))
    share = participation_share(A, np.linalg.eigvals(A))
    assert np.allclose(np.sort(share, axis=1), [0.0, 0.0, 1.0, 1.0], atol=1e-9)
