"""report.md: the tuning as a readable summary (schedule.csv: outputs/tables.py)."""

from __future__ import annotations

import numpy as np

from .._version import __version__
from ..inputs.case import TARGET_STRATEGIES


def _num(value, fmt="{:.4g}"):
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "–"
    if isinstance(value, float) and np.isinf(value):
        return "∞" if value > 0 else "−∞"
    return fmt.format(value)


def _relative(source, case_path) -> str:
    """A source path relative to the case file's folder (stable across checkouts)."""
    import os

    try:
        return os.path.relpath(str(source), start=str(case_path.resolve().parent))
    except ValueError:
        return str(source)


def _source_text(case) -> str:
    sources = case.source if isinstance(case.source, list) else [case.source]
    return ", ".join(f"`{_relative(s, case.path)}`" for s in sources)


def render_report(result, case_shown=None, ours=None, disc=None, reference=None) -> str:
    """A Markdown summary: inputs, targets, the verdict, the findings, the per-point analysis,
    the DISCON.IN values as written and ROSCO's own tuning beside them.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
    case_shown : str, optional
        How to name the case file (default: its path as loaded).
    ours : dict, optional
        The DISCON.IN values of ``result``
        (:func:`fowt_tune.tuning.rosco_parameters.owned_parameters`) when the caller has them already.
    disc : fowt_tune.readers.discon.DisconFile, optional
        The DISCON.IN as written (parsed back): its values are tabulated as ROSCO reads them.
    reference : fowt_tune.outputs.reference.Reference, optional
        ROSCO's own tuning of the turbine on the same plant, shown side by side.

    Returns
    -------
    str
    """
    from . import review

    case, f = result.case, result.columns
    c, t, p = case.control, case.turbine, case.platform
    nu_plt = float(result.plant.nu_plt.flat[0])
    lines = [
        f"# fowt-tune report: {case.name}",
        "",
        f"- fowt-tune {__version__}; case file `{case_shown or case.path}`",
        f"- sensitivity source ({case.source_kind}): {_source_text(case)}",
        f"- turbine {t.name}: J_r = {t.rotor_inertia:.5g} kg·m², N_g = {t.gearbox_ratio:g}, "
        f"h_t = {t.hub_height:g} m, rated {t.rated_power / 1e6:g} MW at "
        f"{t.rated_rotor_speed:g} rad/s (rated generator torque "
        f"{t.rated_generator_torque:.5g} N·m)",
        f"- platform {p.name}: J_t = {p.pitch_inertia:.5g} kg·m², D_t = {p.pitch_damping:.5g} "
        f"N·m·s/rad, K_t = {p.pitch_stiffness:.5g} N·m/rad → nu_plt = {nu_plt:.4g} rad/s "
        f"(T = {2 * np.pi / nu_plt:.3g} s)",
        f"- targets: zeta_rot = {c.zeta_rot}, nu_rot = {c.nu_rot} rad/s, "
        f"k_beta strategy `{c.k_beta_strategy}`"
        + (f", zeta_plt = {c.zeta_plt}" if c.k_beta_strategy in TARGET_STRATEGIES else "")
        + f", m_tau_g = {c.m_tau_g}"
        + (f", torque limit {c.torque_compensation_limit.max_torque_fraction:g} × rated at "
           f"{np.degrees(c.torque_compensation_limit.pitch_amplitude):g}° platform pitch"
           if c.torque_compensation_limit else ""),
        "",
        "Signs as in docs/method.md §1 (k_beta > 0 feathers while the rotor moves downwind); "
        "PC_GS_KP = −k_P, PC_GS_KI = −k_I, Fl_Kp = −k_beta on the ROSCO side. "
        "zeta_plt_decoupled is the paper's formula (rotor at constant speed); "
        "zeta_plt_coupled / zeta_rot_coupled are the platform / rotor modes of the loop ROSCO "
        "runs with this DISCON.IN (its generator-speed low-pass, floating-feedback filters, "
        "actuator and torque law; fowt_tune.core.rosco_loop); the *_ideal columns of "
        "schedule.csv are the paper's unfiltered loop eig(A0 + Bc·K0).",
        "",
    ]
    lines += review.verdict_section(result, result.diagnostics, reference)
    lines += review.findings_section(result.diagnostics)
    above = np.asarray(f["above_rated"], bool)
    below = np.asarray(f["wind_speed"])[~above]
    lines += ["## Schedule (pitch-controlled points)", ""]
    if below.size:
        lines += [f"Below rated (ROSCO's pitch loop inactive; listed in schedule.csv only): "
                  f"{', '.join(f'{w:g}' for w in below)} m/s.", ""]
    cols = [("wind_speed", "v [m/s]"), ("k_P", "k_P [s]"), ("k_I", "k_I [-]"),
            ("k_beta", "k_beta [s]"), ("k_tau_g", "k_tau_g [N·m·s/rad]"),
            ("zeta_plt_decoupled", "ζ_plt formula"), ("zeta_plt_coupled", "ζ_plt coupled"),
            ("nu_plt_coupled", "ν_plt coupled [rad/s]"), ("zeta_rot_coupled", "ζ_rot coupled"),
            ("nu_rot_coupled", "ν_rot coupled [rad/s]"), ("stable", "stable"),
            ("zeta_plt_ideal", "ζ_plt paper loop"), ("stable_ideal", "stable paper loop"), ("k_beta_stable_min", "k_beta stable min"),
            ("k_beta_stable_max", "k_beta stable max"), ("phi_nmpz", "φ-NMPZ"),
            ("omega_nmpz", "ω-NMPZ"), ("m_tau_g_min", "m_tau_g min")]
    lines.append("| " + " | ".join(h for _, h in cols) + " |")
    lines.append("|" + "---|" * len(cols))
    no_interval = ("k_beta_stable_min", "k_beta_stable_max")
    for i in np.flatnonzero(above):
        empty = all(k in f and np.isnan(float(f[k][i])) for k in no_interval)
        lines.append("| " + " | ".join("none¹" if empty and k in no_interval else _num(f[k][i])
                                        for k, _ in cols) + " |")
    reasons = review.unstable_reasons(result)
    if reasons:
        lines += ["", "¹ No stable k_beta exists at these points:", ""] + reasons
    lines += ["", "Full table with all columns and units: `schedule.csv`.", ""]
    if disc is not None:
        lines += review.values_section(result, disc, reference)
    lines += _filter_section(result, ours)
    if getattr(case, "rosco_options", None) is not None:
        from ..tuning.rosco_defaults import describe_choices

        lines += ["## Differences from ROSCO's toolbox (DISCON.IN)", "",
                  "Every parameter not listed here is what ROSCO 2.10.6's toolbox "
                  "(tune_controller + write_DISCON) writes for this ROSCO tuning YAML "
                  "(fowt_tune.tuning.rosco_defaults).", "", describe_choices(), ""]
    return "\n".join(lines)


