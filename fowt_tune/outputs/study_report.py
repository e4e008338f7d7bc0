"""report.md of a design study (``fowt-tune batch``): what was varied, how many variants pass
the gate, the listed variants ranked, and a verdict naming the best one that passes.

Pure: the summary table, the study and the findings in, Markdown text out.
"""

from __future__ import annotations

import math
from collections import Counter

from .tables import summary_unit

#: Column of the default ranking (larger is better).
RANK_COLUMN = "zeta_plt_coupled_min"


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _value(value) -> str:
    if _missing(value):
        return "—"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{float(value):g}"
    if hasattr(value, "item"):  # numpy scalar
        return _value(value.item())
    return str(value).replace("|", "\\|")


def _values(values, shown=12) -> str:
    text = ", ".join(_value(v) for v in values[:shown])
    return text + (f", … ({len(values)} values)" if len(values) > shown else "")


def _fixed(value, digits: int) -> str:
    return "—" if _missing(value) else f"{float(value):.{digits}f}"


def ranked(table, sort_by=None, findings=None, *, strict=False, allow=()):
    """The listed variants in report order.

    Parameters
    ----------
    table : pandas.DataFrame
        The summary table as written to summary.csv.
    sort_by : str, optional
        The ``--sort-by`` column: the table is then already in its order.
    findings : dict of str -> list of fowt_tune.findings.Finding, optional
        Each analysed variant's findings: the clean passes first, then the passes whose
        platform damping is below the default floor (``damping_below_default_floor``),
        then the variants that fail or are invalid.
    strict : bool
        Warnings fail too (as the gate).
    allow : iterable of str
        Codes accepted on purpose.

    Returns
    -------
    pandas.DataFrame
        ``table`` itself when ``sort_by`` is given, else sorted by those tiers, then by
        ``zeta_plt_coupled_min`` descending (stable; variants without a value last).
    """
    if sort_by is not None:
        return table
    order = table.sort_values(RANK_COLUMN, ascending=False, kind="stable", na_position="last")
    if findings is None:
        return order
    states = gate_states(order, findings, strict=strict, allow=allow)
    low = {vid for vid, own in findings.items()
           if any(f.code == "damping_below_default_floor" for f in own)}
    tier = [0 if states[vid] == "pass" and vid not in low else
            1 if states[vid] == "pass" else 2 for vid in order["id"]]
    return order.assign(_tier=tier).sort_values("_tier", kind="stable").drop(columns="_tier")


def gate_states(table, findings, *, strict=False, allow=()) -> dict:
    """Whether each listed variant passes the gate, as ``fowt-tune batch`` exits on it.

    Parameters
    ----------
    table : pandas.DataFrame
        The listed summary rows (columns ``id``, ``status``).
    findings : dict of str -> list of fowt_tune.findings.Finding
        Each analysed variant's findings.
    strict : bool
        Warnings fail too.
    allow : iterable of str
        Codes accepted on purpose.

    Returns
    -------
    dict of str -> str
        ``pass``, ``fail`` (a blocking finding) or ``invalid`` (status not ok, no finding
        blocking), per variant id.
    """
    from ..findings import failed

    out = {}
    for vid, status in zip(table["id"], table["status"]):
        if vid in findings and failed(findings[vid], strict=strict, allow=allow):
            out[vid] = "fail"
        else:
            out[vid] = "pass" if status == "ok" else "invalid"
    return out


def _codes(vid, findings, strict, allow) -> str:
    from ..findings import blocking

    own = findings.get(vid, [])
    bad = {f.code for f in blocking(own, strict=strict, allow=allow)}
    return ", ".join(f"**{c}**" if c in bad else c for c in sorted({f.code for f in own})) \
        or "—"


def _gate_rule(strict, allow) -> str:
    rule = "an error finding fails" + (" and so does a warning (--strict)" if strict else "")
    if allow:
        rule += "; accepted on purpose (--allow): " + ", ".join(f"`{c}`" for c in allow)
    return rule


