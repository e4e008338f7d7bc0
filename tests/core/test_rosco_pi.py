"""Filter-aware speed PI law (fowt_tune.core.rosco_pi) against hand-built state-space loops."""

from types import SimpleNamespace

import numpy as np
import pytest

from fowt_tune.core.laws import speed_pi_gains
from fowt_tune.core.rosco_loop import LoopSettings
from fowt_tune.core.rosco_pi import filtered_speed_pi_gains

#: Rotor sensitivities of the IEA-15 plant near 14, 18 and 22 m/s (a·dTa/dΩ [1/s],
#: a·dTa/dβ [1/s² per rad]), with a = 1 so that the attributes are a_r and b.
A_R = np.array([-0.12, -0.22, -0.31])
B = np.array([-0.55, -0.81, -1.05])

#: ROSCO 2.10.6's shipped IEA-15 UMaineSemi filters: 2nd-order speed low-pass at
#: 1.0081 rad/s (damping 0.7) and the 2nd-order pitch-actuator filter at 1.5708 rad/s (0.707).
ROSCO_SHIPPED = dict(F_LPFType=2, F_LPFCornerFreq=1.0081, F_LPFDamping=0.7, PA_Mode=2,
                     PA_CornerFreq=1.5708, PA_Damping=0.707)


def plant():
    return SimpleNamespace(a=1.0, N_g=1.0, dTa_dOmega=A_R, dTa_dbeta=B)


def rotor_loop(a_r, b, k_P, k_I, w_f, z_f, w_a, z_a, k_cp=0.0):
    """The rotor loop written out by hand: states (Ω, y, y', θ, β, β'), with y the
    speed after ROSCO's SecLPFilter, θ = ∫y, β the pitch after the actuator filter,
    β_c = k_P·y + k_I·θ and the generator torque k_cp·y (a = N_g = 1: Ω' = a_r·Ω + b·β −
    k_cp·y)."""
    A = np.zeros((6, 6))
    A[0, 0], A[0, 4] = a_r, b
    A[0, 1] = -k_cp
    A[1, 2] = 1.0
    A[2, 0], A[2, 1], A[2, 2] = w_f**2, -w_f**2, -2 * z_f * w_f
    A[3, 1] = 1.0
    A[4, 5] = 1.0
    A[5, 1], A[5, 3] = w_a**2 * k_P, w_a**2 * k_I
    A[5, 4], A[5, 5] = -w_a**2, -2 * z_a * w_a
    return A


@pytest.mark.parametrize("zeta", [0.4, 0.7, 1.0, 1.3])
def test_without_filters_it_is_the_paper_law(zeta):
    k_P, k_I = filtered_speed_pi_gains(plant(), zeta, 0.2, LoopSettings.ideal())
    ref_P, ref_I = speed_pi_gains(plant(), zeta, 0.2)
    np.testing.assert_allclose(k_P, ref_P, rtol=1e-12)
    np.testing.assert_allclose(k_I, ref_I, rtol=1e-12)


@pytest.mark.parametrize("zeta,nu", [(0.5, 0.2), (0.7, 0.15), (1.0, 0.2), (1.2, 0.1)])
def test_the_filtered_rotor_loop_has_the_target_roots(zeta, nu):
    settings = LoopSettings.ideal().replace(**ROSCO_SHIPPED)
    k_P, k_I = filtered_speed_pi_gains(plant(), zeta, nu, settings)
    target = np.roots([1.0, 2 * zeta * nu, nu**2])
    # a double root moves by sqrt(round-off) under perturbation
    tol = 2e-6 * nu if zeta == 1.0 else 1e-9 * nu
    for i in range(len(A_R)):
        lam = np.linalg.eigvals(rotor_loop(A_R[i], B[i], k_P[i], k_I[i], 1.0081, 0.7,
                                           1.5708, 0.707))
        for r in target:
            assert np.min(np.abs(lam - r)) < tol, (i, r, lam)
        assert np.all(lam.real < 0)
        # the paper's gains put the filtered loop elsewhere
        p, q = speed_pi_gains(plant(), zeta, nu)
        lam0 = np.linalg.eigvals(rotor_loop(A_R[i], B[i], p[i], q[i], 1.0081, 0.7, 1.5708,
                                            0.707))
        assert max(np.min(np.abs(lam0 - r)) for r in target) > 1e-3 * nu


def test_block_at_and_derivative_agree_with_the_transfer_function():
    settings = LoopSettings.ideal().replace(**ROSCO_SHIPPED)
    chain = settings.speed_chain()
    s = np.array([-0.2 + 0.1j, 0.3j, -1.0 + 0j])
    w, z = 1.0081, 0.7
    np.testing.assert_allclose(chain.at(s), w**2 / (s**2 + 2 * z * w * s + w**2), rtol=1e-12)
    np.testing.assert_allclose(chain.derivative_at(s),
                               -w**2 * (2 * s + 2 * z * w) / (s**2 + 2 * z * w * s + w**2)**2,
                               rtol=1e-10)


#: A constant-power torque law (VS_ConstPower 1): k_cp = −VS_RtPwr/(eta·PC_RefSpd²) = −0.05.
CONST_POWER = dict(VS_ConstPower=1, VS_RtPwr=0.05, VS_GenEff=100.0, PC_RefSpd=1.0)


@pytest.mark.parametrize("filters", [{}, ROSCO_SHIPPED])
def test_the_constant_power_slope_is_in_the_pi_law(filters):
    """With VS_ConstPower 1 the torque falls as the speed rises (k_cp = −P/(eta·Ω²)), which
    ROSCO's toolbox adds to its A (controller.py): both laws place the roots on the rotor loop
    that has it (written out by hand; no filters: the 2nd-order roots of the paper's law with
    a_r − N_g·a·k_cp); without the slope the roots are off by more than 1 %."""
    nu, zeta = 0.2, 0.7
    target = np.roots([1.0, 2 * zeta * nu, nu**2])
    settings = LoopSettings.ideal().replace(**filters, **CONST_POWER)
    w_f, z_f = (1.0081, 0.7) if filters else (1e6, 0.7)        # no filter: a very fast one
    w_a, z_a = (1.5708, 0.707) if filters else (1e6, 0.707)
    from fowt_tune.tuning.schedule import speed_pi

    law = "filtered" if filters else "paper"
    k_P, k_I = speed_pi(plant(), zeta, nu, law, settings)
    p0, q0 = (filtered_speed_pi_gains(plant(), zeta, nu, settings.replace(VS_ConstPower=0))
              if filters else speed_pi_gains(plant(), zeta, nu))
    for i in range(len(A_R)):
        lam = np.linalg.eigvals(rotor_loop(A_R[i], B[i], k_P[i], k_I[i], w_f, z_f, w_a, z_a,
                                           k_cp=-0.05))
        for r in target:
            assert np.min(np.abs(lam - r)) < 1e-5 * nu, (i, r, lam)
        lam0 = np.linalg.eigvals(rotor_loop(A_R[i], B[i], p0[i], q0[i], w_f, z_f, w_a, z_a,
                                            k_cp=-0.05))
        assert max(np.min(np.abs(lam0 - r)) for r in target) > 1e-2 * nu
