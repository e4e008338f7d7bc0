"""Figures of a tuning (issues 6, 17): PNG files drawn from a folder's own files.

The five figures of :func:`write_plots` are drawn from
:class:`~fowt_tune.outputs.figure_data.FigureData` (what they show, computed without
matplotlib, in :mod:`fowt_tune.outputs.figure_data`). matplotlib is an optional extra
(``pip install fowt-tune[plots]``), imported only inside the functions. The figures reuse one
Agg figure (no pyplot) with fixed sizes, fonts and margins (no tight_layout), so reference
images stay comparable and drawing stays fast.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..core import responses as R
from ..inputs.errors import InputError
from .figure_data import (FigureData, figure_responses, locus_points, result_figure_data,
                          tracked_locus)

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
DPI = 100
#: Size of the single-axis figures (the same for every run: stable reference images). [in]
FIGSIZE = (9.0, 5.0)
#: Fixed text style (DejaVu Sans ships with matplotlib).
STYLE = {"font.family": "DejaVu Sans", "font.size": 9.0, "axes.titlesize": 10.0,
         "legend.fontsize": 8.0, "figure.titlesize": 11.0, "axes.unicode_minus": True}
#: Pole-zero and root-locus axes show |s| up to this. [rad/s]
ZOOM = 1.5
#: Damping-ratio axes are clipped to this range (a mode turning into two real poles has a
#: huge "damping ratio" that would flatten everything else). [-]
ZETA_AXIS = (-1.0, 2.0)


def require_matplotlib(docstrings: bool = True) -> None:
    """Raise InputError now if matplotlib is not installed (before any work is done).

    Parameters
    ----------
    docstrings : bool
        False (the ``fowt-tune`` commands that draw): import the classes the figures use
        without generating matplotlib's property lists. While it imports, matplotlib writes
        the docstring of every Artist subclass's ``set()`` (``matplotlib.artist.kwdoc``), a
        third of its import time on a small machine, for text a command-line process never
        shows. ``kwdoc`` is put back once the import is done; a Python session that imports
        fowt_tune keeps matplotlib's full docstrings (the library never passes False).

    Raises
    ------
    InputError
        matplotlib is not installed (the ``pip install "fowt-tune[plots]"`` line).
    """
    import sys

    from ..inputs.errors import require_extra

    require_extra("matplotlib", "plots", "figures")
    if docstrings or "matplotlib.figure" in sys.modules:
        return
    import matplotlib.artist as artist

    kwdoc = getattr(artist, "kwdoc", None)
    if kwdoc is None:  # another matplotlib: import it the usual way
        return
    artist.kwdoc = lambda _artist: ""
    try:
        import matplotlib.backends.backend_agg  # noqa: F401  (Figure, Axes, their artists)
        import matplotlib.figure  # noqa: F401
    finally:
        artist.kwdoc = kwdoc


def new_figure(size=FIGSIZE):
    """One Agg figure (no pyplot), reused by :func:`write_plots` for every figure.

    Parameters
    ----------
    size : tuple of float
        Width and height. [in]

    Returns
    -------
    matplotlib.figure.Figure
    """
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def figure_style():
    """A fixed style so committed reference images stay comparable (DejaVu Sans, 9 pt).

    Returns
    -------
    contextlib.AbstractContextManager
        ``matplotlib.rc_context`` of :data:`STYLE`.
    """
    import matplotlib

    return matplotlib.rc_context(STYLE)


def save_figure(fig, path) -> Path:
    """Save a figure as PNG atomically (:func:`fowt_tune.outputs.files.atomic_target`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path

    Returns
    -------
    Path
    """
    from .files import atomic_target

    path = Path(path)
    with atomic_target(path) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(figure_png(fig))
    return path


def figure_png(fig) -> bytes:
    """The figure as PNG bytes (what :func:`save_figure` writes).

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    bytes
    """
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": None},
                pil_kwargs={"compress_level": 1})
    return buffer.getvalue()


# --------------------------------------------------------------------------- helpers


def _edges(ws):
    ws = np.asarray(ws, float)
    if ws.size == 0:
        return ws
    step = np.diff(ws) if ws.size > 1 else np.array([1.0])
    return np.concatenate([[ws[0] - 0.5 * step[0]], 0.5 * (ws[1:] + ws[:-1]),
                           [ws[-1] + 0.5 * step[-1]]])


def _shade(ax, ws, mask, label, color="tab:red", alpha=0.12):
    """Shade half-way around each wind speed where ``mask`` (adjacent spans merged)."""
    edges = _edges(ws)
    first = True
    i, n = 0, len(ws)
    while i < n:
        if not mask[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and mask[j + 1]:
            j += 1
        ax.axvspan(edges[i], edges[j + 1], color=color, alpha=alpha, lw=0,
                   label=label if first else None, gid=f"shade:{label}")
        first = False
        i = j + 1


def _zeta_limits(ax, *series):
    """Fit the damping axis to the data, within :data:`ZETA_AXIS`."""
    values = np.concatenate([np.asarray(v, float).ravel() for v in series] or [np.zeros(0)])
    values = values[np.isfinite(values)]
    values = np.clip(values, *ZETA_AXIS)
    if values.size:
        lo, hi = min(values.min(), 0.0), max(values.max(), 0.0)
        pad = 0.05 * max(hi - lo, 0.1)
        ax.set_ylim(lo - pad, hi + pad)


def _reference_label(data) -> str:
    from .reference import SHIPPED_NAME

    path = Path(data.reference.path)
    return "ROSCO's shipped tuning" if path.name == SHIPPED_NAME else f"reference {path.name}"


def loop_name(data) -> str:
    """The loop a figure of ``data`` draws, for its title: ROSCO's (the DISCON.IN's filters,
    actuator and torque law) or, without a file or settings, the paper's."""
    if data.settings is None:
        return "the paper's loop (no filters)"
    return "ROSCO's loop with this DISCON.IN" if data.discon is not None else "ROSCO's loop"


