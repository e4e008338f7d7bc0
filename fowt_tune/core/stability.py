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


def real_roots(coeffs):
    """Real roots of polynomials of degree <= 3 in k, batched (NaN where there is none).

    Leading coefficients below 1e-13 of the largest are dropped, so a polynomial whose top
    term cancels to round-off is solved at its true degree.

    Parameters
    ----------
    coeffs : numpy.ndarray, shape (..., d + 1), d <= 3
        Lowest degree first.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Real roots within ±K_BETA_HORIZON, NaN-padded. [s]
    """
    c = np.concatenate([coeffs, np.zeros(coeffs.shape[:-1] + (4 - coeffs.shape[-1],))], -1)
    scale = np.abs(c).max(axis=-1, keepdims=True)
    c = np.where(np.abs(c) <= 1e-13 * scale, 0.0, c)
    out = np.full(c.shape[:-1] + (3,), np.nan + 0j)
    cubic = c[..., 3] != 0
    quad = ~cubic & (c[..., 2] != 0)
    lin = ~cubic & ~quad & (c[..., 1] != 0)
    if cubic.any():
        cc = c[cubic]
        companion = np.zeros((cc.shape[0], 3, 3))
        companion[:, 1, 0] = companion[:, 2, 1] = 1.0
        companion[:, :, 2] = -cc[:, :3] / cc[:, 3:4]
        out[cubic] = np.linalg.eigvals(companion)
    if quad.any():
        cq = c[quad]
        disc = np.sqrt((cq[:, 1] ** 2 - 4 * cq[:, 2] * cq[:, 0]).astype(complex))
        q = -0.5 * (cq[:, 1] + np.where(cq[:, 1] >= 0, 1.0, -1.0) * disc)
        with np.errstate(divide="ignore", invalid="ignore"):
            roots = np.stack([q / cq[:, 2], cq[:, 0] / q, np.full(len(q), np.nan)], -1)
        out[quad] = roots
    if lin.any():
        cl = c[lin]
        out[lin] = np.stack([-cl[:, 0] / cl[:, 1], np.full(len(cl), np.nan),
                             np.full(len(cl), np.nan)], -1)
    real = np.abs(out.imag) <= 1e-9 * (1.0 + np.abs(out.real))
    roots = np.where(real & (np.abs(out.real) < K_BETA_HORIZON), out.real, np.nan)
    return roots


def stable_k_beta_interval(plant, gains, k_beta):
    """The interval of k_beta keeping the closed loop stable, around the chosen k_beta.

    Vectorised over all leading axes: the breakpoints are the real roots of the
    Routh–Hurwitz polynomials, each segment between breakpoints is tested at its midpoint,
    and the run of stable segments containing k_beta (or, if k_beta is unstable, the
    nearest stable run) is returned.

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
        NaN where no k_beta is stable; ±inf where unbounded. [s]
    """
    conditions = hurwitz_polynomials_in_k(plant, gains)
    shape = np.broadcast_shapes(plant.shape, np.shape(k_beta), conditions[0].shape[:-1])
    polys = [np.broadcast_to(c, shape + c.shape[-1:]) for c in conditions]
    k = np.broadcast_to(np.asarray(k_beta, float), shape)
    breaks = np.sort(np.concatenate([real_roots(p) for p in polys], axis=-1), axis=-1)
    m = breaks.shape[-1]  # NaN sort last; segments 0..m between -inf, breaks..., +inf
    finite = np.isfinite(breaks)
    count = finite.sum(axis=-1)
    span = 1.0 + np.nanmax(np.abs(np.where(finite, breaks, 0.0)), axis=-1)
    lower = np.concatenate([np.full(shape + (1,), -np.inf), breaks], -1)  # segment starts
    upper = np.concatenate([breaks, np.full(shape + (1,), np.inf)], -1)
    idx = np.arange(m + 1)
    valid = idx <= count[..., None]
    upper = np.where(idx == count[..., None], np.inf, upper)
    first = np.where(count > 0, breaks[..., 0], 0.0)
    last = np.take_along_axis(breaks, np.maximum(count - 1, 0)[..., None], -1)[..., 0]
    last = np.where(count > 0, last, 0.0)
    probe = np.where(np.isfinite(lower) & np.isfinite(upper), 0.5 * (lower + upper),
                     np.where(np.isfinite(upper), (first - span)[..., None],
                              (last + span)[..., None]))
    probe = np.where(count[..., None] == 0, 0.0, probe)
    ok = valid.copy()
    for p in polys:
        ok &= _polyval(p[..., None, :], probe) > 0
    # distance from k to each stable segment; 0 inside
    dist = np.where(ok, np.maximum(0.0, np.maximum(lower - k[..., None], k[..., None] - upper)),
                    np.inf)
    seg = np.argmin(dist, axis=-1)
    any_ok = np.isfinite(np.take_along_axis(dist, seg[..., None], -1)[..., 0])
    # grow the run of stable segments around seg
    left, right = seg.copy(), seg.copy()
    for _ in range(m):
        step_l = (left > 0) & np.take_along_axis(ok, np.maximum(left - 1, 0)[..., None],
                                                 -1)[..., 0]
        left = np.where(step_l, left - 1, left)
        step_r = np.take_along_axis(ok, np.minimum(right + 1, m)[..., None], -1)[..., 0]
        step_r &= right < m
        right = np.where(step_r, right + 1, right)
    lo = np.take_along_axis(lower, left[..., None], -1)[..., 0]
    hi = np.take_along_axis(upper, right[..., None], -1)[..., 0]
    return np.where(any_ok, lo, np.nan), np.where(any_ok, hi, np.nan)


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
