"""The operating point under ROSCO's pitch saturation (PS_Mode > 0, minimum-pitch table).

ROSCO 2.10 (ControllerBlocks.f90 ``PitchSaturation``) limits the pitch command from below by
PS_BldPitchMin interpolated at its filtered wind-speed estimate (any PS_Mode > 0), and never
below PC_FinePit. Where that minimum exceeds the steady pitch of the operating schedule, the
turbine runs at the minimum pitch: the pitch PI sits on its lower limit (its integrator is
clamped there, so the pitch loop is open for small perturbations) and the aerodynamic
sensitivities change. This module computes the clipped pitch and, for a Cp-surface source,
re-evaluates the sensitivities at it (rotor speed held at the schedule's value: above rated
the torque controller keeps rated speed); for a sensitivity-table source nothing can be
re-evaluated and a flag tells the caller to emit a finding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SaturatedPoints:
    """Operating points after the minimum-pitch table (arrays over the points).

    Attributes
    ----------
    pitch : numpy.ndarray
        max(steady pitch, PS_BldPitchMin(V), PC_FinePit). [rad]
    min_pitch : numpy.ndarray
        The table's minimum pitch at each wind speed. [rad]
    clipped : numpy.ndarray of bool
        The table lifts the pitch above the steady schedule (pitch loop saturated).
    derivatives : dict or None
        Sensitivities at the clipped pitch (keys of
        :func:`fowt_tune.sources.cp_surface.aero_derivatives`, per rotor speed), None when no
        surface was given.
    needs_surface : bool
        True when some point is clipped but no Cp surface was given to re-evaluate it.
    """

    pitch: np.ndarray
    min_pitch: np.ndarray
    clipped: np.ndarray
    derivatives: dict | None
    needs_surface: bool


def saturated_operating_points(values, wind_speed, pitch, rotor_speed=None, *, surface=None,
                               rotor_radius=None, air_density=None, tolerance=1e-6):
    """Apply ROSCO's minimum-pitch table to steady operating points.

    Parameters
    ----------
    values : mapping or fowt_tune.discon.reader.DisconFile
        PS_Mode, PS_WindSpeeds [m/s], PS_BldPitchMin [rad], PC_FinePit [rad].
    wind_speed : array_like
        [m/s]
    pitch : array_like
        Steady pitch of the schedule. [rad]
    rotor_speed : array_like, optional
        Steady rotor (LSS) speed, needed to re-evaluate the surface. [rad/s]
    surface : fowt_tune.sources.cp_surface.CpSurface, optional
        Re-evaluate the sensitivities at the clipped pitch.
    rotor_radius, air_density : float, optional
        With ``surface``. [m], [kg/m³]
    tolerance : float
        Pitch lift below this is not a clip. [rad]

    Returns
    -------
    SaturatedPoints
    """
    g = values.get
    v = np.asarray(wind_speed, float)
    beta = np.asarray(pitch, float)
    fine = float(g("PC_FinePit", 0.0) or 0.0)
    if int(g("PS_Mode", 0) or 0) > 0 and g("PS_WindSpeeds") is not None:
        table_v = np.atleast_1d(np.asarray(g("PS_WindSpeeds"), float))
        table_p = np.atleast_1d(np.asarray(g("PS_BldPitchMin"), float))
        floor = np.maximum(np.interp(v, table_v, table_p), fine)   # ROSCO interp1d clamps
    else:
        floor = np.full(v.shape, fine)
    clipped = floor > beta + tolerance
    new_pitch = np.where(clipped, floor, beta)
    derivatives = None
    if surface is not None and rotor_speed is not None:
        from ..aero.rotor import aero_derivatives

        derivatives = aero_derivatives(surface, v, np.asarray(rotor_speed, float), new_pitch,
                                       rotor_radius=rotor_radius, air_density=air_density)
    return SaturatedPoints(pitch=new_pitch, min_pitch=floor, clipped=clipped,
                           derivatives=derivatives,
                           needs_surface=bool(clipped.any() and derivatives is None))