#: Tukey fence (in interquartile ranges) beyond which a damping value of a compared tuning
#: is an outlier: clipped at the axis edge and marked with its value. [-]
OUTLIER_FENCE = 3.0


def damping_axis(compared, band=()) -> tuple:
    """The damping figure's axis: the band where the compared tunings are.

    Parameters
    ----------
    compared : sequence of array_like
        The compared tunings' damping ratios (this DISCON.IN's, the reference's). [-]
    band : sequence of array_like
        Values the axis must show besides (the target band). [-]

    Returns
    -------
    lo, hi : float
        Axis limits, padded by 5 %: the compared values within OUTLIER_FENCE
        interquartile ranges of their quartiles (and within :data:`ZETA_AXIS`), the band
        and 0. [-]
    """
    values = np.concatenate([np.ravel(np.asarray(v, float)) for v in compared] or [[]])
    values = values[np.isfinite(values)]
    keep = values
    if values.size >= 4:
        q1, q3 = np.percentile(values, [25.0, 75.0])
        reach = OUTLIER_FENCE * max(q3 - q1, 0.02)
        keep = values[(values >= q1 - reach) & (values <= q3 + reach)]
    extra = np.concatenate([np.ravel(np.asarray(v, float)) for v in band] or [[]])
    keep = np.concatenate([np.clip(keep, *ZETA_AXIS), extra[np.isfinite(extra)], [0.0]])
    lo, hi = float(keep.min()), float(keep.max())
    pad = 0.05 * max(hi - lo, 0.1)
    return lo - pad, hi + pad


def _mark_outside(ax, ws, y, limits, color, gid, values=False):
    """Points of a curve beyond the axis limits: a triangle on the edge (its value written
    beside it when ``values``)."""
    from matplotlib.transforms import blended_transform_factory

    edge = blended_transform_factory(ax.transData, ax.transAxes)
    y = np.asarray(y, float)
    for side, mask, pos, marker in (("above", y > limits[1], 0.985, "^"),
                                    ("below", y < limits[0], 0.015, "v")):
        if not mask.any():
            continue
        ax.plot(ws[mask], np.full(mask.sum(), pos), marker, ms=6, color=color, ls="none",
                transform=edge, clip_on=False, gid=f"outside:{gid}:{side}")
        if values:
            for w, v in zip(ws[mask], y[mask]):
                ax.annotate(f"{v:.3g}", (w, pos), xycoords=edge, xytext=(4, -3 if side ==
                            "above" else 3), textcoords="offset points", fontsize=7,
                            color=color, va="top" if side == "above" else "bottom")