def _filter_section(result, ours=None) -> list:
    """ROSCO's floating-feedback filter chain at nu_plt: what the rate feedback really is."""
    from ..inputs.errors import InputError
    from ..tuning.rosco_parameters import fl_filter_response, owned_parameters

    if ours is None:
        try:
            ours = owned_parameters(result)
        except InputError:
            return []
    corner, damping = ours["F_FlCornerFreq"]
    high = ours["F_FlHighPassFreq"]
    nu = float(np.mean(result.columns["nu_plt"]))
    phase, gain = fl_filter_response(nu, corner_freq=corner, damping=damping,
                                     highpass_freq=high)
    out = ["## ROSCO floating-feedback filters (DISCON.IN)", "",
           f"F_FlCornerFreq = {corner:.6g} rad/s (damping {damping:.4g}), F_FlHighPassFreq = "
           f"{high:.6g} rad/s: at nu_plt = {nu:.4g} rad/s the filter chain has phase "
           f"{phase:+.2f}° and gain {gain:.4f}, so Fl_Kp acts as a rate feedback of "
           f"{gain:.3f}·k_beta there (the paper assumes a pure rate feedback).", ""]
    design = getattr(result, "design", None)
    if design is not None:
        f = result.columns
        rows = getattr(design, "rows", np.arange(len(design.k_beta)))
        ws = np.asarray(f["wind_speed"])[rows]
        n_ok = int(np.sum(design.reachable))
        out += ["### Coupled design on ROSCO's loop", "",
                f"The filter above and k_beta per point were designed for the filtered loop "
                f"(fowt_tune.tuning.floating_design): the target zeta_plt is reached at "
                f"{n_ok} of {len(rows)} above-rated points"
                + ("" if n_ok == len(rows) else
                   "; elsewhere k_beta gives the best damping any stable k_beta reaches with "
                   "the searched filters") + ". The cost in speed regulation is the coupled "
                "rotor mode:", "",
                "| v [m/s] | reached | ζ_plt | filter gain at ν_plt | filter phase at ν_plt "
                "[deg] | ζ_rot coupled | ν_rot coupled [rad/s] |", "|---|---|---|---|---|---|---|"]
        for j, w in enumerate(ws):
            out.append(f"| {w:g} | {'yes' if design.reachable[j] else 'no'} | "
                       f"{_num(design.zeta_plt[j])} | {_num(design.filter_gain[j])} | "
                       f"{_num(design.filter_phase[j])} | {_num(design.zeta_rot[j])} | "
                       f"{_num(design.nu_rot[j])} |")
        out.append("")
    return out
