"""The files of ``fowt-tune optimize``: DISCON.IN, pareto.csv, attribution.csv, pareto.png,
report.md.

- ``DISCON.IN``: the template with the chosen design's values patched in
  (:func:`fowt_tune.rosco.writer.patch_template`: every other line as the template's), a
  first comment line naming the command, and the template's rotor performance file copied
  beside it.
- ``pareto.csv``: one row per feasible non-dominated design (lifetime tower DEL against
  platform-pitch std), then the ``baseline``, ``recommended`` and ``chosen`` rows; objectives,
  the worst-point overspeed margin and Ms, and the design parameters; ``#`` lines with the
  provenance (commit, template and baseline sha256, package versions).
- ``attribution.csv``: what each design group buys
  (:func:`fowt_tune.tuning.optimize.group_steps`): the baseline file with one group of DISCON
  entries moved alone to the chosen file's values, the chosen file with one group put back,
  and both files; the predicted lifetime figures and their changes against the baseline.
- ``pareto.png``: DEL against platform-pitch std, coloured by the overspeed margin, with the
  baseline, the recommended tuning and the chosen design marked.
- ``report.md``: the settings, the constraints and their values, what moved (parameters and
  per-wind-speed predictions against the baseline), the attribution of the objective to the
  design groups, the gate's verdict, and the time against the OpenFAST flights the same
  search would need.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

#: pareto.csv columns after the label: name -> unit.
PARETO_COLUMNS = {
    "archive_index": "-", "generation": "-", "lifetime_tower_del_m4": "N.m",
    "platform_pitch_std": "rad", "pitch_travel_rate": "rad/s", "overspeed_margin": "-",
    "ms_max": "-",
}
#: One 700-s OpenFAST flight on this class of machine (campaign README: 9-22 min). [s]
OPENFAST_FLIGHT_SECONDS = 15 * 60.0
#: Seeds per wind speed a flown search would need (the campaign's). [-]
OPENFAST_SEEDS = 3


def overspeed_margin(pred, base):
    """Worst-point margin to the overspeed constraint: 1 − max_i Ω_max,i/(1.02·Ω_max,base,i).

    Parameters
    ----------
    pred, base : dict
        Predictions (``rotor_speed_max`` [rad/s]).

    Returns
    -------
    float
        > 0: within the constraint. [-]
    """
    from ..tuning.optimize import OVERSPEED_MARGIN

    ratio = np.asarray(pred["rotor_speed_max"], float) / (
        np.asarray(base["rotor_speed_max"], float) * (1.0 + OVERSPEED_MARGIN))
    return float(1.0 - np.max(ratio)) if np.all(np.isfinite(ratio)) else math.nan


def _row(label, index, generation, f, pred, base, values):
    return {"label": label, "archive_index": index, "generation": generation,
            "lifetime_tower_del_m4": f[0], "platform_pitch_std": f[1],
            "pitch_travel_rate": f[2], "overspeed_margin": overspeed_margin(pred, base),
            "ms_max": float(np.nanmax(pred["ms"])) if np.any(np.isfinite(pred["ms"]))
            else math.nan, **values}


def pareto_rows(result, recommended=None) -> list:
    """The rows of pareto.csv (module docstring).

    Parameters
    ----------
    result : fowt_tune.tuning.optimize.Result
    recommended : dict, optional
        Predictions of the recommended tuning.

    Returns
    -------
    list of dict
    """
    from ..tuning.optimize import objectives

    a, space = result.archive, result.problem.space
    blank = {n: math.nan for n in space.names}
    rows = [_row("front", int(i), a.generation[i], a.F[i], a.predictions[i], result.baseline,
                 space.values(a.X[i])) for i in result.front]
    rows.append(_row("baseline", -1, -1, objectives(result.baseline, result.weights),
                     result.baseline, result.baseline, blank))
    if recommended is not None:
        rows.append(_row("recommended", -1, -1, objectives(recommended, result.weights),
                         recommended, result.baseline, blank))
    if result.best is not None:
        i = result.best
        rows.append(_row("chosen", i, a.generation[i], a.F[i], a.predictions[i],
                         result.baseline, space.values(a.X[i])))
    return rows


def render_pareto_csv(rows, provenance_lines) -> str:
    """pareto.csv text: ``#`` provenance lines, a ``# units:`` line, then the rows.

    Parameters
    ----------
    rows : list of dict
        :func:`pareto_rows`.
    provenance_lines : list of str

    Returns
    -------
    str
    """
    from .tables import csv_number

    names = ["label"] + list(PARETO_COLUMNS) + [k for k in rows[0] if k not in PARETO_COLUMNS
                                                 and k != "label"]
    units = ["-"] + list(PARETO_COLUMNS.values()) + ["" for _ in names[len(PARETO_COLUMNS) + 1:]]
    return _csv_text(provenance_lines, units, names,
                     [[str(r[n]) if isinstance(r[n], str) else csv_number(r[n]) for n in names]
                      for r in rows])


def _csv_text(provenance_lines, units, names, cells) -> str:
    """A csv of this module: ``#`` provenance lines, a ``# units:`` line, the header, rows.

    Parameters
    ----------
    provenance_lines : list of str
    units, names : list of str
    cells : list of list of str
        Formatted rows.

    Returns
    -------
    str
    """
    out = io.StringIO()
    for line in provenance_lines:
        out.write(f"# {line}\n")
    out.write("# units: " + ",".join(units) + "\n")
    out.write(",".join(names) + "\n")
    for row in cells:
        out.write(",".join(row) + "\n")
    return out.getvalue()


#: attribution.csv columns after step and group: name -> unit.
ATTRIBUTION_COLUMNS = {
    "lifetime_tower_del_m4": "N.m", "platform_pitch_std": "rad", "pitch_travel_rate": "rad/s",
    "mean_power": "W",
}
#: attribution.csv's figures: column -> :data:`fowt_tune.tuning.optimize.STEP_FIGURES` key.
_ATTRIBUTION_FIGURES = dict(zip(ATTRIBUTION_COLUMNS, ("del", "platform_pitch",
                                                      "pitch_travel", "mean_power")))
_ATTRIBUTION_RENAME = {f"{v}_change": f"{k}_change" for k, v in _ATTRIBUTION_FIGURES.items()}


def render_attribution_csv(rows, provenance_lines) -> str:
    """attribution.csv text: ``#`` provenance lines, a ``# units:`` line, then the rows.

    Parameters
    ----------
    rows : list of dict
        :func:`fowt_tune.tuning.optimize.group_steps`.
    provenance_lines : list of str

    Returns
    -------
    str
        Columns ``step``, ``group``, the figures (:data:`ATTRIBUTION_COLUMNS`) and their
        changes against the baseline (``<figure>_change`` [-]).
    """
    from .tables import csv_number

    figures = list(ATTRIBUTION_COLUMNS)
    names = ["step", "group"] + figures + [f"{f}_change" for f in figures]
    units = ["-", "-"] + list(ATTRIBUTION_COLUMNS.values()) + ["-"] * len(figures)
    cells = []
    for r in rows:
        values = ([r[_ATTRIBUTION_FIGURES[f]] for f in figures]
                  + [r[f"{_ATTRIBUTION_FIGURES[f]}_change"] for f in figures])
        cells.append([r["step"], f'"{r["group"]}"' if "," in r["group"] else r["group"]]
                     + [csv_number(v) for v in values])
    return _csv_text(provenance_lines, units, names, cells)


def attribution_markdown(table) -> str:
    """The attribution table of a README from attribution.csv (read with ``comment='#'``).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`render_attribution_csv`'s rows.

    Returns
    -------
    str
        A markdown table: per row, the change of the lifetime tower DEL (m = 4),
        platform-pitch std, pitch travel and mean power against the baseline, in percent.
    """
    label = {"baseline": "baseline file", "chosen": "chosen file (every group)"}
    lines = ["| step | group | tower DEL (m = 4) | platform-pitch std | pitch travel | "
             "mean power |", "|---|---|---|---|---|---|"]
    for r in table.itertuples(index=False):
        group = "" if not isinstance(r.group, str) else r.group
        step = label.get(r.step, {"alone": "moved alone", "all but": "all but"}.get(r.step,
                                                                                  r.step))
        lines.append(f"| {step} | {group} | " + " | ".join(
            f"{100.0 * getattr(r, f + '_change'):+.1f} %" for f in ATTRIBUTION_COLUMNS)
            + " |")
    return "\n".join(lines) + "\n"


def render_relaxed_csv(rows, wind_speed, provenance_lines) -> str:
    """relaxed.csv text: what each constraint costs (``#`` provenance, ``# units:``, rows).

    Parameters
    ----------
    rows : list of dict
        :func:`fowt_tune.tuning.optimize.relaxations`.
    wind_speed : array_like, shape (n,)
        The points. [m/s]
    provenance_lines : list of str

    Returns
    -------
    str
        Columns ``relaxed``, ``designs``, ``archive_index``, ``objective_change`` [-] and
        ``del_change_V<v>`` [-] per point.
    """
    from .tables import csv_number

    points = [f"del_change_V{v:g}" for v in np.asarray(wind_speed, float)]
    names = ["relaxed", "designs", "archive_index", "objective_change"] + points
    return _csv_text(provenance_lines, ["-"] * len(names), names,
                     [[r["relaxed"], str(r["designs"]), str(r["archive_index"]),
                       csv_number(r["objective_change"])]
                      + [csv_number(v) for v in r["del_change"]] for r in rows])


def relaxed_markdown(table, wind_speeds=None) -> str:
    """The "what the constraints cost" table of a README from relaxed.csv.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`render_relaxed_csv`'s rows (read with ``comment='#'``).
    wind_speeds : sequence of float, optional
        The points shown (default every point). [m/s]

    Returns
    -------
    str
        A markdown table: per relaxed constraint, the designs meeting the others, the best
        objective change and the lowest tower-DEL change at each point shown, in percent.
    """
    cols = [c for c in table.columns if c.startswith("del_change_V")]
    if wind_speeds is not None:
        cols = [f"del_change_V{v:g}" for v in wind_speeds]
    head = ["constraint dropped", "designs meeting the rest", "best objective"] + [
        f"lowest DEL at {c[len('del_change_V'):]} m/s" for c in cols]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def pct(v):
        return "–" if not np.isfinite(v) else f"{100.0 * v:+.1f} %"

    for r in table.itertuples(index=False):
        name = "none (the chosen file)" if r.relaxed == "none" else f"`{r.relaxed}`"
        lines.append(f"| {name} | {r.designs} | {pct(r.objective_change)} | "
                     + " | ".join(pct(getattr(r, c)) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def pareto_figure(rows) -> bytes:
    """pareto.png: DEL against platform-pitch std, coloured by the overspeed margin.

    Parameters
    ----------
    rows : list of dict
        :func:`pareto_rows`.

    Returns
    -------
    bytes
        The PNG.
    """
    from .plots import figure_style, new_figure

    with figure_style():
        fig = new_figure((7.0, 5.0))
        ax = fig.add_axes([0.11, 0.11, 0.72, 0.8])
        front = [r for r in rows if r["label"] == "front"]
        x = np.degrees([r["platform_pitch_std"] for r in front])
        y = np.array([r["lifetime_tower_del_m4"] for r in front]) / 1e6
        c = np.array([r["overspeed_margin"] for r in front]) * 100.0
        sc = ax.scatter(x, y, c=c, cmap="viridis", s=22, label="Pareto front (feasible)")
        cax = fig.add_axes([0.86, 0.11, 0.03, 0.8])
        fig.colorbar(sc, cax=cax, label="overspeed margin [%] (worst wind speed)")
        marks = {"baseline": ("*", "tab:red", "baseline (ROSCO's file)"),
                 "recommended": ("^", "tab:orange", "recommended (fixed target)"),
                 "chosen": ("o", "none", "chosen")}
        for r in rows:
            if r["label"] in marks:
                m, color, text = marks[r["label"]]
                ax.scatter([math.degrees(r["platform_pitch_std"])],
                           [r["lifetime_tower_del_m4"] / 1e6], marker=m, s=140,
                           facecolors=color, edgecolors="black", label=text, zorder=3)
        ax.set_xlabel("platform-pitch std, Weibull-weighted RMS [deg]")
        ax.set_ylabel("lifetime tower-base DEL, m = 4 [MN·m]")
        ax.set_title("fowt-tune optimize: predicted Pareto front")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", metadata={"Software": None})
    return buffer.getvalue()


def _fmt(x, digits=4):
    if isinstance(x, str):
        return x
    if x is None or not np.isfinite(x):
        return "—"
    return f"{x:.{digits}g}"


def render_report(result, *, recommended, attribution_rows, findings, elapsed, command,
                  provenance_lines, relaxed_rows=()) -> str:
    """report.md (module docstring).

    Parameters
    ----------
    result : fowt_tune.tuning.optimize.Result
    recommended : dict or None
        Predictions of the recommended tuning.
    attribution_rows : list of dict
        :func:`fowt_tune.tuning.optimize.group_steps` (empty: no attribution section).
    relaxed_rows : list of dict
        :func:`fowt_tune.tuning.optimize.relaxations` (empty: no such section).
    findings : list of fowt_tune.findings.Finding
        The gate of the written file.
    elapsed : float
        Wall time of the search. [s]
    command : str
    provenance_lines : list of str

    Returns
    -------
    str
    """
    from ..tuning.optimize import (CONSTRAINTS, MS_LIMIT, OBJECTIVES, OVERSPEED_MARGIN,
                                   OVERSPEED_OF_RATED, PITCH_TRAVEL_MARGIN, POWER_TOLERANCE,
                                   objectives)

    s, a = result.settings, result.archive
    wind = result.problem.wind_speed
    bw = s.bandwidth(result.problem.model)
    lines = ["# fowt-tune optimize", "", f"`{command}`", ""]
    lines += [f"- {p}" for p in provenance_lines]
    lines += ["", "## Search", "",
              f"pymoo NSGA-II, population {s.population}, {s.generations} generations, seed "
              f"{s.seed}: {result.evaluations} designs evaluated in {elapsed:.1f} s. "
              f"Objective: `{s.objective}` ({OBJECTIVES[s.objective][0]}); IEC class "
              f"{s.iec_class} (Rayleigh), turbulence {s.turbulence}. Predictions: "
              f"`fowt_tune.tuning.predict` on the case's {result.problem.model} plant. The "
              f"same search flown in OpenFAST would need {result.evaluations} designs × "
              f"{len(wind)} wind speeds × {OPENFAST_SEEDS} seeds = "
              f"{result.evaluations * len(wind) * OPENFAST_SEEDS:,} flights of 700 s, "
              f"about {result.evaluations * len(wind) * OPENFAST_SEEDS * OPENFAST_FLIGHT_SECONDS / 3600.0:,.0f}"
              " core-hours at 15 min each.", "",
              "Constraints (g <= 0 at every above-rated wind speed): stable; speed-loop "
              f"sensitivity peak Ms <= {MS_LIMIT:g}; max rotor speed <= baseline + "
              f"{100 * OVERSPEED_MARGIN:g} % and <= {100 * OVERSPEED_OF_RATED:g} % of rated; "
              "platform-pitch std <= baseline; mean power within "
              f"±{100 * POWER_TOLERANCE:g} %; pitch travel <= baseline + "
              f"{100 * PITCH_TRAVEL_MARGIN:g} %"
              + ("; tower DEL <= baseline" if s.del_each else "")
              + (f"; speed-loop bandwidth >= {bw:g} × baseline's" if bw > 0 else "")
              + ".", ""]
    if result.best is None:
        G = np.array(a.G)
        lines += ["**No design met every constraint.** Smallest violation of each constraint "
                  "over all designs:", "", "| constraint | smallest g |", "|---|---|"]
        lines += [f"| {n} | {_fmt(v)} |" for n, v in zip(CONSTRAINTS, G.min(axis=0))]
        return "\n".join(lines) + "\n"
    best = a.predictions[result.best]
    f_best, f_base = a.F[result.best], objectives(result.baseline, result.weights)
    lines += ["## Result (predicted)", "",
              "| objective | baseline | chosen | change |" +
              (" recommended |" if recommended is not None else ""),
              "|---|---|---|---|" + ("---|" if recommended is not None else "")]
    f_rec = objectives(recommended, result.weights) if recommended is not None else None
    for k, name in enumerate(OBJECTIVES):
        row = (f"| {name} | {_fmt(f_base[k])} | {_fmt(f_best[k])} | "
               f"{100 * (f_best[k] / f_base[k] - 1):+.1f} % |")
        if f_rec is not None:
            row += f" {_fmt(f_rec[k])} |"
        lines.append(row)
    lines += ["", "Per wind speed, chosen against baseline (predicted):", "",
              "| wind [m/s] | weight | tower DEL m=4 | platform-pitch std | max rotor speed | "
              "mean power | pitch travel | speed-loop bandwidth | Ms chosen | Ms baseline |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    w = result.weights / result.weights.sum()
    for i, u in enumerate(wind):
        def ch(key):
            return f"{100 * (best[key][i] / result.baseline[key][i] - 1):+.1f} %"
        lines.append(f"| {u:g} | {w[i]:.3f} | {ch('tower_del_m4')} | "
                     f"{ch('platform_pitch_std')} | {ch('rotor_speed_max')} | "
                     f"{ch('mean_power')} | {ch('pitch_travel_rate')} | "
                     f"{ch('speed_loop_bandwidth')} | {_fmt(best['ms'][i], 3)} | "
                     f"{_fmt(result.baseline['ms'][i], 3)} |")
    space = result.problem.space
    default = space.values(space.default(result.problem.template))
    chosen = space.values(a.X[result.best])
    lines += ["", "## What moved", "",
              "| parameter | meaning | unit | default (baseline's) | chosen | bounds |",
              "|---|---|---|---|---|---|"]
    for p in space.parameters:
        lines.append(f"| `{p.name}` | {p.meaning} | {p.unit} | {_fmt(default[p.name])} | "
                     f"{_fmt(chosen[p.name])} | {_fmt(p.lower)} … {_fmt(p.upper)} |")
    if attribution_rows:
        import pandas as pd

        lines += ["", "## Attribution", "",
                  "Each group of DISCON entries moved alone from the baseline file to the "
                  "chosen file's values, and the chosen file with each group put back to the "
                  "baseline's (predicted lifetime figures against the baseline; also in "
                  "attribution.csv):", "", attribution_markdown(pd.DataFrame(attribution_rows)
                                                      .rename(columns=_ATTRIBUTION_RENAME))]
    if relaxed_rows:
        import pandas as pd

        text = render_relaxed_csv(relaxed_rows, result.problem.wind_speed, [])
        table = pd.read_csv(io.StringIO(text), comment="#")
        lines += ["", "## What the constraints cost", "",
                  "Per constraint, the evaluated design of lowest objective among those "
                  "meeting every other constraint, and per wind speed the lowest predicted "
                  "tower DEL (m = 4) among them, against the baseline (also in "
                  "relaxed.csv):", "", relaxed_markdown(table)]
    lines += ["", "## Gate of the written DISCON.IN", ""]
    errors = [f for f in findings if f.severity == "error"]
    lines.append("passes (no error finding)" if not errors else
                 "**fails**: " + "; ".join(f"{f.code}: {f.message}" for f in errors))
    others = [f for f in findings if f.severity != "error"]
    lines += [f"- {f.severity} `{f.code}`: {f.message}" for f in others]
    return "\n".join(lines) + "\n"


def optimize_files(result, outdir, *, template_path, case, recommended, attribution_rows,
                   elapsed, command, provenance_lines, plots=True):
    """Render every file of an optimize run (nothing is written here).

    Parameters
    ----------
    result : fowt_tune.tuning.optimize.Result
        With a chosen design.
    outdir : Path
    template_path : Path
        The DISCON.IN the design is patched into.
    case : fowt_tune.inputs.case.Case
    recommended : dict or None
        Predictions of the recommended tuning.
    attribution_rows : list of dict
    elapsed : float
        [s]
    command : str
    provenance_lines : list of str
    plots : bool
        Render pareto.png (needs matplotlib).

    Returns
    -------
    files : dict of Path -> str or bytes
    findings : list of fowt_tune.findings.Finding
        The gate of the rendered DISCON.IN.
    """
    from ..inputs.errors import read_user_text
    from ..readers.discon import parse_discon
    from ..rosco.verify import gate
    from ..rosco.writer import patch_template
    from ..tuning.optimize import relaxations
    from .files import _perf_copy, _template_perf_file

    outdir = Path(outdir)
    discon_path = outdir / "DISCON.IN"
    text = read_user_text(template_path, "template DISCON.IN")
    source, perf_name = _template_perf_file(text, Path(template_path), case, discon_path,
                                            "copy")
    patched = patch_template(text, result.changes(), perf_name=perf_name, force=True)
    eol = "\r\n" if "\r\n" in text else "\n"
    patched = f"! {command}{eol}" + patched
    files = {discon_path: patched}
    copy = _perf_copy(source, outdir, perf_name, "copy")
    files.update(copy)
    staged = {target: Path(source) for target in copy}
    _, findings = gate(parse_discon(patched, discon_path), case, cp_file=source,
                       path=discon_path, staged=staged, as_frame=False)
    rows = pareto_rows(result, recommended)
    files[outdir / "pareto.csv"] = render_pareto_csv(rows, provenance_lines)
    if attribution_rows:
        files[outdir / "attribution.csv"] = render_attribution_csv(attribution_rows,
                                                                   provenance_lines)
    if plots:
        files[outdir / "pareto.png"] = pareto_figure(rows)
    relaxed = relaxations(result)
    files[outdir / "relaxed.csv"] = render_relaxed_csv(relaxed, result.problem.wind_speed,
                                                       provenance_lines)
    files[outdir / "report.md"] = render_report(
        result, recommended=recommended, attribution_rows=attribution_rows, findings=findings,
        elapsed=elapsed, command=command, provenance_lines=provenance_lines,
        relaxed_rows=relaxed)
    return files, findings
