"""Committed tuning files: regenerate them all from one list, or check they are up to date.

The list (YAML) names, per output folder, a case file, the fields to set on it and
optionally a template DISCON.IN (``schedule --template``: only fowt-tune's blocks replaced)::

    schedules:
      iea15_zeta_0.25:
        case: ../examples/iea15_volturnus/case.yaml
        set: {control.zeta_plt: 0.25}
      iea22_recommended:
        case: ../examples/iea22_semi/case.yaml
        template: ../examples/iea22_semi/IEA-22-280-RWT-Semi_DISCON.IN

Paths are relative to the list's folder; each entry writes ``<name>/DISCON.IN``,
``schedule.csv`` and ``report.md`` there.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..inputs.errors import InputError


@dataclass
class Entry:
    """One committed tuning: its folder, case, overrides and template (or None)."""

    name: str
    outdir: Path
    case_path: Path
    overrides: dict
    template: Path | None = None


def load_list(path) -> list:
    """Read a schedules list.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    list of Entry

    Raises
    ------
    InputError
        For a missing file, unknown keys or a malformed entry.
    """
    from ..inputs.case import _check_keys, read_yaml

    path = Path(path)
    data = read_yaml(path, "schedules list")
    _check_keys(data or {}, ("schedules",), "", path)
    entries = []
    for name, spec in ((data or {}).get("schedules") or {}).items():
        _check_keys(spec, ("case", "set", "template"), f"schedules.{name}", path)
        if "case" not in spec:
            raise InputError("missing 'case'", path=path, field=f"schedules.{name}.case")
        overrides = spec.get("set") or {}
        if not isinstance(overrides, dict):
            raise InputError("expected a mapping of dotted fields", path=path,
                             field=f"schedules.{name}.set")
        template = spec.get("template")
        template = None if template is None else path.parent / str(template)
        if template is not None and not template.is_file():
            raise InputError("template DISCON.IN not found", path=path,
                             field=f"schedules.{name}.template")
        entries.append(Entry(str(name), path.parent / str(name), path.parent / spec["case"],
                             overrides, template))
    if not entries:
        raise InputError("no schedules listed", path=path, field="schedules")
    return entries


def render_entry(entry) -> dict:
    """The files of one entry, rendered.

    Parameters
    ----------
    entry : Entry
        One committed tuning of the list (:func:`load_list`).

    Returns
    -------
    dict of Path -> str
    """
    from ..inputs.case import load_case, with_overrides
    from ..readers.discon import template_values
    from .files import tuning_files
    from ..tuning.schedule import tune

    case = load_case(entry.case_path)
    if entry.overrides:
        case = with_overrides(case, entry.overrides)
    result = tune(case, template=template_values(entry.template))
    return tuning_files(result, entry.outdir, template=entry.template)


def stale_differences(files: dict, *, rtol=None) -> list:
    """The first difference of each file whose committed content differs from the rendered
    one, or that is missing: numbers within a relative tolerance, text exactly, versions and
    dates in the headers ignored (:func:`fowt_tune.outputs.compare.first_difference`).

    Parameters
    ----------
    files : dict of Path -> str
        What a fresh run writes.
    rtol : float, optional
        Relative tolerance on numbers (default 1e-9). [-]

    Returns
    -------
    list of fowt_tune.outputs.compare.Difference
        One per missing or differing file: the line, the parameter or column and the wind
        speed where it first differs, and how many more lines differ.
    """
    from .compare import RTOL, differences

    return differences(files, rtol=RTOL if rtol is None else rtol)
