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


def plant_at(model, point, surface=None):
    """The linear plant of the simulation model at a steady point (same Cp spline).

    Parameters
    ----------
    model : fowt_tune.simulate.model.FowtModel
    point : fowt_tune.simulate.model.SteadyPoint
    surface : CpSurface, optional
        Default: read from the model's performance file.

    Returns
    -------
    fowt_tune.plant.Plant
        Speed derivatives per generator speed.
    """
    from ..core.plant import Plant
    from ..aero.rotor import aero_derivatives

    surface = surface if surface is not None else model.surface()
    d = aero_derivatives(surface, [point.wind_speed], [point.rotor_speed],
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
    from ..core.rosco_loop import (
        LoopSettings,
        build_loop,
        gains_from_discon,
        loop_modes,
    )
    from .run import initial_state

    surface = model.surface()
    point = initial_state(model, discon, wind_speed, surface=surface)
    plant = plant_at(model, point, surface)
    settings = LoopSettings.from_discon(discon, actuator_bandwidth=model.actuator_bandwidth,
                                        delay=delay)
    k_P, k_I, k_beta = gains_from_discon(discon, point.pitch, point.wind_speed, plant.h_t)
    loop = build_loop(plant, k_P, k_I, k_beta, settings=settings,
                      gen_speed=point.rotor_speed * model.gearbox_ratio)
    return loop_modes(loop.A), loop, point


#: Eigenvalues with |λ| below this enter the decay fit. [rad/s]
SLOW_MODES = 2.0


def fit_platform_decay(t, phi, loop, modes):
    """Platform damping ratio and frequency fitted to a simulated free decay of phi.

    phi(t) is fitted (least squares) by the linear model's own structure: a constant plus one
    term per eigenvalue slower than :data:`SLOW_MODES` — a damped sinusoid for the platform
    pair with free frequency and damping (started at the linear values), damped sinusoids and
    exponentials at the linear model's other eigenvalues with free amplitudes and phases.
    Only the platform pair's damping and frequency are fitted, so a filter mode mixed with the
    platform cannot be mistaken for it. Applied to the linear model's own response, the fit
    returns the model's platform eigenvalue (tested).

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

    lam = np.linalg.eigvals(loop.A)
    p = complex(modes.platform_eigenvalue)
    slow = np.abs(lam) < SLOW_MODES
    others = [x for x in lam[slow] if x.imag > 1e-6 and abs(x - p) > 1e-9]
    reals = [x.real for x in lam[slow] if abs(x.imag) <= 1e-6]
    scale = np.abs(phi).max() or 1.0
    y = phi / scale
    n_o = len(others)

    def model_(x):
        z, w = x[0], x[1]
        wd = w * np.sqrt(abs(1 - z * z))
        out = np.exp(-z * w * t) * (x[2] * np.cos(wd * t) + x[3] * np.sin(wd * t)) + x[4]
        for j, o in enumerate(others):
            a, b = x[5 + 2 * j], x[6 + 2 * j]
            out = out + np.exp(o.real * t) * (a * np.cos(o.imag * t) + b * np.sin(o.imag * t))
        for j, r in enumerate(reals):
            out = out + x[5 + 2 * n_o + j] * np.exp(r * t)
        return out

    x0 = np.r_[-p.real / abs(p), abs(p), 1.0, 0.0, 0.0, np.zeros(2 * n_o + len(reals))]
    res = least_squares(lambda x: model_(x) - y, x0, method="lm", max_nfev=20000)
    return float(res.x[0]), float(res.x[1])


#: Growing decays are fitted until |phi − phi_0| exceeds this multiple of the offset. [-]
GROWTH_LIMIT = 10.0
#: Default initial platform-pitch offset (0.02°). [rad]
DEFAULT_OFFSET = math.radians(0.02)


def free_decay(model, discon_path, wind_speed, *, duration=200.0, phi_offset=DEFAULT_OFFSET,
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
    from ..readers.discon import read_discon
    from .environment import parse_wind
    from .run import simulate

    disc = read_discon(discon_path)
    modes, loop, point = linear_prediction(model, disc, wind_speed, delay=delay)
    k_P, k_I, k_beta = gains_from_discon(disc, point.pitch, point.wind_speed,
                                         model.hub_height)
    ideal = loop_modes(build_loop(plant_at(model, point), k_P, k_I, k_beta).A)  # paper's loop
    run = simulate(model, discon_path, parse_wind(str(wind_speed)), duration=duration,
                   phi_offset=phi_offset)
    out = {"wind_speed": wind_speed, "zeta_lin": float(modes.zeta_plt),
           "nu_lin": float(modes.nu_plt), "zeta_rot_lin": float(modes.zeta_rot),
           "nu_rot_lin": float(modes.nu_rot), "zeta_ideal": float(ideal.zeta_plt),
           "ok": bool(run.ok), "error": run.error, "zeta_sim": np.nan, "nu_sim": np.nan}
    if run.ok:
        t = run.data.time.values
        x = run.data.phi.values - point.phi
        # a growing oscillation is fitted while it is small (linear): up to GROWTH_LIMIT times
        # the initial offset
        big = np.flatnonzero(np.abs(x) > GROWTH_LIMIT * abs(phi_offset))
        end = big[0] if len(big) else len(t)
        out["fit_window"] = float(t[end - 1])
        out["zeta_sim"], out["nu_sim"] = fit_platform_decay(t[:end], x[:end], loop, modes)
    return out


def fit_damped_oscillation(t, y):
    """Damping ratio and natural frequency of a free decay, model-free.

    Least-squares fit of ``y(t) = c + d·(t − t_0) + exp(−ζ·ν·(t − t_0))·(a·cos ν_d(t − t_0) +
    b·sin ν_d(t − t_0))``, ν_d = ν·sqrt(1 − ζ²): one damped mode on a slowly drifting mean
    (the drift takes up a slow surge or mean-tilt settling, as in OpenFAST). Started from the
    zero crossings' period and the logarithmic decrement of the peaks. For an exact damped
    sinusoid it returns its ζ and ν (tested).

    Parameters
    ----------
    t : numpy.ndarray
        Time. [s]
    y : numpy.ndarray
        Decaying signal (e.g. platform pitch). [any unit]

    Returns
    -------
    zeta : float
        [-] (negative when the oscillation grows)
    nu : float
        Undamped natural frequency. [rad/s]
    """
    from scipy.optimize import least_squares

    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    tau = t - t[0]
    scale = float(np.abs(y - y.mean()).max()) or 1.0
    z = (y - y.mean()) / scale
    cross = np.flatnonzero(np.diff(np.signbit(z)))
    if len(cross) >= 3:
        wd0 = math.pi * (len(cross) - 1) / (tau[cross[-1]] - tau[cross[0]])
    else:
        wd0 = 2 * math.pi / max(tau[-1], 1e-9)
    peaks = [np.abs(z[a:b]).max() for a, b in zip(cross[:-1], cross[1:])]
    zeta0 = 0.05
    if len(peaks) >= 2 and peaks[0] > 0 and peaks[-1] > 0:
        dec = math.log(peaks[0] / peaks[-1]) / (len(peaks) - 1)     # per half period
        zeta0 = float(np.clip(dec / math.sqrt(math.pi ** 2 + dec ** 2), -0.5, 0.9))

    def model_(x):
        zeta, nu, a, b, c, d = x
        wd = nu * math.sqrt(max(1.0 - zeta * zeta, 1e-12))
        return (c + d * tau + np.exp(-zeta * nu * tau) * (a * np.cos(wd * tau)
                                                          + b * np.sin(wd * tau)))

    x0 = np.r_[zeta0, wd0 / math.sqrt(max(1 - zeta0 ** 2, 1e-6)), z[0], 0.0, 0.0, 0.0]
    res = least_squares(lambda x: (model_(x) - z), x0, method="lm", max_nfev=20000)
    return float(res.x[0]), float(abs(res.x[1]))
