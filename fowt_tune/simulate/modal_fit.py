"""Modes of a multi-channel free decay: the eigensystem realization algorithm (ERA), refined
by a variable-projection least-squares fit.

A free decay of a linear system is y_k = C·A_d^k·x_0 (sampled every Δt): a sum of damped
modes shared by every channel. ERA (Juang & Pappa 1985) builds the block Hankel matrices of
the record, H0 = [y_{i+j}] and H1 = [y_{i+j+1}], keeps the ``order`` largest singular values
of H0 = U·S·Vᵀ and realises A_d = S^(−1/2)·Uᵀ·H1·V·S^(−1/2); its eigenvalues μ give the
continuous ones λ = ln(μ)/Δt, each mode's frequency |λ| and damping −Re λ/|λ|, and its
amplitude in each channel. The modes ERA finds are then refined together
(:func:`refine`): y_c(t) = a_c + b_c·t + Σ_i Re(r_ci·e^(λ_i t)) fitted to all channels by
least squares over the λ_i (the residues and the per-channel mean and drift are linear and
solved exactly at each step). A slow surge oscillation and a platform mode on the same
record are separated this way, which a one-mode fit of the platform pitch cannot do.

The channels are scaled to unit standard deviation first, so each counts alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


#: Candidates damped at least this much are fitted as real poles (and not reported). [-]
OSCILLATORY_ZETA = 0.9


@dataclass
class DecayMode:
    """One identified mode.

    Attributes
    ----------
    nu : float
        Natural frequency |λ|. [rad/s]
    zeta : float
        Damping ratio −Re λ/|λ|. [-]
    amplitude : numpy.ndarray
        Initial amplitude |r_c| of the mode in each channel (channel units).
    share : numpy.ndarray
        The mode's share of each channel's modal amplitudes. [-]
    """

    nu: float
    zeta: float
    amplitude: np.ndarray
    share: np.ndarray


def _decimate(t, Y, dt):
    """Block-mean resampling to ~dt (an anti-aliasing average), uniform input assumed."""
    step = max(1, int(round(dt / (t[1] - t[0]))))
    n = (len(t) // step) * step
    return (t[:n].reshape(-1, step).mean(axis=1),
            Y[:n].reshape(-1, step, Y.shape[1]).mean(axis=1))


def era(t, Y, *, order=12, dt=0.5, rows=None):
    """Continuous eigenvalues of a free decay by ERA (module docstring).

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniform sample times. [s]
    Y : array_like, shape (N, c)
        Channels.
    order : int
        Realisation order (number of singular values kept).
    dt : float
        Resampling step before the Hankel matrices. [s]
    rows : int, optional
        Block rows of the Hankel matrix (default: a third of the record).

    Returns
    -------
    numpy.ndarray (complex)
        Eigenvalues with Im >= 0 (one per oscillatory pair, real ones as they are). [1/s]
    """
    t = np.asarray(t, float)
    Y = np.asarray(Y, float).reshape(len(t), -1)
    ts, Ys = _decimate(t, Y, dt)
    Ys = Ys / np.where(Ys.std(axis=0) > 0, Ys.std(axis=0), 1.0)   # offsets are modes at 0
    h = ts[1] - ts[0]
    n = len(ts)
    rows = rows or max(order, n // 3)
    cols = n - rows - 1
    if cols < order:
        raise ValueError(f"era: the record is too short for order {order}")
    c = Ys.shape[1]
    H0 = np.empty((rows * c, cols))
    H1 = np.empty((rows * c, cols))
    for i in range(rows):
        H0[i * c:(i + 1) * c] = Ys[i:i + cols].T
        H1[i * c:(i + 1) * c] = Ys[i + 1:i + 1 + cols].T
    U, S, Vt = np.linalg.svd(H0, full_matrices=False)
    U, S, Vt = U[:, :order], S[:order], Vt[:order]
    Sh = 1.0 / np.sqrt(S)
    Ad = (Sh[:, None] * (U.T @ H1 @ Vt.T)) * Sh[None, :]
    mu = np.linalg.eigvals(Ad)
    lam = np.log(mu.astype(complex)) / h
    return lam[lam.imag >= -1e-12]


def _design(t, lam):
    """Columns of the linear least-squares problem: 1, t, and Re/Im parts of each mode."""
    cols = [np.ones_like(t), t]
    for l_ in lam:
        e = np.exp(l_ * t)
        if abs(l_.imag) > 1e-12:
            cols += [e.real, e.imag]
        else:
            cols.append(e.real)
    return np.column_stack(cols)


def refine(t, Y, lam0):
    """Variable-projection fit of shared modes to all channels (module docstring).

    Parameters
    ----------
    t : array_like, shape (N,)
        [s]
    Y : array_like, shape (N, c)
    lam0 : array_like (complex)
        Starting eigenvalues (Im >= 0). [1/s]

    Returns
    -------
    lam : numpy.ndarray (complex)
        Fitted eigenvalues. [1/s]
    residues : numpy.ndarray (complex), shape (len(lam), c)
        Each mode's complex amplitude per channel at t = t[0] (channel units).
    rms : float
        Root-mean-square residual over the scaled channels. [-]
    """
    from scipy.optimize import least_squares

    t = np.asarray(t, float) - float(t[0])
    Y = np.asarray(Y, float).reshape(len(t), -1)
    scale = np.where(Y.std(axis=0) > 0, Y.std(axis=0), 1.0)
    Z = Y / scale
    lam0 = np.asarray(lam0, complex)
    osc = np.abs(lam0.imag) > 1e-12

    def unpack(x):
        out, k = [], 0
        for is_osc in osc:
            if is_osc:
                out.append(complex(x[k], abs(x[k + 1])))
                k += 2
            else:
                out.append(complex(x[k], 0.0))
                k += 1
        return np.array(out)

    def residual(x):
        M = _design(t, unpack(x))
        coef, *_ = np.linalg.lstsq(M, Z, rcond=None)
        return (M @ coef - Z).ravel()

    x0 = np.concatenate([[l_.real, l_.imag] if o else [l_.real] for l_, o in zip(lam0, osc)])
    fit = least_squares(residual, x0, method="lm", max_nfev=4000)
    lam = unpack(fit.x)
    M = _design(t, lam)
    coef, *_ = np.linalg.lstsq(M, Z, rcond=None)
    residues, k = [], 2
    for is_osc in osc:
        if is_osc:
            residues.append((coef[k] - 1j * coef[k + 1]) * scale)
            k += 2
        else:
            residues.append(coef[k] * scale + 0j)
            k += 1
    return lam, np.array(residues), float(np.sqrt(np.mean(fit.fun ** 2)))


def decay_modes(t, Y, *, band=(0.02, 1.5), order=12, dt=0.5, max_modes=4):
    """The modes of a multi-channel free decay in a frequency band, strongest first.

    ERA at ``order`` (:func:`era`) gives candidates; those in ``band`` with damping above
    −0.5 are kept (the ones damped more than :data:`OSCILLATORY_ZETA` as real poles), at
    most ``max_modes`` by their summed scaled amplitude, and refined together
    (:func:`refine`). The oscillatory ones are reported.

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniform sample times. [s]
    Y : array_like, shape (N, c)
        Channels (e.g. platform pitch, surge, rotor speed).
    band : tuple of float
        Natural-frequency band of the modes reported. [rad/s]
    order : int
    dt : float
        [s]
    max_modes : int

    Returns
    -------
    list of DecayMode
        The oscillatory modes, sorted by natural frequency.
    """
    t = np.asarray(t, float)
    Y = np.asarray(Y, float).reshape(len(t), -1)
    lam = era(t, Y, order=order, dt=dt)
    nu = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -lam.real / nu
    ok = (nu >= band[0]) & (nu <= band[1]) & (zeta > -0.5)
    cand = lam[ok]
    # a nearly critically damped pair is a real pole to the fit (a degenerate pair otherwise)
    cand = np.where(-cand.real / np.abs(cand) >= OSCILLATORY_ZETA, -np.abs(cand) + 0j, cand)
    cand = np.unique(np.round(cand, 12))
    if not len(cand):
        return []
    ts, Ys = _decimate(t, Y, dt)
    _, res, _ = refine(ts, Ys, cand)
    scale = np.where(Ys.std(axis=0) > 0, Ys.std(axis=0), 1.0)
    strength = (np.abs(res) / scale).sum(axis=1)
    keep = np.argsort(-strength)[:max_modes]
    lam, res, _ = refine(ts, Ys, cand[keep])
    amp = np.abs(res)
    share = amp / np.maximum(amp.sum(axis=0, keepdims=True), 1e-300)
    out = [DecayMode(nu=float(abs(l_)), zeta=float(-l_.real / abs(l_)), amplitude=amp[i],
                     share=share[i]) for i, l_ in enumerate(lam)
           if abs(l_.imag) > 1e-12]
    return sorted(out, key=lambda m: m.nu)