def study_report(table, study, findings, *, strict=False, allow=(), sort_by=None,
                 ascending=False, figure=None, written=True) -> str:
    """report.md of one ``fowt-tune batch`` run.

    Parameters
    ----------
    table : pandas.DataFrame
        The summary rows written to summary.csv (after ``--require-stable`` and
        ``--sort-by``); columns of :func:`fowt_tune.tuning.batch.summary_frame`.
    study : fowt_tune.inputs.study.Study
    findings : dict of str -> list of fowt_tune.findings.Finding
        Each analysed variant's findings (the gate of its DISCON.IN).
    strict : bool
        Warnings fail the gate too (``--strict``).
    allow : iterable of str
        Codes accepted on purpose (``--allow``).
    sort_by : str, optional
        The ``--sort-by`` column (the table is in its order); default: rank by
        ``zeta_plt_coupled_min``, descending.
    ascending : bool
        The ``--sort-by`` order (only named in the text).
    figure : str, optional
        A PNG beside report.md to link (relative name).
    written : bool
        Each variant's DISCON.IN was written (not ``--analysis-only``).

    Returns
    -------
    str
        The Markdown text (ends with a newline).
    """
    allow = tuple(allow)
    order = ranked(table, sort_by, findings, strict=strict, allow=allow)
    states = gate_states(order, findings, strict=strict, allow=allow)
    cases = ", ".join(f"`{c.path.name}` ({c.name})" for c in study.cases)
    lines = [f"# Study report: {study.path.name}", "",
             (f"Base case: {cases}. Mode `{study.mode}`, {len(study.variants)} variants. "
              "Gains in ROSCO's terms (DISCON.IN: PC_GS_KP, PC_GS_KI, Fl_Kp); per-variant "
              "values in summary.csv"
              + (", files in one folder per variant." if written else
                 " (--analysis-only: no variant files).")), ""]

    lines += ["## Varied fields", ""]
    if study.vary:
        lines += ["| field | unit | values |", "|---|---|---|"]
        lines += [f"| `{k}` | {summary_unit(k)} | {_values(values)} |"
                  for k, values in study.vary.items()]
    else:
        lines.append("None: the study runs its base case(s) as they are.")
    lines.append("")

    counts = Counter(states.values())
    hidden = len(study.variants) - len(order)
    lines += ["## Gate", "",
              f"- variants listed in summary.csv: {len(order)}"
              + (f" ({hidden} more hidden by --require-stable)" if hidden else ""),
              f"- analysed (status ok): {int((order['status'] == 'ok').sum())}",
              f"- invalid or failed (status not ok): {int((order['status'] != 'ok').sum())}",
              f"- failing the gate: {counts['fail']}",
              f"- passing the gate: {counts['pass']}",
              (f"- gate (as the exit code of `fowt-tune batch`): {_gate_rule(strict, allow)}; "
               "codes in docs/findings.md"), ""]

    how = (f"in summary.csv's order (--sort-by {sort_by}, "
           f"{'ascending' if ascending else 'descending'})" if sort_by is not None else
           "passing the gate first (those with platform damping below the default floor, "
           "`damping_below_default_floor`, after every clean pass), then failing; within "
           "each, by `zeta_plt_coupled_min`, the worst coupled platform damping ratio of the "
           "loop ROSCO runs, largest first")
    lines += ["## Ranking", "", f"Listed variants {how}. Blocking finding codes in bold.", ""]
    head = (["rank", "id", *(f"{k} [{summary_unit(k)}]" for k in study.vary), "status [-]",
             "gate [-]", "zeta_plt_coupled_min [-]", "at wind speed [m/s]", "n_unstable [-]",
             "largest \\|Fl_Kp\\| [s]", "k_beta_reachable [bool]", "finding codes [-]"])
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for rank, (_, row) in enumerate(order.iterrows(), start=1):
        n_unstable = row["n_unstable"]
        cells = [str(rank), f"`{row['id']}`", *(_value(row[k]) for k in study.vary),
                 str(row["status"]), states[row["id"]], _fixed(row[RANK_COLUMN], 4),
                 _value(row["zeta_plt_coupled_min_wind_speed"]),
                 "—" if _missing(n_unstable) else str(int(n_unstable)),
                 _value(row["max_abs_Fl_Kp"]), _value(row["k_beta_reachable"]),
                 _codes(row["id"], findings, strict, allow)]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    if figure:
        lines += [f"![zeta_plt_coupled_min of each variant]({figure})", ""]

    lines += ["## Verdict", "", _verdict(order, states, study, findings, strict, allow, written),
              ""]
    return "\n".join(lines)


def _verdict(order, states, study, findings, strict, allow, written) -> str:
    from ..findings import blocking

    if order.empty:
        return "No variant is listed in summary.csv: nothing to choose from."
    passing = [vid for vid in order["id"] if states[vid] == "pass"]
    n = len(order)
    if passing:
        row = order[order["id"] == passing[0]].iloc[0]
        rank = list(order["id"]).index(passing[0]) + 1
        values = _label(order, passing[0], study)
        text = (f"**`{passing[0]}`** ({values}) is the best variant that "
                f"passes the gate (rank {rank}; {len(passing)} of {n} listed variants pass): "
                f"zeta_plt_coupled_min = {_fixed(row[RANK_COLUMN], 4)} at "
                f"{_value(row['zeta_plt_coupled_min_wind_speed'])} m/s, "
                f"largest |Fl_Kp| = {_value(row['max_abs_Fl_Kp'])} s"
                + (f", its DISCON.IN is `{passing[0]}/DISCON.IN`." if written else "."))
        above = []
        for vid in list(order["id"])[:rank - 1][:3]:
            codes = sorted({f.code for f in blocking(findings.get(vid, []), strict=strict,
                                                     allow=allow)})
            above.append(f"`{vid}` ({_label(order, vid, study)}: "
                         f"{', '.join(codes) or 'invalid'})")
        if above:
            more = f" and {rank - 1 - len(above)} more" if rank - 1 > len(above) else ""
            text += f" Ranked above it but failing: {', '.join(above)}{more}."
        return text
    tally = Counter()
    for vid in order["id"]:
        tally.update({f.code for f in blocking(findings.get(vid, []), strict=strict,
                                                allow=allow)})
    text = f"**No listed variant passes the gate** ({n} listed)."
    if tally:
        top = sorted(tally.items(), key=lambda item: (-item[1], item[0]))[:3]
        common = ", ".join(f"`{code}` ({k} of {n})" for code, k in top)
        text += f" Most common blocking codes: {common}."
    invalid = order[order["status"] != "ok"]
    if len(invalid):
        first = str(invalid.iloc[0]["error"]).replace("|", "\\|")
        vid = invalid.iloc[0]["id"]
        text += (f" {len(invalid)} invalid or failed (e.g. `{vid}`, "
                 f"{_label(order, vid, study)}: {first}).")
    return text


def _label(order, vid, study) -> str:
    """The varied values of variant ``vid`` as text (its row of the table)."""
    row = order[order["id"] == vid].iloc[0]
    return ", ".join(f"{k} = {_value(row[k])}" for k in study.vary) or "the base case"
