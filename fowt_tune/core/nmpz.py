"""Non-minimum-phase zeros of blade pitch → platform pitch and → rotor speed (method.md §6).

Feedback through the pitch input (k_P, k_I, k_beta) does not move these zeros; the torque
compensation k_tau_g moves the omega zeros (it acts through the other input).
"""

from __future__ import annotations

import numpy as np


def phi_zero(plant):
    """The non-origin zero of beta → phi, N31(s) ∝ s·(J_r/N_g·dFa/dbeta·s + dTa/dbeta·dFa/dOmega
    − dFa/dbeta·dTa/dOmega) (eq6b).

    .. math::
        z = \\frac{N_g}{J_r}\\,\\frac{\\partial F_a/\\partial\\beta\\;\\partial T_a/\\partial\\Omega
            - \\partial T_a/\\partial\\beta\\;\\partial F_a/\\partial\\Omega}
            {\\partial F_a/\\partial\\beta}

    Parameters
    ----------
    plant : Plant
        Speed derivatives per generator speed.

    Returns
    -------
    numpy.ndarray
        Real zero; > 0 is a phi-NMPZ (eq:cond_nmpz). [rad/s]
    """
    p = plant
    return p.a * (p.dFa_dbeta * p.dTa_dOmega - p.dTa_dbeta * p.dFa_dOmega) / p.dFa_dbeta


def omega_zero_polynomial(plant, k_tau_g):
    """Coefficients (alpha, b, c) of N21(s)/s = alpha·s² + b·s + c (beta → omega).

    alpha = J_t/h_t·dTa/dbeta, c = K_t/h_t·dTa/dbeta,
    b = D_t/h_t·dTa/dbeta + h_t·(dTa/dbeta·dFa/dV − dFa/dbeta·dTa/dV) − k_tau_g·N_g·dFa/dbeta.

    Parameters
    ----------
    plant : Plant
    k_tau_g : array_like
        [N·m·s/rad]

    Returns
    -------
    alpha, b, c : numpy.ndarray
    """
    p = plant
    alpha = p.J_t / p.h_t * p.dTa_dbeta
    b = (p.D_t / p.h_t * p.dTa_dbeta + p.h_t * (p.dTa_dbeta * p.dFa_dV - p.dFa_dbeta * p.dTa_dV)
         - np.asarray(k_tau_g, float) * p.N_g * p.dFa_dbeta)
    c = p.K_t / p.h_t * p.dTa_dbeta
    return alpha, b, c


def omega_zeros(plant, k_tau_g):
    """The two non-origin zeros of beta → omega, sorted by decreasing real part.

    Parameters
    ----------
    plant : Plant
    k_tau_g : array_like
        [N·m·s/rad]

    Returns
    -------
    numpy.ndarray, complex, shape (..., 2)
        [rad/s]; a root with Re > 0 is an omega-NMPZ (eq:cond_nmpz2).
    """
    alpha, b, c = omega_zero_polynomial(plant, k_tau_g)
    root = np.sqrt((b * b - 4.0 * alpha * c).astype(complex))
    q = -0.5 * (b + np.where(b >= 0, 1.0, -1.0) * root)  # no cancellation
    z = np.stack([q / alpha, c / q], axis=-1)
    order = np.argsort(-z.real, axis=-1, kind="stable")
    return np.take_along_axis(z, order, axis=-1)


def m_tau_g_min(plant):
    """Smallest Stockhouse fraction m_tau_g that moves the omega zeros to Re <= 0.

    With k_tau_g = −m·h_t/N_g·dTa/dV the middle coefficient is
    b(m) = b(0) + m·h_t·dTa/dV·dFa/dbeta, and since c/alpha = K_t/J_t > 0 the zeros have
    Re <= 0 iff b(m)/alpha >= 0.

    Parameters
    ----------
    plant : Plant

    Returns
    -------
    numpy.ndarray
        0 where there is no omega-NMPZ at m = 0; NaN where no m >= 0 removes it. [-]
    """
    alpha, b0, _ = omega_zero_polynomial(plant, 0.0)
    g0 = b0 / alpha
    slope = plant.h_t * plant.dTa_dV * plant.dFa_dbeta / alpha
    with np.errstate(divide="ignore", invalid="ignore"):
        m = np.where(g0 >= 0, 0.0, np.where(slope > 0, -g0 / slope, np.nan))
    return m
