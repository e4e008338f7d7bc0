"""Coupled closed-loop stability in k_beta, and the k_beta that gives a coupled target damping.

k_beta enters A through the rank-one term Bc[:, 0]·k_beta·e_phidotᵀ, so det(sI − A) is affine
in k_beta: p(s; k) = p0(s) + k·p1(s), with p0, p1 taken from the characteristic polynomial of
A at k = 0 and k = 1. A monic quartic s⁴ + a3·s³ + a2·s² + a1·s + a0 is Hurwitz iff
a3, a2, a1, a0 > 0, a3·a2 − a1 > 0 and a3·a2·a1 − a1² − a3²·a0 > 0 (Routh–Hurwitz); each of
these is a polynomial in k of degree ≤ 3, so the stable set of k is bounded by their real
roots and found exactly.
"""

from __future__ import annotations

import numpy as np

from .model import characteristic_polynomial, closed_loop
from .modes import modal_analysis


def _pmul(a, b):
    """Product of polynomials in k (coefficients lowest degree first, last axis)."""
    out = np.zeros(np.broadcast_shapes(a.shape[:-1], b.shape[:-1]) + (a.shape[-1] + b.shape[-1] - 1,))
    for i in range(a.shape[-1]):
        for j in range(b.shape[-1]):
            out[..., i + j] += a[..., i] * b[..., j]
    return out


def _padd(*polys):
    n = max(p.shape[-1] for p in polys)
    out = 0.0
    for p in polys:
        out = out + np.concatenate([p, np.zeros(p.shape[:-1] + (n - p.shape[-1],))], axis=-1)
    return out


def hurwitz_polynomials_in_k(plant, gains):
    """The Routh–Hurwitz conditions of the closed loop as polynomials in k_beta.

    Parameters
    ----------
    plant : Plant
    gains : Gains
        k_beta of ``gains`` is ignored (it is the variable).

    Returns
    -------
    list of numpy.ndarray
        Each of shape (..., d + 1), coefficients lowest degree first; the loop is stable at
        k iff all of them are > 0 at k.
    """
    p0 = characteristic_polynomial(closed_loop(plant, gains.replace(k_beta=0.0)))
    p1 = characteristic_polynomial(closed_loop(plant, gains.replace(k_beta=1.0))) - p0
    # a_j(k) = p0[j] + k·p1[j], coefficients of s^(4-j) in numpy.poly order
    a3, a2, a1, a0 = (np.stack([p0[..., j], p1[..., j]], axis=-1) for j in (1, 2, 3, 4))
    d2 = _padd(_pmul(a3, a2), -a1)
    d3 = _padd(_pmul(_pmul(a3, a2), a1), -_pmul(a1, a1), -_pmul(_pmul(a3, a3), a0))
    return [a3, a2, a1, a0, d2, d3]


def _polyval(coeffs, k):
    out = np.zeros(np.broadcast_shapes(coeffs.shape[:-1], np.shape(k)))
    for j in range(coeffs.shape[-1] - 1, -1, -1):
        out = out * k + coeffs[..., j]
    return out


#: |k_beta| beyond this is reported as unbounded: such roots come from round-off in nearly
#: cancelling leading coefficients, and no pitch gain of that size is meaningful. [s]
K_BETA_HORIZON = 1e6


def _real_roots(coeffs):
    """Real roots within ±K_BETA_HORIZON of one polynomial (lowest degree first)."""
    c = np.trim_zeros(np.asarray(coeffs, float), "b")
    scale = np.max(np.abs(c)) if c.size else 0.0
    while c.size > 1 and abs(c[-1]) <= 1e-13 * scale:
        c = c[:-1]
    if c.size <= 1:
        return np.empty(0)
    roots = np.roots(c[::-1])
    real = roots[np.abs(roots.imag) <= 1e-9 * (1.0 + np.abs(roots.real))].real
    return np.unique(real[np.abs(real) < K_BETA_HORIZON])


def stable_intervals(conditions, index):
    """All intervals of k where every condition polynomial is positive, at one point.

    Parameters
    ----------
    conditions : list of numpy.ndarray
        From :func:`hurwitz_polynomials_in_k`.
    index : tuple
        Index of the operating point in the leading axes.

    Returns
    -------
    list of (float, float)
        Open intervals (lo, hi), ±inf for unbounded ends, in increasing order.
    """
    polys = [c[index] for c in conditions]
    breaks = np.unique(np.concatenate([_real_roots(p) for p in polys] + [np.empty(0)]))
    if breaks.size == 0:
        edges = np.array([-np.inf, np.inf])
        probes = np.array([0.0])
    else:
        span = 1.0 + np.abs(breaks).max()
        edges = np.concatenate([[-np.inf], breaks, [np.inf]])
        probes = np.concatenate([[breaks[0] - span], 0.5 * (breaks[1:] + breaks[:-1]),
                                 [breaks[-1] + span]])
    ok = np.all([_polyval(p, probes) > 0 for p in polys], axis=0)
    intervals = []
    for i, good in enumerate(ok):
        if not good:
            continue
        lo, hi = edges[i], edges[i + 1]
        if intervals and intervals[-1][1] == lo:
            intervals[-1] = (intervals[-1][0], hi)
        else:
            intervals.append((lo, hi))
    return intervals


