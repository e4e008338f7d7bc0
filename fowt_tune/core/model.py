"""State-space matrices of the 2-DOF FOWT (method.md §2–§3) and the controller gains.

x = (theta, omega, phi, phidot), u_c = (beta, tau_g), u_d = (v, w); all functions are batched
over leading axes (operating points, design variants): matrices have shape ``(..., 4, 4)``.
The closed loop, the paper's A0 + Bc·K0 included, is
:func:`fowt_tune.core.rosco_loop.build_loop` (``LoopSettings.ideal()``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

#: State names, in order.
STATES = ("theta", "omega", "phi", "phidot")


@dataclass
class Gains:
    """Controller gains (our sign convention, method.md §1), arrays broadcasting together.

    Attributes
    ----------
    k_P : array_like
        Pitch per generator-speed perturbation. [s] (rad per rad/s)
    k_I : array_like
        Pitch per integrated generator-speed perturbation. [-] (rad per rad)
    k_beta : array_like
        Pitch per platform pitch rate. [s]
    k_tau_g : array_like
        Generator torque (HSS) per platform pitch rate. [N·m·s/rad]
    """

    k_P: np.ndarray = 0.0
    k_I: np.ndarray = 0.0
    k_beta: np.ndarray = 0.0
    k_tau_g: np.ndarray = 0.0

    def __post_init__(self):
        for f in fields(self):
            setattr(self, f.name, np.asarray(getattr(self, f.name), dtype=float))

    def replace(self, **changes) -> "Gains":
        """A copy with some gains replaced."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return Gains(**values)


def state_matrices(plant):
    """Open-loop matrices A0, Bc, Bd of eq. (3).

    Parameters
    ----------
    plant : fowt_tune.core.plant.Plant
        Plant parameters (speed derivatives per generator speed).

    Returns
    -------
    A0 : numpy.ndarray, shape (..., 4, 4)
    Bc : numpy.ndarray, shape (..., 4, 2)
        Columns: blade pitch [rad], generator torque [N·m].
    Bd : numpy.ndarray, shape (..., 4, 2)
        Columns: wind speed [m/s], wave input [unit of w].
    """
    p = plant
    shape = p.shape
    a = p.a
    A0 = np.zeros(shape + (4, 4))
    A0[..., 0, 1] = 1.0
    A0[..., 1, 1] = a * p.dTa_dOmega
    A0[..., 1, 3] = -p.h_t * a * p.dTa_dV
    A0[..., 2, 3] = 1.0
    A0[..., 3, 1] = p.h_t / p.J_t * p.dFa_dOmega
    A0[..., 3, 2] = -p.K_t / p.J_t
    A0[..., 3, 3] = -(p.D_t + p.h_t**2 * p.dFa_dV) / p.J_t
    Bc = np.zeros(shape + (4, 2))
    Bc[..., 1, 0] = a * p.dTa_dbeta
    Bc[..., 1, 1] = -p.N_g * a
    Bc[..., 3, 0] = p.h_t / p.J_t * p.dFa_dbeta
    Bd = np.zeros(shape + (4, 2))
    Bd[..., 1, 0] = a * p.dTa_dV
    Bd[..., 3, 0] = p.h_t / p.J_t * p.dFa_dV
    Bd[..., 3, 1] = p.dTaw_dw / p.J_t
    return A0, Bc, Bd
