"""Floating feedback designed for the loop it will run in (ROSCO's filters, issue 11 item 3).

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
crossing qualifies, the stable interval is sampled (``samples``) and the admissible sample
of largest zeta_plt is refined by golden-section search on its two neighbouring intervals
(the best reachable value, flagged unreachable).

The filter is chosen to reach the target at the most points, then to maximise the smallest
achieved damping, then the smallest rotor damping. The number of points reached is exact
from the crossings of every candidate; only candidates tied on it are scored on the
best-reachable search, first coarsely (:data:`COARSE_SAMPLES` samples), then the best
:data:`COARSE_KEEP` in full. The candidates are scored in :data:`SCORE_CHUNKS` fixed chunks
and the best :data:`COARSE_KEEP` evaluated one each, in forked processes where ``jobs``
allows (:func:`fowt_tune.parallel.run_forked`): the same batches either way, so the design
does not depend on ``jobs``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..core.rosco_loop import Loop, LoopModes, build_loop, loop_modes
from ..core.rosco_stability import (affine_polynomials, damping_crossing_gains,
                                     stable_k_beta_interval)
from ..parallel import run_chunked, run_forked

#: Default grid of F_FlCornerFreq natural frequencies. [rad/s]
DEFAULT_CORNERS = tuple(np.round(np.geomspace(0.1, 2.0, 11), 4))
#: Default grid of F_FlCornerFreq damping ratios. [-]
DEFAULT_DAMPINGS = (0.5, 0.7, 1.0)
#: |zeta_plt − target| that counts as reached. [-]
TOLERANCE = 1e-5
#: A design must keep every closed-loop root at least this far left of the imaginary axis.
#: [1/s]
STABILITY_MARGIN = 1e-6
#: Coarse pass: k_beta samples and golden-section iterations of the best-reachable search
#: (where the target is not reached); the best COARSE_KEEP filters are then refined in full.
COARSE_SAMPLES, COARSE_ITERATIONS, COARSE_KEEP = 15, 0, 2
#: Golden-section iterations of the full best-reachable search (0.618^25 ≈ 6e-6 of one
#: sample interval). [-]
GOLDEN_ITERATIONS = 25
#: Candidate filters are scored in this many fixed chunks (one process each where ``jobs``
#: allows); fixed, so that the batches, and with them the round-off, do not depend on jobs.
SCORE_CHUNKS = 2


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
    scores : list of dict
        Per candidate filter: corner, damping, high_pass, n_reached, min_zeta.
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
    scores: list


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
            pieces.append((todo[near][ok[near]], _rows(mn, ok[near])))
        pieces.append((todo[plain], _rows(m, plain)))
        k_out[todo[ok]] = k[ok]
    return k_out, pieces


def _rows(modes, select):
    """The rows ``select`` (mask or indices) of a flat-batch LoopModes."""
    return LoopModes(**{f: getattr(modes, f)[select] for f in LoopModes.__dataclass_fields__})


def _nan_modes(n, m):
    """A flat-batch LoopModes of ``n`` rows of NaN (``m`` eigenvalues each)."""
    fields = {f: np.full(n, np.nan) for f in LoopModes.__dataclass_fields__}
    fields.update(eigenvalues=np.full((n, m), complex(np.nan, np.nan)),
                  platform_eigenvalue=np.full(n, complex(np.nan, np.nan)),
                  rotor_eigenvalue=np.full(n, complex(np.nan, np.nan)))
    return LoopModes(**fields)


def _gather(n, pieces):
    """One flat-batch LoopModes of ``n`` rows from (rows, LoopModes) pieces covering each
    row once."""
    out = {}
    for f in LoopModes.__dataclass_fields__:
        parts = [getattr(modes, f) for _, modes in pieces]
        out[f] = np.empty((n,) + parts[0].shape[1:], np.result_type(*parts))
        for (rows, _), part in zip(pieces, parts):
            out[f][rows] = part
    return LoopModes(**out)


def _best_reachable(A, b, c, lo_c, hi_c, samples, floors, golden_iterations):
    """Largest admissible zeta_plt: ``samples`` across [lo_c, hi_c], then golden-section
    search on the best sample's two neighbouring intervals. Returns k (N,), NaN where no
    sample is admissible."""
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
    return np.where(np.isfinite(best), k_sample, np.nan)


def _per_point(plant, k_P, k_I, settings, zeta_target, samples, zeta_rot_min, nu_rot_min,
               gen_speed, golden_iterations=40):
    """Best k_beta per point for one filter (vectorised over the leading axes).

    Exact crossings first (:func:`_crossing_design`), the best reachable damping
    (:func:`_best_reachable`, ``samples`` k_beta samples) only where the target is not met;
    ``samples=None`` skips that search (k_beta NaN there). Returns k_beta, reached,
    the modes at k_beta (NaN where k_beta is NaN), admissible, and the stable interval.
    """
    base = settings if isinstance(settings, Loop) else build_loop(
        plant, k_P, k_I, 0.0, settings=settings, gen_speed=gen_speed)
    shape = base.A.shape[:-2]
    m_size = base.A.shape[-1]
    target = np.broadcast_to(np.asarray(zeta_target, float), shape)
    bk = np.broadcast_to(base.b_k, shape + (m_size,))
    ck = np.broadcast_to(np.reshape(base.c_k, base.c_k.shape[:-2] + (m_size,))
                         if base.c_k.ndim > 1 else base.c_k, shape + (m_size,))
    polynomials = affine_polynomials(base, 0.0)
    lo, hi = stable_k_beta_interval(base, 0.0, 0.0, polynomials=polynomials)
    lo_c = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - 200.0, -200.0))
    hi_c = np.where(np.isfinite(hi), hi, lo_c + 400.0)
    k_cand, _ = damping_crossing_gains(*polynomials, target)
    k_cand = np.where((k_cand > lo_c[..., None]) & (k_cand < hi_c[..., None]), k_cand, np.nan)
    floors = (zeta_rot_min, nu_rot_min)
    A = base.A.reshape((-1, m_size, m_size))
    b, c = bk.reshape((-1, m_size)), ck.reshape((-1, m_size))
    stable_any = ~np.isnan(lo).ravel()
    k_cross, pieces = _crossing_design(A, b, c, k_cand.reshape((A.shape[0], -1)),
                                       target.ravel(), floors)
    k_out = np.where(stable_any, k_cross, np.nan)
    rest = np.flatnonzero(stable_any & np.isnan(k_cross))
    if rest.size and samples:
        k_out[rest] = _best_reachable(A[rest], b[rest], c[rest], lo_c.ravel()[rest],
                                      hi_c.ravel()[rest], samples, floors, golden_iterations)
    # the modes at an accepted crossing are known already; the other rows with a k_beta are
    # solved, and those without one (not admissible, so never read) are NaN
    pieces = [(rows[stable_any[rows]], _rows(modes, stable_any[rows]))
              for rows, modes in pieces]
    other = np.ones(A.shape[0], bool)
    for rows, _ in pieces:
        other[rows] = False
    solve = other & np.isfinite(k_out)
    if solve.any():
        k_solve = k_out[solve]
        pieces.append((np.flatnonzero(solve), loop_modes(
            A[solve] + k_solve[:, None, None] * (b[solve][:, :, None] * c[solve][:, None, :]))))
    pieces.append((np.flatnonzero(other & ~solve), _nan_modes(int((other & ~solve).sum()),
                                                               m_size)))
    final = _gather(A.shape[0], pieces)
    final = LoopModes(**{f: np.reshape(getattr(final, f), shape + np.shape(getattr(final, f))[1:])
                         for f in LoopModes.__dataclass_fields__})
    k_out = k_out.reshape(shape)
    adm = _admissible(final, *floors) & np.isfinite(k_out)
    reach = np.isfinite(k_cross.reshape(shape)) & adm & (np.abs(final.zeta_plt - target)
                                                          <= TOLERANCE)
    return k_out, reach, final, adm, lo, hi


def _stacked(plant, k_P, k_I, candidates, gen_speed):
    """The k_beta = 0 loops of several filter settings stacked on a leading axis (one Loop)."""
    loops = [build_loop(plant, k_P, k_I, 0.0, settings=s, gen_speed=gen_speed)
             for s in candidates]
    A = np.stack([lp.A for lp in loops])
    b = np.stack([lp.b_k for lp in loops])
    c = np.stack([np.broadcast_to(lp.c_k, lp.b_k.shape) for lp in loops])[..., None, :]
    return Loop(A=A, B=np.stack([lp.B for lp in loops]), C=loops[0].C, states=loops[0].states,
                b_k=b, c_k=c)


def _keys(plant, k_P, k_I, candidates, zeta_target, samples, zeta_rot_min, nu_rot_min,
          gen_speed):
    """Scores (n_reached, smallest zeta_plt capped at the target, smallest zeta_rot) of
    candidate filters, the candidates of one state size in one batch. ``samples=None``
    scores the exact crossings only: n_reached is then final, the rest only where every
    point is reached (else −inf)."""
    sizes = {}
    for i, s in enumerate(candidates):
        n = (s.floating_chain().n, s.speed_chain().n, s.actuator_chain().n)
        sizes.setdefault(n, []).append(i)
    keys = [None] * len(candidates)
    for idx in sizes.values():
        base = _stacked(plant, k_P, k_I, [candidates[i] for i in idx], gen_speed)
        _, reach, final, adm, _, _ = _per_point(plant, k_P, k_I, base, zeta_target, samples,
                                                zeta_rot_min, nu_rot_min, gen_speed,
                                                COARSE_ITERATIONS)
        zeta = np.where(adm, final.zeta_plt, -np.inf)
        n_reached = reach.sum(axis=-1)
        min_zeta = np.min(np.minimum(zeta, zeta_target), axis=-1)
        min_rot = np.min(np.where(adm, final.zeta_rot, -np.inf), axis=-1)
        for j, i in enumerate(idx):
            keys[i] = (int(n_reached[j]), float(min_zeta[j]), float(min_rot[j]))
    return keys


def _chunked_keys(plant, k_P, k_I, candidates, zeta_target, samples, zeta_rot_min,
                  nu_rot_min, gen_speed, jobs):
    """:func:`_keys` of the candidates in :data:`SCORE_CHUNKS` fixed chunks, run at once in
    forked processes where ``jobs`` allows."""

    def keys(chunk):
        return _keys(plant, k_P, k_I, chunk, zeta_target, samples, zeta_rot_min, nu_rot_min,
                     gen_speed)

    return run_chunked(keys, candidates, SCORE_CHUNKS, jobs=jobs)


def design_floating_feedback(plant, k_P, k_I, settings, zeta_target, *, corners=None,
                             dampings=None, high_pass=None, samples=61, zeta_rot_min=None,
                             nu_rot_min=None, gen_speed=None, jobs=1) -> FloatingDesign:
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
    gen_speed : array_like, optional
        Operating generator speed (VS_ConstPower = 1). [rad/s]
    jobs : int, optional
        Processes the search may use (forked, Linux; None: one per core). The design is the
        same for every value.

    Returns
    -------
    FloatingDesign
    """
    shape = plant.shape
    zeta_target = np.broadcast_to(np.asarray(zeta_target, float), shape)
    corners = DEFAULT_CORNERS if corners is None else corners
    dampings = DEFAULT_DAMPINGS if dampings is None else dampings
    high_pass = (settings.F_FlHighPassFreq,) if high_pass is None else high_pass
    def evaluate(s, n_samples, iterations):
        k, reach, final, adm, lo, hi = _per_point(plant, k_P, k_I, s, zeta_target, n_samples,
                                                  zeta_rot_min, nu_rot_min, gen_speed,
                                                  iterations)
        zeta = np.where(adm, final.zeta_plt, -np.inf)
        key = (int(reach.sum()), float(np.min(np.minimum(zeta, zeta_target))),
               float(np.min(np.where(adm, final.zeta_rot, -np.inf))))
        return key, (key, s, k, reach, final, adm, lo, hi)

    candidates = [settings.replace(F_FlCornerFreq=(float(w), float(z)), F_FlHighPassFreq=hp)
                  for w in corners for z in dampings for hp in high_pass]
    args = (plant, k_P, k_I, None, zeta_target, None, zeta_rot_min, nu_rot_min, gen_speed)
    # n_reached is exact from the crossings alone; only candidates tied on it need the
    # (costly) best-reachable search, first coarse, then in full for the best COARSE_KEEP
    keys = _chunked_keys(*args[:3], candidates, *args[4:], jobs)
    top = max(key[0] for key in keys)
    tied = [i for i, key in enumerate(keys) if key[0] == top]
    if len(tied) > 1 and top < len(zeta_target):
        coarse = _chunked_keys(*args[:3], [candidates[i] for i in tied], zeta_target,
                               min(samples, COARSE_SAMPLES), *args[6:], jobs)
        for i, key in zip(tied, coarse):
            keys[i] = key
    scores = [{"corner": s.F_FlCornerFreq[0], "damping": s.F_FlCornerFreq[1],
               "high_pass": s.F_FlHighPassFreq, "n_reached": key[0], "min_zeta": key[1]}
              for s, key in zip(candidates, keys)]
    order = sorted(tied, key=lambda i: keys[i], reverse=True)
    evaluated = run_forked([functools.partial(evaluate, candidates[i], samples,
                                              GOLDEN_ITERATIONS) for i in order[:COARSE_KEEP]],
                           jobs=jobs)
    best = None
    for key, full in evaluated:
        if best is None or key > best[0]:
            best = full
    _, s, k, reach, final, adm, lo, hi = best
    h = s.floating_chain().response(np.ravel(plant.nu_plt)).reshape(np.shape(plant.nu_plt))
    h = np.broadcast_to(h, shape)
    nan = np.where(adm, 1.0, np.nan)
    return FloatingDesign(settings=s, k_beta=k, reachable=reach, zeta_plt=final.zeta_plt * nan,
                          nu_plt=final.nu_plt * nan, zeta_rot=final.zeta_rot * nan,
                          nu_rot=final.nu_rot * nan, k_beta_lo=lo, k_beta_hi=hi,
                          filter_gain=np.abs(h), filter_phase=np.degrees(np.angle(h)),
                          scores=scores)