def stable_k_beta_interval(plant, gains, k_beta):
    """The interval of k_beta keeping the closed loop stable, around the chosen k_beta.

    Parameters
    ----------
    plant : Plant
    gains : Gains
        k_P, k_I, k_tau_g of each point (k_beta ignored).
    k_beta : array_like
        The chosen k_beta. [s]

    Returns
    -------
    lo, hi : numpy.ndarray
        The stable interval containing k_beta, or if k_beta is unstable the nearest one;
        NaN where no k_beta is stable; ±inf where unbounded. [s]
    """
    conditions = hurwitz_polynomials_in_k(plant, gains)
    k_beta = np.broadcast_to(np.asarray(k_beta, float), plant.shape)
    lo = np.full(plant.shape, np.nan)
    hi = np.full(plant.shape, np.nan)
    for index in np.ndindex(plant.shape):
        intervals = stable_intervals(conditions, index)
        if not intervals:
            continue
        k = k_beta[index]
        dist = [0.0 if a <= k <= b else min(abs(k - a), abs(k - b)) for a, b in intervals]
        lo[index], hi[index] = intervals[int(np.argmin(dist))]
    return lo, hi


def solve_coupled_k_beta(plant, gains, zeta_target, k_lo, k_hi, k_guess, samples=161):
    """k_beta that gives the coupled closed-loop platform mode a target damping ratio.

    Scans k_beta over [k_lo, k_hi] (per point), keeps stable samples, finds where the
    platform-mode damping crosses the target, takes the crossing nearest ``k_guess`` and
    refines it by bisection on the eigenvalues of A.

    Parameters
    ----------
    plant : Plant
    gains : Gains
        k_P, k_I, k_tau_g (k_beta ignored).
    zeta_target : array_like
        Target platform damping ratio of the coupled loop. [-]
    k_lo, k_hi : array_like
        Search range per point. [s]
    k_guess : array_like
        Preferred solution (e.g. the decoupled formula's k_beta). [s]
    samples : int
        Scan resolution.

    Returns
    -------
    k_beta : numpy.ndarray
        The solution; where unreachable, the stable sample whose damping is closest to the
        target; NaN where no sample is stable. [s]
    reachable : numpy.ndarray of bool
    zeta_achieved : numpy.ndarray
        Coupled platform damping at the returned k_beta. [-]
    """
    shape = plant.shape
    zeta_target = np.broadcast_to(np.asarray(zeta_target, float), shape)
    k_lo = np.broadcast_to(np.asarray(k_lo, float), shape)
    k_hi = np.broadcast_to(np.asarray(k_hi, float), shape)
    k_guess = np.broadcast_to(np.asarray(k_guess, float), shape)
    t = np.linspace(0.0, 1.0, samples)
    ks = k_lo[..., None] + (k_hi - k_lo)[..., None] * t  # (..., samples)
    grid_plant = plant.take((Ellipsis, None))
    grid_gains = gains.replace(k_P=gains.k_P[..., None], k_I=gains.k_I[..., None],
                               k_tau_g=gains.k_tau_g[..., None], k_beta=ks)
    modes = modal_analysis(closed_loop(grid_plant, grid_gains))
    err = modes.zeta_plt - zeta_target[..., None]
    stable = modes.stable & np.isfinite(err)

    # choose, per point, the sign change nearest k_guess between two stable samples
    sign_change = stable[..., :-1] & stable[..., 1:] & (np.sign(err[..., :-1])
                                                        != np.sign(err[..., 1:]))
    mids = 0.5 * (ks[..., :-1] + ks[..., 1:])
    distance = np.where(sign_change, np.abs(mids - k_guess[..., None]), np.inf)
    j = np.argmin(distance, axis=-1)
    has_cross = np.isfinite(np.take_along_axis(distance, j[..., None], -1)[..., 0])
    a = np.take_along_axis(ks, j[..., None], -1)[..., 0]
    b = np.take_along_axis(ks, j[..., None] + 1, -1)[..., 0]
    err_a = np.take_along_axis(err, j[..., None], -1)[..., 0]
    k_cross = _bisect(plant, gains, zeta_target, a, b, err_a)
    final = modal_analysis(closed_loop(plant, gains.replace(k_beta=k_cross)))
    reachable = (has_cross & final.stable
                 & (np.abs(final.zeta_plt - zeta_target) <= 1e-6))

    # unreachable: the stable sample with damping closest to the target
    closest = np.argmin(np.where(stable, np.abs(err), np.inf), axis=-1)
    k_best = np.take_along_axis(ks, closest[..., None], -1)[..., 0]
    k_best = np.where(stable.any(axis=-1), k_best, np.nan)
    k_out = np.where(reachable, k_cross, k_best)
    final = modal_analysis(closed_loop(plant, gains.replace(k_beta=np.nan_to_num(k_out))))
    zeta_achieved = np.where(np.isfinite(k_out), final.zeta_plt, np.nan)
    return k_out, reachable, zeta_achieved


def _bisect(plant, gains, target, a, b, err_a, iterations=60):
    """Vectorised bisection on zeta_plt(k) − target over brackets [a, b] with sign err_a."""
    a, b, err_a = a.copy(), b.copy(), err_a.copy()
    for _ in range(iterations):
        m = 0.5 * (a + b)
        err_m = modal_analysis(closed_loop(plant, gains.replace(k_beta=m))).zeta_plt - target
        same = (err_m > 0) == (err_a > 0)
        a = np.where(same, m, a)
        err_a = np.where(same, err_m, err_a)
        b = np.where(same, b, m)
    return 0.5 * (a + b)
