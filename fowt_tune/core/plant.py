"""The linearized 2-DOF FOWT plant at each operating point, in the paper's variables.

The paper's speed is the **generator** speed Omega (method.md §1), while tables give speed
derivatives per rotor speed; :func:`plant_from_inputs` is the one place that converts them
(dTa/dOmega_gen = dTa/dOmega_rot / N_g, same for dFa/dOmega).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


@dataclass
class Plant:
    """Parameters of the linear model, numpy arrays broadcasting over operating points.

    Attributes
    ----------
    J_r : array_like
        Drivetrain inertia about the LSS. [kg·m²]
    N_g : array_like
        Gearbox ratio. [-]
    h_t : array_like
        Rotor height above the platform pitch axis. [m]
    J_t : array_like
        Platform pitch inertia incl. added mass. [kg·m²]
    D_t : array_like
        Platform pitch damping. [N·m·s/rad]
    K_t : array_like
        Platform pitch restoring stiffness. [N·m/rad]
    dTa_dOmega : array_like
        Aerodynamic torque per **generator** speed. [N·m·s/rad]
    dTa_dV : array_like
        Aerodynamic torque per relative wind speed. [N·s]
    dTa_dbeta : array_like
        Aerodynamic torque per blade pitch. [N·m/rad]
    dFa_dOmega : array_like
        Thrust per **generator** speed. [N·s/rad]
    dFa_dV : array_like
        Thrust per relative wind speed. [N·s/m]
    dFa_dbeta : array_like
        Thrust per blade pitch. [N/rad]
    dTaw_dw : array_like
        Wave pitch moment per wave input (1 when w is the wave moment itself). [N·m/unit]
    """

    J_r: np.ndarray
    N_g: np.ndarray
    h_t: np.ndarray
    J_t: np.ndarray
    D_t: np.ndarray
    K_t: np.ndarray
    dTa_dOmega: np.ndarray
    dTa_dV: np.ndarray
    dTa_dbeta: np.ndarray
    dFa_dOmega: np.ndarray
    dFa_dV: np.ndarray
    dFa_dbeta: np.ndarray
    dTaw_dw: np.ndarray = 1.0

    def __post_init__(self):
        arrays = np.broadcast_arrays(*(np.asarray(getattr(self, f.name), dtype=float)
                                       for f in fields(self)))
        for f, value in zip(fields(self), arrays):
            setattr(self, f.name, value)

    @property
    def shape(self):
        """Broadcast shape of the operating points (and design variants)."""
        return self.J_r.shape

    @property
    def a(self):
        """N_g/J_r, the rotor-equation factor. [1/(kg·m²)]"""
        return self.N_g / self.J_r

    @property
    def nu_plt(self):
        """Natural platform pitch frequency sqrt(K_t/J_t). [rad/s]"""
        return np.sqrt(self.K_t / self.J_t)

    def take(self, index):
        """The plant at ``index`` (numpy index into the operating-point axes)."""
        return Plant(**{f.name: getattr(self, f.name)[index] for f in fields(self)})


def plant_from_inputs(points, turbine, platform) -> Plant:
    """Build the plant from a sensitivity table and the case's turbine and platform.

    Parameters
    ----------
    points : fowt_tune.inputs.table.OperatingPoints
        Sensitivities, speed derivatives per rotor speed (SI).
    turbine : fowt_tune.inputs.case.Turbine
        Uses rotor_inertia [kg·m²], gearbox_ratio [-], hub_height [m] (floats, or arrays
        of shape (V, 1) for V design variants).
    platform : fowt_tune.inputs.case.Platform
        Uses pitch_inertia [kg·m²], pitch_damping [N·m·s/rad], pitch_stiffness [N·m/rad].

    Returns
    -------
    Plant
        With speed derivatives per generator speed.
    """
    N_g = np.asarray(turbine.gearbox_ratio, float)  # arrays allowed (design variants)
    return Plant(
        J_r=turbine.rotor_inertia, N_g=N_g, h_t=turbine.hub_height,
        J_t=platform.pitch_inertia, D_t=platform.pitch_damping, K_t=platform.pitch_stiffness,
        dTa_dOmega=points.dTa_dOmega / N_g, dTa_dV=points.dTa_dV,
        dTa_dbeta=points.dTa_dbeta, dFa_dOmega=points.dFa_dOmega / N_g,
        dFa_dV=points.dFa_dV, dFa_dbeta=points.dFa_dbeta,
    )
