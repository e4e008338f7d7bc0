"""Floating feedback designed for the loop it will run in (ROSCO's filters, issue 11 item 3).

For given PI gains and ROSCO's other filters (:class:`~fowt_tune.core.rosco_loop.LoopSettings`)
choose ONE floating-feedback filter for the whole schedule (ROSCO has one F_FlCornerFreq and
one F_FlHighPassFreq) and, per operating point, k_beta (= −Fl_Kp) so that the platform mode of
the filtered loop (:func:`~fowt_tune.core.rosco_loop.loop_modes`) has the target damping.

Per filter and point: the exact stable k_beta interval
(:func:`~fowt_tune.core.rosco_stability.stable_k_beta_interval`) is sampled at ``samples``
points; samples violating the optional rotor-mode floors (zeta_rot, nu_rot) are discarded;
where zeta_plt − target changes sign between two admissible samples, the crossing with the
smallest |k_beta| (least pitch activity) is refined by bisection to |zeta_plt − target| <=
1e-5; elsewhere the admissible sample of largest zeta_plt is refined by golden-section search
on its two neighbouring intervals (the best reachable value, flagged unreachable).
The filter is chosen to reach the target at the most points, then to maximise the smallest
achieved damping, then the smallest rotor damping. To stay interactive every candidate filter
is first scored on a coarse pass (:data:`COARSE_SAMPLES` samples, few iterations); the best
:data:`COARSE_KEEP` are then designed in full and the best of those is returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.rosco_loop import Loop, build_loop, loop_modes
from ..core.rosco_stability import stable_k_beta_interval

#: Default grid of F_FlCornerFreq natural frequencies. [rad/s]
DEFAULT_CORNERS = tuple(np.round(np.geomspace(0.1, 2.0, 11), 4))
#: Default grid of F_FlCornerFreq damping ratios. [-]
DEFAULT_DAMPINGS = (0.5, 0.7, 1.0)
#: Coarse pass: k_beta samples, (bisection, golden-section) iterations, and the |zeta − target|
#: that counts as reached there; the best COARSE_KEEP filters are then refined in full.
COARSE_SAMPLES, COARSE_ITERATIONS, COARSE_TOLERANCE, COARSE_KEEP = 15, (12, 12), 1e-3, 2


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
    ok = modes.stable & np.isfinite(modes.zeta_plt)
    if zeta_rot_min is not None:
        ok &= modes.zeta_rot >= zeta_rot_min
    if nu_rot_min is not None:
        ok &= modes.nu_rot >= nu_rot_min
    return ok


def _per_point(plant, k_P, k_I, settings, zeta_target, samples, zeta_rot_min, nu_rot_min,
               gen_speed, iterations=(50, 40)):
    """Best k_beta per point for one filter (vectorised over the points)."""
    base = settings if isinstance(settings, Loop) else build_loop(
        plant, k_P, k_I, 0.0, settings=settings, gen_speed=gen_speed)
    shape = base.A.shape[:-2]
    zeta_target = np.broadcast_to(zeta_target, shape)
    bk = base.b_k
    ck = np.broadcast_to(base.c_k.reshape(base.c_k.shape[:-2] + (base.c_k.shape[-1],))
                         if base.c_k.ndim > 1 else base.c_k, bk.shape)
    lo, hi = stable_k_beta_interval(base, 0.0, 0.0)
    lo_c = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - 200.0, -200.0))
    hi_c = np.where(np.isfinite(hi), hi, lo_c + 400.0)
    width = hi_c - lo_c
    t = np.linspace(0.0, 1.0, samples)[1:-1]
    ks = lo_c[..., None] + width[..., None] * t                     # (..., S)
    ks = np.where(np.isnan(ks), 0.0, ks)

    def modes_at(k):
        if k.ndim == len(shape):
            return loop_modes(base.A + k[..., None, None] * (bk[..., :, None] * ck[..., None, :]))
        return loop_modes(base.A[..., None, :, :] + k[..., None, None]
                          * (bk[..., None, :, None] * ck[..., None, None, :]))

    m = modes_at(ks)
    ok = _admissible(m, zeta_rot_min, nu_rot_min) & ~np.isnan(lo)[..., None]
    err = m.zeta_plt - zeta_target[..., None]
    cross = ok[..., :-1] & ok[..., 1:] & (np.sign(err[..., :-1]) != np.sign(err[..., 1:]))
    mid = 0.5 * (ks[..., :-1] + ks[..., 1:])
    j = np.argmin(np.where(cross, np.abs(mid), np.inf), axis=-1)
    has = cross.any(axis=-1)
    a = np.take_along_axis(ks, j[..., None], -1)[..., 0]
    b = np.take_along_axis(ks, j[..., None] + 1, -1)[..., 0]
    ea = np.take_along_axis(err, j[..., None], -1)[..., 0]
    for _ in range(iterations[0]):
        c = 0.5 * (a + b)
        ec = modes_at(c).zeta_plt - zeta_target
        same = np.sign(ec) == np.sign(ea)
        a, ea, b = np.where(same, c, a), np.where(same, ec, ea), np.where(same, b, c)
    k_cross = 0.5 * (a + b)
    # best reachable: largest admissible zeta, refined by golden section on the neighbours
    score = np.where(ok, m.zeta_plt, -np.inf)
    i = np.argmax(score, axis=-1)
    S = ks.shape[-1]
    left = np.take_along_axis(ks, np.maximum(i - 1, 0)[..., None], -1)[..., 0]
    right = np.take_along_axis(ks, np.minimum(i + 1, S - 1)[..., None], -1)[..., 0]
    g = (np.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = right - g * (right - left), left + g * (right - left)

    def f(k):
        mm = modes_at(k)
        return np.where(_admissible(mm, zeta_rot_min, nu_rot_min), mm.zeta_plt, -np.inf)

    f1, f2 = f(x1), f(x2)
    for _ in range(iterations[1]):
        up = f1 < f2                        # maximum in [x1, right]
        left = np.where(up, x1, left)
        right = np.where(up, right, x2)
        x1n = np.where(up, x2, right - g * (right - left))
        x2n = np.where(up, left + g * (right - left), x1)
        f1n = np.where(up, f2, np.nan)
        f2n = np.where(up, np.nan, f1)
        new1, new2 = f(x1n), f(x2n)
        f1 = np.where(up, f1n, new1)
        f2 = np.where(up, new2, f2n)
        x1, x2 = x1n, x2n
    k_gold = np.where(f1 >= f2, x1, x2)
    k_sample = np.take_along_axis(ks, i[..., None], -1)[..., 0]
    better = f(k_gold) >= np.take_along_axis(score, i[..., None], -1)[..., 0]
    k_best = np.where(better, k_gold, k_sample)
    any_ok = ok.any(axis=-1)
    k_out = np.where(has, k_cross, np.where(any_ok, k_best, np.nan))
    final = modes_at(np.nan_to_num(k_out))
    adm = _admissible(final, zeta_rot_min, nu_rot_min) & np.isfinite(k_out)
    tol = 1e-5 if iterations[0] >= 30 else COARSE_TOLERANCE
    reach = has & adm & (np.abs(final.zeta_plt - zeta_target) <= tol)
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


def _coarse_keys(plant, k_P, k_I, candidates, zeta_target, samples, zeta_rot_min,
                 nu_rot_min, gen_speed):
    """Coarse scores of every candidate filter, the candidates of one state size at once."""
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


def design_floating_feedback(plant, k_P, k_I, settings, zeta_target, *, corners=None,
                             dampings=None, high_pass=None, samples=61, zeta_rot_min=None,
                             nu_rot_min=None, gen_speed=None) -> FloatingDesign:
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
    keys = _coarse_keys(plant, k_P, k_I, candidates, zeta_target, min(samples, COARSE_SAMPLES),
                        zeta_rot_min, nu_rot_min, gen_speed) if len(candidates) > COARSE_KEEP \
        else [(0, 0.0, 0.0)] * len(candidates)
    scores, coarse = [], []
    for s, key in zip(candidates, keys):
        coarse.append((key, s))
        scores.append({"corner": s.F_FlCornerFreq[0], "damping": s.F_FlCornerFreq[1],
                       "high_pass": s.F_FlHighPassFreq, "n_reached": key[0],
                       "min_zeta": key[1]})
    order = sorted(range(len(coarse)), key=lambda i: coarse[i][0], reverse=True)
    best = None
    for i in order[:COARSE_KEEP]:
        key, full = evaluate(coarse[i][1], samples, (50, 40))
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
