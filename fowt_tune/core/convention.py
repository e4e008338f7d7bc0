"""The one place where fowt-tune's gains become ROSCO's DISCON.IN numbers and back.

fowt-tune (method.md §1) uses the paper's control law
``beta = k_P*omega + k_I*theta + k_beta*phidot`` with omega the generator-speed perturbation
and phidot the platform pitch rate (positive nose-down, rotor moving downwind).
ROSCO 2.10 acts on the speed error ``PC_RefSpd - GenSpeed`` and computes
``Fl_PitCom = -Fl_Kp * (filtered nacelle pitch rate)`` (method.md §7), hence

    PC_GS_KP = -k_P,   PC_GS_KI = -k_I,   Fl_Kp = -k_beta.

No other module flips these signs.
"""

from __future__ import annotations

import numpy as np


def to_rosco(k_P, k_I, k_beta):
    """Convert fowt-tune gains to ROSCO DISCON.IN gains.

    Parameters
    ----------
    k_P : array_like
        Proportional pitch gain on the generator-speed perturbation. [s]
    k_I : array_like
        Integral pitch gain on the integrated generator-speed perturbation. [-]
    k_beta : array_like
        Blade-pitch gain on the platform pitch rate. [s]

    Returns
    -------
    PC_GS_KP : numpy.ndarray
        ROSCO proportional gain. [s]
    PC_GS_KI : numpy.ndarray
        ROSCO integral gain. [-]
    Fl_Kp : numpy.ndarray
        ROSCO floating-feedback gain on the nacelle pitch rate. [s]
    """
    return -np.asarray(k_P, float), -np.asarray(k_I, float), -np.asarray(k_beta, float)


def from_rosco(PC_GS_KP, PC_GS_KI, Fl_Kp):
    """Convert ROSCO DISCON.IN gains back to fowt-tune gains (inverse of :func:`to_rosco`).

    Parameters
    ----------
    PC_GS_KP : array_like
        ROSCO proportional gain. [s]
    PC_GS_KI : array_like
        ROSCO integral gain. [-]
    Fl_Kp : array_like
        ROSCO floating-feedback gain. [s]

    Returns
    -------
    k_P, k_I, k_beta : numpy.ndarray
        fowt-tune gains. [s], [-], [s]
    """
    return -np.asarray(PC_GS_KP, float), -np.asarray(PC_GS_KI, float), -np.asarray(Fl_Kp, float)


def floating_gain_per_pitch_rate(k_fl, fl_mode, hub_height=None):
    """Our k_beta (pitch per platform pitch rate) from the gain on ROSCO's floating signal.

    ROSCO 2.10's ``FloatingFeedback`` (Controllers.f90) computes Fl_PitCom = −Fl_Kp·signal:
    Fl_Mode 2 the nacelle pitch rate (phidot on the rigid 2-DOF platform), Fl_Mode 1 the
    tower-top fore-aft translational velocity (h_t·phidot), Fl_Mode 0 nothing. With
    k_fl = −Fl_Kp (:func:`from_rosco`): k_beta = k_fl, k_fl·h_t or 0.

    Parameters
    ----------
    k_fl : array_like
        Pitch per floating signal, our sign: [s] (Fl_Mode 2) or [rad·s/m] (Fl_Mode 1).
    fl_mode : int
        ROSCO's Fl_Mode.
    hub_height : array_like, optional
        h_t, needed for Fl_Mode 1. [m]

    Returns
    -------
    numpy.ndarray
        [s]
    """
    k_fl = np.asarray(k_fl, float)
    if fl_mode == 2:
        return k_fl
    if fl_mode == 1:
        if hub_height is None:
            raise ValueError("Fl_Mode 1 feeds back the tower-top velocity: the rotor height "
                             "above the platform pitch axis (h_t) is needed")
        return k_fl * np.asarray(hub_height, float)
    return np.zeros(k_fl.shape)