def _begin(fig, size):
    # Figure.clear() clears every Axes (rebuilding its ticks) before deleting it: delete the
    # previous figure's Axes first, then the clear has nothing left to rebuild
    for ax in tuple(fig.axes):
        fig.delaxes(ax)
    fig.clear()
    fig.set_size_inches(*size)
    return fig


# --------------------------------------------------------------------------- figures


def draw_gain_schedules(fig, data):
    """Figure 1: the gains as written in DISCON.IN against wind speed, region 3 only.

    One panel per ROSCO gain (PC_GS_KP, PC_GS_KI, Fl_Kp; FT_TauG_Kp only when not all
    zero): schedule.csv's column (line), the file's value as ROSCO interpolates it at each
    point (markers) and ROSCO's shipped tuning of the turbine (grey) when known. Below-rated
    rows (no pitch control) are left out so they do not set the scale.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    data : FigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..core.convention import to_rosco

    rows = data.drawn
    ws = data.col("wind_speed", rows)
    panels = [("PC_GS_KP", "PC_GS_KP [s]"), ("PC_GS_KI", "PC_GS_KI [-]"),
              ("Fl_Kp", "Fl_Kp [s]")]
    if np.any(data.col("k_tau_g", rows) != 0.0):
        panels.append(("k_tau_g", "k_tau_g (FT_TauG_Kp) [N·m·s/rad]"))
    flown = {}
    if data.gains is not None and data.discon is not None:
        g = data.gains
        kp, ki, fl = to_rosco(np.asarray(g.k_P)[rows], np.asarray(g.k_I)[rows],
                              np.asarray(g.k_beta)[rows])
        flown = {"PC_GS_KP": kp, "PC_GS_KI": ki, "Fl_Kp": fl,
                 "k_tau_g": np.asarray(g.k_tau_g, float)[rows]}
    n = len(panels)
    _begin(fig, (10.0, 3.4 if n == 3 else 6.4))
    grid = (1, 3) if n == 3 else (2, 2)
    axes = fig.subplots(*grid, sharex=True, squeeze=False).ravel()
    ref = data.reference.columns if data.reference is not None else None
    for ax, (col, label) in zip(axes, panels):
        ax.plot(ws, data.col(col, rows), "-", color="tab:blue", lw=1.5,
                label="schedule.csv", gid=f"schedule:{col}")
        if col in flown:
            ax.plot(ws, flown[col], "o", ms=3, color="k", label="DISCON.IN (as ROSCO reads it)",
                    gid=f"discon:{col}")
        if ref is not None and col in ref:
            ax.plot(ref["wind_speed"], ref[col], "-", color="0.55", lw=1.2,
                    label=_reference_label(data), gid=f"reference:{col}")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(label)
        ax.set_xlabel("wind speed [m/s]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    fig.suptitle(f"{data.name}: pitch-controller gains above rated (ROSCO sign convention)")
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.16 if n == 3 else 0.09,
                        top=0.86 if n == 3 else 0.92, wspace=0.32, hspace=0.3)
    return fig


def draw_damping(fig, data):
    """Figure 2: platform damping above rated: target band, the paper's formula and loop,
    the real (ROSCO) loop, ROSCO's shipped tuning; unstable points shaded; NMPZ ticks.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    data : FigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..findings import DAMPING_TOLERANCE

    rows = data.drawn
    ws = data.col("wind_speed", rows)
    _begin(fig, FIGSIZE)
    ax = fig.subplots()
    unstable = ~data.flag("stable", rows)
    _shade(ax, ws, unstable, "real loop unstable")
    series, unstable_points = [], []
    target = data.col("zeta_plt_target", rows) if "zeta_plt_target" in data.columns else None
    if target is not None and np.isfinite(target).any():
        ax.fill_between(ws, target - DAMPING_TOLERANCE, target + DAMPING_TOLERANCE,
                        color="tab:green", alpha=0.18, lw=0,
                        label=f"target ζ_plt ± {DAMPING_TOLERANCE:g}", gid="band:target")
        ax.plot(ws, target, "-", color="tab:green", lw=0.8, gid="schedule:zeta_plt_target")
        series.append(target)
    lines = [("zeta0_plt", "ζ0 (k_beta = 0, formula)", dict(color="k", ls=":", lw=1)),
             ("zeta_plt_decoupled", "paper's formula (decoupled)",
              dict(color="tab:blue", ls="--", lw=1.2)),
             ("zeta_plt_ideal", "paper's loop (unfiltered, coupled)",
              dict(color="tab:cyan", ls="-.", lw=1.2)),
             ("zeta_plt_coupled", "real ROSCO loop (this DISCON.IN)",
              dict(color="tab:orange", ls="-", lw=2.2, marker="o", ms=3))]
    compared, curves = [], []
    stability = {"zeta_plt_ideal": "stable_ideal", "zeta_plt_coupled": "stable"}
    for col, label, style in lines:
        if col in data.columns:
            y = data.col(col, rows)
            ax.plot(ws, y, label=label, gid=f"schedule:{col}", **style)
            curves.append((ws, y, style["color"], col, col == "zeta_plt_coupled"))
            if col == "zeta_plt_coupled":
                compared.append(y)
            flag = stability.get(col)
            if flag in data.columns:
                bad = ~data.flag(flag, rows)
                unstable_points.append((ws[bad], y[bad], col))
    if data.reference is not None:
        ref = data.reference.columns
        rw, ry = np.asarray(ref["wind_speed"], float), np.asarray(ref["zeta_plt_coupled"], float)
        ax.plot(rw, ry, "-", color="0.45", lw=1.5, marker="s", ms=3,
                label=f"{_reference_label(data)} (real loop)", gid="reference:zeta_plt_coupled")
        compared.append(ry)
        curves.append((rw, ry, "0.45", "reference", True))
        if "stable" in ref:
            bad = ~np.asarray(ref["stable"], bool)
            unstable_points.append((rw[bad], ry[bad], "reference"))
    first = True
    for uw, uy, col in unstable_points:
        if uw.size:
            ax.plot(uw, uy, "x", color="tab:red", ms=7, mew=1.6, ls="none", zorder=5,
                    label="unstable loop at this point (× on its curve)" if first else None,
                    gid=f"unstable:{col}")
            first = False
    from matplotlib.transforms import blended_transform_factory

    rug = blended_transform_factory(ax.transData, ax.transAxes)
    for col, y, marker, color, label in (("phi_nmpz", 0.025, "v", "tab:red", "φ-NMPZ"),
                                         ("omega_nmpz", 0.06, "^", "tab:purple", "ω-NMPZ")):
        if col in data.columns:
            mask = data.flag(col, rows)
            if mask.any():
                ax.plot(ws[mask], np.full(mask.sum(), y), marker, ms=4, color=color, ls="none",
                        transform=rug, label=f"{label} (at these wind speeds)",
                        gid=f"nmpz:{col}")
    ax.axhline(0.0, color="0.5", lw=0.8)
    band = [target - DAMPING_TOLERANCE, target + DAMPING_TOLERANCE] if series else []
    limits = damping_axis(compared or [c[1] for c in curves], band)
    ax.set_ylim(*limits)
    outside, lines_by_gid = False, {ln.get_gid(): ln for ln in ax.get_lines()}
    for cw, cy, color, gid, compared_tuning in curves:
        beyond = (cy > limits[1]) | (cy < limits[0])
        if not beyond.any():
            continue
        if compared_tuning:  # an outlier of a compared tuning: on the edge, with its value
            _mark_outside(ax, cw, cy, limits, color, gid, values=True)
            outside = True
        else:  # a reference curve leaving the compared band: its legend says so
            line = lines_by_gid.get(f"schedule:{gid}")
            if line is not None:
                line.set_label(f"{line.get_label()}\n({int(beyond.sum())} of {beyond.size} "
                               "points beyond the axis)")
    if outside:
        ax.plot([], [], "^", color="0.3", ls="none",
                label="outlier beyond the axis (▲ above, ▼ below, value)")
    ax.set_xlabel("wind speed [m/s]")
    ax.set_ylabel("platform damping ratio ζ_plt [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.suptitle(f"{data.name}: platform damping above rated, {loop_name(data)} "
                 "and the paper's", x=0.02, ha="left")
    fig.subplots_adjust(left=0.08, right=0.68, bottom=0.1, top=0.9)
    return fig


