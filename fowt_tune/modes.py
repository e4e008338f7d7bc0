"""Platform and rotor modes of the closed loop, identified by modal participation.

The four eigenvalues of A form two pairs. The platform pair is the one whose eigenvectors
live in (phi, phidot): for eigenvalue i the participation of state k is
p_ki = |V_ki·W_ik| (right eigenvectors V, left W = V⁻¹), which does not depend on how the
states are scaled; the platform share of eigenvalue i is (p_phi,i + p_phidot,i)/Σ_k p_ki.
The two eigenvalues with the largest platform share are the platform mode, the other two
the rotor mode. Each pair gives nu = sqrt(|λ1·λ2|) and zeta = −Re(λ1 + λ2)/(2·nu)
(for a complex pair: zeta = −Re λ/|λ|).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Modes:
    """Modal summary of closed-loop matrices, arrays over the leading axes.

    Attributes
    ----------
    eigenvalues : numpy.ndarray, shape (..., 4)
        All eigenvalues. [rad/s]
    platform_eigenvalue, rotor_eigenvalue : numpy.ndarray (complex)
        The pair member with Im >= 0. [rad/s]
    nu_plt, nu_rot : numpy.ndarray
        Natural frequency of each pair. [rad/s]
    zeta_plt, zeta_rot : numpy.ndarray
        Damping ratio of each pair. [-]
    platform_share : numpy.ndarray
        Platform participation share of the platform pair, in [0, 1]. [-]
    max_real : numpy.ndarray
        Largest real part of all eigenvalues; < 0 means stable. [1/s]
    """

    eigenvalues: np.ndarray
    platform_eigenvalue: np.ndarray
    rotor_eigenvalue: np.ndarray
    nu_plt: np.ndarray
    zeta_plt: np.ndarray
    nu_rot: np.ndarray
    zeta_rot: np.ndarray
    platform_share: np.ndarray
    max_real: np.ndarray

    @property
    def stable(self):
        """True where every eigenvalue has a negative real part."""
        return self.max_real < 0.0


def _pair_frequency_damping(l1, l2):
    nu = np.sqrt(np.abs((l1 * l2).real))
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -(l1 + l2).real / (2.0 * nu)
    return nu, zeta


def modal_analysis(A) -> Modes:
    """Eigen-analysis of closed-loop matrices, batched.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., 4, 4)
        Closed-loop matrices with state order (theta, omega, phi, phidot).

    Returns
    -------
    Modes
    """
    A = np.asarray(A, dtype=float)
    lam, V = np.linalg.eig(A)
    with np.errstate(all="ignore"):
        W = np.linalg.inv(V)
    part = np.abs(V * np.swapaxes(W, -1, -2))  # part[..., k, i] = |V_ki W_ik|
    total = part.sum(axis=-2)
    share = (part[..., 2, :] + part[..., 3, :]) / np.where(total > 0, total, 1.0)
    share = np.where(np.isfinite(share), share, 0.0)
    # Rank by platform share; ties between conjugates are broken by the imaginary part so
    # that both members of a pair sit next to each other.
    order = np.lexsort((-lam.imag, -np.round(share, 9)), axis=-1)
    lam_sorted = np.take_along_axis(lam, order, axis=-1)
    share_sorted = np.take_along_axis(share, order, axis=-1)
    p1, p2, r1, r2 = (lam_sorted[..., i] for i in range(4))
    nu_plt, zeta_plt = _pair_frequency_damping(p1, p2)
    nu_rot, zeta_rot = _pair_frequency_damping(r1, r2)
    platform_eig = np.where(p1.imag >= p2.imag, p1, p2)
    rotor_eig = np.where(r1.imag >= r2.imag, r1, r2)
    return Modes(eigenvalues=lam, platform_eigenvalue=platform_eig, rotor_eigenvalue=rotor_eig,
                 nu_plt=nu_plt, zeta_plt=zeta_plt, nu_rot=nu_rot, zeta_rot=zeta_rot,
                 platform_share=0.5 * (share_sorted[..., 0] + share_sorted[..., 1]),
                 max_real=lam.real.max(axis=-1))
