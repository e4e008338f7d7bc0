"""Free-decay check of the ROSCO loop model against ROSCO's compiled controller.

The nonlinear 2-DOF model (:mod:`.model`) flies ROSCO's libdiscon at a constant wind from an
initial platform-pitch offset; the platform damping ratio fitted to phi(t) is compared with
the platform mode of :func:`fowt_tune.core.rosco_loop.build_loop` built from the same Cp
spline at the same steady point, with the DISCON.IN's own filters and the simulation's
actuator.
"""

from __future__ import annotations

import math

import numpy as np


def plant_at(model, point):
    """The linear plant of the simulation model at a steady point (same Cp spline).

    Parameters
    ----------
    model : fowt_tune.simulate.model.FowtModel
    point : fowt_tune.simulate.model.SteadyPoint

    Returns
    -------
    fowt_tune.plant.Plant
        Speed derivatives per generator speed.
    """
    from ..plant import Plant
    from ..sources.cp_surface import aero_derivatives

    d = aero_derivatives(model.surface(), [point.wind_speed], [point.rotor_speed],
                         [point.pitch], rotor_radius=model.rotor_radius,
                         air_density=model.air_density)
    ng = model.gearbox_ratio
    return Plant(J_r=model.rotor_inertia, N_g=ng, h_t=model.hub_height,
                 J_t=model.pitch_inertia, D_t=model.pitch_damping, K_t=model.pitch_stiffness,
                 dTa_dOmega=d["dTa_dOmega"][0] / ng, dTa_dV=d["dTa_dV"][0],
                 dTa_dbeta=d["dTa_dbeta"][0], dFa_dOmega=d["dFa_dOmega"][0] / ng,
                 dFa_dV=d["dFa_dV"][0], dFa_dbeta=d["dFa_dbeta"][0])


def linear_prediction(model, discon, wind_speed, *, delay=True):
    """Platform and rotor modes of ROSCO's loop for the simulation model at ``wind_speed``.

    Parameters
    ----------
    model : fowt_tune.simulate.model.FowtModel
    discon : fowt_tune.discon.reader.DisconFile
    wind_speed : float
        [m/s]
    delay : bool
        Include the DT/2 hold delay (Padé).

    Returns
    -------
    modes : fowt_tune.core.rosco_loop.LoopModes
    loop : fowt_tune.core.rosco_loop.Loop
    point : fowt_tune.simulate.model.SteadyPoint
    """
    from ..core.rosco_loop import LoopSettings, build_loop, gains_from_discon, loop_modes
    from .run import initial_state

    point = initial_state(model, discon, wind_speed)
    plant = plant_at(model, point)
    settings = LoopSettings.from_discon(discon, actuator_bandwidth=model.actuator_bandwidth,
                                        delay=delay)
    k_P, k_I, k_beta = gains_from_discon(discon, point.pitch, point.wind_speed)
    loop = build_loop(plant, k_P, k_I, k_beta, settings=settings,
                      gen_speed=point.rotor_speed * model.gearbox_ratio)
    return loop_modes(loop.A), loop, point


def fit_platform_decay(t, phi, loop, modes):
    """Platform damping ratio and frequency fitted to a simulated free decay of phi.

    phi(t) is fitted (least squares) by the linear model's own structure: a damped sinusoid
    for each oscillatory eigenvalue that carries phi (frequency and damping free for the
    platform pair, started at the linear values; the other pairs' frequencies and damping held
    at the linear values, their amplitudes and phases free), plus a constant and the slowest
    real mode. Only the platform pair's damping and frequency are reported.

    Parameters
    ----------
    t : numpy.ndarray
        Time. [s]
    phi : numpy.ndarray
        Platform pitch minus its steady value. [rad]
    loop : fowt_tune.core.rosco_loop.Loop
    modes : fowt_tune.core.rosco_loop.LoopModes
        Of ``loop`` (a single operating point).

    Returns
    -------
    zeta : float
        [-]
    nu : float
        [rad/s]
    """
    from scipy.optimize import least_squares

    lam, V = np.linalg.eig(loop.A)
    p = complex(modes.platform_eigenvalue)
    others = [x for x in lam if x.imag > 1e-6 and abs(x - p) > 1e-9
              and abs(V[2, list(lam).index(x)]) > 1e-3 * np.abs(V[2]).max()]
    slow = min((x.real for x in lam if abs(x.imag) <= 1e-9), key=abs, default=-0.01)
    scale = np.abs(phi).max() or 1.0
    y = phi / scale

    def model_(x):
        z, w = x[0], x[1]
        out = np.exp(-z * w * t) * (x[2] * np.cos(w * np.sqrt(abs(1 - z * z)) * t)
                                    + x[3] * np.sin(w * np.sqrt(abs(1 - z * z)) * t))
        out = out + x[4] + x[5] * np.exp(slow * t)
        for j, o in enumerate(others):
            a, b = x[6 + 2 * j], x[7 + 2 * j]
            out = out + np.exp(o.real * t) * (a * np.cos(o.imag * t) + b * np.sin(o.imag * t))
        return out

    x0 = np.r_[-p.real / abs(p), abs(p), 1.0, 0.0, 0.0, 0.0, np.zeros(2 * len(others))]
    res = least_squares(lambda x: model_(x) - y, x0, method="lm", max_nfev=20000)
    return float(res.x[0]), float(res.x[1])


def free_decay(model, discon_path, wind_speed, *, duration=200.0, phi_offset=math.radians(1.0),
               delay=True):
    """Simulated and predicted platform damping of one free decay.

    Parameters
    ----------
    model : fowt_tune.simulate.model.FowtModel
    discon_path : str or Path
    wind_speed : float
        [m/s]
    duration : float
        [s]
    phi_offset : float
        Initial platform-pitch offset. [rad]
    delay : bool
        Include the DT/2 hold delay in the prediction.

    Returns
    -------
    dict
        zeta_sim, nu_sim (fitted), zeta_lin, nu_lin (linear model), zeta_ideal (paper's loop,
        same gains), ok (simulation finished), error.
    """
    from ..core.rosco_loop import build_loop, gains_from_discon, loop_modes
    from ..discon.reader import read_discon
    from .environment import parse_wind
    from .run import simulate

    disc = read_discon(discon_path)
    modes, loop, point = linear_prediction(model, disc, wind_speed, delay=delay)
    k_P, k_I, k_beta = gains_from_discon(disc, point.pitch, point.wind_speed)
    ideal = loop_modes(build_loop(plant_at(model, point), k_P, k_I, k_beta).A)
    run = simulate(model, discon_path, parse_wind(str(wind_speed)), duration=duration,
                   phi_offset=phi_offset)
    out = dict(wind_speed=wind_speed, zeta_lin=float(modes.zeta_plt),
               nu_lin=float(modes.nu_plt), zeta_rot_lin=float(modes.zeta_rot),
               nu_rot_lin=float(modes.nu_rot), zeta_ideal=float(ideal.zeta_plt),
               ok=bool(run.ok), error=run.error, zeta_sim=np.nan, nu_sim=np.nan)
    if run.ok:
        t = run.data.time.values
        out["zeta_sim"], out["nu_sim"] = fit_platform_decay(t, run.data.phi.values - point.phi
                                                            + phi_offset * 0.0, loop, modes)
    return out
