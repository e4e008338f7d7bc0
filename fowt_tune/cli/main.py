"""The ``fowt-tune`` command line: parses options, calls the library, prints.

Heavy modules (numpy, pandas, scipy) are imported inside the commands so that ``--help``
starts fast.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .._version import __version__
from .common import EXIT_CHECK_FAILED, control_overrides, user_errors


#: Commands that live in their own modules: name -> (module, attribute). They are imported
#: only when named (or for --help), so ``fowt-tune schedule`` does not pay for them.
LAZY_COMMANDS = {"init": (".init", "init"), "sensitivities": (".sensitivities", "sensitivities"),
                 "check": (".check", "check"), "batch": (".batch", "batch"),
                 "plot": (".plot", "plot"), "step": (".plot", "step"),
                 "simulate": (".simulate", "simulate")}


class _LazyGroup(click.Group):
    """A click group that imports a command's module when the command is asked for."""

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
@click.option("--template", type=click.Path(dir_okay=False, path_type=Path),
              help="Existing DISCON.IN: replace only the blocks fowt-tune owns, keep every "
                   "other line byte-identical.")
@click.option("--perf-file", "perf_file", type=click.Choice(["copy", "keep", "absolute"]),
              default="copy", show_default=True,
              help="How DISCON.IN names ROSCO's Cp/Ct/Cq file (resolved from DISCON.IN's "
                   "folder): copy it beside DISCON.IN, keep the path relative to DISCON.IN "
                   "(with --template: the template's own), or write its absolute path.")
@click.option("--force", is_flag=True, help="Overwrite existing output files; accept a "
              "template of another ROSCO version.")
@click.option("--plots", is_flag=True, help="Also write PNG figures (needs matplotlib, the "
              "'plots' extra) and link them from report.md.")
@click.option("--strict", is_flag=True, help="Exit with code 1 if there is any warning.")
@click.option("-q", "--quiet", is_flag=True, help="Do not print warnings to stderr.")
@user_errors
def schedule(case_file, outdir, template, perf_file, force, plots, strict, quiet, **overrides):
    """Compute the gain schedule of CASE_FILE and write OUTDIR/schedule.csv, report.md and
    DISCON.IN (ROSCO 2.10).

    Exit codes: 0 done, 1 warnings with --strict, 2 bad input (nothing written).
    """
    from ..inputs.case import load_case
    from ..outputs.files import check_writable, tuning_files, write_outputs
    from ..tuning.schedule import tune

    given = {f"control.{key}": value for key, value in overrides.items() if value is not None}
    case = load_case(case_file, given)
    if not quiet:
        for note in case.notes:
            click.echo(f"note: {note}", err=True)
    result = tune(case)
    files = tuning_files(result, outdir, template=template, force_template=force,
                         perf_file=perf_file)
    check_writable(files, force)
    if plots:
        from ..outputs.plots import plots_markdown, replace_figures_section, require_matplotlib, write_plots

        require_matplotlib()
        figures = write_plots(result, outdir, force=force)
        report = outdir / "report.md"
        files[report] = replace_figures_section(files[report], plots_markdown(figures, outdir))
    written = write_outputs(files, force=force)
    if not quiet:
        for diagnostic in result.diagnostics:
            click.echo(str(diagnostic), err=True)
    click.echo(f"wrote {', '.join(str(p) for p in written)}")
    if strict and result.warnings:
        click.echo(f"--strict: {len(result.warnings)} warning(s)", err=True)
        sys.exit(EXIT_CHECK_FAILED)


@main.command()
@click.argument("list_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--check", "check_only", is_flag=True,
              help="Write nothing; exit 1 if any committed file differs from a fresh run.")
@user_errors
def regenerate(list_file, check_only):
    """Regenerate every tuning listed in LIST_FILE (e.g. schedules/schedules.yaml).

    With --check (for CI) nothing is written and the exit code is 1 when a committed
    DISCON.IN, schedule.csv or report.md is out of date.
    """
    from ..outputs.files import write_outputs
    from ..outputs.regenerate import load_list, render_entry, stale_files

    stale = []
    for entry in load_list(list_file):
        files = render_entry(entry)
        if check_only:
            stale += stale_files(files)
        else:
            write_outputs(files, force=True)
            click.echo(f"{entry.name}: wrote {len(files)} files")
    if check_only:
        for path in stale:
            click.echo(f"out of date: {path}", err=True)
        if stale:
            click.echo(f"run: fowt-tune regenerate {list_file}", err=True)
            sys.exit(EXIT_CHECK_FAILED)
        click.echo("all committed tuning files are up to date")


