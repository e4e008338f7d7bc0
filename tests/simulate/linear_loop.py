"""A numerical linearization of the 2-DOF simulation model with ROSCO's above-rated loop: the
test oracle for the loop analysis (``build_loop``) and the simulated free decays."""

from __future__ import annotations

import math

import numpy as np

from fowt_tune.core.convention import from_rosco
from fowt_tune.simulate.model import Dynamics, FowtModel, SteadyPoint


def linear_closed_loop(model: FowtModel, point: SteadyPoint, discon, *, dynamics=None,
                       ideal=False):
    """Linearization of the model with ROSCO's above-rated pitch loop, filters included.

    For comparing a simulated free decay with the linear analysis. Plant: Jacobian (central
    differences) of :class:`Dynamics` at ``point``. Controller, as ROSCO 2.10 runs it above
    rated (VS_ConstPower = 0: constant torque): first-order low-pass of the generator speed
    (F_LPFCornerFreq), PI pitch law ``δbeta_c = −KP·δOmega_gf − KI·∫δOmega_gf`` with
    KP, KI = PC_GS_KP, PC_GS_KI interpolated at the steady pitch, floating feedback
    ``−Fl_Kp·H(s)·phidot`` with H = second-order low-pass (F_FlCornerFreq) times first-order
    high-pass (F_FlHighPassFreq) and Fl_Kp at the steady wind, and the model's pitch actuator.
    Neglected: sampling (dt/2 delay), setpoint smoother, gain-scheduling and wind-estimator
    dynamics, notch filters.

    With ``ideal=True`` the loop of the paper and of :mod:`fowt_tune.tuning.schedule`: no filters,
    no speed low-pass, an ideal actuator — ``beta = −KP·N_g·δOmega_r − KI·theta − Fl_Kp·phidot``
    (the same gains), so ``schedule``'s ``zeta_plt_coupled`` is recovered when the case's
    sensitivities come from the same Cp surface.

    Parameters
    ----------
    model : FowtModel
    point : SteadyPoint
    discon : fowt_tune.readers.discon.DisconFile
    dynamics : Dynamics, optional
        The model's equations at ``point`` (built from ``model`` if not given).
    ideal : bool
        Drop ROSCO's filters and the actuator (see above).

    Returns
    -------
    A : numpy.ndarray
        Closed-loop matrix; states (Omega_r, phi, phidot, beta, Omega_gf, theta, lp1, lp2,
        q_hp), or (Omega_r, phi, phidot, theta) when ``ideal``.
    platform : complex
        The eigenvalue (Im >= 0) of the platform-dominated pair. [rad/s]
    zeta : float
        Its damping ratio. [-]
    nu : float
        Its natural frequency. [rad/s]
    """
    dyn = dynamics or Dynamics(model)
    x0 = np.array([point.rotor_speed, point.phi, 0.0, point.pitch])
    u0 = np.array([point.pitch, point.gen_torque])

    def f(x, u):
        return np.array(dyn.rhs(*x, point.wind_speed, 0.0, *u)[:4])

    n_x = 4
    jx = np.zeros((4, 4))
    ju = np.zeros((4, 2))
    for i in range(n_x):
        h = 1e-6 * max(1.0, abs(x0[i]))
        e = np.zeros(4)
        e[i] = h
        jx[:, i] = (f(x0 + e, u0) - f(x0 - e, u0)) / (2 * h)
    for i in range(2):
        h = 1e-6 * max(1.0, abs(u0[i]))
        e = np.zeros(2)
        e[i] = h
        ju[:, i] = (f(x0, u0 + e) - f(x0, u0 - e)) / (2 * h)
    ng = model.gearbox_ratio
    w_lpf = float(discon.get("F_LPFCornerFreq"))
    angles = np.atleast_1d(np.asarray(discon.get("PC_GS_angles"), float))
    kp = float(np.interp(point.pitch, angles, np.atleast_1d(discon.get("PC_GS_KP"))))
    ki = float(np.interp(point.pitch, angles, np.atleast_1d(discon.get("PC_GS_KI"))))
    fl_u = np.atleast_1d(np.asarray(discon.get("Fl_U", [point.wind_speed]), float))
    fl_kp_all = np.atleast_1d(np.asarray(discon.get("Fl_Kp", 0.0), float))
    fl_kp = float(np.interp(point.wind_speed, fl_u, fl_kp_all)) if len(fl_kp_all) > 1 \
        else float(fl_kp_all[0])
    if int(discon.get("Fl_Mode", 0) or 0) == 0:
        fl_kp = 0.0
    corner = np.atleast_1d(np.asarray(discon.get("F_FlCornerFreq"), float))
    w_c, z_c = float(corner[0]), float(corner[1]) if len(corner) > 1 else 1.0
    w_hp = float(discon.get("F_FlHighPassFreq"))
    k_P, k_I, k_beta = (float(g) for g in from_rosco(kp, ki, fl_kp))  # our sign convention
    if ideal:
        # beta algebraic: d(Om, phi, dphi)/dt = J[:3,:3] x + J[:3, beta]·beta; theta' = N·Om
        dbeta = jx[:3, 3]
        A = np.zeros((4, 4))
        A[:3, :3] = jx[:3, :3]
        row = np.array([k_P * ng, 0.0, k_beta, k_I])
        A[:3, :] += np.outer(dbeta, row)
        A[3, 0] = ng
        return (A, *_platform_mode(A, (1, 2)))
    if not math.isfinite(model.actuator_bandwidth):
        raise ValueError("linear_closed_loop needs a finite actuator bandwidth (or ideal=True)")
    # states: 0 Om, 1 phi, 2 dphi, 3 beta, 4 Om_gf, 5 theta, 6 lp1, 7 lp2, 8 hp(q)
    n = 9
    A = np.zeros((n, n))
    A[:4, :4] = jx
    # beta is a state: the plant's "beta_cmd" input enters only through dbeta/dt
    A[4, 0] = w_lpf * ng
    A[4, 4] = -w_lpf
    A[5, 4] = 1.0
    A[6, 7] = 1.0
    A[7, 2] = w_c**2
    A[7, 6] = -w_c**2
    A[7, 7] = -2.0 * z_c * w_c
    A[8, 6] = w_hp        # q' = w_hp (y − q), y = lp1
    A[8, 8] = -w_hp
    # beta_c = k_P·Om_gf + k_I·theta + k_beta·(lp1 − q), the filtered rate feedback
    row = np.zeros(n)
    row[4], row[5] = k_P, k_I
    row[6], row[8] = k_beta, -k_beta
    A[:4, :] += np.outer(ju[:, 0], row)
    return (A, *_platform_mode(A, (1, 2)))


def _platform_mode(A, platform_states):
    """The oscillatory eigenvalue with the largest participation of the platform states."""
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    part = np.abs(V * W.T)
    share = part[list(platform_states)].sum(axis=0) / part.sum(axis=0)
    candidates = [i for i in range(len(lam)) if lam[i].imag > 1e-6]
    best = max(candidates, key=lambda i: share[i])
    eig = complex(lam[best])
    nu = abs(eig)
    return eig, -eig.real / nu, nu