def _zoom(points, limit=ZOOM):
    """Axis limits around the points within ``limit`` rad/s of the origin (filter and
    actuator poles far to the left would hide the platform and rotor modes)."""
    pts = np.asarray(points, complex).ravel()
    pts = pts[np.isfinite(pts) & (np.abs(pts) <= limit)]
    if pts.size == 0:
        return (-limit, limit), (-limit, limit)
    x = (min(pts.real.min(), 0.0), max(pts.real.max(), 0.0))
    y = (min(pts.imag.min(), 0.0), max(pts.imag.max(), 0.0))
    px, py = 0.08 * max(x[1] - x[0], 0.05), 0.08 * max(y[1] - y[0], 0.05)
    return (x[0] - px, x[1] + px), (y[0] - py, y[1] + py)


def draw_pole_zero(fig, data):
    """Figure 4: closed-loop poles (x), β→φ zeros (o) and β→ω zeros (□) of every
    above-rated point, coloured by wind speed (colour bar); the right half-plane shaded.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    data : FigureData
        Needs ``plant`` and ``gains``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    rows = data.drawn
    ws = data.col("wind_speed", rows)
    plant = data.plant.take(rows)
    g = data.gains
    gains = type(g)(**{k: np.asarray(getattr(g, k), float)[rows]
                       for k in ("k_P", "k_I", "k_beta", "k_tau_g")})
    pz = R.pole_zero_data(plant, gains, data.settings)
    _begin(fig, FIGSIZE)
    ax = fig.subplots()
    cmap = colormaps["viridis"]
    norm = Normalize(ws.min(), ws.max() if ws.max() > ws.min() else ws.min() + 1.0)
    npole, nphi, nom = pz.poles.shape[-1], pz.phi_zeros.shape[-1], pz.omega_zeros.shape[-1]
    poles = pz.poles.ravel()
    zphi, zom = pz.phi_zeros.ravel(), pz.omega_zeros.ravel()
    ax.scatter(poles.real, poles.imag, c=np.repeat(ws, npole), cmap=cmap, norm=norm,
               marker="x", s=22, lw=1.0, gid="poles")
    ax.scatter(zphi.real, zphi.imag, facecolors="none", edgecolors=cmap(norm(np.repeat(ws, nphi))),
               marker="o", s=30, lw=1.0, gid="zeros:phi")
    ax.scatter(zom.real, zom.imag, facecolors="none", edgecolors=cmap(norm(np.repeat(ws, nom))),
               marker="s", s=30, lw=1.0, gid="zeros:omega")
    xlim, ylim = _zoom(np.concatenate([poles, zphi, zom]))
    ax.axvspan(0.0, max(xlim[1], 0.0), color="tab:red", alpha=0.07, lw=0,
               label="right half-plane (a zero here: NMPZ)")
    ax.plot([], [], "x", color="0.3", label="closed-loop poles")
    ax.plot([], [], "o", mfc="none", color="0.3", label="zeros β→φ")
    ax.plot([], [], "s", mfc="none", color="0.3", label="zeros β→ω")
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="wind speed [m/s]",
                 fraction=0.05, pad=0.02)
    ax.set_xlabel("Re s [1/s]")
    ax.set_ylabel("Im s [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left")
    ax.set_title(f"{data.name}: poles and zeros above rated, {loop_name(data)} "
                 f"(|s| ≤ {ZOOM:g} rad/s shown)")
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.1, top=0.92)
    return fig


def draw_root_locus(fig, data, points=None, loci=None):
    """Figure 5: the platform mode against k_beta, followed by continuity, at up to three
    above-rated points: eigenvalues (top; every other branch grey) and the damping ratio
    −Re λ/|λ| of the followed branch with the paper's formula (bottom).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    data : FigureData
    points : list of int, optional
        Rows (default :func:`~fowt_tune.outputs.figure_data.locus_points`).
    loci : list of RootLocus, optional
        Already computed (:func:`~fowt_tune.outputs.figure_data.root_loci`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    points = locus_points(data) if points is None else list(points)
    tracked = (figure_responses(data, "root_locus", points) if loci is None
               else [(rl, tracked_locus(rl)) for rl in loci])
    loci = [rl for rl, _ in tracked]
    n = max(len(loci), 1)
    _begin(fig, (4.2 * n + 0.6, 7.0))
    axes = fig.subplots(2, n, squeeze=False)
    for j, ((rl, (branches, ip, ir, k0)), i) in enumerate(zip(tracked, points)):
        ax, bx = axes[0][j], axes[1][j]
        for c in range(branches.shape[1]):
            if c in (ip, ir) or np.all(branches[:, c].imag < 0):
                continue
            ax.plot(branches[:, c].real, branches[:, c].imag, "-", color="0.8", lw=0.8)
        rot = branches[:, ir]
        ax.plot(rot.real, rot.imag, "-", color="tab:purple", lw=1.0, label="rotor mode",
                gid="locus:rotor")
        lam = branches[:, ip]
        ax.plot(lam.real, lam.imag, "-", color="tab:orange", lw=1.8,
                label="platform mode (followed)", gid="locus:platform")
        ax.plot(lam.real[-1], lam.imag[-1], ">", color="tab:orange", ms=6,
                label="largest k_beta of the grid")
        ax.plot(lam.real[k0], lam.imag[k0], "k*", ms=10, label="k_beta in DISCON.IN", zorder=4)
        z0 = int(np.argmin(np.abs(rl.k_beta)))
        ax.plot(lam.real[z0], lam.imag[z0], "ko", mfc="none", ms=7, label="k_beta = 0",
                zorder=4)
        xlim, ylim = _zoom(np.concatenate([lam, rot]))
        ax.set_xlim(*xlim)
        ax.set_ylim(max(ylim[0], -0.02), ylim[1])
        ax.axvline(0.0, color="0.4", lw=0.8)
        ax.locator_params(nbins=5)
        bx.locator_params(nbins=5)
        ax.set_xlabel("Re λ [1/s]")
        ax.set_ylabel("Im λ [rad/s]")
        ax.set_title(f"v = {data.col('wind_speed')[i]:g} m/s")
        ax.grid(True, alpha=0.3)
        lo, hi = rl.stable_interval
        if np.isfinite(lo) or np.isfinite(hi):
            a = lo if np.isfinite(lo) else rl.k_beta.min()
            b = hi if np.isfinite(hi) else rl.k_beta.max()
            bx.axvspan(a, b, color="tab:green", alpha=0.15, lw=0, label="stable k_beta")
            bx.set_title(f"stable for k_beta in ({lo:.3g}, {hi:.3g}) s", fontsize=8)
        else:
            bx.set_title("no stable k_beta", fontsize=8)
        with np.errstate(invalid="ignore", divide="ignore"):
            zeta = -lam.real / np.abs(lam)
        bx.plot(rl.k_beta, zeta, "-", color="tab:orange", lw=1.6,
                label="real loop (followed mode)", gid="locus:zeta")
        bx.plot(rl.k_beta, rl.zeta_plt_decoupled, "--", color="tab:blue",
                label="paper's formula", gid="locus:formula")
        bx.axvline(rl.k_beta_tuned, color="k", lw=1, label="k_beta in DISCON.IN")
        bx.axhline(0.0, color="0.5", lw=0.8)
        _zeta_limits(bx, zeta, rl.zeta_plt_decoupled)
        bx.set_xlabel("k_beta [s]")
        bx.set_ylabel("platform damping ratio [-]")
        bx.grid(True, alpha=0.3)
    if loci:  # one legend per row (the same entries in every panel)
        fig.legend(*axes[0][0].get_legend_handles_labels(), loc="upper right", ncol=5,
                   fontsize=7, bbox_to_anchor=(0.98, 0.955), frameon=False)
        fig.legend(*axes[1][0].get_legend_handles_labels(), loc="upper right", ncol=5,
                   fontsize=7, bbox_to_anchor=(0.98, 0.475), frameon=False)
    fig.suptitle(f"{data.name}: platform mode against k_beta, {loop_name(data)} (other "
                 "gains and filters as in the file)", x=0.02, ha="left")
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.08, top=0.88, wspace=0.3,
                        hspace=0.42)
    return fig


