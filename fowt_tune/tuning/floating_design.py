"""Floating feedback designed for the loop it will run in (ROSCO's filters).

For given PI gains and ROSCO's other filters (:class:`~fowt_tune.core.rosco_loop.LoopSettings`)
choose ONE floating-feedback filter for the whole schedule (ROSCO has one F_FlCornerFreq and
one F_FlHighPassFreq) and, per operating point, k_beta (= −Fl_Kp) so that the platform mode of
the filtered loop (:func:`~fowt_tune.core.rosco_loop.loop_modes`) has the target damping.

Per filter and point, k_beta enters the loop as a rank-one term, A(k) = A(0) + k·b·cᵀ, so
det(sI − A(k)) = p0(s) + k·p1(s). Every k_beta at which some closed-loop root has exactly the
target damping is a real root of one polynomial
(:func:`~fowt_tune.core.rosco_stability.damping_crossing_gains`): no bracketing, no sampling.
Those inside the exact stable interval
(:func:`~fowt_tune.core.rosco_stability.stable_k_beta_interval`) are tried by increasing
|k_beta| (least pitch activity); the first whose root is the platform mode of
:func:`~fowt_tune.core.rosco_loop.loop_modes` (|zeta_plt − target| <= :data:`TOLERANCE`)
and that satisfies the optional rotor-mode floors (zeta_rot, nu_rot) is the design. Where no
crossing qualifies, the stable interval is sampled (``samples``), the admissible sample of
largest zeta_plt is refined by golden-section search on its two neighbouring intervals, and
the peak is then located exactly (:func:`_refine_peak`: bisection on the sign of
d zeta_plt/d k_beta, from the eigenvector derivative, or on the edge of the admissible set):
the best reachable value, flagged unreachable.

The filter is chosen for the worst point. Each above-rated point scores
:func:`point_scores`: 1 where the target is reached, else the ratio of the best reachable
to the asked damping, less 1 where that is below the floor (``zeta_floor``, capped at the
asked value), so a filter that keeps every point above the floor always beats one that does
not. A filter's score is its smallest point score; the chosen filter has the largest score,
then the least pitch activity (the smallest largest |k_beta|, as the crossings prefer the
smallest |k_beta| per point). Keys within :data:`SCORE_TIE` are tied, and a tie goes to the
first candidate in a fixed order (smallest corner frequency, then damping, then high-pass
corner), so round-off cannot change the choice; the k_beta of the chosen filter are then
computed (crossings and peaks, both well conditioned).

Only scores need the costly best-reachable search. A filter that reaches the target
everywhere scores 1, the most possible: if one does, only those are compared. Otherwise the
filters are scored on a coarse search (:data:`COARSE_SAMPLES` samples, no golden section),
and those within :data:`COARSE_MARGIN` of the best coarse score again in full; both by
branch and bound (:func:`_bounded_pool`), so a filter is searched only at the points needed
to rule it out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.rosco_loop import Loop, build_loop, eigensystem, loop_modes, modes_of_eigensystem
from ..core.rosco_stability import (affine_polynomials, damping_crossing_gains,
                                     stable_k_beta_interval)

#: Default grid of F_FlCornerFreq natural frequencies. [rad/s]
DEFAULT_CORNERS = tuple(np.round(np.geomspace(0.1, 2.0, 11), 4))
#: Default grid of F_FlCornerFreq damping ratios. [-]
DEFAULT_DAMPINGS = (0.5, 0.7, 1.0)
#: |zeta_plt − target| that counts as reached. [-]
TOLERANCE = 1e-5
#: A design must keep every closed-loop root at least this far left of the imaginary axis.
#: [1/s]
STABILITY_MARGIN = 1e-6
#: Filter scores (:func:`point_scores`, [-]) and smallest rotor-mode dampings [-] closer than
#: this are tied (then the fixed candidate order decides).
SCORE_TIE = 1e-6
#: Coarse scoring: k_beta samples of the best-reachable search (no golden section). [-]
COARSE_SAMPLES = 15
#: Filters whose coarse score is within this of the best coarse score are scored in full. [-]
COARSE_MARGIN = 0.05
#: Golden-section iterations of the full best-reachable search (0.618^25 ≈ 6e-6 of one
#: sample interval). [-]
GOLDEN_ITERATIONS = 25
#: Half-width of the bracket around the golden-section result in which :func:`_refine_peak`
#: locates the peak, as a fraction of one sample interval. [-]
PEAK_BRACKET = 1e-3
#: Bisection steps of :func:`_refine_peak`. [-]
PEAK_BISECTIONS = 60
#: Searches a ``shared`` dict of :func:`design_floating_feedback` keeps (the most recent). [-]
SHARED_SEARCHES = 8
#: Default floor on the coupled platform damping the search respects. [-]
ZETA_FLOOR = 0.05


@dataclass
class FloatingDesign:
    """Result of :func:`design_floating_feedback` (arrays over the operating points).

    Attributes
    ----------
    settings : LoopSettings
        The loop with the chosen floating-feedback filter.
    k_beta : numpy.ndarray
        Our convention (Fl_Kp = −k_beta). [s]
    reachable : numpy.ndarray of bool
        The target is met (within 1e-5) with a stable loop satisfying the floors.
    zeta_plt, nu_plt : numpy.ndarray
        Platform mode of the filtered loop at k_beta. [-], [rad/s]
    zeta_rot, nu_rot : numpy.ndarray
        Coupled rotor mode at k_beta (the cost in speed regulation). [-], [rad/s]
    k_beta_lo, k_beta_hi : numpy.ndarray
        Stable k_beta interval with the chosen filter. [s]
    filter_gain, filter_phase : numpy.ndarray
        |H| [-] and arg H [deg] of the floating-feedback chain (low-pass × high-pass ×
        notches) at the plant's nu_plt = sqrt(K_t/J_t).
    score : float
        The chosen filter's score (smallest :func:`point_scores`). [-]
    scores : list of dict
        Per candidate filter, in the fixed order: corner [rad/s], damping [-], high_pass
        [rad/s], n_reached (exact, from the crossings), score [-] and max_abs_k_beta [s]
        (from the full search where ``full`` is True; else from the coarse one, an upper
        bound where it stopped early; NaN where no search was needed).
    """

    settings: object
    k_beta: np.ndarray
    reachable: np.ndarray
    zeta_plt: np.ndarray
    nu_plt: np.ndarray
    zeta_rot: np.ndarray
    nu_rot: np.ndarray
    k_beta_lo: np.ndarray
    k_beta_hi: np.ndarray
    filter_gain: np.ndarray
    filter_phase: np.ndarray
    score: float
    scores: list


def point_scores(zeta, reached, asked, floor=ZETA_FLOOR):
    """The score of each point for the filter choice (module docstring).

    Parameters
    ----------
    zeta : array_like
        Best reachable coupled platform damping (NaN where no k_beta is admissible). [-]
    reached : array_like of bool
        The asked damping is reached.
    asked : array_like
        The asked (target) damping. [-]
    floor : array_like
        Floor on the damping; a point below min(floor, asked) scores its ratio less 1. [-]

    Returns
    -------
    numpy.ndarray
        1 where reached, else min(zeta/asked, 1) (less 1 below the floor); −inf where no
        k_beta is admissible. [-]
    """
    zeta, asked = np.asarray(zeta, float), np.asarray(asked, float)
    reached = np.asarray(reached, bool)
    with np.errstate(all="ignore"):
        ratio = np.where(asked > 0, np.minimum(zeta / asked, 1.0),
                         np.where(zeta >= asked, 1.0, -np.inf))
    below = zeta < np.minimum(np.asarray(floor, float), asked)
    score = np.where(below, ratio - 1.0, ratio)
    score = np.where(np.isfinite(zeta), score, -np.inf)
    return np.where(reached, 1.0, score)


def _admissible(modes, zeta_rot_min, nu_rot_min):
    # a margin: an exact crossing can put a root on the imaginary axis (a target of 0),
    # which the file's rounded gains would then fly on the wrong side
    ok = (modes.max_real < -STABILITY_MARGIN) & np.isfinite(modes.zeta_plt)
    if zeta_rot_min is not None:
        ok &= modes.zeta_rot >= zeta_rot_min
    if nu_rot_min is not None:
        ok &= modes.nu_rot >= nu_rot_min
    return ok


def _modes_at(A, b, c, k):
    """loop_modes of A + k·b·cᵀ (flat batch: A (N, m, m), b, c (N, m), k (N,) or (N, S))."""
    if k.ndim == 1:
        return loop_modes(A + k[:, None, None] * (b[:, :, None] * c[:, None, :]))
    return loop_modes(A[:, None] + k[..., None, None] * (b[:, None, :, None] * c[:, None, None, :]))


def _crossing_design(A, b, c, k_cand, target, floors, tol=TOLERANCE, polish=4):
    """The admissible crossing of smallest |k_beta| whose platform mode has the target.

    ``k_cand`` (N, D) holds every real k_beta at which some closed-loop root has damping
    ``target`` (:func:`~fowt_tune.core.rosco_stability.damping_crossing_gains`); they are
    tried by increasing |k_beta| and accepted where :func:`loop_modes` names that root the
    platform mode (|zeta_plt − target| <= ``tol`` after at most ``polish`` secant steps on
    round-off) and the loop is admissible.

    Returns k (N,), NaN where none is accepted, and the (rows, LoopModes) pieces of the
    accepted rows at that k (what :func:`loop_modes` gives there, already computed).
    """
    order = np.argsort(np.where(np.isfinite(k_cand), np.abs(k_cand), np.inf), axis=-1)
    k_cand = np.take_along_axis(k_cand, order, -1)
    k_out = np.full(A.shape[0], np.nan)
    pieces = []
    for j in range(k_cand.shape[-1]):
        todo = np.flatnonzero(np.isnan(k_out) & np.isfinite(k_cand[:, j]))
        if todo.size == 0:
            continue
        k = k_cand[todo, j]
        Ab, bb, cb, tb = A[todo], b[todo], c[todo], target[todo]
        m = _modes_at(Ab, bb, cb, k)
        err = m.zeta_plt - tb
        ok = _admissible(m, *floors) & (np.abs(err) <= tol)
        # round-off only (the root is exact in theory): a few secant steps where close
        near = np.flatnonzero(_admissible(m, *floors) & (np.abs(err) > tol)
                              & (np.abs(err) < 1e-3))
        kn, en = k[near], err[near]
        polish_now = polish if near.size else 0
        for _ in range(polish_now):
            h = 1e-7 * (1.0 + np.abs(kn))
            d = (_modes_at(Ab[near], bb[near], cb[near], kn + h).zeta_plt - tb[near] - en) / h
            with np.errstate(all="ignore"):
                kn = kn + np.nan_to_num(np.where(d != 0, -en / d, 0.0))
            mn = _modes_at(Ab[near], bb[near], cb[near], kn)
            en = mn.zeta_plt - tb[near]
            if np.all(np.abs(en) <= tol):
                break
        plain = ok.copy()
        if polish_now:
            k[near] = kn
            ok[near] = _admissible(mn, *floors) & (np.abs(en) <= tol)
            plain[near] = False
            pieces.append((todo[near][ok[near]], mn.rows(ok[near])))
        pieces.append((todo[plain], m.rows(plain)))
        k_out[todo[ok]] = k[ok]
    return k_out, pieces


def _search_interval(lo, hi):
    """The k_beta range searched for the best reachable damping: the stable interval, with
    a finite stand-in (±200 s, 400 s wide) for an unbounded side. [s]"""
    lo_c = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - 200.0, -200.0))
    hi_c = np.where(np.isfinite(hi), hi, lo_c + 400.0)
    return lo_c, hi_c


def _slope(A, b, c, k, floors):
    """zeta_plt, d zeta_plt/d k and admissibility of A + k·b·cᵀ (flat batch).

    With W = V⁻¹ the eigenvector derivative of the platform eigenvalue λ is
    dλ/dk = (W·b)_i·(cᵀ·V)_i, and zeta = −Re λ/|λ| gives
    d zeta/dk = −(Re λ'·|λ|² − Re λ·Re(conj λ·λ'))/|λ|³.
    """
    lam, V, W = eigensystem(A + k[:, None, None] * (b[:, :, None] * c[:, None, :]))
    modes = modes_of_eigensystem(lam, V, W)
    i = modes.index[:, 0]
    rows = np.arange(len(k))
    li = lam[rows, i]
    d_lam = (W @ b[:, :, None])[rows, i, 0] * (c[:, None, :] @ V)[rows, 0, i]
    r = np.abs(li)
    with np.errstate(all="ignore"):
        dz = -(d_lam.real * r * r - li.real * (np.conj(li) * d_lam).real) / r**3
    return modes.zeta_plt, dz, _admissible(modes, *floors)


def _refine_peak(A, b, c, k, width, floors):
    """The best-reachable k_beta located exactly near a golden-section result ``k``.

    In [k − width, k + width]: where zeta_plt rises at the left end and falls at the right
    (both admissible), bisection on the sign of d zeta_plt/d k (:func:`_slope`) finds the
    stationary point; where the damping rises into the edge of the admissible set (a floor,
    the stability margin), bisection on admissibility finds the edge (its admissible side).
    Both are well conditioned, unlike the argmax of sampled values; elsewhere ``k`` is kept.
    Flat batch; returns k (N,). [s]
    """
    lo, hi = k - width, k + width
    _, g_l, a_l = _slope(A, b, c, lo, floors)
    _, g_r, a_r = _slope(A, b, c, hi, floors)
    interior = a_l & a_r & (g_l > 0) & (g_r < 0)
    right_edge = a_l & ~a_r & (g_l > 0)
    left_edge = a_r & ~a_l & (g_r < 0)
    todo = np.flatnonzero(interior | right_edge | left_edge)
    out = k.copy()
    if todo.size == 0:
        return out
    A, b, c = A[todo], b[todo], c[todo]
    x_lo, x_hi = lo[todo], hi[todo]
    inner, right = interior[todo], right_edge[todo]
    for _ in range(PEAK_BISECTIONS):
        mid = 0.5 * (x_lo + x_hi)
        _, g, a = _slope(A, b, c, mid, floors)
        low_side = np.where(inner, a & (g > 0), np.where(right, a, ~a))
        x_lo, x_hi = np.where(low_side, mid, x_lo), np.where(low_side, x_hi, mid)
        if np.all(x_hi - x_lo <= 4.0 * np.finfo(float).eps * (1.0 + np.abs(mid))):
            break
    out[todo] = np.where(inner, 0.5 * (x_lo + x_hi), np.where(right, x_lo, x_hi))
    return out


def _best_reachable(A, b, c, lo_c, hi_c, samples, floors, golden_iterations, refine=False):
    """Largest admissible zeta_plt: ``samples`` across [lo_c, hi_c], then golden-section
    search on the best sample's two neighbouring intervals, then (``refine``) the peak
    located exactly by :func:`_refine_peak`. Returns k (N,), NaN where no sample is
    admissible."""
    t = np.linspace(0.0, 1.0, samples)[1:-1]
    ks = lo_c[:, None] + (hi_c - lo_c)[:, None] * t                     # (N, S)
    m = _modes_at(A, b, c, ks)
    score = np.where(_admissible(m, *floors), m.zeta_plt, -np.inf)
    i = np.argmax(score, axis=-1)
    S = ks.shape[-1]
    best = np.take_along_axis(score, i[:, None], -1)[:, 0]
    k_sample = np.take_along_axis(ks, i[:, None], -1)[:, 0]
    if golden_iterations:
        left = np.take_along_axis(ks, np.maximum(i - 1, 0)[:, None], -1)[:, 0]
        right = np.take_along_axis(ks, np.minimum(i + 1, S - 1)[:, None], -1)[:, 0]

        def f(k):
            mm = _modes_at(A, b, c, k)
            return np.where(_admissible(mm, *floors), mm.zeta_plt, -np.inf)

        g = (np.sqrt(5.0) - 1.0) / 2.0
        x1, x2 = right - g * (right - left), left + g * (right - left)
        f1, f2 = f(x1), f(x2)
        for _ in range(golden_iterations):
            up = f1 < f2                        # maximum in [x1, right]
            left = np.where(up, x1, left)
            right = np.where(up, right, x2)
            x_new = np.where(up, left + g * (right - left), right - g * (right - left))
            f_new = f(x_new)
            x1, x2 = np.where(up, x2, x_new), np.where(up, x_new, x1)
            f1, f2 = np.where(up, f2, f_new), np.where(up, f_new, f1)
        k_gold = np.where(f1 >= f2, x1, x2)
        k_sample = np.where(np.maximum(f1, f2) >= best, k_gold, k_sample)
    ok = np.isfinite(best)
    if refine and ok.any():
        rows = np.flatnonzero(ok)
        width = PEAK_BRACKET * (hi_c[rows] - lo_c[rows]) / (samples - 1)
        k_sample[rows] = _refine_peak(A[rows], b[rows], c[rows], k_sample[rows], width, floors)
    return np.where(ok, k_sample, np.nan)


def candidate_filters(settings, corners=None, dampings=None, high_pass=None):
    """The candidate floating-feedback filters, in the fixed order that breaks ties.

    Parameters
    ----------
    settings : LoopSettings
        ROSCO's other filters.
    corners, dampings, high_pass : sequence of float, optional
        As :func:`design_floating_feedback`.

    Returns
    -------
    list of LoopSettings
        Ordered by corner frequency, then damping, then high-pass corner (ascending, no
        high-pass first); a loop without a floating-feedback low-pass (the paper's) and no
        grid given is its own one candidate.
    """
    if settings.F_FlCornerFreq is None and corners is None and dampings is None:
        return [settings]                   # no floating-feedback low-pass (the paper's loop)
    corners = DEFAULT_CORNERS if corners is None else corners
    dampings = DEFAULT_DAMPINGS if dampings is None else dampings
    high_pass = (settings.F_FlHighPassFreq,) if high_pass is None else high_pass
    hp = sorted(set(high_pass), key=lambda h: (h is not None and h != 0, h or 0.0))
    return [settings.replace(F_FlCornerFreq=(float(w), float(z)), F_FlHighPassFreq=h)
            for w in sorted(set(float(w) for w in corners))
            for z in sorted(set(float(z) for z in dampings)) for h in hp]


def _stacked(plant, k_P, k_I, candidates, gen_speed):
    """The k_beta = 0 loops of several filter settings stacked on a leading axis (one Loop)."""
    loops = [build_loop(plant, k_P, k_I, 0.0, settings=s, gen_speed=gen_speed)
             for s in candidates]
    A = np.stack([lp.A for lp in loops])
    b = np.stack([lp.b_k for lp in loops])
    c = np.stack([np.broadcast_to(lp.c_k, lp.b_k.shape) for lp in loops])[..., None, :]
    return Loop(A=A, B=np.stack([lp.B for lp in loops]), C=loops[0].C, states=loops[0].states,
                b_k=b, c_k=c)


#: The per-(candidate, point) results a :class:`_Search` keeps.
_FIELDS = ("k", "zeta_plt", "nu_plt", "zeta_rot", "nu_rot")


class _SearchLoops:
    """What a filter search needs that does not depend on the target damping: per group of
    candidates of one state size, the k_beta = 0 loops (flat: A (N, m, m), b, c (N, m)), their
    affine polynomials, stable intervals and search intervals, and the best-reachable k_beta
    found so far per (group, flat row, samples, golden iterations).

    Variants of a study with the same plant, PI gains, candidate filters and rotor floors
    (e.g. a sweep of the target damping) share one (:func:`design_floating_feedback`'s
    ``shared``): their searches cost one build of the loops, and the best-reachable searches
    of the pairs they have in common are done once. Each row's search is independent of the
    others in its batch (fixed iterations, one eigen-solve per matrix), so a shared result is
    the same double as a fresh one.
    """

    def __init__(self, plant, k_P, k_I, candidates, gen_speed):
        self.groups = []            # (candidate indices, A, b, c, lo, hi, lo_c, hi_c, polys)
        self.best = {}              # (group, flat, samples, golden iterations) -> k [s]
        sizes = {}
        for i, s in enumerate(candidates):
            sizes.setdefault((s.floating_chain().n, s.speed_chain().n, s.actuator_chain().n),
                             []).append(i)
        for idx in sizes.values():
            base = _stacked(plant, k_P, k_I, [candidates[i] for i in idx], gen_speed)
            m = base.A.shape[-1]
            shape = base.A.shape[:-2]
            polynomials = affine_polynomials(base, 0.0)
            lo, hi = stable_k_beta_interval(base, 0.0, 0.0, polynomials=polynomials)
            lo_c, hi_c = _search_interval(lo, hi)
            A = base.A.reshape((-1, m, m))
            b = np.broadcast_to(base.b_k, shape + (m,)).reshape((-1, m))
            c = np.broadcast_to(base.c_k.reshape(base.c_k.shape[:-2] + (m,)),
                                shape + (m,)).reshape((-1, m))
            self.groups.append((np.asarray(idx), A, b, c, lo, hi, lo_c, hi_c, polynomials))

    @staticmethod
    def key(plant, k_P, k_I, candidates, floors, gen_speed):
        """The inputs that decide a :class:`_SearchLoops` and its best-reachable searches
        (bytes of the arrays: equal inputs, equal key)."""
        from dataclasses import fields

        def raw(x):
            x = np.asarray(x, float)
            return x.shape, x.tobytes()

        return (tuple(raw(getattr(plant, f.name)) for f in fields(plant)), raw(k_P), raw(k_I),
                tuple(candidates), tuple(floors),
                None if gen_speed is None else raw(gen_speed))

    def best_reachable(self, g, flat, samples, floors, golden_iterations):
        """:func:`_best_reachable` (no refinement) of rows ``flat`` of group ``g``, each row
        searched once. [s]"""
        _, A, b, c, _, _, lo_c, hi_c, _ = self.groups[g]
        keys = [(g, f, samples, golden_iterations) for f in flat.tolist()]
        todo = np.asarray([i for i, key in enumerate(keys) if key not in self.best], int)
        if todo.size:
            rows = flat[todo]
            found = _best_reachable(A[rows], b[rows], c[rows], lo_c.ravel()[rows],
                                    hi_c.ravel()[rows], samples, floors, golden_iterations)
            self.best.update(zip([keys[i] for i in todo.tolist()], found.tolist()))
        return np.array([self.best[key] for key in keys], float)


class _Search:
    """Every (candidate filter, operating point) loop of a filter search.

    On construction, exact for every pair: the stable interval, the crossings of the target
    damping and the accepted one (:func:`_crossing_design`), the modes there. :meth:`search`
    adds the best-reachable search of chosen pairs. Arrays of shape (candidates, points):
    ``k`` [s], ``zeta_plt``, ``nu_plt``, ``zeta_rot``, ``nu_rot``, ``admissible``,
    ``reached``, ``known`` (reached or searched), ``lo``, ``hi`` [s]. The candidates of one
    state size are one batch; the loops come from ``loops`` (a :class:`_SearchLoops` of the
    same plant, gains, candidates and floors, possibly shared with other searches).
    """

    def __init__(self, loops, n, target, floors):
        C = sum(len(group[0]) for group in loops.groups)
        self.loops = loops
        self.target, self.floors = target, floors
        for name in _FIELDS:
            setattr(self, name, np.full((C, n), np.nan))
        self.lo, self.hi = np.full((C, n), np.nan), np.full((C, n), np.nan)
        self.admissible = np.zeros((C, n), bool)
        self.reached = np.zeros((C, n), bool)
        self._groups = []           # (candidate indices, A, b, c, lo_c, hi_c) per state size
        self._where = {}            # candidate -> (group, position)
        for rows, A, b, c, lo, hi, lo_c, hi_c, polynomials in loops.groups:
            tg = np.broadcast_to(target, lo.shape)
            k_cand, _ = damping_crossing_gains(*polynomials, tg)
            k_cand = np.where((k_cand > lo_c[..., None]) & (k_cand < hi_c[..., None]), k_cand,
                              np.nan)
            k_cross, pieces = _crossing_design(A, b, c, k_cand.reshape((A.shape[0], -1)),
                                               tg.ravel(), floors)
            stable_any = ~np.isnan(lo).ravel()
            self.lo[rows], self.hi[rows] = lo, hi
            g = len(self._groups)
            self._groups.append((rows, A, b, c, lo_c.ravel(), hi_c.ravel()))
            for j, i in enumerate(rows.tolist()):
                self._where[i] = (g, j)
            for flat, modes in pieces:
                keep = stable_any[flat]
                self._store(g, flat[keep], k_cross[flat[keep]], modes.rows(keep))
        self.known = self.reached.copy()

    def _store(self, g, flat, k, modes):
        rows, *_ = self._groups[g]
        n = self.k.shape[1]
        ci, pi = rows[flat // n], flat % n
        self.k[ci, pi] = k
        for name in _FIELDS[1:]:
            getattr(self, name)[ci, pi] = getattr(modes, name)
        adm = _admissible(modes, *self.floors) & np.isfinite(k)
        self.admissible[ci, pi] = adm
        self.reached[ci, pi] = adm & (np.abs(modes.zeta_plt - self.target[pi]) <= TOLERANCE)
        if hasattr(self, "known"):
            self.known[ci, pi] = True

    def search(self, pairs, samples, golden_iterations=GOLDEN_ITERATIONS, refine=False):
        """The best reachable damping at (candidate, point) pairs not reached.

        Parameters
        ----------
        pairs : iterable of (int, int)
            Candidate and point indices.
        samples, golden_iterations : int
            Of :func:`_best_reachable`.
        refine : bool
            Locate the peaks exactly (:func:`_refine_peak`).
        """
        n = self.k.shape[1]
        by_group = {}
        for ci, pi in pairs:
            if not self.reached[ci, pi] and np.isfinite(self.lo[ci, pi]):
                g, j = self._where[ci]
                by_group.setdefault(g, []).append(j * n + pi)
            else:
                self.known[ci, pi] = True
        for g, flat in by_group.items():
            _, A, b, c, lo_c, hi_c = self._groups[g]
            flat = np.asarray(flat)
            k = self.loops.best_reachable(g, flat, samples, self.floors, golden_iterations)
            if refine and np.isfinite(k).any():     # as _best_reachable(..., refine=True)
                rows = flat[np.isfinite(k)]
                width = PEAK_BRACKET * (hi_c[rows] - lo_c[rows]) / (samples - 1)
                k[np.isfinite(k)] = _refine_peak(A[rows], b[rows], c[rows], k[np.isfinite(k)],
                                                 width, self.floors)
            has = np.isfinite(k)
            sel = flat[has]
            self._store(g, sel, k[has], loop_modes(
                A[sel] + k[has][:, None, None] * (b[sel][:, :, None] * c[sel][:, None, :])))
            none = flat[~has]
            rows, *_ = self._groups[g]
            ci, pi = rows[none // n], none % n
            self.known[ci, pi] = True
            self.k[ci, pi] = np.nan
            self.admissible[ci, pi] = False

    def forget(self, candidates):
        """Mark the searched points of ``candidates`` unknown again (for a finer search)."""
        rows = list(candidates)
        self.known[rows] = self.reached[rows]

    def keys(self, floor):
        """Per candidate, (score, −largest |k_beta|) over its known points (an upper bound
        of the score while points are unknown): :func:`point_scores`. [-], [s]"""
        zeta = np.where(self.admissible, self.zeta_plt, np.nan)
        score = np.where(self.known, point_scores(zeta, self.reached, self.target, floor),
                         np.inf)
        score = np.minimum(score.min(axis=1), 1.0)
        activity = np.where(self.known & self.admissible, np.abs(self.k), 0.0).max(axis=1)
        return [(float(a), -float(b)) for a, b in zip(score, activity)]


def _choose(keys, pool):
    """The best of ``pool`` by lexicographic keys (larger is better). Keys within
    :data:`SCORE_TIE` of the best are tied, part by part, and the first tied index of the
    pool wins (the candidates are in the fixed order)."""
    pool = list(pool)
    for part in range(len(keys[pool[0]])):
        best = max(keys[i][part] for i in pool)
        pool = [i for i in pool if keys[i][part] >= best - SCORE_TIE or keys[i][part] == best]
    return pool[0]


def _hardness_order(reached):
    """Points by decreasing number of candidates that miss the target there (then by index):
    where a filter's worst point most likely is."""
    misses = (~reached).sum(axis=0)
    return np.lexsort((np.arange(reached.shape[1]), -misses))


def _bounded_pool(search, floor, among, samples, golden_iterations, margin):
    """The candidates of ``among`` whose score is within ``margin`` of the best one.

    Branch and bound, exact for that question: a candidate's score is the smallest of its
    point scores, so its known points bound it from above. The open candidate of best bound
    is searched at all its points (a lower bound of the best), then every other open one at
    its hardest unknown point (:func:`_hardness_order`), and candidates whose bound falls
    more than ``margin`` below the best are dropped. The survivors are searched at every
    point.
    """
    C, n = search.k.shape
    order = _hardness_order(search.reached)
    alive = np.zeros(C, bool)
    alive[list(among)] = True
    best = -np.inf
    while True:
        keys = search.keys(floor)
        bound = np.array([key[0] for key in keys])
        complete = search.known.all(axis=1)
        if (alive & complete).any():
            best = max(best, bound[alive & complete].max())
        alive &= bound >= best - margin
        open_ = alive & ~complete
        if not open_.any():
            return [int(i) for i in np.flatnonzero(alive)]
        lead = int(np.flatnonzero(open_ & (bound == bound[open_].max()))[0])
        pairs = [(lead, p) for p in range(n) if not search.known[lead, p]]
        for i in np.flatnonzero(open_):
            unknown = [p for p in order if not search.known[i, p]]
            if unknown and i != lead:
                pairs.append((int(i), int(unknown[0])))
        search.search(pairs, samples, golden_iterations)


def design_floating_feedback(plant, k_P, k_I, settings, zeta_target, *, corners=None,
                             dampings=None, high_pass=None, samples=61, zeta_rot_min=None,
                             nu_rot_min=None, zeta_floor=ZETA_FLOOR,
                             gen_speed=None, shared=None) -> FloatingDesign:
    """Choose the floating-feedback filter (one) and k_beta per point for a target zeta_plt.

    Parameters
    ----------
    plant : fowt_tune.plant.Plant
        Shape (n,): the above-rated operating points.
    k_P, k_I : array_like
        PI gains in our convention (e.g. ROSCO's default: nu_rot 0.2 rad/s, zeta_rot 1).
        [s], [-]
    settings : LoopSettings
        ROSCO's other filters (speed low-pass, notches, actuator, torque law).
    zeta_target : array_like
        Target platform damping ratio of the filtered loop. [-]
    corners : sequence of float, optional
        Candidate F_FlCornerFreq frequencies (default 0.1–2 rad/s, 11 values);
        ``[settings.F_FlCornerFreq[0]]`` keeps the file's. [rad/s]
    dampings : sequence of float, optional
        Candidate F_FlCornerFreq damping ratios (default 0.5, 0.7, 1). [-]
    high_pass : sequence of float, optional
        Candidate F_FlHighPassFreq (default the settings' value). [rad/s]
    samples : int
        k_beta samples across each stable interval.
    zeta_rot_min, nu_rot_min : float, optional
        Floors on the coupled rotor mode's damping [-] and frequency [rad/s].
    zeta_floor : array_like
        Floor on the coupled platform damping that the filter choice respects
        (:func:`point_scores`). [-]
    gen_speed : array_like, optional
        Operating generator speed (VS_ConstPower = 1). [rad/s]
    shared : dict, optional
        Searches of other designs (e.g. the variants of a batch), kept in this dict: a
        design with the same plant, gains, candidate filters and rotor floors reuses their
        loops and best-reachable searches (the same numbers as searching afresh).

    Returns
    -------
    FloatingDesign
    """
    shape = plant.shape
    target = np.broadcast_to(np.asarray(zeta_target, float), shape)
    floor = np.broadcast_to(np.asarray(zeta_floor, float), shape)
    candidates = candidate_filters(settings, corners, dampings, high_pass)
    floors = (zeta_rot_min, nu_rot_min)
    shared = {} if shared is None else shared
    key = _SearchLoops.key(plant, k_P, k_I, candidates, floors, gen_speed)
    loops = shared.pop(key, None)
    if loops is None:
        loops = _SearchLoops(plant, k_P, k_I, candidates, gen_speed)
        while len(shared) >= SHARED_SEARCHES:      # bounded memory: the oldest goes
            shared.pop(next(iter(shared)))
    shared[key] = loops                             # the newest last
    search = _Search(loops, shape[-1], target, floors)
    n_reached = search.reached.sum(axis=1)
    everywhere = np.flatnonzero(n_reached == target.size)
    coarse_keys = {}
    if everywhere.size:         # score 1, the most possible: nothing to search
        pool = [int(i) for i in everywhere]
    else:
        pool = _bounded_pool(search, floor, range(len(candidates)),
                             min(samples, COARSE_SAMPLES), 0, COARSE_MARGIN)
        coarse_keys = dict(enumerate(search.keys(floor)))
        search.forget(pool)
        pool = _bounded_pool(search, floor, pool, samples, GOLDEN_ITERATIONS, SCORE_TIE)
    keys = search.keys(floor)
    chosen = _choose(keys, pool)
    if not search.reached[chosen].all():        # the peaks located exactly
        search.search([(chosen, p) for p in range(target.size)], samples, refine=True)
    scores = []
    for i, cand in enumerate(candidates):
        key = keys[i] if i in pool else coarse_keys.get(i, (np.nan, np.nan))
        corner, damping = cand.F_FlCornerFreq or (np.nan, np.nan)
        scores.append({"corner": corner, "damping": damping,
                       "high_pass": cand.F_FlHighPassFreq, "n_reached": int(n_reached[i]),
                       "score": key[0], "max_abs_k_beta": -key[1], "full": i in pool})
    s = candidates[chosen]
    h = s.floating_chain().response(np.ravel(plant.nu_plt)).reshape(np.shape(plant.nu_plt))
    h = np.broadcast_to(h, shape)
    nan = np.where(search.admissible[chosen], 1.0, np.nan)
    return FloatingDesign(settings=s, k_beta=search.k[chosen], reachable=search.reached[chosen],
                          zeta_plt=search.zeta_plt[chosen] * nan,
                          nu_plt=search.nu_plt[chosen] * nan,
                          zeta_rot=search.zeta_rot[chosen] * nan,
                          nu_rot=search.nu_rot[chosen] * nan, k_beta_lo=search.lo[chosen],
                          k_beta_hi=search.hi[chosen], filter_gain=np.abs(h),
                          filter_phase=np.degrees(np.angle(h)),
                          score=search.keys(floor)[chosen][0], scores=scores)
