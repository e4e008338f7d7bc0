"""The design-review sections of report.md: the file's values next to ours, the findings with
their codes, ROSCO's own tuning of the turbine side by side, and a verdict (issue 17).

Everything here is read from what is written: the DISCON.IN text as parsed back
(:mod:`fowt_tune.readers.discon`), the gains as ROSCO interpolates them
(:func:`fowt_tune.core.rosco_loop.scheduled_gains`) and the one list of findings of the gate
(:func:`fowt_tune.rosco.verify.gate`), the same list the DISCON.IN header prints.
"""

from __future__ import annotations

import numpy as np

from .reference import SHIPPED_NAME

#: DISCON.IN filter and actuator parameters shown in the report (as written).
FILTER_NAMES = ("F_LPFType", "F_LPFCornerFreq", "F_LPFDamping", "F_NumNotchFilts",
                "F_NotchFreqs", "F_NotchBetaNum", "F_NotchBetaDen", "F_GenSpdNotch_N",
                "F_GenSpdNotch_Ind", "F_TwrTopNotch_N", "F_TwrTopNotch_Ind", "F_FlCornerFreq",
                "F_FlHighPassFreq", "F_FlpCornerFreq", "Fl_Mode", "PA_Mode", "PA_CornerFreq",
                "PA_Damping")
#: Units of :data:`FILTER_NAMES` (ROSCO's, SI).
FILTER_UNITS = {"F_LPFCornerFreq": "rad/s", "F_NotchFreqs": "rad/s", "F_FlCornerFreq":
                "rad/s, -", "F_FlHighPassFreq": "rad/s", "F_FlpCornerFreq": "rad/s, -",
                "PA_CornerFreq": "rad/s", "F_LPFDamping": "-", "F_NotchBetaNum": "-",
                "F_NotchBetaDen": "-", "PA_Damping": "-"}


def _fmt(value, fmt="{:.4g}"):
    if value is None:
        return "–"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (tuple, list, np.ndarray)):
        return ", ".join(_fmt(v, fmt) for v in value) if len(value) else "–"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, float) and not np.isfinite(value):
        return "–" if np.isnan(value) else ("∞" if value > 0 else "−∞")
    return fmt.format(value)


def written_gains(disc, points):
    """The gains as written in ``disc`` at each operating point, as ROSCO reads them.

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
    points : fowt_tune.inputs.table.OperatingPoints

    Returns
    -------
    dict of str -> numpy.ndarray
        PC_GS_KP [s], PC_GS_KI [-] (interpolated in blade pitch), Fl_Kp [s] (in wind speed).
    """
    from ..core.rosco_loop import scheduled_gains

    kp, ki, fl = scheduled_gains(disc, points.pitch, points.wind_speed)
    return {"PC_GS_KP": np.asarray(kp, float), "PC_GS_KI": np.asarray(ki, float),
            "Fl_Kp": np.asarray(fl, float)}