def draw_bode(fig, data, points=None):
    """Figure 3: |φ/w| normalised by the static gain, coupled (solid) and the paper's G_plt
    (dashed), at up to three above-rated points, I_damped shaded.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    data : FigureData
    points : list of int, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    points = locus_points(data) if points is None else list(points)
    bodes = figure_responses(data, "bode", points)
    labels = [f"v = {data.col('wind_speed')[i]:g} m/s" for i in points]
    return _draw_bode(fig, bodes, labels, f"{data.name}: platform pitch per wave input, "
                      f"{loop_name(data)} (solid) and the paper's G_plt (dashed)")


def _draw_bode(fig, bodes, labels, title):
    n = max(len(bodes), 1)
    _begin(fig, (4.2 * n, 4.2))
    axes = fig.subplots(1, n, squeeze=False, sharey=True)
    for ax, bode, label in zip(axes[0], bodes, labels):
        ax.axvspan(*bode.band, color="gold", alpha=0.3, lw=0, label="I_damped")
        for j, k in enumerate(bode.k_beta):
            color = f"C{j}"
            stable = bode.stable is None or bool(bode.stable[j])
            ax.loglog(bode.frequency, np.abs(bode.coupled[j]) / bode.static_gain,
                      "-" if stable else ":", color=color, lw=1.5 if stable else 2.0,
                      label=f"coupled, k_beta = {k:.3g} s"
                            + ("" if stable else ": UNSTABLE loop, no steady response"),
                      gid=f"bode:coupled:{j}:{'stable' if stable else 'unstable'}")
            ax.loglog(bode.frequency, np.abs(bode.decoupled[j]) / bode.static_gain, "--",
                      color=color, label=f"G_plt, ζ = {bode.zeta_decoupled[j]:.3g}")
        ax.axvline(bode.nu_plt, color="0.5", lw=0.8)
        ax.set_xlabel("ω [rad/s]")
        ax.set_title(label)
        ax.grid(True, which="major", alpha=0.3)
        from matplotlib.ticker import FuncFormatter, NullLocator

        plain = FuncFormatter(lambda v, _: f"{v:g}")  # no mathtext 10^k labels: much faster
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_locator(NullLocator())
            axis.set_major_formatter(plain)
        ax.legend(fontsize=7, loc="lower left")
    axes[0][0].set_ylabel("|φ/w| · K_t / (dTaw/dw)  [-]")
    fig.suptitle(title)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.12, top=0.86, wspace=0.08)
    return fig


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
    with figure_style():
        fig = new_figure((8.0, 9.0))
        axes = fig.subplots(4, 1, sharex=True)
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
        fig.subplots_adjust(left=0.13, right=0.97, bottom=0.06, top=0.94, hspace=0.12)
        return save_figure(fig, path)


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
    n = max(len(items), 1)
    with figure_style():
        fig = new_figure((2.9 * n, 7.5))
        axes = fig.subplots(3, n, squeeze=False, sharex=True)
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
        fig.subplots_adjust(left=0.6 / (2.9 * n) + 0.02, right=0.99, bottom=0.07, top=0.87,
                            wspace=0.45, hspace=0.12)
        return save_figure(fig, path)


#: The figure functions of :func:`write_plots`, by :data:`FIGURES` key.
DRAW = {"gain_schedules": draw_gain_schedules, "damping": draw_damping, "bode": draw_bode,
        "pole_zero": draw_pole_zero, "root_locus": draw_root_locus}
#: Figures that need the case's plant (skipped when a folder is plotted without its case).
NEEDS_PLANT = ("bode", "pole_zero", "root_locus")


def figure_paths(outdir, keys=None):
    """The PNG paths :func:`write_plots` writes into ``outdir``, in order.

    Parameters
    ----------
    outdir : str or Path
    keys : list of str, optional
        :data:`FIGURES` keys (default all).

    Returns
    -------
    list of Path
    """
    keys = list(FIGURES) if keys is None else keys
    return [Path(outdir) / FIGURES[k][0] for k in keys]


def _draw_png(data, keys, points) -> list:
    """Draw the figures ``keys`` on one reused Agg figure; their PNG bytes."""
    out = []
    with figure_style():
        fig = new_figure()
        for key in keys:
            draw = DRAW[key]
            if key in ("bode", "root_locus"):
                draw(fig, data, points)
            else:
                draw(fig, data)
            out.append(figure_png(fig))
        _begin(fig, FIGSIZE)
    return out


def write_plots(data, outdir, force=False, points=None) -> list:
    """Write the figures of a tuning into ``outdir``.

    Parameters
    ----------
    data : FigureData or TuningResult
        A TuningResult is drawn through
        :func:`~fowt_tune.outputs.figure_data.result_figure_data` (its own schedule.csv;
        no reference).
    outdir : str or Path
        Created if missing.
    force : bool
        Overwrite existing PNGs (otherwise refuse before writing anything).
    points : list of int, optional
        Rows of the Bode and root-locus figures; default
        :func:`~fowt_tune.outputs.figure_data.locus_points`.

    Returns
    -------
    list of Path
        Written files, in the order of :data:`FIGURES` (the plant's figures only when
        ``data.plant`` is known).

    Raises
    ------
    InputError
        A PNG exists and ``force`` is not set, or matplotlib is missing.
    """
    from .files import write_outputs

    return write_outputs(render_plots(data, outdir, force=force, points=points), force=force)


def render_plots(data, outdir, force=False, points=None) -> dict:
    """The figures of a tuning as PNG bytes, for the command to write with its other files
    in one :func:`fowt_tune.outputs.files.write_outputs` (all staged, then renamed: an
    interrupted command leaves no figure without its DISCON.IN).

    Parameters
    ----------
    data, outdir, force, points
        As for :func:`write_plots`.

    Returns
    -------
    dict of Path -> bytes
        In the order of :data:`FIGURES`.

    Raises
    ------
    InputError
        A PNG exists and ``force`` is not set, or matplotlib is missing.
    """
    if not isinstance(data, FigureData):
        data = result_figure_data(data, reference=False)
    keys = [k for k in FIGURES if data.plant is not None or k not in NEEDS_PLANT]
    outdir = Path(outdir)
    paths = figure_paths(outdir, keys)
    for path in paths:
        if path.is_dir():
            raise InputError("is a folder, expected a file path", path=path)
        if path.exists() and not force:
            raise InputError("exists already; use --force to overwrite it", path=path)
    require_matplotlib()  # fail early, before anything is written
    points = locus_points(data) if points is None else list(points)
    return dict(zip(paths, _draw_png(data, keys, points)))


def figure_link(path, outdir) -> str:
    """How report.md links a figure: its path relative to ``outdir``, with ``/``.

    Parameters
    ----------
    path : str or Path
        The figure.
    outdir : str or Path
        The report's folder.

    Returns
    -------
    str
    """
    try:
        rel = os.path.relpath(Path(path), Path(outdir))
    except ValueError:
        rel = str(path)
    return rel.replace(os.sep, "/")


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
        rel = figure_link(path, outdir)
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
