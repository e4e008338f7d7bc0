"""Speed PI gains that place the rotor-loop roots on ROSCO's filtered loop.

The paper's PI law (:func:`fowt_tune.core.laws.speed_pi_gains`) places the roots of
χ_rot = s² + 2·ζ_rot·ν_rot·s + ν_rot² for the rotor alone, Ω' = a_r·Ω + b·β with
β = k_P·Ω + k_I·∫Ω (the signs of :mod:`fowt_tune.core.laws`). ROSCO acts on the generator
speed after its low-pass and notches, and (PA_Mode 1/2) sends the pitch command through its
actuator filter, so the rotor loop it runs is

    s − a_r + N_g·a·k_cp·H_speed(s) − b·G(s)·(k_P + k_I/s) = 0,    G = H_speed·H_actuator,

with k_cp the constant-power torque slope on the filtered speed (VS_ConstPower 1, else 0:
:func:`fowt_tune.core.rosco_loop.constant_power_slope`). The gains enter linearly. Asking
that the two roots s₁, s₂ of χ_rot be roots of this loop gives two linear equations

    k_P + k_I/s_i = c(s_i),    c(s) = (s − a_r + N_g·a·k_cp·H_speed(s)) / (b·G(s)):

* ζ_rot < 1: s₁ = ν(−ζ + j√(1−ζ²)); one complex equation gives both real gains,
  k_I = Im c(s₁) / Im(1/s₁), k_P = Re c(s₁) − k_I·Re(1/s₁);
* ζ_rot > 1: two real roots, a 2×2 real system;
* ζ_rot = 1: the double root −ν also zeroes the derivative: k_I = −s²·c'(s),
  k_P = c(s) + s·c'(s).

With G = H_speed = 1 each case is the paper's law exactly (with the slope, as
:func:`fowt_tune.core.laws.speed_pi_gains`). The filters' own roots are not placed:
they stay near their corners when those are well above ν_rot (``build_loop`` shows them).
"""

from __future__ import annotations

import numpy as np

#: |ζ_rot − 1| below which the two real roots are treated as one double root. [-]
DOUBLE_ROOT_TOLERANCE = 1e-6


def filtered_speed_pi_gains(plant, zeta_rot, nu_rot, settings, gen_speed=None):
    """PI gains placing χ_rot's roots on ROSCO's filtered rotor loop (module docstring).

    Parameters
    ----------
    plant : fowt_tune.core.plant.Plant
        Gives a_r = a·dTa/dΩ [1/s] and b = a·dTa/dβ [rad/s² per rad], batched.
    zeta_rot : array_like
        Target rotor-loop damping ratio, > 0. [-]
    nu_rot : array_like
        Target rotor-loop natural frequency, > 0. [rad/s]
    settings : fowt_tune.core.rosco_loop.LoopSettings
        The loop's generator-speed chain, actuator chain and torque law.
    gen_speed : array_like, optional
        Operating generator speed of the constant-power slope (default PC_RefSpd). [rad/s]

    Returns
    -------
    k_P : numpy.ndarray
        [s]
    k_I : numpy.ndarray
        [-]
    """
    from .rosco_loop import constant_power_slope, series

    speed = settings.speed_chain()
    chain = series(speed, settings.actuator_chain())
    a_r = np.asarray(plant.a * plant.dTa_dOmega, float)
    b = np.asarray(plant.a * plant.dTa_dbeta, float)
    torque = np.asarray(plant.a * plant.N_g * constant_power_slope(settings, gen_speed), float)
    zeta, nu, a_r, b, torque = np.broadcast_arrays(np.asarray(zeta_rot, float),
                                                   np.asarray(nu_rot, float), a_r, b, torque)

    def c(s):
        return (s - a_r + torque * speed.at(s)) / (b * chain.at(s))

    def c_prime(s):
        g = chain.at(s)
        num = s - a_r + torque * speed.at(s)
        d_num = 1.0 + torque * speed.derivative_at(s)
        return (d_num * g - num * chain.derivative_at(s)) / (b * g * g)

    root = np.sqrt(np.abs(1.0 - zeta**2) + 0j)
    # complex pair (ζ < 1)
    s1 = nu * (-zeta + 1j * root)
    inv = 1.0 / s1
    c1 = c(s1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k_I_pair = np.imag(c1) / np.imag(inv)
    k_P_pair = np.real(c1) - k_I_pair * np.real(inv)
    # two real roots (ζ > 1)
    r1, r2 = nu * (-zeta + root.real), nu * (-zeta - root.real)
    d1, d2 = np.real(c(r1 + 0j)), np.real(c(r2 + 0j))
    with np.errstate(divide="ignore", invalid="ignore"):
        k_I_real = (d1 - d2) / (1.0 / r1 - 1.0 / r2)
    k_P_real = d1 - k_I_real / r1
    # double root (ζ = 1)
    r = -nu + 0j
    cp = np.real(c_prime(r))
    k_I_double = -(nu**2) * cp
    k_P_double = np.real(c(r)) - nu * cp
    double = np.abs(zeta - 1.0) < DOUBLE_ROOT_TOLERANCE
    pair = (zeta < 1.0) & ~double
    k_P = np.where(double, k_P_double, np.where(pair, k_P_pair, k_P_real))
    k_I = np.where(double, k_I_double, np.where(pair, k_I_pair, k_I_real))
    return k_P, k_I
