"""``fowt-tune upgrade-model``: copy an OpenFAST v4 model in the OpenFAST v5.0.0 format."""

from __future__ import annotations

from pathlib import Path

import click

from .common import force_option, format_option, grammar_output, quiet_option, result, \
    user_errors


@click.command("upgrade-model")
@click.argument("fst", metavar="MODEL.fst", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--outdir", required=True,
              type=click.Path(file_okay=False, path_type=Path),
              help="Folder to write the upgraded copy into: the model folder and the "
                   "sibling folders it names (../NAME/...) keep their layout inside it.")
@force_option("Overwrite files that exist in the output folder.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("upgrade-model")
def upgrade_model(fst, outdir, force, quiet, fmt):
    """Copy MODEL.fst (an OpenFAST v4 model) and edit its files to the OpenFAST v5.0.0
    input format, so that OpenFAST v5, openfast-io and fowt-tune read it.

    The lines v5 reads and v4 decks lack are added with their neutral values (the v4
    behaviour), the lines v5 no longer reads are removed, the ElastoDyn blade table loses
    its v4 PitchAxis column (openfast-io would read the twist as mass), and every other
    byte is kept; each edit is listed. A v5 deck is copied unchanged. Nothing is written
    outside the output folder, nothing is overwritten without --force.

    Exit codes: 0 done, 2 bad input (nothing written).
    """
    from ..inputs.openfast_upgrade import upgrade_model as plan
    from ..outputs.files import write_outputs

    up = plan(fst)
    files = {outdir / rel: content for rel, content in up.files.items()}
    write_outputs(files, force=force)
    new_fst = outdir / up.fst
    for rel, changes in up.changes.items():
        for change in changes:
            click.echo(f"{rel}: {change}", err=True)
    if not up.changed:
        click.echo("already in the OpenFAST v5.0.0 format: copied unchanged", err=True)
    result(fst=str(new_fst), changes={str(k): v for k, v in up.changes.items() if v})
    click.echo(f"wrote {len(files)} files; the model: {new_fst}")
    result(written=[str(p) for p in files])
