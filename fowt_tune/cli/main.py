"""The ``fowt-tune`` command line: parses options, calls the library, prints.

Heavy modules (numpy, pandas, scipy) are imported inside the commands so that ``--help``
starts fast.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .._version import __version__
from .common import (EXIT_CHECK_FAILED, control_overrides, force_option, format_option,
                     grammar_output, load_case_with_flags, quiet_option, result, user_errors,
                     overspeed_limit_option, zeta_plt_floor_option)
from .gate import gate_options


#: Commands that live in their own modules: name -> (module, attribute). They are imported
#: only when named (or for --help), so ``fowt-tune schedule`` does not pay for them.
LAZY_COMMANDS = {"init": (".init", "init"), "sensitivities": (".sensitivities", "sensitivities"),
                 "check": (".check", "check"), "batch": (".batch", "batch"),
                 "plot": (".plot", "plot"), "step": (".plot", "step"),
                 "simulate": (".simulate", "simulate"),
                 "upgrade-model": (".upgrade_model", "upgrade_model"),
                 "optimize": (".optimize", "optimize"),
                 "plant": (".plant", "plant"), "predict": (".predict", "predict"),
                 "linearize": (".linearize", "linearize")}


#: Exit code of a command stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130


class _LazyGroup(click.Group):
    """A click group that imports a command's module when the command is asked for, and the
    one place that turns click's own errors into fowt-tune's: a usage mistake (an unknown
    option, a folder given for a file) is one ``error:`` line with exit code 2, and Ctrl-C
    is exit code 130 in every command."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except (KeyboardInterrupt, click.exceptions.Abort):
            click.echo("interrupted (Ctrl-C): nothing half-written was left", err=True)
            sys.exit(EXIT_INTERRUPTED)
        except getattr(click.exceptions, "NoArgsIsHelpError", ()) as exc:
            click.echo(exc.format_message(), err=True)  # the help, as click shows it
            sys.exit(exc.exit_code)
        except click.exceptions.UsageError as exc:
            where = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
            message = " ".join(exc.format_message().split())
            click.echo(f"error: {message}{where}", err=True)
            sys.exit(exc.exit_code)
        except click.exceptions.ClickException as exc:
            click.echo(f"error: {' '.join(exc.format_message().split())}", err=True)
            sys.exit(exc.exit_code)
        sys.exit(code if isinstance(code, int) else 0)

    def list_commands(self, ctx):
        return sorted(set(super().list_commands(ctx)) | set(LAZY_COMMANDS))

    def get_command(self, ctx, cmd_name):
        command = super().get_command(ctx, cmd_name)
        if command is None and cmd_name in LAZY_COMMANDS:
            import importlib

            module, attribute = LAZY_COMMANDS[cmd_name]
            command = getattr(importlib.import_module(module, __package__), attribute)
            self.add_command(command, cmd_name)
        return command


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="fowt-tune")
def main():
    """Tune the blade-pitch controller of a floating offshore wind turbine for ROSCO.

    Per operating point: speed PI gains, torque and pitch compensation of the platform
    pitch rate, the coupled closed-loop modes, stability and non-minimum-phase zeros.
    Units are SI throughout; signs as in docs/method.md.
    """


@main.command()
@click.argument("case_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--outdir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder for DISCON.IN, schedule.csv and report.md (created if "
                   "missing).")
@control_overrides
@zeta_plt_floor_option
@overspeed_limit_option
@click.option("--template", type=click.Path(dir_okay=False, path_type=Path),
              help="Existing DISCON.IN: replace only the blocks fowt-tune owns, keep every "
                   "other line byte-identical; fowt-tune's header comments (strategy, target, "
                   "operating points) are added after the template's, so that check --case "
                   "reads what the file was designed for.")
@click.option("--perf-file", "perf_file", type=click.Choice(["copy", "keep", "absolute"]),
              default="copy", show_default=True,
              help="How DISCON.IN names ROSCO's Cp/Ct/Cq file (resolved from DISCON.IN's "
                   "folder): copy it beside DISCON.IN, keep the path relative to DISCON.IN "
                   "(with --template: the template's own), or write its absolute path.")
