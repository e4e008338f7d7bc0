"""``fowt-tune plot OUTDIR [--case CASE.yaml]`` and ``fowt-tune step CASE.yaml --wind W``.

Registered on the main group with ``main.add_command(plot)`` / ``main.add_command(step)``.
Heavy modules (numpy, scipy, pandas, matplotlib) are imported inside the commands;
matplotlib only when a figure is asked for. Exit codes: 0 done, 2 bad input.
"""

from __future__ import annotations

from pathlib import Path

import click

from .common import (control_overrides, force_option, format_option, grammar_output, option,
                     output_file_option, quiet_option, user_errors, wrote)
from .common import result as record

#: Times (after the step) of the printed step-response table. [s]
TABLE_OFFSETS = (0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 75.0, 100.0, 150.0,
                 200.0, 300.0, 500.0)
def _case_of(outdir, case_file, discon):
    """The case behind OUTDIR: --case, else the case file DISCON.IN's header names (None if
    neither is known or the named file is gone), and the note to print (or None)."""
    from ..inputs.case import load_case

    if case_file is not None:
        return load_case(case_file), None
    if discon is None:
        return None, None
    from ..rosco.header import unwrap_comments

    for line in unwrap_comments(discon.lines):
        text = line.lstrip("!").strip()
        if text.startswith("- case file:"):
            named = (outdir / text.split(":", 1)[1].strip())
            if named.is_file():
                return load_case(named), None
            return None, (f"note: DISCON.IN names the case file {named}, which does not "
                          "exist; give --case for the Bode, pole-zero and root-locus figures")
    return None, None


@click.command("plot")
@click.argument("outdir", type=click.Path(file_okay=False, path_type=Path))
@click.option("--case", "case_file", type=click.Path(dir_okay=False, path_type=Path),
              help="The case OUTDIR was made from, for its plant (default: the case file "
                   "DISCON.IN's header names). Only the plant is taken from it: the gains "
                   "and filters are OUTDIR/DISCON.IN's.")
@click.option("--reference", "reference_file", type=click.Path(dir_okay=False, path_type=Path),
              help="A reference DISCON.IN (e.g. ROSCO's own tuning of the turbine) drawn beside "
                   "ours; default ROSCO's shipped file when the case is the IEA-15/VolturnUS-S.")
@click.option("--report-format", "report_format", type=click.Choice(["md", "html"]),
              default="md", show_default=True,
              help="html: also write OUTDIR/report.html with the figures inline.")
