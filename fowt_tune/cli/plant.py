"""``fowt-tune plant``: convert OpenFAST linearizations into the full-order plant model file."""

from __future__ import annotations

from pathlib import Path

import click

from .common import (force_option, format_option, grammar_output, output_file_option,
                     quiet_option, result, user_errors, wrote)
from ..inputs.errors import InputError


@click.command("plant")
@click.argument("lin_files", nargs=-1, metavar="LIN_FILE...")
@click.option("--openfast-lin", "openfast_lin", multiple=True, metavar="GLOB",
              help="OpenFAST *.lin files (glob, quoted; repeatable).")
@click.option("--model", "model", type=click.Path(dir_okay=False), metavar="MODEL.fst",
              help="The OpenFAST model linearized: its ElastoDyn tower mode shapes give "
                   "the nacelle pitch rate when the files lack NcIMURVys, and its WAMIT "
                   "files and HydroDyn drag the platform loads (first-order wave "
                   "excitation, quadratic drag).")
@click.option("--tolerance", type=float, default=None,
              help="Modal-truncation tolerance: a mode is kept when it reaches this "
                   "fraction of an input-output pair's peak response [-] (default 0.01).")
@output_file_option("Model file to write (.npz).", required=True)
@force_option("Overwrite the output file.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("plant")
def plant(lin_files, openfast_lin, model, tolerance, output, force, quiet, fmt):
    """Convert OpenFAST linearization files into fowt-tune's full-order plant model file.

    The files <root>.<k>.lin of one root are one operating point (its azimuths): each goes
    through ROSCO's MBC3 and azimuth average (the rosco extra), its inputs, outputs and
    states are found by their descriptions, and it is reduced by modal truncation. Name the
    written file as `plant_model:` in a case; later commands read it in milliseconds."""
    from ..readers.openfast_lin import expand_lin_globs
    from ..inputs.plant_model import TOLERANCE, plant_from_lin, plant_model_bytes, \
        tower_top_slopes
    from ..outputs.files import check_writable, write_outputs
    from ..provenance import file_sha256, provenance

    files = expand_lin_globs(list(openfast_lin) + list(lin_files))
    if not files:
        raise InputError("no .lin files given (LIN_FILE... or --openfast-lin GLOB)")
    output = Path(output)
    check_writable([output], force)
    slopes = tower_top_slopes(model) if model else None
    hydro = _hydro(model) if model else None
    tol = TOLERANCE if tolerance is None else tolerance
    if not 0.0 <= tol < 1.0:
        raise InputError(f"--tolerance must be in [0, 1), got {tol!r}")
    full = plant_from_lin(files, tower_slopes=slopes, tolerance=tol, hydro=hydro,
                          source=f"{len(files)} OpenFAST linearization files"
                                 f"{', model ' + Path(model).name if model else ''}")
    prov = provenance()
    prov["lin_sha256"] = {Path(f).name: file_sha256(f) for f in files}
    prov["tolerance"] = tol
    write_outputs({output: plant_model_bytes(full, provenance=prov)}, force=force)
    result(n_points=full.n_points, n_states=full.n_states,
           wind_speeds=[float(v) for v in full.wind_speed])
    wrote([output], prefix=f"wrote {full.n_points} operating points "
                           f"({full.n_states} states each) to")


def _hydro(model):
    """The model's WAMIT data, or None (with a note) for a model without them."""
    from ..inputs.plant_model import hydro_data

    try:
        return hydro_data(model)
    except InputError as exc:
        click.echo(f"note: no platform-load inputs: {exc}", err=True)
        return None
