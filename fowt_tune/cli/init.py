"""``fowt-tune init``: a complete, commented case file from a ROSCO tuning YAML."""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

import click

from .common import (force_option, format_option, grammar_output, output_file_option,
                     quiet_option, user_errors, wrote)
from .progress import progress_for


def _yaml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # shortest text that reads back to the same float
    if isinstance(value, int):
        return str(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_yaml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    return json.dumps(str(value), ensure_ascii=False)


def _relative(path, folder) -> str:
    try:
        return os.path.relpath(Path(path).resolve(), Path(folder).resolve())
    except ValueError:  # another drive (Windows)
        return str(Path(path).resolve())


def render_case(rosco, output: Path, check=None) -> str:
    """The case file text for a read ROSCO tuning YAML.

    Parameters
    ----------
    rosco : fowt_tune.inputs.rosco_yaml.RoscoCase
        The YAML and model data.
    output : Path
        Where the case will be written (paths inside are made relative to its folder).
    check : fowt_tune.inputs.openfast_model.LinearizationCheck, optional
        Comparison with OpenFAST's linearization, printed as comments.

    Returns
    -------
    str
        YAML with every case field, its unit and where its value came from.
    """
    from ..inputs.case import REQUIRED, SCHEMA

    folder = output.parent
    data, sources = rosco.data, rosco.sources
    lines = [f"# fowt-tune case written by `fowt-tune init` from {rosco.path.name}",
             f"# OpenFAST model: {_relative(rosco.fst, folder)}",
             "# Every field: value, [unit], where it came from. Edit freely: values written here",
             "# are used as they are. To re-derive them from the model at every run instead,",
             f"# use `rosco_tuning: {_relative(rosco.path, folder)}` and keep only the fields to "
             "override.",
             "# `schedule` on this file writes the same DISCON.IN as `schedule` on the YAML:",
             "# the `rosco_toolbox:` section at the end keeps what the YAML says about every",
             "# value fowt-tune does not tune (filters, notch, peak shaving, VS, WE, PA).", ""]
    lines.append(f"name: {_yaml_value(rosco.path.stem)}")
    lines.append(f"cp_surface: {_yaml_value(_relative(data['cp_surface'], folder))}"
                 f"   # {sources['cp_surface']}")
    lines.append(f"performance_file: {_yaml_value(_relative(data['performance_file'], folder))}"
                 "   # ROSCO's PerfFileName (same file)")
    lines.append("cp_surface_options:")
    for key, value in data["cp_surface_options"].items():
        lines.append(f"  {key}: {_yaml_value(value)}   # "
                     f"{sources.get('cp_surface_options.' + key, '')}")
    for section in ("turbine", "platform", "control"):
        lines += ["", f"{section}:"]
        given = data[section]
        for key, spec in SCHEMA[section].items():
            unit = f"[{spec.unit or '-'}]"
            if key in given:
                source = sources.get(f"{section}.{key}", "")
                lines.append(f"  {key}: {_yaml_value(given[key])}   # {unit} {source}")
            elif spec.default is None or spec.default is REQUIRED:
                lines.append(f"  # {key}:   # {unit} not given: {spec.doc}")
            else:
                lines.append(f"  {key}: {_yaml_value(spec.default)}   # {unit} fowt-tune "
                             f"default. {spec.doc}")
    lines += _toolbox_lines(rosco)
    model = rosco.model
    lines += ["", "# ---- how the platform parameters were derived (SI) ----"]
    for name, derived in model.details.items():
        lines.append(f"# {name} = {derived.value:.6g} {derived.unit}  ({derived.source})")
    lines.append(f"# nu_plt = sqrt(K_t/J_t) = {model.pitch_frequency:.4g} rad/s")
    if check is not None:
        lines += ["#", "# ---- check against OpenFAST's linearization of this model ----"]
        lines += [f"# {line}" for line in check.lines()]
    if rosco.notes:
        lines += ["", "# ---- not used by fowt-tune ----"]
        lines += [f"# note: {note}" for note in rosco.notes]
    return "\n".join(lines) + "\n"


def _toolbox_lines(rosco) -> list:
    """The ``rosco_toolbox:`` section: the YAML's values ROSCO's toolbox rules read for the
    DISCON.IN parameters fowt-tune does not tune (those that feed only what fowt-tune tunes,
    :data:`~fowt_tune.inputs.rosco_yaml.TUNED_KEYS`, are left out)."""
    from ..inputs.rosco_yaml import TUNED_KEYS, toolbox_keys

    options = rosco.data.get("rosco_options") or {}
    allowed = set(toolbox_keys()) - set(TUNED_KEYS)
    kept = {k: v for k, v in options.items() if k in allowed}
    if not kept:
        return []
    lines = ["", "# ROSCO 2.10.6's toolbox derives DISCON.IN's filters, notch, peak shaving, VS, WE",
             "# and PA values from these (fowt_tune.tuning.rosco_defaults; docs/rosco-yaml.md).",
             "# fowt-tune tunes PC_GS_*, Fl_* and F_Fl* itself from the sections above.",
             "rosco_toolbox:"]
    for key, value in kept.items():
        lines.append(f"  {key}: {_yaml_value(value)}   # "
                     f"{rosco.sources.get('rosco_toolbox.' + key, '')}")
    return lines


def _default_lin_files(fst: Path) -> list:
    return sorted(set(fst.parent.glob("*.lin")) | set(fst.parent.glob("*/*.lin")))


def _write_checked(output: Path, text: str, rosco) -> None:
    """Write the case only if it loads as a case (:func:`fowt_tune.inputs.case.load_case`,
    every field and what they imply together): staged beside ``output``, loaded from there
    (its paths are relative to that folder), then renamed; a value the case refuses is
    named by the ROSCO YAML key or model file it came from, and nothing is written."""
    from ..inputs.case import load_case
    from ..inputs.errors import InputError
    from ..outputs.files import create_beside, remove_stale_staging

    made = [p for p in [output.parent, *output.parent.parents] if not p.exists()]
    output.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_staging(output)
    fd, staged = create_beside(output, ".tmp.yaml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)
        try:
            load_case(staged)
        except InputError as exc:
            source = rosco.sources.get(exc.field or "", "")
            origin = f", from {source}" if source else ""
            raise InputError(f"the case init would write is refused: {exc.message} "
                             f"({exc.field or 'case'}{origin}); nothing written",
                             path=rosco.path) from None
        os.replace(staged, output)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(staged)
        for folder in made:
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


@click.command()
@click.argument("rosco_yaml", type=click.Path(dir_okay=False, path_type=Path))
@output_file_option("The case file to write.", required=True)
@click.option("--lin", "lin_globs", multiple=True, metavar="GLOB",
              help="OpenFAST .lin files of this model to compare the platform pitch mode with "
                   "(default: *.lin beside the .fst and one folder below).")
@click.option("--no-lin", is_flag=True, help="Do not compare with a linearization.")
@force_option("Overwrite an existing case file.")
@quiet_option()
@format_option()
@user_errors
@grammar_output("init")
def init(rosco_yaml, output, lin_globs, no_lin, force, quiet, fmt):
    """Write a complete, commented case file from ROSCO_YAML (a ROSCO tuning YAML) and the
    OpenFAST model it names: turbine, platform pitch inertia/stiffness/damping, control
    targets, with each value's unit and source. Needs the 'openfast' extra.

    Exit codes: 0 done, 2 bad input (nothing written).
    """
    from ..inputs.openfast_model import linearization_check
    from ..inputs.case import read_rosco_case
    from ..outputs.files import check_writable

    check_writable([output], force)
    shown = progress_for(quiet)
    shown.stage(f"reading {rosco_yaml} and the OpenFAST model it names")
    rosco = read_rosco_case(rosco_yaml)
    check = None
    if not no_lin:
        if lin_globs:
            from ..readers.openfast_lin import expand_lin_globs

            files = expand_lin_globs(list(lin_globs))
        else:
            files = _default_lin_files(rosco.fst)
        if files:
            with shown.bar(len(files), f"{len(files)} .lin files") as advance:
                check = linearization_check(rosco.model, files, progress=advance)
    text = render_case(rosco, output, check)
    _write_checked(output, text, rosco)
    for note in rosco.notes:
        click.echo(f"note: {note}", err=True)
    if check is not None:
        for line in check.lines()[:2]:
            click.echo(line)
    wrote([output])
