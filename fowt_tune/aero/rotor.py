"""The rotor model on a Cp/Ct surface (:mod:`fowt_tune.readers.cp_surface`): steady schedule and
aerodynamic derivatives.

From the surface we build the steady operating schedule the way ROSCO's toolbox does (``rosco.toolbox.controller.Controller.tune_controller``)
and, at each point, the six aerodynamic derivatives from the analytic partial derivatives of
a smooth interpolant of the surfaces (bicubic interpolating splines over (pitch, TSR), the
same interpolant ROSCO uses for the values of Cp and Ct).

Formulas (A = pi R², lambda = Omega R / v, Omega the rotor (LSS) speed, beta the pitch)::

    Ta = 1/2 rho A v³ Cp(lambda, beta) / Omega        Fa = 1/2 rho A v² Ct(lambda, beta)

    dTa/dOmega = 1/2 rho A v³ / Omega² · (lambda Cp_lambda − Cp)
    dTa/dv     = 1/2 rho A v² / Omega  · (3 Cp − lambda Cp_lambda)
    dTa/dbeta  = 1/2 rho A v³ / Omega  · Cp_beta
    dFa/dOmega = 1/2 rho A v R · Ct_lambda
    dFa/dv     = 1/2 rho A v   · (2 Ct − lambda Ct_lambda)
    dFa/dbeta  = 1/2 rho A v²  · Ct_beta

with Cx_lambda = dCx/dlambda and Cx_beta = dCx/dbeta the spline's partial derivatives
(exact derivatives of the interpolant, independent of the grid spacing; ROSCO instead
interpolates ``numpy.gradient`` of the table, a central difference with an O(h²) error and a
first-order one at the grid edges, divided by the first grid step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..inputs.errors import InputError
from ..readers.cp_surface import CpSurface
from .spline import BicubicSpline


#: Default wind speeds: cut-in 3 to cut-out 25 m/s in 1 m/s steps. [m/s]
DEFAULT_WIND_SPEEDS = np.arange(3.0, 25.0 + 0.5, 1.0)

REGION_BELOW_RATED = "below_rated"      # operational TSR (speed saturated), fine pitch
REGION_TORQUE_LIMITED = "torque_limited"  # rated aero torque, speed below rated, fine pitch
REGION_ABOVE_RATED = "above_rated"      # rated speed, pitch feathered to hold rated power


@dataclass
class SteadySchedule:
    """Steady operating points derived from a Cp surface (all SI).

    Attributes
    ----------
    wind_speed : numpy.ndarray
        Hub-height wind speed. [m/s]
    rotor_speed : numpy.ndarray
        Steady rotor (LSS) speed. [rad/s]
    pitch : numpy.ndarray
        Steady blade pitch. [rad]
    tsr : numpy.ndarray
        Tip-speed ratio ``rotor_speed * R / wind_speed``. [-]
    region : list of str
        :data:`REGION_BELOW_RATED`, :data:`REGION_TORQUE_LIMITED` or
        :data:`REGION_ABOVE_RATED` per point.
    tsr_operational : float
        Region-2 tip-speed ratio used. [-]
    aero_rated_power : float
        Aerodynamic power held above rated, ``rated_power / generator_efficiency``. [W]
    """

    wind_speed: np.ndarray
    rotor_speed: np.ndarray
    pitch: np.ndarray
    tsr: np.ndarray
    region: list
    tsr_operational: float
    aero_rated_power: float


# --------------------------------------------------------------------------- interpolants


def surface_spline(surface: CpSurface, table: np.ndarray):
    """Bicubic interpolant of a coefficient table over (pitch [rad], TSR [-]).

    Parameters
    ----------
    surface : CpSurface
    table : numpy.ndarray
        ``surface.cp``, ``surface.ct`` or ``surface.cq`` (rows TSR, columns pitch).

    Returns
    -------
    fowt_tune.aero.spline.BicubicSpline
        The interpolating spline scipy's ``RectBivariateSpline(..., kx=3, ky=3, s=0)`` builds,
        without importing scipy. Evaluate with ``.ev(pitch, tsr)``; ``dx=1`` / ``dy=1`` give
        the partial derivatives.
    """

    # One fit per (surface, table): the bisections evaluate the same spline many times. The
    # cache lives on the surface and holds its arrays by identity, so replacing one refits.
    cache = surface.__dict__.setdefault("_splines", {})
    hit = cache.get(id(table))
    if hit is not None and hit[0] is table and hit[1] is surface.pitch and hit[2] is surface.tsr:
        return hit[3]
    n_pitch, n_tsr = len(surface.pitch), len(surface.tsr)
    if n_pitch < 4 or n_tsr < 4:
        raise InputError(f"the surface needs at least 4 pitch and 4 TSR entries for a smooth "
                         f"(bicubic) interpolant, got {n_pitch} x {n_tsr}", path=surface.path)
    # x = pitch, y = TSR: the table is transposed from the file's rows = TSR.
    spline = BicubicSpline(surface.pitch, surface.tsr, table.T)
    cache[id(table)] = (table, surface.pitch, surface.tsr, spline)
    return spline


def bisect_root(func, lo, hi, iterations=60):
    """Vectorised bracketing root finder for func(x) = 0, sign(func(lo)) != sign(func(hi)).

    Illinois (modified regula falsi) steps, superlinear on smooth functions, with a
    bisection step wherever an Illinois step would leave the bracket or two steps have not
    halved it, so the bracket always shrinks at least as fast as bisection every second
    step. Stops when every bracket is within a few ulps (or after ``iterations``
    evaluations), so the root is as exact as bisection's, in about a fifth of the
    evaluations on the Cp surfaces here.

    Parameters
    ----------
    func : callable
        Vectorised function of an array.
    lo, hi : numpy.ndarray
        Brackets, element-wise.
    iterations : int
        Most evaluations after the two at the ends (60 bisections reach double precision).

    Returns
    -------
    numpy.ndarray
        The end of the final bracket with the smaller |func|.
    """
    a, b = np.array(lo, dtype=float), np.array(hi, dtype=float)
    fa, fb = np.asarray(func(a), float), np.asarray(func(b), float)
    width_before = np.abs(b - a)
    stale = np.zeros(a.shape, int)
    for _ in range(iterations):
        width = np.abs(b - a)
        done = (width <= 4.0 * np.finfo(float).eps * np.maximum(np.abs(a), np.abs(b))) | (
            fa == 0.0) | (fb == 0.0)
        if done.all():
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            c = b - fb * (b - a) / (fb - fa)
        inside = np.isfinite(c) & (c > np.minimum(a, b)) & (c < np.maximum(a, b))
        c = np.where(inside & (stale < 2), c, 0.5 * (a + b))
        fc = np.asarray(func(c), float)
        crossed = np.sign(fc) != np.sign(fb)
        # Illinois: the end kept twice in a row has its value halved
        a_new = np.where(crossed, b, a)
        fa_new = np.where(crossed, fb, 0.5 * fa)
        a, fa = np.where(done, a, a_new), np.where(done, fa, fa_new)
        b, fb = np.where(done, b, c), np.where(done, fb, fc)
        shrunk = np.abs(b - a) <= 0.5 * width_before
        stale = np.where(shrunk | done, 0, stale + 1)
        width_before = np.where(shrunk, np.abs(b - a), width_before)
    return np.where(np.abs(fa) < np.abs(fb), a, b)


def optimal_tsr(surface: CpSurface, pitch: float = 0.0) -> float:
    """Tip-speed ratio of maximum Cp at a given pitch, from the smooth interpolant.

    Parameters
    ----------
    surface : CpSurface
    pitch : float
        Blade pitch. [rad]

    Returns
    -------
    float
        TSR maximising Cp(lambda, pitch) within the surface's TSR range. [-]
    """
    _check_pitch_in_grid(surface, pitch, "min_pitch")
    cp = surface_spline(surface, surface.cp)
    fine = np.linspace(surface.tsr[0], surface.tsr[-1], 40 * len(surface.tsr))
    values = cp.ev(np.full_like(fine, pitch), fine)
    k = int(np.argmax(values))
    if k == 0 or k == len(fine) - 1:
        return float(fine[k])  # the maximum sits on the edge of the surface
    # interior maximum: the root of dCp/dlambda between the neighbours of the best sample
    slope = lambda x: cp.ev(np.full_like(x, pitch), x, dy=1)  # noqa: E731
    return float(bisect_root(slope, np.array(fine[k - 1]), np.array(fine[k + 1])))


def _check_pitch_in_grid(surface, pitch, name):
    if not surface.pitch[0] <= pitch <= surface.pitch[-1]:
        raise InputError(f"{name} = {math.degrees(pitch):g} deg is outside the surface's pitch "
                         f"range {math.degrees(surface.pitch[0]):g} to "
                         f"{math.degrees(surface.pitch[-1]):g} deg", path=surface.path)


# --------------------------------------------------------------------------- schedule


def _check_wind_speeds(wind_speeds):
    v = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    if v.ndim != 1 or len(v) == 0:
        raise InputError("wind speeds: expected a non-empty list of speeds [m/s]")
    if not np.isfinite(v).all() or (v <= 0).any():
        raise InputError("wind speeds must be positive finite numbers [m/s]")
    if (np.diff(v) <= 0).any():
        raise InputError("wind speeds must be strictly increasing")
    return v


def _check_tsr_in_grid(surface, v, tsr, what):
    outside = (tsr < surface.tsr[0]) | (tsr > surface.tsr[-1])
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise InputError(f"at {v[i]:g} m/s the steady tip-speed ratio {tsr[i]:.3f} ({what}) "
                         f"is outside the surface's TSR range {surface.tsr[0]:g} to "
                         f"{surface.tsr[-1]:g}; no extrapolation: remove this wind speed or "
                         f"extend the surface", path=surface.path)


def _feathered_pitch(surface, cp, v, tsr, target, min_pitch):
    """Pitch >= min_pitch on the feathering side of max Cp with Cp(tsr, pitch) = target.

    Returns (pitch, found) where found is False where even the least feathered pitch on
    that side gives Cp < target (the rotor cannot reach rated power at rated speed).
    """
    n_fine = 40 * len(surface.pitch)
    grid = np.linspace(max(min_pitch, surface.pitch[0]), surface.pitch[-1], n_fine)
    # one basis matrix per axis (the spline's tensor form) instead of len(v) x n_fine point
    # evaluations: the grid only brackets the root that bisect_root then finds with ev
    values = cp.grid(grid, tsr).T
    peak = np.argmax(values, axis=1)
    rows = np.arange(len(v))
    found = values[rows, peak] >= target
    after = np.arange(n_fine)[None, :] > peak[:, None]
    below = (values <= target[:, None]) & after
    if (found & ~below.any(axis=1)).any():
        i = int(np.flatnonzero(found & ~below.any(axis=1))[0])
        raise InputError(f"at {v[i]:g} m/s no pitch up to {math.degrees(surface.pitch[-1]):g}"
                         f" deg (the end of the surface) sheds enough power to hold rated "
                         f"power (Cp {target[i]:.4f} needed, {values[i, -1]:.4f} at the "
                         f"largest pitch); no extrapolation: extend the surface or remove "
                         f"this wind speed", path=surface.path)
    k = np.where(found, np.argmax(below, axis=1), 1)
    lo, hi = grid[np.maximum(k - 1, 0)], grid[k]
    pitch = bisect_root(lambda b: cp.ev(b, tsr) - target, lo, hi)
    return np.where(found, pitch, min_pitch), found


def steady_schedule(surface: CpSurface, *, rotor_radius: float, air_density: float,
                    rated_rotor_speed: float, rated_power: float,
                    generator_efficiency: float = 1.0, min_rotor_speed: float = 0.0,
                    min_pitch: float = 0.0, tsr_operational: float | None = None,
                    wind_speeds=None) -> SteadySchedule:
    """Steady rotor speed and pitch at each wind speed, as ROSCO's toolbox schedules them.

    Region 2 (below rated): TSR = ``tsr_operational`` at ``min_pitch``, the rotor speed
    saturated to [``min_rotor_speed``, ``rated_rotor_speed``]. Once the aerodynamic power
    reaches ``P_a = rated_power / generator_efficiency`` (ROSCO's rated torque includes the
    generator efficiency): rated rotor speed and the pitch on the feathering side of the
    Cp maximum (pitch >= ``min_pitch``) with ``1/2 rho A v³ Cp = P_a``. Where the power
    reaches ``P_a`` before the speed reaches rated (a TSR above ROSCO's), the generator torque
    stays at its rated value ``P_a / rated_rotor_speed`` at fine pitch and the rotor speed
    settles between the region-2 and the rated speed (``region == "torque_limited"``).

    Parameters
    ----------
    surface : CpSurface
    rotor_radius : float
        Rotor radius R. [m]
    air_density : float
        Air density rho. [kg/m³]
    rated_rotor_speed : float
        Rated rotor (LSS) speed. [rad/s]
    rated_power : float
        Rated electrical power. [W]
    generator_efficiency : float
        Generator efficiency in (0, 1]. [-]
    min_rotor_speed : float
        Minimum rotor speed. [rad/s]
    min_pitch : float
        Fine (minimum) blade pitch. [rad]
    tsr_operational : float, optional
        Region-2 TSR; default: the TSR of maximum Cp at ``min_pitch``. [-]
    wind_speeds : array_like, optional
        Strictly increasing wind speeds; default 3 to 25 m/s in 1 m/s steps. [m/s]

    Returns
    -------
    SteadySchedule

    Raises
    ------
    InputError
        For non-positive parameters, a pitch or TSR outside the surface (no extrapolation)
        or a wind speed at which no pitch inside the surface holds rated power.
    """
    for name, value in (("rotor_radius", rotor_radius), ("air_density", air_density),
                        ("rated_rotor_speed", rated_rotor_speed), ("rated_power", rated_power)):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive number, got {value!r}")
    if not 0 < generator_efficiency <= 1:
        raise InputError(f"generator_efficiency must be in (0, 1], got {generator_efficiency!r}")
    if not 0 <= min_rotor_speed <= rated_rotor_speed:
        raise InputError(f"min_rotor_speed {min_rotor_speed!r} rad/s must be in [0, "
                         f"rated_rotor_speed = {rated_rotor_speed:g} rad/s]")
    _check_pitch_in_grid(surface, min_pitch, "min_pitch")
    v = _check_wind_speeds(DEFAULT_WIND_SPEEDS if wind_speeds is None else wind_speeds)
    if tsr_operational is None:
        tsr_operational = optimal_tsr(surface, min_pitch)
    elif not surface.tsr[0] <= tsr_operational <= surface.tsr[-1]:
        raise InputError(f"tsr_operational = {tsr_operational:g} is outside the surface's TSR "
                         f"range {surface.tsr[0]:g} to {surface.tsr[-1]:g}", path=surface.path)

    cp = surface_spline(surface, surface.cp)
    R = rotor_radius
    half_rho_a = 0.5 * air_density * math.pi * R**2
    p_aero = rated_power / generator_efficiency
    fine = np.full_like(v, min_pitch)

    omega = np.clip(tsr_operational * v / R, min_rotor_speed, rated_rotor_speed)
    tsr = omega * R / v
    _check_tsr_in_grid(surface, v, tsr, "region 2, rotor speed saturated to "
                       "[min_rotor_speed, rated_rotor_speed]")
    power = half_rho_a * v**3 * cp.ev(fine, tsr)
    pitch = fine.copy()
    region = np.array([REGION_BELOW_RATED] * len(v), dtype=object)

    over = power > p_aero
    if over.any():
        vo = v[over]
        tsr_r = rated_rotor_speed * R / vo
        _check_tsr_in_grid(surface, vo, tsr_r, "rated rotor speed")
        target = p_aero / (half_rho_a * vo**3)
        beta, found = _feathered_pitch(surface, cp, vo, tsr_r, target, min_pitch)
        idx = np.flatnonzero(over)
        pitch[idx[found]] = beta[found]
        omega[idx[found]] = rated_rotor_speed
        region[idx[found]] = REGION_ABOVE_RATED
        limited = idx[~found]
        if len(limited):
            omega[limited] = _torque_limited_speed(cp, v[limited], omega[limited], half_rho_a,
                                                   R, p_aero / rated_rotor_speed,
                                                   rated_rotor_speed, min_pitch)
            region[limited] = REGION_TORQUE_LIMITED
    tsr = omega * R / v
    return SteadySchedule(wind_speed=v, rotor_speed=omega, pitch=pitch, tsr=tsr,
                          region=list(region), tsr_operational=float(tsr_operational),
                          aero_rated_power=p_aero)


def _torque_limited_speed(cp, v, omega_lo, half_rho_a, R, torque, omega_hi, pitch):
    """Rotor speed in [omega_lo, omega_hi] where the aerodynamic torque equals ``torque``."""
    beta = np.full_like(v, pitch)

    def excess(omega):
        return half_rho_a * v**3 * cp.ev(beta, omega * R / v) / omega - torque

    return bisect_root(excess, omega_lo, np.full_like(v, omega_hi))


# --------------------------------------------------------------------------- derivatives


def aero_derivatives(surface: CpSurface, wind_speed, rotor_speed, pitch, *,
                     rotor_radius: float, air_density: float) -> dict:
    """The six aerodynamic derivatives at given points (formulas in the module docstring).

    Parameters
    ----------
    surface : CpSurface
    wind_speed : array_like
        Wind speed. [m/s]
    rotor_speed : array_like
        Rotor (LSS) speed. [rad/s]
    pitch : array_like
        Blade pitch. [rad]
    rotor_radius : float
        [m]
    air_density : float
        [kg/m³]

    Returns
    -------
    dict of str -> numpy.ndarray
        ``dTa_dOmega`` [N·m·s/rad], ``dTa_dV`` [N·s], ``dTa_dbeta`` [N·m/rad],
        ``dFa_dOmega`` [N·s/rad], ``dFa_dV`` [N·s/m], ``dFa_dbeta`` [N/rad] (per rotor
        speed), plus ``cp``, ``ct`` and ``tsr`` [-] at the points.

    Raises
    ------
    InputError
        If a point lies outside the surface (no extrapolation).
    """
    v = np.asarray(wind_speed, dtype=float)
    omega = np.asarray(rotor_speed, dtype=float)
    beta = np.asarray(pitch, dtype=float)
    R = rotor_radius
    lam = omega * R / v
    _check_tsr_in_grid(surface, v, lam, "derivative point")
    outside = (beta < surface.pitch[0]) | (beta > surface.pitch[-1])
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise InputError(f"at {v[i]:g} m/s the pitch {math.degrees(beta[i]):g} deg is outside "
                         f"the surface", path=surface.path)
    cp_s, ct_s = surface_spline(surface, surface.cp), surface_spline(surface, surface.ct)
    cp, cp_b, cp_l = cp_s.ev_gradient(beta, lam)
    ct, ct_b, ct_l = ct_s.ev_gradient(beta, lam)
    q = 0.5 * air_density * math.pi * R**2
    return {
        "dTa_dOmega": q * v**3 / omega**2 * (lam * cp_l - cp),
        "dTa_dV": q * v**2 / omega * (3.0 * cp - lam * cp_l),
        "dTa_dbeta": q * v**3 / omega * cp_b,
        "dFa_dOmega": q * v * R * ct_l,
        "dFa_dV": q * v * (2.0 * ct - lam * ct_l),
        "dFa_dbeta": q * v**2 * ct_b,
        "cp": cp, "ct": ct, "tsr": lam,
    }