def values_section(result, disc, reference=None) -> list:
    """'DISCON.IN as written' table: the file's PC_GS_KP, PC_GS_KI, Fl_Kp at each
    above-rated point next to our k_P, k_I, k_beta, and the real-loop damping; ROSCO's
    shipped tuning beside them when known; the filters as written.

    Parameters
    ----------
    result : TuningResult
    disc : fowt_tune.readers.discon.DisconFile
        The DISCON.IN as written.
    reference : fowt_tune.outputs.reference.Reference, optional

    Returns
    -------
    list of str
        Markdown lines.
    """
    f = result.columns
    above = np.flatnonzero(np.asarray(f["above_rated"], bool))
    values = written_gains(disc, result.points)
    ref = None
    if reference is not None:
        ref = reference
        ref_values = written_gains(reference.values, result.points)
    head = ["v [m/s]", "PC_GS_KP [s] (file)", "k_P [s]", "PC_GS_KI [-] (file)", "k_I [-]",
            "Fl_Kp [s] (file)", "k_beta [s]", "ζ_plt real loop", "stable"]
    shipped = ref is not None and reference.path.name == SHIPPED_NAME
    who = "ROSCO" if shipped else "reference"
    if ref is not None:
        head += [f"{who} PC_GS_KP [s]", f"{who} PC_GS_KI [-]", f"{who} Fl_Kp [s]",
                 f"{who} ζ_plt real loop", f"{who} stable"]
    out = [VALUES_HEADING, "",
           "The file's values at each pitch-controlled point as ROSCO interpolates them "
           "(PC_GS_* in blade pitch, Fl_Kp in its wind-speed estimate), beside our k_P, k_I, "
           "k_beta (PC_GS_KP = −k_P, PC_GS_KI = −k_I, Fl_Kp = −k_beta)"
           + ((f", and ROSCO's own tuning of this turbine (`{reference.path.name}`)" if shipped
               else f", and the reference `{reference.path}`") + " flown on the same plant "
              "and loop model" if ref is not None else "") + ".", "",
           "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in above:
        w = float(f["wind_speed"][i])
        cells = [_fmt(w, "{:g}"), _fmt(values["PC_GS_KP"][i]), _fmt(float(f["k_P"][i])),
                 _fmt(values["PC_GS_KI"][i]), _fmt(float(f["k_I"][i])),
                 _fmt(values["Fl_Kp"][i]), _fmt(float(f["k_beta"][i])),
                 _fmt(float(f["zeta_plt_coupled"][i])), _fmt(bool(f["stable"][i]))]
        if ref is not None:
            zeta_ref, stable_ref = ref.at(w, "zeta_plt_coupled"), ref.at(w, "stable")
            cells += [_fmt(ref_values["PC_GS_KP"][i]), _fmt(ref_values["PC_GS_KI"][i]),
                      _fmt(ref_values["Fl_Kp"][i]),
                      _fmt(None if zeta_ref is None else float(zeta_ref)),
                      _fmt(None if stable_ref is None else bool(stable_ref))]
        out.append("| " + " | ".join(cells) + " |")
    out += ["", "### Filters and actuator (as written)", "",
            "| parameter | unit | this DISCON.IN |" + ((" ROSCO's file |" if shipped else
                                                       " reference |") if ref is not None
                                                      else ""),
            "|---|---|---|" + ("---|" if ref is not None else "")]
    for name in FILTER_NAMES:
        ours = disc.get(name)
        theirs = reference.values.get(name) if ref is not None else None
        if ours is None and theirs is None:
            continue
        row = f"| {name} | {FILTER_UNITS.get(name, '-')} | {_fmt(ours, '{:.6g}')} |"
        if ref is not None:
            row += f" {_fmt(theirs, '{:.6g}')} |"
        out.append(row)
    out.append("")
    return out


#: Heading of :func:`values_section` in report.md.
VALUES_HEADING = "## DISCON.IN as written, next to our gains"


def replace_values_section(report_text: str, section: list, before: str = "") -> str:
    """report.md with its :func:`values_section` replaced by ``section`` (``plot
    --reference``: the table then has the reference's columns).

    Parameters
    ----------
    report_text : str
        A report.md of ``fowt-tune schedule``.
    section : list of str
        The new section's lines (:func:`values_section`).
    before : str, optional
        Where a report without the section gets it: before this text (e.g. the figures
        section's marker), else at the end.

    Returns
    -------
    str
        The section replaces the old one up to the next ``## `` heading.
    """
    text = "\n".join(section).rstrip("\n") + "\n\n"
    start = report_text.find(VALUES_HEADING)
    if start < 0:
        start = report_text.find(before) if before else -1
        start = len(report_text) if start < 0 else start
        end = start
    else:
        end = report_text.find("\n## ", start + len(VALUES_HEADING))
        end = len(report_text) if end < 0 else end + 1
    return report_text[:start] + text + report_text[end:]


def findings_section(findings) -> list:
    """The gate's findings with their codes (the list the DISCON.IN header prints).

    Parameters
    ----------
    findings : list of fowt_tune.findings.Finding

    Returns
    -------
    list of str
    """
    from ..findings import sort_findings

    out = ["## Findings", "",
           "The gate's findings on the DISCON.IN as written (`fowt-tune check --case` reports the "
           "same; codes in docs/findings.md; the DISCON.IN header lists the same codes).", ""]
    if not findings:
        return out + ["None.", ""]
    for d in sort_findings(findings):
        ws = getattr(d, "wind_speeds", ()) or ()
        where = (f" (at {', '.join(f'{w:g}' for w in ws)} m/s)"
                 if len(ws) and "m/s" not in d.message else "")
        out.append(f"- **{d.severity}** `{d.code}`: {d.message}{where}")
    return out + [""]


def unstable_reasons(result) -> list:
    """Why an above-rated point has no stable k_beta (one line per such point).

    Parameters
    ----------
    result : TuningResult

    Returns
    -------
    list of str
    """
    f = result.columns
    out = []
    above = np.asarray(f["above_rated"], bool)
    lo = np.asarray(f.get("k_beta_stable_min", np.full(above.shape, np.nan)), float)
    hi = np.asarray(f.get("k_beta_stable_max", np.full(above.shape, np.nan)), float)
    for i in np.flatnonzero(above & np.isnan(lo) & np.isnan(hi)):
        zp, zr = float(f["zeta_plt_coupled"][i]), float(f["zeta_rot_coupled"][i])
        which = ("the platform mode" if zp < 0 else "the rotor-speed mode" if zr < 0
                 else "a filter or actuator mode")
        out.append(f"- {float(f['wind_speed'][i]):g} m/s: no Fl_Kp stabilises the loop ROSCO "
                   f"runs with PC_GS_KP = {-float(f['k_P'][i]):.4g} s, PC_GS_KI = "
                   f"{-float(f['k_I'][i]):.4g} and these filters; at the written Fl_Kp "
                   f"{which} is unstable (ζ_plt = {zp:.3g}, ζ_rot = {zr:.3g}, largest Re λ = "
                   f"{float(f['max_real_eig'][i]):.3g} 1/s). The speed loop itself must change "
                   "(slower nu_rot, other filters), not k_beta.")
    return out


def verdict_section(result, findings, reference=None) -> list:
    """A one-paragraph verdict: does the file pass the gate, how much platform damping above
    rated against the target, and against ROSCO's own tuning.

    Parameters
    ----------
    result : TuningResult
    findings : list of fowt_tune.findings.Finding
    reference : Reference, optional

    Returns
    -------
    list of str
    """
    from ..findings import failed

    f = result.columns
    above = np.asarray(f["above_rated"], bool)
    ws = np.asarray(f["wind_speed"], float)[above]
    stable = np.asarray(f["stable"], bool)[above]
    zeta = np.asarray(f["zeta_plt_coupled"], float)[above]
    target = np.asarray(f.get("zeta_plt_target", np.full(above.shape, np.nan)), float)[above]
    errors = sorted({d.code for d in findings if d.severity == "error"})
    warnings = sorted({d.code for d in findings if d.severity == "warning"})
    parts = [("**Verdict: the DISCON.IN passes the gate**" if not failed(findings) else
              "**Verdict: the DISCON.IN FAILS the gate**")
             + (f" (errors: {', '.join(f'`{c}`' for c in errors)})" if errors else "")
             + (f"; warnings: {', '.join(f'`{c}`' for c in warnings)}" if warnings else "")
             + "."]
    if ws.size:
        n_ok = int(stable.sum())
        unstable = ws[~stable]
        parts.append(f"ROSCO's loop with this file is stable at {n_ok} of {ws.size} "
                     "pitch-controlled points"
                     + (f" (unstable at {', '.join(f'{w:g}' for w in unstable)} m/s)"
                        if unstable.size else "") + ".")
        from ..findings import FLOOR_TOLERANCE
        from ..tuning.diagnostics import extreme
        from ..tuning.schedule import zeta_plt_floor

        lowest, at = extreme(zeta, ws)
        parts.append(f"Its platform damping above rated is ζ_plt = {lowest:.3g} (at {at}) to "
                     f"{np.nanmax(zeta):.3g}")
        floor = zeta_plt_floor(result.case)
        below = ~(zeta >= floor - FLOOR_TOLERANCE)
        has_target = np.isfinite(target)
        if below.any():
            parts[-1] += (f", below the floor {floor:g} at "
                          f"{', '.join(f'{w:g}' for w in ws[below])} m/s")
        elif has_target.any():
            from ..findings import DAMPING_TOLERANCE

            low = has_target & (zeta < target - DAMPING_TOLERANCE)
            parts[-1] += (", within the target's tolerance everywhere" if not low.any() else
                          f", more than {DAMPING_TOLERANCE:g} below the target at "
                          f"{', '.join(f'{w:g}' for w in ws[low])} m/s")
        parts[-1] += "."
        if reference is not None:
            ref_zeta = np.asarray(reference.columns["zeta_plt_coupled"], float)
            ref_stable = np.asarray(reference.columns["stable"], bool)
            parts.append(f"ROSCO's own tuning of this turbine, flown on the same model, gives "
                         f"ζ_plt = {ref_zeta.min():.3g} to {ref_zeta.max():.3g} (mean "
                         f"{ref_zeta.mean():.3g} against our {np.nanmean(zeta):.3g})"
                         f" and is stable at {int(ref_stable.sum())} of {ref_stable.size} points.")
        om = np.asarray(f["omega_nmpz"], bool)[above]
        if om.any():
            parts.append(f"The pitch-to-speed response is non-minimum-phase (ω-NMPZ) at "
                         f"{int(om.sum())} of {ws.size} points: speed regulation there is "
                         "limited by the plant, not by the tuning.")
    return ["## Verdict", "", " ".join(parts), ""]
