"""``fowt-tune predict``: spectral predictions of OpenFAST statistics for DISCON.IN files."""

from __future__ import annotations

from pathlib import Path

import click

from .common import (force_option, format_option, grammar_output, output_file_option,
                     quiet_option, result, user_errors, wrote)
from ..inputs.errors import InputError


@click.command("predict")
@click.argument("case_file", metavar="CASE.yaml", type=click.Path(dir_okay=False))
@click.option("--discon", "discons", multiple=True, required=True,
              type=click.Path(dir_okay=False), metavar="DISCON.IN",
              help="A DISCON.IN to predict (repeatable; the first is the reference of the "
                   "% columns).")
@click.option("--label", "labels", multiple=True, help="Label of each --discon (default: "
              "the folder or file name).")
@click.option("--wind", "wind", metavar="LIST|START:STOP:STEP",
              help="Wind speeds [m/s] among the plant's operating points (default: every "
                   "above-rated point).")
@click.option("--plant-model", "plant_model", type=click.Path(dir_okay=False),
              metavar="FILE.npz", help="Full-order plant model file (default: the case's "
              "plant_model).")
@output_file_option("Also write the table as CSV (SI columns, one row per wind speed and "
                    "design).")
@force_option("Overwrite the output file.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("predict")
def predict(case_file, discons, labels, wind, plant_model, output, force, quiet, fmt):
    """Predict what OpenFAST flies with each DISCON.IN: ROSCO's loop closed around the case's
    full-order plant (its 2-DOF plant where it has none), driven by the rotor-effective IEC
    Kaimal wind and the JONSWAP sea of the case's site, per above-rated wind speed.

    Rows: platform-pitch, rotor-speed, blade-pitch and tower-base-moment standard
    deviations, pitch travel, tower-base DEL (Dirlik, m = 3 and 4, 1 Hz over 600 s), the
    expected maximum rotor speed over 600 s (Davenport's peak factor) and the closed-loop
    platform mode; columns per file, then the change against the first."""
    import numpy as np

    from ..inputs.case import load_case
    from ..readers.discon import read_discon
    from ..tuning.predict import case_predictions, prediction_frame, prediction_table_text

    if labels and len(labels) != len(discons):
        raise InputError(f"give one --label per --discon ({len(labels)} labels, "
                         f"{len(discons)} files)")
    names = list(labels) if labels else _default_labels(discons)
    case = load_case(case_file)
    values = [read_discon(d) for d in discons]
    speeds = None
    if wind:
        from ..inputs.ranges import parse_wind_speeds

        speeds = np.asarray(parse_wind_speeds(wind, "--wind", None), float)
    table = case_predictions(case, values, names=names, wind_speeds=speeds,
                             plant_model=plant_model)
    for note in table.notes:
        click.echo(f"note: {note}", err=True)
    frame = prediction_frame(table)
    if output:
        from ..outputs.files import check_writable, write_outputs

        check_writable([Path(output)], force)
        write_outputs({Path(output): frame.to_csv(index=False, float_format="%.6g")},
                      force=force)
    result(model=table.model, designs=list(table.designs),
           wind_speeds=[float(v) for v in table.wind_speed],
           rows=frame.to_dict(orient="records"))
    click.echo(prediction_table_text(table))
    if output:
        wrote([output])


def _default_labels(discons):
    names = []
    for d in discons:
        p = Path(d)
        name = p.parent.name if p.name.upper() == "DISCON.IN" and p.parent.name else p.stem
        names.append(name)
    seen = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n} ({seen[n]})")
    return out
