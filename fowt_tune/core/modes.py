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


def _structured(A) -> bool:
    """True when rows 0 and 2 of every matrix are theta' = omega and phi' = phidot."""
    return bool(np.all(A[..., 0, :] == (0.0, 1.0, 0.0, 0.0))
                and np.all(A[..., 2, :] == (0.0, 0.0, 0.0, 1.0)))


def participation_share(A, lam):
    """Platform participation share of each eigenvalue of the FOWT closed-loop matrix.

    For A with rows theta' = omega and phi' = phidot, right eigenvectors are
    v = (v0, λ·v0, v2, λ·v2) with v0·p(λ) = a13·λ·v2 and v2·q(λ) = (a30 + a31·λ)·v0, where
    p = λ² − a11·λ − a10 and q = λ² − a33·λ − a32; left eigenvectors satisfy
    w1·p = w3·(a30 + a31·λ), w3·q = a13·λ·w1, w0 = (λ − a11)·w1 − a31·w3,
    w2 = (λ − a33)·w3 − a13·w1. Participation |v_k·w_k| needs no normalisation since the
    share divides by its sum.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., 4, 4)
    lam : numpy.ndarray, shape (..., 4)
        Eigenvalues of A.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        (|v2·w2| + |v3·w3|) / Σ_k |v_k·w_k| per eigenvalue. [-]
    """
    a = A[..., None]  # broadcast over the eigenvalue axis
    a10, a11, a13 = a[..., 1, 0, :], a[..., 1, 1, :], a[..., 1, 3, :]
    a30, a31, a32, a33 = a[..., 3, 0, :], a[..., 3, 1, :], a[..., 3, 2, :], a[..., 3, 3, :]
    p = lam * lam - a11 * lam - a10
    q = lam * lam - a33 * lam - a32
    c = a30 + a31 * lam
    a13_lam = a13 * lam
    # right eigenvector (v0, λ·v0, v2, λ·v2): candidate A (v0, v2) = (a13·λ, p), B = (q, c)
    use_a = np.abs(a13_lam) ** 2 + np.abs(p) ** 2 >= np.abs(q) ** 2 + np.abs(c) ** 2
    v0 = np.where(use_a, a13_lam, q)
    v2 = np.where(use_a, p, c)
    # left eigenvector: candidate A (w1, w3) = (c, p), B = (q, a13·λ)
    w1a, w3a, w1b, w3b = c, p, q, a13_lam

    def left(w1, w3):
        return (lam - a11) * w1 - a31 * w3, w1, (lam - a33) * w3 - a13 * w1, w3

    la, lb = left(w1a, w3a), left(w1b, w3b)
    norm_a = sum(np.abs(x) ** 2 for x in la)
    norm_b = sum(np.abs(x) ** 2 for x in lb)
    w0, w1, w2, w3 = (np.where(norm_a >= norm_b, xa, xb) for xa, xb in zip(la, lb))
    parts = (np.abs(v0 * w0), np.abs(lam * v0 * w1), np.abs(v2 * w2), np.abs(lam * v2 * w3))
    total = parts[0] + parts[1] + parts[2] + parts[3]
    with np.errstate(invalid="ignore", divide="ignore"):
        share = (parts[2] + parts[3]) / total
    return np.where(np.isfinite(share), share, 0.0)


def _numerical_share(A):
    lam, V = np.linalg.eig(A)
    with np.errstate(all="ignore"):
        W = np.linalg.inv(V)
    part = np.abs(V * np.swapaxes(W, -1, -2))  # part[..., k, i] = |V_ki W_ik|
    total = part.sum(axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = (part[..., 2, :] + part[..., 3, :]) / total
    return lam, np.where(np.isfinite(share), share, 0.0)


def modal_analysis(A) -> Modes:
    """Eigen-analysis of closed-loop matrices, batched.

    Eigenvalues come from LAPACK. For matrices with the FOWT structure the participation
    factors come from the closed-form eigenvectors of :func:`participation_share` (exact,
    and faster than LAPACK's eigenvector matrix and its inverse on millions of 4×4
    matrices); other matrices use the numerical eigenvectors.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., 4, 4)
        Closed-loop matrices with state order (theta, omega, phi, phidot).

    Returns
    -------
    Modes
    """
    A = np.asarray(A, dtype=float)
    if _structured(A):
        lam = np.linalg.eigvals(A)
        share = participation_share(A, lam)
    else:
        lam, share = _numerical_share(A)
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