@click.option("--force", is_flag=True, help="Overwrite existing output files; accept a "
              "template of another ROSCO version.")
@click.option("--plots", is_flag=True, help="Also write PNG figures (needs matplotlib, the "
              "'plots' extra) and link them from report.md.")
@click.option("--report-format", "report_format", type=click.Choice(["md", "html"]),
              default="md", show_default=True,
              help="html: also write OUTDIR/report.html, report.md as one self-contained "
                   "page with the figures inline.")
@click.option("--require-pass", is_flag=True,
              help="Write nothing (exit 1) when the tuning fails the gate; by default the "
                   "files are written and the exit code is 1.")
@quiet_option("Do not print notes, findings or the verdict (when passing) to stderr.")
@gate_options(formats=("text", "json", "parquet"))
@user_errors
def schedule(case_file, outdir, template, perf_file, force, plots, report_format, require_pass,
             quiet, fmt, strict, allow, **overrides):
    """Compute the gain schedule of CASE_FILE and write OUTDIR/schedule.csv, report.md and
    DISCON.IN (ROSCO 2.10).

    The DISCON.IN written goes through the same gate as `fowt-tune check --case CASE_FILE`
    (same codes, docs/findings.md): an error (an unstable point, platform damping more
    than 0.02 below the target, a sign ROSCO would misread) exits 1, a warning too with
    --strict. The files are still written (to inspect them) unless --require-pass.

    --format parquet also writes OUTDIR/schedule.parquet (each column's unit in its field
    metadata; needs pyarrow, the 'parquet' extra) and prints as text.

    Exit codes: 0 passes, 1 the tuning fails the gate, 2 bad input (nothing written).
    """
    from ..findings import failed, report
    from ..outputs.files import check_writable, tuning_files, write_outputs
    from ..tuning.schedule import tune
    from .gate import check_allow, dumps, next_step, text_lines, verdict_line

    check_allow(allow)
    parquet = fmt == "parquet"
    if parquet:
        from ..outputs.tables import require_parquet

        require_parquet()
        fmt = "text"
    case = load_case_with_flags(case_file, overrides)
    if not quiet and fmt == "text":
        for note in case.notes:
            click.echo(note if note.startswith("warning [") else f"note: {note}", err=True)

    def tuned():
        result = tune(case, template=_template_values(template))
        return result, tuning_files(result, outdir, template=template, force_template=force,
                                    perf_file=perf_file)

    figure_data = None
    if plots:
        from ..outputs.figure_data import compute_responses, result_figure_data
        from ..outputs.plots import require_matplotlib

        require_matplotlib(docstrings=False)  # a missing extra is reported before any work
        result, files = tuned()
        # drawn from the files about to be written, as `fowt-tune plot OUTDIR` draws them
        figure_data = compute_responses(result_figure_data(result, files, outdir))
    else:
        result, files = tuned()
    if parquet:
        from ..outputs.tables import schedule_parquet

        files[outdir / "schedule.parquet"] = schedule_parquet(result)
    report_html = outdir / "report.html"
    if report_format == "html":
        files[report_html] = ""  # rendered below, once the figures exist; checked here
    check_writable(files, force)
    discon = outdir / "DISCON.IN"
    findings = list(result.diagnostics)  # the gate of the DISCON.IN (tuning_files)
    bad = failed(findings, strict=strict, allow=allow)
    written, figures = [], []
    if not (bad and require_pass):
        if plots:
            from ..outputs.plots import plots_markdown, render_plots, replace_figures_section

            # staged with the other files: an interrupted run leaves no figure behind
            images = render_plots(figure_data, outdir, force=force)
            figures = list(images)
            report_md = outdir / "report.md"
            files[report_md] = replace_figures_section(files[report_md],
                                                       plots_markdown(figures, outdir))
            files.update(images)
        if report_format == "html":
            from ..outputs.html import markdown_to_html

            from ..outputs.plots import figure_link

            staged = {figure_link(p, outdir): files[p] for p in figures}
            files[report_html] = markdown_to_html(files[outdir / "report.md"], outdir,
                                                  title=f"fowt-tune report: {case.name}",
                                                  images=staged)
        written = write_outputs(files, force=force)
    if fmt == "json":
        click.echo(dumps(report(discon if discon in files else None, findings, strict=strict,
                                allow=allow, command="schedule",
                                written=[str(p) for p in written])))
    else:
        if written:
            click.echo(f"wrote {', '.join(str(p) for p in written)}")
        else:
            click.echo("--require-pass: the tuning fails the gate; nothing written", err=True)
        if not quiet:
            for line in text_lines(findings, allow, indent="", lines=False):
                click.echo(line, err=True)
        if bad or not quiet:
            click.echo(verdict_line(findings, strict=strict, allow=allow), err=True)
        if written and not quiet:
            click.echo(next_step(findings, outdir, strict=strict, allow=allow), err=True)
    if bad:
        sys.exit(EXIT_CHECK_FAILED)


