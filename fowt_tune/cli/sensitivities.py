"""``fowt-tune sensitivities``: write the sensitivity table from a Cp surface or .lin files."""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path

import click

from .common import (force_option, format_option, grammar_output, output_file_option,
                     quiet_option, result, user_errors, wrote)
from .progress import progress_for
from ..inputs.errors import InputError


@click.command("sensitivities")
@click.argument("case_file", metavar="CASE.yaml", type=click.Path(dir_okay=False))
@click.argument("more_lin", nargs=-1, metavar="[LIN_FILE]...")
@click.option("--cp-surface", "cp_surface", type=click.Path(dir_okay=False),
              help="ROSCO rotor-performance file Cp_Ct_Cq.*.txt.")
@click.option("--openfast-lin", "openfast_lin", multiple=True, metavar="GLOB",
              help="OpenFAST *.lin files (glob, quoted; repeatable).")
@output_file_option("Table CSV to write.", required=True)
@force_option("Overwrite the output file.")
@click.option("--wind-speeds", "wind_speeds", metavar="START:STOP:STEP|LIST",
              help="Cp surface only: wind speeds [m/s], e.g. 3:25:1 or 5,8,11,14 "
                   "(default 3:25:1).")
@quiet_option()
@format_option()
@user_errors
@grammar_output("sensitivities")
def sensitivities(case_file, more_lin, cp_surface, openfast_lin, output, force, wind_speeds,
                  quiet, fmt):
    """Write the aerodynamic sensitivity table (SI, per rotor speed) of CASE.yaml's turbine
    from a Cp/Ct surface or OpenFAST linearization files.

    A glob the shell expanded (``--openfast-lin run/*.lin`` unquoted) arrives as extra
    LIN_FILE arguments: they are taken as further .lin files."""
    from ..inputs.case import load_case
    from ..outputs.files import check_writable, write_outputs
    from ..tuning.inputs import points_from_case
    from ..inputs.table import format_sensitivity_table

    if more_lin and not openfast_lin:
        raise InputError(f"unexpected extra arguments ({' '.join(more_lin[:3])}"
                         f"{' ...' if len(more_lin) > 3 else ''}): .lin files go after "
                         f"--openfast-lin")
    openfast_lin = list(openfast_lin) + list(more_lin)
    check_writable([Path(output)], force)
    case = load_case(case_file)
    lin_files = []
    if cp_surface is None and (openfast_lin or case.source_kind == "openfast_lin"):
        from ..readers.openfast_lin import expand_lin_globs

        lin_files = expand_lin_globs(openfast_lin or case.source)
    with progress_for(quiet).bar(len(lin_files), f"{len(lin_files)} .lin files") as advance:
        points = points_from_case(case, cp_surface=cp_surface,
                                  openfast_lin=lin_files or openfast_lin or None,
                                  wind_speeds=wind_speeds, progress=advance)
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    comments = [f"fowt-tune sensitivities, {stamp}", f"case: {case_file}",
                f"source: {points.source}"]
    write_outputs({Path(output): format_sensitivity_table(points, comments)}, force=force)
    result(n_points=len(points), source=str(points.source))
    wrote([output], prefix=f"wrote {len(points)} operating points to")
