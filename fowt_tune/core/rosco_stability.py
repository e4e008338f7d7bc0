"""The stable k_beta interval of ROSCO's filtered loop (:mod:`.rosco_loop`), exact and batched.

k_beta enters the loop only through beta_c = … + k_beta·q, so A(k) = A_a + k·b·cᵀ
(``Loop.b_k``, ``Loop.c_k``) and det(sI − A(k)) = p0(s) + k·p1(s) is affine in k, with
p0 = det(sI − A(0)) and p1 = det(sI − A(1)) − p0 (both from the eigenvalues, as monic
products). An eigenvalue crosses the imaginary axis at a real k only
  * at s = 0: k = −p0(0)/p1(0), or
  * at s = ±jw, w > 0, where p0(jw) + k·p1(jw) = 0 with k real: w is a real root of
    Im(p0(jw)·conj(p1(jw))) = I0·R1 − R0·I1 (a real polynomial in w of degree < 2m) and
    k = −Re(p0(jw)/p1(jw)).
These breakpoints are exact (up to round-off); each segment between them is tested by the
Routh–Hurwitz array of p0 + k·p1 at its midpoint, and the run of stable segments containing
the chosen k_beta (or the nearest stable run) is returned. Nothing is bracketed: the model is
affine in k_beta for every combination of ROSCO's filters.
"""

from __future__ import annotations

import numpy as np

#: |k_beta| beyond this is reported as unbounded. [s]
K_BETA_HORIZON = 1e6


def poly_from_roots(lam):
    """Monic polynomial coefficients (highest power first) from roots, batched.

    Parameters
    ----------
    lam : numpy.ndarray (complex), shape (..., m)

    Returns
    -------
    numpy.ndarray, shape (..., m + 1)
        Real parts (the roots come in conjugate pairs).
    """
    c = np.zeros(lam.shape[:-1] + (lam.shape[-1] + 1,), complex)
    c[..., 0] = 1.0
    for j in range(lam.shape[-1]):
        c[..., 1:j + 2] = c[..., 1:j + 2] - lam[..., j:j + 1] * c[..., 0:j + 1]
    return c.real


def routh_stable(c):
    """True where every root of the polynomial has Re < 0 (Routh–Hurwitz array), batched.

    Parameters
    ----------
    c : numpy.ndarray, shape (..., n + 1)
        Coefficients, highest power first, leading coefficient > 0.

    Returns
    -------
    numpy.ndarray of bool
    """
    c = np.asarray(c, float)
    n = c.shape[-1] - 1
    width = n // 2 + 1
    r0 = np.zeros(c.shape[:-1] + (width,))
    r1 = np.zeros_like(r0)
    r0[..., :len(range(0, n + 1, 2))] = c[..., 0::2]
    r1[..., :len(range(1, n + 1, 2))] = c[..., 1::2]
    ok = c[..., 0] > 0
    for _ in range(n):
        ok &= r1[..., 0] > 0
        with np.errstate(all="ignore"):
            factor = r0[..., :1] / r1[..., :1]
        nxt = np.zeros_like(r0)
        nxt[..., :-1] = r0[..., 1:] - factor * r1[..., 1:]
        r0, r1 = r1, np.where(ok[..., None], nxt, 1.0)
    return ok


def _pmul(a, b):
    out = np.zeros(np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
                   + (a.shape[-1] + b.shape[-1] - 1,))
    for i in range(a.shape[-1]):
        out[..., i:i + b.shape[-1]] += a[..., i:i + 1] * b
    return out


def _real_imag_in_w(p):
    """p(jw) = R(w) + j·I(w); coefficients lowest power of w first."""
    n = p.shape[-1] - 1
    low = p[..., ::-1]                                   # coefficient of s^k at index k
    k = np.arange(n + 1)
    jk = (1j) ** k
    R = low * jk.real
    I = low * jk.imag
    return R, I


