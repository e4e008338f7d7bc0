"""Tuning laws per operating point: speed PI, torque compensation, platform pitch gain.

Each law is a pure function of a :class:`~fowt_tune.core.plant.Plant` (speed derivatives per
generator speed) and its targets, vectorised over operating points (method.md §4).
"""

from __future__ import annotations

import numpy as np


def speed_pi_gains(plant, zeta_rot, nu_rot, torque_slope=0.0):
    """PI gains giving the rotor loop chi_rot = s² + 2·zeta_rot·nu_rot·s + nu_rot².

    .. math::
        k_I = -\\nu_{rot}^2 / b, \\qquad k_P = -(a_r + 2\\zeta_{rot}\\nu_{rot}) / b,

    with :math:`a_r = (N_g/J_r)\\,(\\partial T_a/\\partial\\Omega - N_g\\,k_{cp})` and
    :math:`b = (N_g/J_r)\\,\\partial T_a/\\partial\\beta` (paper eq:PI_tuning). k_cp is
    the slope of the generator torque with the generator speed, d tau_g/d Omega_g: ROSCO's
    constant-power law above rated (VS_ConstPower 1) has k_cp = −P/(eta·Omega_g²) and adds
    N_g·a·P/(eta·Omega_g²) to the rotor pole, as ROSCO's toolbox adds
    P/(J·Omega_rot²) to its ``A`` (controller.py, without eta); 0 for constant torque.

    Parameters
    ----------
    plant : Plant
    zeta_rot : array_like
        Target rotor-loop damping ratio. [-]
    nu_rot : array_like
        Target rotor-loop natural frequency. [rad/s]
    torque_slope : array_like
        k_cp, d tau_g/d Omega_g of the torque law (HSS). [N·m·s/rad]

    Returns
    -------
    k_P : numpy.ndarray
        [s]
    k_I : numpy.ndarray
        [-]
    """
    a_r = plant.a * (plant.dTa_dOmega - plant.N_g * np.asarray(torque_slope, float))
    b = plant.a * plant.dTa_dbeta
    k_I = -np.asarray(nu_rot, float) ** 2 / b
    k_P = -(a_r + 2.0 * np.asarray(zeta_rot, float) * nu_rot) / b
    return k_P, k_I


def torque_compensation_gain(plant, m_tau_g):
    """Stockhouse torque compensation k_tau_g = −m_tau_g·h_t/N_g·dTa/dV (eq. ktau_g).

    Parameters
    ----------
    plant : Plant
    m_tau_g : array_like
        Fraction of full compensation, in [0, 1]. [-]

    Returns
    -------
    numpy.ndarray
        Generator torque (HSS) per platform pitch rate. [N·m·s/rad]
    """
    return -np.asarray(m_tau_g, float) * plant.h_t / plant.N_g * plant.dTa_dV + 0.0  # no -0.0


def torque_compensation_fraction(k_tau_g, plant, rated_generator_torque, pitch_amplitude):
    """Compensation torque amplitude over rated torque for a platform pitch oscillation.

    Parameters
    ----------
    k_tau_g : array_like
        [N·m·s/rad]
    plant : Plant
        Gives nu_plt = sqrt(K_t/J_t), the oscillation frequency. [rad/s]
    rated_generator_torque : float
        [N·m]
    pitch_amplitude : float
        Platform pitch amplitude. [rad]

    Returns
    -------
    numpy.ndarray
        |k_tau_g|·pitch_amplitude·nu_plt / rated torque. [-]
    """
    return np.abs(k_tau_g) * pitch_amplitude * plant.nu_plt / rated_generator_torque


def limit_torque_compensation(k_tau_g, plant, rated_generator_torque, limit):
    """Saturate |k_tau_g| so the compensation torque stays within a fraction of rated.

    Parameters
    ----------
    k_tau_g : array_like
        Unlimited gain. [N·m·s/rad]
    plant : Plant
    rated_generator_torque : float
        [N·m]
    limit : fowt_tune.inputs.case.TorqueLimit or None
        ``max_torque_fraction`` [-] (NaN: no limit) at ``pitch_amplitude`` [rad]
        oscillating at nu_plt; fields may be arrays.

    Returns
    -------
    k_limited : numpy.ndarray
        [N·m·s/rad]
    limited : numpy.ndarray of bool
        Where the limit was active.
    """
    k_tau_g = np.asarray(k_tau_g, float)
    if limit is None:
        return k_tau_g, np.zeros(k_tau_g.shape, bool)
    fraction = np.asarray(limit.max_torque_fraction, float)
    k_max = np.where(np.isnan(fraction), np.inf,  # NaN fraction: no limit at that point
                     fraction * rated_generator_torque / (limit.pitch_amplitude * plant.nu_plt))
    limited = np.abs(k_tau_g) > k_max
    return np.clip(k_tau_g, -k_max, k_max), limited


def open_loop_platform_damping(plant):
    """zeta0 = (D_t + h_t²·dFa/dV)/(2·sqrt(K_t·J_t)), the platform damping at k_beta = 0.

    Returns
    -------
    numpy.ndarray
        [-]
    """
    return (plant.D_t + plant.h_t**2 * plant.dFa_dV) / (2.0 * np.sqrt(plant.K_t * plant.J_t))


def decoupled_platform_damping(plant, k_beta):
    """Platform damping of eq:plt_dyn_param (rotor at constant speed, k_P = k_I = 0).

    .. math::
        \\zeta_{plt} = \\frac{D_t + h_t^2\\,\\partial F_a/\\partial V
                     - k_\\beta h_t\\,\\partial F_a/\\partial\\beta}{2\\sqrt{K_t J_t}}

    Parameters
    ----------
    plant : Plant
    k_beta : array_like
        [s]

    Returns
    -------
    numpy.ndarray
        [-]
    """
    return ((plant.D_t + plant.h_t**2 * plant.dFa_dV - np.asarray(k_beta, float) * plant.h_t
             * plant.dFa_dbeta) / (2.0 * np.sqrt(plant.K_t * plant.J_t)))


def k_beta_zeta(plant, zeta_plt):
    """The paper's zeta_plt-fixed gain (eq. k_b_strategy).

    .. math::
        k_\\beta = \\frac{D_t + h_t^2\\,\\partial F_a/\\partial V - 2\\sqrt{K_t J_t}\\,
                   \\zeta_{plt}}{h_t\\,\\partial F_a/\\partial\\beta}

    Parameters
    ----------
    plant : Plant
    zeta_plt : array_like
        Target platform damping ratio. [-]

    Returns
    -------
    numpy.ndarray
        [s]; > 0 adds damping when dFa/dbeta < 0.
    """
    return ((plant.D_t + plant.h_t**2 * plant.dFa_dV
             - 2.0 * np.sqrt(plant.K_t * plant.J_t) * np.asarray(zeta_plt, float))
            / (plant.h_t * plant.dFa_dbeta))


def k_beta_rosco(plant):
    """ROSCO's floating feedback in our sign: k_beta = −h_t·dTa/dV / dTa/dbeta (method.md §4).

    It cancels the PI's quasi-static pitch reaction to the relative-wind change h_t·phidot.

    Returns
    -------
    numpy.ndarray
        [s]
    """
    return -plant.h_t * plant.dTa_dV / plant.dTa_dbeta
