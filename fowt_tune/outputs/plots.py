"""Figures of a tuning (issue 6): PNG files drawn from :mod:`fowt_tune.core.responses`.

matplotlib is an optional extra (``pip install fowt-tune[plots]``) and is imported only
inside the functions, with the headless ``Agg`` backend; importing this module does not
import it. Every figure function takes a :class:`~fowt_tune.tuning.schedule.TuningResult` (or the
data of :mod:`fowt_tune.core.responses`) and a path, and writes one PNG atomically.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..core import responses as R
from ..inputs.errors import InputError

#: File name and title of each figure written by :func:`write_plots`, in order.
FIGURES = {
    "gain_schedules": ("gain_schedules.png", "Gain schedules vs wind speed"),
    "damping": ("platform_damping.png", "Platform and rotor damping vs wind speed"),
    "bode": ("bode_phi_wave.png", "Bode magnitude of phi/w (platform pitch per wave input)"),
    "pole_zero": ("pole_zero.png", "Closed-loop poles and blade-pitch zeros"),
    "root_locus": ("root_locus.png", "Root locus of the platform mode against k_beta"),
}
#: Markers delimiting the figures section in report.md (so it can be refreshed).
SECTION_BEGIN = "<!-- fowt-tune figures: begin -->"
SECTION_END = "<!-- fowt-tune figures: end -->"
DPI = 110
#: Damping-ratio axes are clipped to this range (a mode turning into two real poles has a
#: huge "damping ratio" that would flatten everything else). [-]
ZETA_AXIS = (-1.0, 2.0)


def _pyplot():
    """matplotlib.pyplot with the Agg backend, or an InputError if it is not installed."""
    from ..inputs.errors import require_extra

    matplotlib = require_extra("matplotlib", "plots", "figures")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def require_matplotlib() -> None:
    """Raise InputError now if matplotlib is not installed (before any work is done)."""
    _pyplot()


def _save(fig, path) -> Path:
    """Save a figure as PNG atomically (:func:`fowt_tune.outputs.files.atomic_target`)."""
    from .files import atomic_target

    plt = _pyplot()
    path = Path(path)
    try:
        with atomic_target(path) as tmp:
            fig.savefig(tmp, format="png", dpi=DPI)
    finally:
        plt.close(fig)
    return path


def _shade_unstable(ax, ws, unstable):
    """Shade half-way around each unstable wind speed."""
    if len(ws) == 0:
        return
    edges = np.concatenate([[ws[0] - 0.5 * (ws[1] - ws[0]) if len(ws) > 1 else ws[0] - 0.5],
                            0.5 * (ws[1:] + ws[:-1]),
                            [ws[-1] + 0.5 * (ws[-1] - ws[-2]) if len(ws) > 1 else ws[-1] + 0.5]])
    first = True
    for i in np.flatnonzero(unstable):
        ax.axvspan(edges[i], edges[i + 1], color="tab:red", alpha=0.12, lw=0,
                   label="coupled loop unstable" if first else None)
        first = False


def _zeta_limits(ax, *series):
    """Fit the damping axis to the data, within :data:`ZETA_AXIS`."""
    values = np.concatenate([np.asarray(v, float).ravel() for v in series])
    values = values[np.isfinite(values)]
    values = np.clip(values, *ZETA_AXIS)
    if values.size:
        lo, hi = min(values.min(), 0.0), max(values.max(), 0.0)
        pad = 0.05 * max(hi - lo, 0.1)
        ax.set_ylim(lo - pad, hi + pad)


def plot_gain_schedules(result, path) -> Path:
    """Figure 1: k_P, k_I, k_beta (with ROSCO's Fl_Kp = −k_beta) and k_tau_g vs wind speed.

    Parameters
    ----------
    result : TuningResult
    path : str or Path
        PNG file.

    Returns
    -------
    Path
    """
    plt = _pyplot()
    f = result.frame
    ws = f["wind_speed"].to_numpy(float)
    above = f["above_rated"].to_numpy(bool)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    panels = [("k_P", "k_P [s]", None), ("k_I", "k_I [-]", None),
              ("k_beta", "k_beta [s]", "Fl_Kp"), ("k_tau_g", "k_tau_g [N·m·s/rad]", None)]
    for ax, (col, label, extra) in zip(axes.flat, panels):
        ax.plot(ws, f[col], "o-", ms=3, label=col)
        if extra:
            ax.plot(ws, f[extra], "s--", ms=3, label=f"{extra} (ROSCO) = −k_beta")
        if col == "k_tau_g" and "k_tau_g_unlimited" in f:
            ax.plot(ws, f["k_tau_g_unlimited"], ":", label="unlimited")
        ax.axhline(0.0, color="0.6", lw=0.8)
        if (~above).any() and above.any():
            ax.axvspan(ws.min(), ws[above].min(), color="0.9", lw=0, label="below rated")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("wind speed [m/s]")
    fig.suptitle(f"{result.case.name}: gain schedules ({result.case.control.k_beta_strategy} "
                 "strategy)")
    fig.tight_layout()
    return _save(fig, path)


def plot_damping(result, path) -> Path:
    """Figure 2: platform damping vs wind speed (zeta0, target, formula, coupled platform and
    rotor), unstable points shaded, NMPZ points marked.

    Parameters
    ----------
    result : TuningResult
    path : str or Path
        PNG to write.

    Returns
    -------
    Path
    """
    plt = _pyplot()
    f = result.frame
    ws = f["wind_speed"].to_numpy(float)
    fig, ax = plt.subplots(figsize=(9, 5.5))
    _shade_unstable(ax, ws, ~f["stable"].to_numpy(bool))
    ax.plot(ws, f["zeta0_plt"], "k:", label="ζ0 (k_beta = 0, decoupled)")
    if np.isfinite(f["zeta_plt_target"].to_numpy(float)).any():
        ax.plot(ws, f["zeta_plt_target"], "g--", label="target ζ_plt")
    ax.plot(ws, f["zeta_plt_decoupled"], "o-", ms=3, color="tab:blue",
            label="ζ_plt, paper's formula (decoupled)")
    ax.plot(ws, f["zeta_plt_coupled"], "s-", ms=4, color="tab:orange",
            label="ζ_plt, coupled closed loop")
    ax.plot(ws, f["zeta_rot_coupled"], "^-", ms=4, color="tab:purple", alpha=0.7,
            label="ζ_rot, coupled closed loop")
    phi_n = f["phi_nmpz"].to_numpy(bool)
    om_n = f["omega_nmpz"].to_numpy(bool)
    zc = f["zeta_plt_coupled"].to_numpy(float)
    if phi_n.any():
        ax.plot(ws[phi_n], zc[phi_n], "x", color="tab:red", ms=10, mew=2, label="φ-NMPZ")
    if om_n.any():
        ax.plot(ws[om_n], zc[om_n], "o", mfc="none", color="tab:red", ms=12,
                label="ω-NMPZ")
    ax.axhline(0.0, color="0.5", lw=0.8)
    _zeta_limits(ax, f["zeta0_plt"], f["zeta_plt_target"], f["zeta_plt_decoupled"], zc,
                 f["zeta_rot_coupled"])
    ax.set_xlabel("wind speed [m/s]")
    ax.set_ylabel("damping ratio [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"{result.case.name}: platform damping")
    fig.tight_layout()
    return _save(fig, path)


def plot_bode(bodes, labels, path, title="phi/w") -> Path:
    """Figure 3: |phi/w| normalised by the static gain dTaw/dw/K_t, for each WaveBode.

    Solid: coupled closed loop; dashed: the paper's decoupled G_plt; one colour per k_beta;
    the band I_damped shaded (the paper's Bode figure).

    Parameters
    ----------
    bodes : list of responses.WaveBode
    labels : list of str
        Panel titles (e.g. the wind speed).
    path : str or Path
    title : str
        The figure's title.

    Returns
    -------
    Path
    """
    plt = _pyplot()
    n = max(len(bodes), 1)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.4), squeeze=False, sharey=True)
    for ax, bode, label in zip(axes[0], bodes, labels):
        ax.axvspan(*bode.band, color="gold", alpha=0.3, lw=0, label="I_damped")
        for j, k in enumerate(bode.k_beta):
            color = f"C{j}"
            ax.loglog(bode.frequency, np.abs(bode.coupled[j]) / bode.static_gain, "-",
                      color=color, label=f"coupled, k_beta = {k:.3g} s")
            ax.loglog(bode.frequency, np.abs(bode.decoupled[j]) / bode.static_gain, "--",
                      color=color,
                      label=f"G_plt, ζ = {bode.zeta_decoupled[j]:.3g}")
        ax.axvline(bode.nu_plt, color="0.5", lw=0.8)
        ax.set_xlabel("ω [rad/s]")
        ax.set_title(label, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("|φ/w| · K_t / (dTaw/dw)  [-]")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def _settings(result):
    """The loop ROSCO runs with the result's DISCON.IN (None: the paper's loop)."""
    discon = getattr(result, "discon", None)
    if not discon:
        return None
    from ..core.rosco_loop import LoopSettings

    return LoopSettings.from_discon(discon)


def plot_pole_zero(result, path) -> Path:
    """Figure 4: closed-loop poles (x) and beta → phi / beta → omega zeros (o, □) per
    operating point, coloured by wind speed; right-half-plane zeros in red.

    Parameters
    ----------
    result : TuningResult
    path : str or Path
        PNG to write.

    Returns
    -------
    Path
    """
    plt = _pyplot()
    f = result.frame
    ws = f["wind_speed"].to_numpy(float)
    pz = R.pole_zero_data(result.plant, R.result_gains(result), _settings(result))
    fig, ax = plt.subplots(figsize=(8, 6.5))
    cmap = plt.get_cmap("viridis")
    norm = plt.Normalize(ws.min(), ws.max() if ws.max() > ws.min() else ws.min() + 1)
    colors = cmap(norm(ws))
    for i in range(len(ws)):
        p = pz.poles[i]
        ax.plot(p.real, p.imag, "x", color=colors[i], ms=6)
        for zeros, marker in ((pz.phi_zeros[i], "o"), (pz.omega_zeros[i], "s")):
            lhp = zeros.real <= 0
            ax.plot(zeros.real[lhp], zeros.imag[lhp], marker, mfc="none", color=colors[i],
                    ms=6)
            ax.plot(zeros.real[~lhp], zeros.imag[~lhp], marker, mfc="none", color="tab:red",
                    ms=9, mew=2)
    ax.plot([], [], "kx", label="closed-loop poles")
    ax.plot([], [], "ko", mfc="none", label="zeros β→φ")
    ax.plot([], [], "ks", mfc="none", label="zeros β→ω")
    ax.plot([], [], "o", mfc="none", color="tab:red", mew=2, label="RHP zero (NMPZ)")
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.4", lw=0.8)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, label="wind speed [m/s]")
    ax.set_xlabel("Re [1/s]")
    ax.set_ylabel("Im [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{result.case.name}: pole-zero map (open-loop pitch input)")
    fig.tight_layout()
    return _save(fig, path)


def plot_root_locus(loci, labels, path) -> Path:
    """Figure 5: platform-mode eigenvalue against k_beta (top) and its damping (bottom),
    stable k_beta interval shaded, tuned k_beta marked.

    Parameters
    ----------
    loci : list of responses.RootLocus
    labels : list of str
    path : str or Path

    Returns
    -------
    Path
    """
    plt = _pyplot()
    n = max(len(loci), 1)
    fig, axes = plt.subplots(2, n, figsize=(4.6 * n, 8), squeeze=False)
    for j, (rl, label) in enumerate(zip(loci, labels)):
        ax, bx = axes[0][j], axes[1][j]
        lam = rl.platform_eigenvalue
        sc = ax.scatter(lam.real, lam.imag, c=rl.k_beta, s=8, cmap="coolwarm")
        rot = rl.rotor_eigenvalue
        ax.plot(rot.real, rot.imag, ".", color="0.7", ms=2, label="rotor mode")
        k_idx = int(np.argmin(np.abs(rl.k_beta - rl.k_beta_tuned)))
        ax.plot(lam.real[k_idx], lam.imag[k_idx], "k*", ms=12, label="tuned k_beta")
        z_idx = int(np.argmin(np.abs(rl.k_beta)))
        ax.plot(lam.real[z_idx], lam.imag[z_idx], "ko", mfc="none", ms=9, label="k_beta = 0")
        ax.axvline(0.0, color="0.4", lw=0.8)
        fig.colorbar(sc, ax=ax, label="k_beta [s]")
        ax.set_xlabel("Re [1/s]")
        ax.set_ylabel("Im [rad/s]")
        ax.set_title(label, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        lo, hi = rl.stable_interval
        if np.isfinite(lo) or np.isfinite(hi):
            a = lo if np.isfinite(lo) else rl.k_beta.min()
            b = hi if np.isfinite(hi) else rl.k_beta.max()
            bx.axvspan(a, b, color="tab:green", alpha=0.15, lw=0,
                       label=f"stable k_beta ({lo:.3g}, {hi:.3g}) s")
        else:
            bx.plot([], [], " ", label="no stable k_beta")
        bx.plot(rl.k_beta, rl.zeta_plt, "-", color="tab:orange", label="ζ_plt coupled")
        bx.plot(rl.k_beta, rl.zeta_plt_decoupled, "--", color="tab:blue",
                label="ζ_plt formula")
        bx.axvline(rl.k_beta_tuned, color="k", lw=1, label="tuned k_beta")
        bx.axhline(0.0, color="0.5", lw=0.8)
        _zeta_limits(bx, rl.zeta_plt, rl.zeta_plt_decoupled)
        bx.set_xlabel("k_beta [s]")
        bx.set_ylabel("platform damping ratio [-]")
        bx.grid(True, alpha=0.3)
        bx.legend(fontsize=7)
    fig.suptitle("Platform mode against k_beta (other gains as tuned)")
    fig.tight_layout()
    return _save(fig, path)


def plot_step(resp, path, title="blade-pitch step", facts=None) -> Path:
    """Step response figure: beta_ol, phi, phidot and omega against time.

    Parameters
    ----------
    resp : responses.StepResponse
    path : str or Path
    title : str
    facts : fowt_tune.paper.StepFacts, optional
        Marks the first sign changes on the curves when given.

    Returns
    -------
    Path
    """
    plt = _pyplot()
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    series = [(resp.beta_ol, "β_ol [rad]"), (resp.phi, "φ [rad]"),
              (resp.phidot, "φ̇ [rad/s]"), (resp.omega, "ω [rad/s]")]
    for ax, (y, label) in zip(axes, series):
        ax.plot(resp.time, y)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.axvline(resp.t_step, color="0.5", lw=0.8, ls=":")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title + (" (closed loop UNSTABLE)" if resp.max_real > 1e-9 else ""))
    fig.tight_layout()
    return _save(fig, path)


def plot_step_grid(items, path, title="blade-pitch step") -> Path:
    """Step responses side by side: one column per (label, StepResponse), rows phi,
    phidot, omega (the paper's NMPZ figures).

    Parameters
    ----------
    items : list of (str, responses.StepResponse)
    path : str or Path
    title : str

    Returns
    -------
    Path
    """
    plt = _pyplot()
    n = max(len(items), 1)
    fig, axes = plt.subplots(3, n, figsize=(2.9 * n, 7.5), squeeze=False, sharex=True)
    for j, (label, resp) in enumerate(items):
        for i, (y, name) in enumerate(((resp.phi, "φ [rad]"), (resp.phidot, "φ̇ [rad/s]"),
                                       (resp.omega, "ω [rad/s]"))):
            ax = axes[i][j]
            ax.plot(resp.time, y, lw=1)
            ax.axhline(0.0, color="0.5", lw=0.8)
            ax.axvline(resp.t_step, color="0.5", lw=0.8, ls=":")
            ax.grid(True, alpha=0.3)
            ax.tick_params(labelsize=7)
            if j == 0:
                ax.set_ylabel(name)
        diverges = resp.max_real > 1e-9  # a pole at 0 (theta, no feedback) is not divergence
        axes[0][j].set_title(label + ("\n(UNSTABLE)" if diverges else ""), fontsize=8)
        axes[-1][j].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def _point_label(result, i):
    f = result.frame
    return f"v = {f['wind_speed'].iloc[i]:g} m/s"


def figure_paths(outdir):
    """The PNG paths :func:`write_plots` writes into ``outdir``, in order."""
    return [Path(outdir) / name for name, _ in FIGURES.values()]


def write_plots(result, outdir, force=False, points=None) -> list:
    """Write all five figures of a tuning into ``outdir``.

    Parameters
    ----------
    result : TuningResult
    outdir : str or Path
        Created if missing.
    force : bool
        Overwrite existing PNGs (otherwise refuse before writing anything).
    points : list of int, optional
        Operating-point rows for the Bode and root-locus figures; default
        :func:`responses.default_points` (first, middle, last above rated).

    Returns
    -------
    list of Path
        Written files, in the order of :data:`FIGURES`.

    Raises
    ------
    InputError
        A PNG exists and ``force`` is not set, or matplotlib is missing.
    """
    outdir = Path(outdir)
    paths = figure_paths(outdir)
    for path in paths:
        if path.is_dir():
            raise InputError("is a folder, expected a file path", path=path)
        if path.exists() and not force:
            raise InputError("exists already; use --force to overwrite it", path=path)
    require_matplotlib()  # fail early, before anything is written
    points = R.default_points(result) if points is None else list(points)
    labels = [_point_label(result, i) for i in points]
    bodes, loci = [], []
    for i in points:
        plant, gains = result.plant.take(i), R.result_gains(result, i)
        bodes.append(R.wave_bode(plant, gains, settings=_settings(result)))
        loci.append(R.root_locus(plant, gains, settings=_settings(result)))
    written = [plot_gain_schedules(result, paths[0]), plot_damping(result, paths[1]),
               plot_bode(bodes, labels, paths[2],
                         title=f"{result.case.name}: platform pitch per wave input"),
               plot_pole_zero(result, paths[3]), plot_root_locus(loci, labels, paths[4])]
    return written


def plots_markdown(paths, outdir) -> str:
    """A Markdown section linking the figures (paths relative to ``outdir``).

    The section is delimited by :data:`SECTION_BEGIN` / :data:`SECTION_END` so that
    :func:`replace_figures_section` can refresh it.

    Parameters
    ----------
    paths : list of Path
    outdir : str or Path
        Folder of report.md.

    Returns
    -------
    str
    """
    titles = {name: title for name, title in FIGURES.values()}
    lines = [SECTION_BEGIN, "## Figures", ""]
    for path in paths:
        path = Path(path)
        try:
            rel = os.path.relpath(path, Path(outdir))
        except ValueError:
            rel = str(path)
        rel = rel.replace(os.sep, "/")
        title = titles.get(path.name, path.stem)
        lines += [f"### {title}", "", f"![{title}]({rel})", ""]
    lines.append("Drawn from the same functions as the numbers (`fowt_tune.core.responses`). "
                 "Bode: |φ/w| normalised by the static gain dTaw/dw/K_t, solid = coupled "
                 "closed loop, dashed = the paper's decoupled G_plt, yellow = I_damped = "
                 "[ν_plt/√2, √2·ν_plt].")
    lines += [SECTION_END, ""]
    return "\n".join(lines)


def replace_figures_section(report_text: str, section: str) -> str:
    """report.md text with its figures section replaced (or appended if absent).

    Parameters
    ----------
    report_text : str
    section : str
        From :func:`plots_markdown`.

    Returns
    -------
    str
    """
    start = report_text.find(SECTION_BEGIN)
    end = report_text.find(SECTION_END)
    if start >= 0 and end > start:
        tail = report_text[end + len(SECTION_END):].lstrip("\n")
        return report_text[:start] + section + tail
    sep = "" if report_text.endswith("\n\n") else ("\n" if report_text.endswith("\n")
                                                    else "\n\n")
    return report_text + sep + section