def _real_positive_roots(coeffs):
    """Real roots w > 0 of polynomials (lowest power first), NaN-padded, batched."""
    c = np.asarray(coeffs, float)
    scale = np.abs(c).max(axis=-1, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    c = np.where(np.abs(c) <= 1e-12 * scale, 0.0, c / scale)
    n = c.shape[-1] - 1
    # strip the common factor w^j (w = 0 is handled by the s = 0 crossing) and the
    # vanishing leading terms, per row: shift each row so that its degree is contiguous
    nz = c != 0
    lo = np.argmax(nz, axis=-1)
    hi = n - np.argmax(nz[..., ::-1], axis=-1)
    deg = hi - lo
    D = max(int(deg.max(initial=0)), 1)
    idx = lo[..., None] + np.arange(D + 1)
    shifted = np.take_along_axis(c, np.minimum(idx, n), -1)
    shifted = np.where(np.arange(D + 1) <= deg[..., None], shifted, 0.0)
    # companion of s^(D − deg)·p(s) (p monic of degree deg): rows of lower degree get
    # D − deg extra roots at 0, dropped below by w > 0
    lead = np.take_along_axis(shifted, deg[..., None], -1)
    lead = np.where(lead != 0, lead, 1.0)
    mon = shifted / lead
    comp = np.zeros(c.shape[:-1] + (D, D))
    comp[..., np.arange(1, D), np.arange(D - 1)] = 1.0
    shift = (D - deg)[..., None]
    src = np.arange(D) - shift                               # coefficient index of p
    col = -np.take_along_axis(mon, np.clip(src, 0, D), -1)
    comp[..., :, D - 1] = np.where(src >= 0, col, 0.0)
    roots = np.linalg.eigvals(comp)
    # eigenvalues of the padded part are 0 (dropped below by w > 0 with a tolerance)
    real = np.abs(roots.imag) <= 1e-7 * (1.0 + np.abs(roots.real))
    w = np.where(real & (roots.real > 1e-9), roots.real, np.nan)
    return w


def _crossing_gains(p0, p1):
    """Every real k at which p0 + k·p1 has a root on the imaginary axis, NaN-padded."""
    with np.errstate(all="ignore"):
        k0 = -p0[..., -1] / p1[..., -1]
    R0, I0 = _real_imag_in_w(p0)
    R1, I1 = _real_imag_in_w(p1)
    f = _pmul(I0, R1) - _pmul(R0, I1)            # odd in w: f = w·g(w²)
    u = _real_positive_roots(f[..., 1::2])                    # roots u = w² > 0, (..., D)
    w = np.sqrt(u)
    s = 1j * np.nan_to_num(w)[..., None]
    powers = s ** np.arange(p0.shape[-1] - 1, -1, -1)
    v0 = (p0[..., None, :] * powers).sum(-1)
    v1 = (p1[..., None, :] * powers).sum(-1)
    with np.errstate(all="ignore"):
        kw = -(v0 / v1)
    kw = np.where(np.isfinite(w) & (np.abs(kw.imag) <= 1e-6 * (1.0 + np.abs(kw.real))),
                  kw.real, np.nan)
    k = np.concatenate([k0[..., None], kw], axis=-1)
    return np.where(np.isfinite(k) & (np.abs(k) < K_BETA_HORIZON), k, np.nan)


def damping_crossing_gains(p0, p1, zeta):
    """Every real k at which p0 + k·p1 has a root of damping ratio ``zeta``, NaN-padded.

    The root-locus generalisation of the imaginary-axis crossings: a root s = nu·e^{j·phi},
    phi = pi − arccos(zeta), nu > 0 lies on the ray of damping zeta, and p0(s) + k·p1(s) = 0
    with k real where Im(p0(s)·conj(p1(s))) = I0·R1 − R0·I1 = 0, a real polynomial in nu of
    degree < 2m (R, I: the real and imaginary parts of p(nu·e^{j·phi})); then
    k = −Re(p0(s)/p1(s)). nu is scaled by |p0(0)|^(1/m) (the geometric mean of the k = 0
    roots' moduli) to keep the companion matrix balanced.

    Parameters
    ----------
    p0, p1 : numpy.ndarray, shape (..., m + 1)
        :func:`affine_polynomials`, highest power first.
    zeta : array_like
        Damping ratio, 0 <= zeta < 1; broadcasts against the leading axes. [-]

    Returns
    -------
    k : numpy.ndarray, shape (..., D)
        The gains, unordered, NaN where none. [s]
    nu : numpy.ndarray, shape (..., D)
        |s| of the root on the ray at each gain. [rad/s]
    """
    shape = p0.shape[:-1]
    n = p0.shape[-1] - 1
    zeta = np.broadcast_to(np.asarray(zeta, float), shape)
    with np.errstate(all="ignore"):
        sigma = np.abs(p0[..., -1]) ** (1.0 / n)
    sigma = np.where(np.isfinite(sigma) & (sigma > 0), sigma, 1.0)
    power = np.arange(n + 1)
    scale = sigma[..., None] ** power
    low0, low1 = p0[..., ::-1] * scale, p1[..., ::-1] * scale
    phi = np.pi - np.arccos(np.clip(zeta, 0.0, 1.0))
    cos, sin = np.cos(power * phi[..., None]), np.sin(power * phi[..., None])
    f = _pmul(low0 * sin, low1 * cos) - _pmul(low0 * cos, low1 * sin)
    x = _real_positive_roots(f)                                   # (..., D), nu / sigma
    nu = x * sigma[..., None]
    s = np.nan_to_num(nu) * np.exp(1j * phi)[..., None]
    powers = s[..., None] ** np.arange(n, -1, -1)
    v0 = (p0[..., None, :] * powers).sum(-1)
    v1 = (p1[..., None, :] * powers).sum(-1)
    with np.errstate(all="ignore"):
        k = -(v0 / v1)
    ok = np.isfinite(nu) & np.isfinite(k) & (np.abs(k.imag) <= 1e-6 * (1.0 + np.abs(k.real)))
    ok &= np.abs(k.real) < K_BETA_HORIZON
    return np.where(ok, k.real, np.nan), np.where(ok, nu, np.nan)


def affine_polynomials(loop, k_beta_now):
    """p0, p1 with det(sI − A(k)) = p0(s) + k·p1(s), highest power first.

    Parameters
    ----------
    loop : fowt_tune.core.rosco_loop.Loop
    k_beta_now : array_like
        The k_beta ``loop.A`` was built with. [s]

    Returns
    -------
    p0, p1 : numpy.ndarray, shape (..., m + 1)
    """
    A0 = loop.with_k_beta(0.0, k_beta_now)
    A1 = A0 + loop.b_k[..., :, None] * loop.c_k
    p0 = poly_from_roots(np.linalg.eigvals(A0))
    p1 = poly_from_roots(np.linalg.eigvals(A1)) - p0
    return p0, p1


def stable_k_beta_interval(loop, k_beta_now, k_beta=None, polynomials=None):
    """The interval of k_beta keeping ROSCO's filtered loop stable, around k_beta (exact).

    Parameters
    ----------
    loop : fowt_tune.core.rosco_loop.Loop
        Built with gains k_P, k_I, k_tau_g of each point and k_beta = ``k_beta_now``.
    k_beta_now : array_like
        The k_beta ``loop`` was built with. [s]
    k_beta : array_like, optional
        The k_beta whose interval is wanted (default ``k_beta_now``). [s]
    polynomials : tuple of numpy.ndarray, optional
        :func:`affine_polynomials` of ``loop`` at ``k_beta_now``, when already computed.

    Returns
    -------
    lo, hi : numpy.ndarray
        Bounds; NaN where no k_beta is stable, ±inf where unbounded. [s]
    """
    shape = loop.A.shape[:-2]
    k_now = np.broadcast_to(np.asarray(k_beta_now, float), shape)
    k = np.broadcast_to(np.asarray(k_now if k_beta is None else k_beta, float), shape)
    p0, p1 = affine_polynomials(loop, k_now) if polynomials is None else polynomials
    breaks = np.sort(_crossing_gains(p0, p1), axis=-1)       # NaN last
    m = breaks.shape[-1]
    count = np.isfinite(breaks).sum(-1)
    span = 1.0 + np.nanmax(np.abs(np.where(np.isfinite(breaks), breaks, 0.0)), axis=-1)
    lower = np.concatenate([np.full(shape + (1,), -np.inf), breaks], -1)
    upper = np.concatenate([breaks, np.full(shape + (1,), np.inf)], -1)
    idx = np.arange(m + 1)
    upper = np.where(idx == count[..., None], np.inf, upper)
    valid = idx <= count[..., None]
    first = np.where(count > 0, breaks[..., 0], 0.0)
    last = np.take_along_axis(breaks, np.maximum(count - 1, 0)[..., None], -1)[..., 0]
    last = np.where(count > 0, last, 0.0)
    with np.errstate(invalid="ignore"):
        probe = np.where(np.isfinite(lower) & np.isfinite(upper), 0.5 * (lower + upper),
                         np.where(np.isfinite(upper), (first - span)[..., None],
                                  (last + span)[..., None]))
    probe = np.where(valid, probe, 0.0)
    poly = p0[..., None, :] + probe[..., None] * p1[..., None, :]
    ok = valid & routh_stable(poly)
    dist = np.where(ok, np.maximum(0.0, np.maximum(lower - k[..., None], k[..., None] - upper)),
                    np.inf)
    seg = np.argmin(dist, axis=-1)
    any_ok = np.isfinite(np.take_along_axis(dist, seg[..., None], -1)[..., 0])
    left, right = seg.copy(), seg.copy()
    for _ in range(m):
        step_l = (left > 0) & np.take_along_axis(ok, np.maximum(left - 1, 0)[..., None],
                                                 -1)[..., 0]
        left = np.where(step_l, left - 1, left)
        step_r = (right < m) & np.take_along_axis(ok, np.minimum(right + 1, m)[..., None],
                                                  -1)[..., 0]
        right = np.where(step_r, right + 1, right)
    lo = np.take_along_axis(lower, left[..., None], -1)[..., 0]
    hi = np.take_along_axis(upper, right[..., None], -1)[..., 0]
    return np.where(any_ok, lo, np.nan), np.where(any_ok, hi, np.nan)