@control_overrides
@click.option("--force", is_flag=True, help="Overwrite existing figures.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("plot")
def plot(outdir, case_file, reference_file, report_format, force, quiet, fmt, **overrides):
    """Draw the figures of OUTDIR from its own schedule.csv and DISCON.IN, and link them from
    OUTDIR/report.md.

    Figures: gain schedules, platform damping, Bode of phi/w with I_damped, pole-zero map,
    root locus in k_beta. Nothing is re-tuned: the case (--case, or the one DISCON.IN's
    header names) gives only the plant at schedule.csv's operating points; without a case
    only the gain-schedule and damping figures are drawn.
    """
    from ..inputs.errors import InputError, read_user_text
    from ..outputs.figure_data import compute_responses, figure_data, read_schedule_csv
    from ..outputs.files import write_outputs
    from ..outputs.plots import (plots_markdown, render_plots, replace_figures_section,
                                 require_matplotlib)
    from ..readers.discon import read_discon

    given = [k.replace("_", "-") for k, v in overrides.items() if v is not None]
    if given:
        click.echo("warning: " + ", ".join(f"--{k}" for k in given) + " ignored: plot draws "
                   f"{outdir}'s own schedule.csv and DISCON.IN and never re-tunes (run "
                   "`fowt-tune schedule` to change the tuning)", err=True)
    def folder_data():
        schedule_csv, discon_path = outdir / "schedule.csv", outdir / "DISCON.IN"
        if not schedule_csv.is_file():
            raise InputError("not found: plot draws an output folder of `fowt-tune schedule`",
                             path=schedule_csv)
        frame = read_schedule_csv(schedule_csv)
        discon = read_discon(discon_path) if discon_path.is_file() else None
        case, note = _case_of(outdir, case_file, discon)
        reference, section, inputs = None, None, None
        if reference_file is not None:
            if case is None:
                raise InputError("--reference needs the case (--case) to fly it on")
            from types import SimpleNamespace

            from ..outputs.reference import load_reference
            from ..outputs.review import values_section
            from ..tuning.inputs import analysis_inputs

            inputs = analysis_inputs(case)
            reference = load_reference(case, reference_file, inputs=inputs)
            if discon is not None:  # report.md's table of the file, with the reference's
                section = values_section(SimpleNamespace(columns=frame,
                                                         points=inputs.points[0]),
                                         discon, reference)
        data = figure_data(frame, discon, case, inputs=inputs, reference=reference)
        return case, note, section, compute_responses(data)

    require_matplotlib(docstrings=False)  # a missing extra is reported before any work
    case, note, section, data = folder_data()
    if note is not None:
        click.echo(note, err=True)
    if case is None:
        click.echo("note: no case; only the gain-schedule and damping figures are drawn "
                   "(give --case for the others)", err=True)
    report = outdir / "report.md"
    report_html = outdir / "report.html"
    if report_format == "html":
        if not report.exists():
            raise InputError("not found: --report-format html converts the folder's report.md",
                             path=report)
        if report_html.exists() and not force:
            raise InputError("exists already; use --force to overwrite it", path=report_html)
    # every file of the command is staged, then all are renamed (write_outputs): an
    # interrupted plot leaves the folder as it was
    files = render_plots(data, outdir, force=force)
    if report.exists():
        text = replace_figures_section(read_user_text(report, "report"),
                                       plots_markdown(list(files), outdir))
        if section is not None:
            from ..outputs.plots import SECTION_BEGIN
            from ..outputs.review import replace_values_section

            text = replace_values_section(text, section, before=SECTION_BEGIN)
        files[report] = text
        if report_format == "html":
            from ..outputs.html import markdown_to_html

            from ..outputs.plots import figure_link

            staged = {figure_link(p, outdir): b for p, b in files.items()
                      if isinstance(b, bytes)}
            files[report_html] = markdown_to_html(text, outdir,
                                                  title=f"fowt-tune report: {data.name}",
                                                  images=staged)
    else:
        click.echo(f"note: no {report}; figures written but not linked from a report "
                   "(run `fowt-tune schedule` first, or `schedule --plots`)", err=True)
    # report.md is the folder's own (refreshed); the figures and report.html were checked
    # against --force above
    wrote(write_outputs(files, force=True))


# the control overrides of `schedule` are accepted for old command lines but ignored (plot
# never re-tunes): hidden from --help
for _param in plot.params:
    if _param.name in ("k_beta_strategy", "zeta_plt", "zeta_rot", "nu_rot", "speed_pi",
                       "m_tau_g", "k_beta"):
        _param.hidden = True


# --------------------------------------------------------------------------- step


def _table(resp, offsets=TABLE_OFFSETS) -> str:
    import numpy as np

    t_end = resp.time[-1]
    times = ([resp.t_step - 1.0] + [resp.t_step + o for o in offsets if resp.t_step + o < t_end]
             + [t_end])
    rows = [f"{'t [s]':>8} {'beta_ol [rad]':>14} {'omega [rad/s]':>14} {'phi [rad]':>12} "
            f"{'phidot [rad/s]':>15}"]
    for t in times:
        if t < 0:
            continue
        i = int(np.argmin(np.abs(resp.time - t)))
        rows.append(f"{resp.time[i]:8.2f} {resp.beta_ol[i]:14.4g} {resp.omega[i]:14.4g} "
                    f"{resp.phi[i]:12.4g} {resp.phidot[i]:15.4g}")
    return "\n".join(rows)


def _claims_text(claims, indent="  ") -> str:
    lines = []
    for c in claims:
        verdict = "model shows it" if c.holds else "the model does NOT show this"
        lines.append(f"{indent}- paper: \"{c.text}\" -> {verdict} ({c.detail})")
    return "\n".join(lines)


def _facts_line(facts, theory, amplitude) -> str:
    final = theory.final_value * amplitude
    fin = (f"final values (theory, -A^-1 b): omega {_small(final[1], amplitude)} rad/s, phi "
           f"{_small(final[2], amplitude)} rad" if theory.stable
           else "no final value: the closed loop is UNSTABLE")
    rate = theory.initial_rate * amplitude
    acc = theory.initial_acceleration * amplitude
    return (f"initial slopes (theory, b): d(omega)/dt = {rate[1]:.4g} rad/s², "
            f"d(phidot)/dt = {rate[3]:.4g} rad/s², d²phi/dt² = {acc[2]:.4g} rad/s²; {fin}")


def _check_outputs(paths, force):
    from ..outputs.files import check_writable

    check_writable([p for p in paths if p is not None], force)


@click.command("step")
@click.argument("case_file", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--wind", type=float, help="Wind speed; the nearest operating point is used "
              "[m/s].")
@click.option("--duration", type=click.FloatRange(min=0, min_open=True), default=200.0,
              show_default=True, help="Simulated time [s].")
@click.option("--t-step", type=click.FloatRange(min=0), default=10.0, show_default=True,
              help="Time of the blade-pitch step [s].")
@click.option("--dt", type=click.FloatRange(min=0, min_open=True), default=0.05,
              show_default=True, help="Output sample interval [s].")
@option("--amplitude-deg", "amplitude", aliases=("--amplitude",), type=float, default=1.0,
        show_default=True, help="Pitch step height [deg] (the model is linear).")
@output_file_option("Write the time series as CSV (SI).", name="out_csv")
@click.option("--plots", is_flag=True, help="Also write a PNG of the response beside "
              "--output (OUTPUT with .png; needs matplotlib).")
@click.option("--plot", "out_png", hidden=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Old spelling: the PNG to write (use --plots with --output).")
@click.option("--loop", "loop", type=click.Choice(["rosco", "paper"]), default=None,
              help="Which closed loop: rosco (default with a case) = the loop ROSCO runs "
              "with the tuning's DISCON.IN, its filters and actuator, as schedule.csv's "
              "'stable' judges it; paper = the paper's unfiltered loop (eq4; "
              "schedule.csv's 'stable_ideal'), the only one for --paper-sets.")
@click.option("--paper-sets", is_flag=True, help="Run the paper's NMPZ parameter sets "
              "(completed with IEA-15/VolturnUS-S values) instead of a case, and compare "
              "with what the paper describes.")
@force_option()
@quiet_option()
@format_option()
@user_errors
@grammar_output("step")
def step(case_file, wind, duration, t_step, dt, amplitude, out_csv, plots, out_png, loop,
         paper_sets, force, quiet, fmt):
    """Blade-pitch step response (step at --t-step) of the linear closed loop.

    The step is an open-loop pitch command added to the tuned feedback: in the loop ROSCO
    runs with the tuning's DISCON.IN (default), ahead of its pitch-actuator filter; in the
    paper's loop (--loop paper), at the blade pitch (eq4, input Bc[:, 0]). The state starts
    at the operating point (zero perturbation). Prints a table and checks the paper's
    description of such responses (NMPZ section).
    """
    import numpy as np

    from ..inputs.errors import InputError

    from ..inputs.limits import MAX_TIME_STEPS, check_count, check_option

    for name, value in (("--duration", duration), ("--t-step", t_step), ("--dt", dt),
                        ("--wind-speed", wind)):
        check_option(name, value)
    if plots and out_png is None:
        if out_csv is None:
            raise InputError("--plots writes the PNG beside --output FILE: give --output")
        out_png = out_csv.with_suffix(".png")
    if not (np.isfinite(amplitude) and abs(amplitude) <= 45.0):
        raise InputError(f"--amplitude-deg: expected a finite step of at most 45 deg, got "
                         f"{amplitude!r}")
    check_count(duration / dt, MAX_TIME_STEPS, "time steps", "--duration / --dt")
    if not duration > t_step:
        raise InputError(f"--duration ({duration:g} s) must exceed --t-step ({t_step:g} s)")
    if amplitude == 0.0:
        raise InputError("--amplitude-deg must not be 0")
    amp = float(np.radians(amplitude))
    _check_outputs([out_csv, out_png], force)
    if out_png is not None:
        from ..outputs.plots import require_matplotlib

        # matplotlib missing: say so before anything is computed or written
        require_matplotlib(docstrings=False)
    if paper_sets:
        if wind is not None or case_file is not None:
            raise InputError("--paper-sets runs the paper's parameter sets: give neither "
                             "CASE_FILE nor --wind with it")
        if loop == "rosco":
            raise InputError("--paper-sets have no DISCON.IN: they run the paper's loop "
                             "(drop --loop rosco)")
        _paper_sets(duration, t_step, dt, amp, out_csv, out_png)
        return
    if case_file is None:
        raise InputError("give CASE_FILE (or --paper-sets)")
    if wind is None:
        raise InputError("give --wind W [m/s]: the operating point to step from")
    _case_step(case_file, wind, duration, t_step, dt, amp, out_csv, out_png, loop or "rosco")


def _case_step(case_file, wind, duration, t_step, dt, amp, out_csv, out_png, loop):
    import numpy as np

    from ..core import responses as R
    from ..inputs.case import load_case
    from ..outputs.files import write_atomic
    from ..paper import paper_claims, step_facts
    from ..tuning.schedule import tune

    result = tune(load_case(case_file))
    f = result.columns  # numpy columns: no pandas for one operating point
    i = R.nearest_point(f["wind_speed"], wind)
    w = float(f["wind_speed"][i])
    plant, gains = result.plant.take(i), R.result_gains(result, i)
    settings = None
    if loop == "rosco":
        from ..core.rosco_loop import LoopSettings

        settings = LoopSettings.from_discon(result.discon)  # the loop schedule analysed
    resp = R.step_response(plant, gains, duration=duration, t_step=t_step, dt=dt,
                           amplitude=amp, settings=settings)
    theory = R.step_theory(plant, gains, settings)
    facts = step_facts(resp, theory.final_value[2] * amp)
    phi_n, om_n = bool(f["phi_nmpz"][i]), bool(f["omega_nmpz"][i])
    where = "" if abs(w - wind) < 1e-9 else f" (nearest to the requested {wind:g} m/s)"
    click.echo(f"{result.case.name}: operating point v = {w:g} m/s{where}; pitch step "
               f"{np.degrees(amp):g} deg at t = {t_step:g} s; gains k_P = "
               f"{float(gains.k_P):.4g} s, k_I = {float(gains.k_I):.4g}, k_beta = "
               f"{float(gains.k_beta):.4g} s, k_tau_g = {float(gains.k_tau_g):.4g} N·m·s/rad")
    which = ("of ROSCO with the tuning's DISCON.IN (filters and actuator)" if loop == "rosco"
             else "of the paper (unfiltered)")
    click.echo(f"closed loop {which}: {'stable' if resp.stable else 'UNSTABLE'}; phi-NMPZ "
               f"{'yes' if phi_n else 'no'} (zero {float(f['phi_nmpz_zero'][i]):.4g} "
               f"rad/s); omega-NMPZ {'yes' if om_n else 'no'}")
    click.echo(_table(resp))
    click.echo(_facts_line(facts, theory, amp))
    click.echo("paper-style verdict:")
    claims = paper_claims(facts, phi_n, om_n)
    click.echo(_claims_text(claims))
    final = theory.final_value * amp if theory.stable else None
    record(case=result.case.name, wind_speed=w, amplitude_rad=amp, t_step=t_step, loop=loop,
           stable=bool(resp.stable), phi_nmpz=phi_n, omega_nmpz=om_n,
           gains={k: float(getattr(gains, k)) for k in ("k_P", "k_I", "k_beta", "k_tau_g")},
           final_omega=None if final is None else float(final[1]),
           final_phi=None if final is None else float(final[2]),
           claims=[{"text": c.text, "holds": bool(c.holds), "detail": c.detail}
                   for c in claims])
    written = []
    if out_csv is not None:
        from ..outputs.tables import render_csv

        write_atomic(out_csv, render_csv(resp.columns(), exact=True))
        written.append(out_csv)
    if out_png is not None:
        from ..outputs.plots import plot_step

        plot_step(resp, out_png, title=f"{result.case.name}, v = {w:g} m/s: "
                                       f"{np.degrees(amp):g} deg pitch step, "
                                       f"{'ROSCO' if loop == 'rosco' else 'paper'}'s loop")
        written.append(out_png)
    wrote(written)


def _small(value, scale):
    """A value printed as 0 when it is round-off relative to ``scale``."""
    return "0" if abs(value) < 1e-12 * abs(scale) else f"{value:.4g}"


def _at(value):
    return "never" if value != value else f"at t = {value:.2f} s"


def _stated(value):
    return "not stated" if value is None else ("true" if value else "false")


def _paper_sets(duration, t_step, dt, amp, out_csv, out_png):
    import numpy as np

    from ..core.nmpz import phi_zero
    from ..outputs.files import write_atomic
    from ..paper import PAPER_COMPLETION, paper_set_runs, paper_summary

    c = PAPER_COMPLETION
    click.echo("The paper's NMPZ parameter sets (tab:nmpz1, tab:nmpz2, tab:nmpz_concl; "
               "kN converted ×1e3). The paper prints only the six aerodynamic derivatives; "
               "completed with IEA-15-240-RWT/VolturnUS-S values (docs/method.md §8): "
               f"J_r = {c['J_r']:.6g} kg·m², N_g = {c['N_g']:g}, h_t = {c['h_t']:g} m, "
               f"J_t = {c['J_t']:.4g} kg·m², K_t = {c['K_t']:.4g} N·m/rad, D_t = "
               f"{c['D_t']:g} N·m·s/rad. Speeds taken as generator speed (N_g = 1). "
               f"Pitch step {np.degrees(amp):g} deg at t = {t_step:g} s, from the operating "
               "point. Two configurations, since the paper gives no gains: no feedback, and "
               "a speed PI; parameters were NOT adjusted to match the paper.")
    runs = paper_set_runs(duration, t_step, dt, amp)
    frames, records = [], []
    for run in runs:
        ps, facts, theory = run["set"], run["facts"], run["theory"]
        click.echo("")
        click.echo(f"{ps.name} ({ps.table}) — {run['config']}")
        click.echo(f"  phi-NMPZ: computed {'true' if run['phi_nmpz'] else 'false'} (zero "
                   f"{float(phi_zero(ps.plant)):.4g} rad/s), paper "
                   f"{_stated(ps.phi_nmpz_stated)}; omega-NMPZ: computed "
                   f"{'true' if run['omega_nmpz'] else 'false'}, paper "
                   f"{_stated(ps.omega_nmpz_stated)}")
        state = "stable" if theory.stable else "not asymptotically stable"
        if run["config"].startswith("no") and not theory.stable:
            state += " (theta integrates omega: pole at 0; the other states settle)"
        elif not theory.stable:
            state = "UNSTABLE: the response diverges"
        click.echo(f"  closed loop {state}; after the step phi first > 0 "
                   f"{_at(facts.phi_positive_at)}, phidot first > 0 "
                   f"{_at(facts.phidot_positive_at)}, omega first > 0 "
                   f"{_at(facts.omega_positive_at)}; final phi {_small(facts.phi_final, amp)} rad "
                   "(theory)")
        click.echo(_claims_text(run["claims"], indent="  "))
        records.append({"set": ps.name, "config": run["config"],
                        "phi_nmpz": bool(run["phi_nmpz"]), "omega_nmpz": bool(run["omega_nmpz"]),
                        "stable": bool(theory.stable),
                        "claims": [{"text": c.text, "holds": bool(c.holds), "detail": c.detail}
                                   for c in run["claims"]]})
        columns = run["response"].columns()
        n = len(columns["t"])
        frames.append({"set": [ps.name] * n,
                       "config": [("no_feedback" if run["config"].startswith("no")
                                   else "speed_pi")] * n, **columns})
    click.echo("")
    click.echo(paper_summary(runs))
    record(paper_sets=records, amplitude_rad=amp, t_step=t_step)
    written = []
    if out_csv is not None:
        from ..outputs.tables import render_csv

        write_atomic(out_csv, render_csv({name: np.concatenate([f[name] for f in frames])
                                          for name in frames[0]}, exact=True))
        written.append(out_csv)
    if out_png is not None:
        from ..outputs.plots import plot_step_grid

        def short(r):
            return "no feedback" if r["config"].startswith("no") else "speed PI"

        plot_step_grid([(f"{r['set'].name}\n{short(r)}", r["response"]) for r in runs], out_png,
                       title="Paper NMPZ sets (IEA-15/VolturnUS-S completion): pitch step")
        written.append(out_png)
    wrote(written)