def _template_values(template):
    from ..readers.discon import template_values

    return template_values(template)


@main.command()
@click.argument("list_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--check", "check_only", is_flag=True,
              help="Write nothing; exit 1 if any committed file differs from a fresh run.")
@force_option("Overwrite committed files that differ from a fresh run (without it only "
              "missing files are written, and a changed file is an error).")
@quiet_option()
@format_option()
@user_errors
@grammar_output("regenerate")
def regenerate(list_file, check_only, force, quiet, fmt):
    """Regenerate every tuning listed in LIST_FILE (e.g. schedules/schedules.yaml).

    A committed file that a fresh run would change is overwritten only with --force
    (otherwise nothing is written and the exit code is 2). With --check (for CI) nothing is
    written and the exit code is 1 when a committed DISCON.IN, schedule.csv or report.md is
    out of date; each such file is named with the first line, parameter (or column) and wind
    speed that differ. Numbers count as equal within 1e-9 relative (1e-12 absolute), text
    must be identical, and versions and dates in the file headers are ignored, so a fresh
    run on other numpy, scipy or BLAS versions passes unless a design changes.
    """
    from ..inputs.errors import InputError
    from ..outputs.files import write_outputs
    from ..outputs.regenerate import load_list, render_entry, stale_differences

    rendered = [(entry, render_entry(entry)) for entry in load_list(list_file)]
    found = [d for _, files in rendered for d in stale_differences(files)]
    stale = [d.path for d in found]
    result(check=check_only, stale=[str(p) for p in stale],
           differences=[d.as_dict() for d in found])
    if check_only:
        for diff in found:
            click.echo(f"out of date: {diff}", err=True)
        if stale:
            click.echo(f"run: fowt-tune regenerate {list_file} --force", err=True)
            sys.exit(EXIT_CHECK_FAILED)
        click.echo("all committed tuning files are up to date")
        return
    changed = [p for p in stale if p.exists()]
    if changed and not force:
        more = f" and {len(changed) - 1} more" if len(changed) > 1 else ""
        raise InputError(f"would overwrite {changed[0]}{more} (changed by a fresh run); "
                         "use --force to overwrite")
    written = []
    for entry, files in rendered:
        todo = {p: t for p, t in files.items() if p in stale}
        written += write_outputs(todo, force=True)
        click.echo(f"{entry.name}: wrote {len(todo)} of {len(files)} files "
                   f"({len(files) - len(todo)} unchanged)", err=True)
    result(written=written)
    click.echo(f"wrote {len(written)} files")


def run():
    """The ``fowt-tune`` console script (and ``python -m fowt_tune``): :func:`main`, then exit.

    Once the command has returned and stdout/stderr are flushed, the process ends with the
    command's exit code at once (``os._exit``), without the interpreter's teardown of every
    module (numpy's thread pool among them): tens of milliseconds a command line gains
    nothing from. Every file is closed by then (all writes are atomic, in ``with`` blocks);
    a bug's traceback still goes the usual way. Tests call :func:`main` (click's runner).
    """
    import os

    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code
    if code is None:
        code = 0
    elif not isinstance(code, int):
        print(code, file=sys.stderr)  # what sys.exit("message") does
        code = 1
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (| head): nothing more to say
            pass
    os._exit(code)
