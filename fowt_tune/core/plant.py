"""The linearized 2-DOF FOWT plant at each operating point, in the paper's variables.

The paper's speed is the **generator** speed Omega (method.md §1), while tables give speed
derivatives per rotor speed. Every change of shaft side goes through :func:`to_generator`
and :func:`to_rotor` (speed x N_g, torque / N_g, a derivative per speed / N_g, an inertia
/ N_g^2); :func:`plant_from_inputs` converts the table's derivatives with them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


#: How a rotor-side (low-speed shaft) quantity scales on the generator (high-speed) side:
#: the power of N_g it is multiplied by.
SHAFT_POWERS = {"speed": 1, "torque": -1, "per_speed": -1, "inertia": -2}


def to_generator(value, gearbox_ratio, quantity):
    """A low-speed-shaft (rotor) quantity seen on the high-speed (generator) shaft.

    .. math:: x_{gen} = x_{rot} \\cdot N_g^{k}, \\quad k = 1 \\text{ (speed)}, -1
       \\text{ (torque, derivative per speed)}, -2 \\text{ (inertia)}

    Parameters
    ----------
    value : array_like
        The rotor-side value: a speed [rad/s], a torque [N·m], a derivative per rotor speed
        [unit·s/rad] or an inertia [kg·m²].
    gearbox_ratio : array_like
        N_g, generator speed over rotor speed. [-]
    quantity : {"speed", "torque", "per_speed", "inertia"}
        What ``value`` is (:data:`SHAFT_POWERS`).

    Returns
    -------
    numpy.ndarray or float
        The generator-side value (same unit).
    """
    k = SHAFT_POWERS[quantity]
    n = np.asarray(gearbox_ratio, float) if np.ndim(gearbox_ratio) else float(gearbox_ratio)
    return value * n if k == 1 else value / n if k == -1 else value / (n * n)


def to_rotor(value, gearbox_ratio, quantity):
    """A high-speed-shaft (generator) quantity seen on the rotor shaft: the inverse of
    :func:`to_generator`.

    Parameters
    ----------
    value : array_like
        The generator-side value (see :func:`to_generator`).
    gearbox_ratio : array_like
        N_g. [-]
    quantity : {"speed", "torque", "per_speed", "inertia"}

    Returns
    -------
    numpy.ndarray or float
        The rotor-side value (same unit).
    """
    k = SHAFT_POWERS[quantity]
    n = np.asarray(gearbox_ratio, float) if np.ndim(gearbox_ratio) else float(gearbox_ratio)
    return value / n if k == 1 else value * n if k == -1 else value * (n * n)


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
        dTa_dOmega=to_generator(points.dTa_dOmega, N_g, "per_speed"), dTa_dV=points.dTa_dV,
        dTa_dbeta=points.dTa_dbeta, dFa_dOmega=to_generator(points.dFa_dOmega, N_g, "per_speed"),
        dFa_dV=points.dFa_dV, dFa_dbeta=points.dFa_dbeta,
    )
