"""Study files: base cases and a ``vary:`` block over dotted case fields, expanded as a
full grid or zipped into design variants (validated once per distinct value)."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputError
from .ranges import range_values


STUDY_KEYS = ("case", "cases", "mode", "vary", "name", "description")
#: Longest base-case part of a variant id (a folder name; the hash keeps ids distinct).
MAX_ID_NAME = 60


def safe_name(name: str) -> str:
    """A case name as one harmless folder-name component: letters, digits, '.', '_', '-'.

    Path separators, '..', control characters and leading dots are replaced, so a variant
    folder named after ``name`` always stays inside the batch output folder.

    Parameters
    ----------
    name : str
        A case's ``name`` (any text).

    Returns
    -------
    str
        Non-empty, at most :data:`MAX_ID_NAME` characters, no leading '.' or '-'.
    """
    import re

    text = re.sub(r"[^A-Za-z0-9._-]+", "_", str(name))
    text = re.sub(r"\.{2,}", "_", text).lstrip(".-_")[:MAX_ID_NAME]
    return text or "case"


@dataclass
class Variant:
    """One design variant.

    Attributes
    ----------
    id : str
        Stable id: base case name and a hash of the varied values.
    base : int
        Index of the base case in the study.
    values : dict
        Varied dotted fields and their values.
    error : str or None
        Why the variant is invalid (then it is not analysed).
    label : str
        What a reader knows the variant by: its varied values (and base case, when the
        study has several), :func:`variant_label`.
    """

    id: str
    base: int
    values: dict
    error: str | None = None
    #: The varied values as text (:func:`variant_label`), e.g. ``zeta_plt=0.25, nu_rot=0.1``.
    label: str = ""


@dataclass
class Study:
    """A parsed study file."""

    path: Path
    cases: list
    vary: dict
    mode: str
    variants: list = field(default_factory=list)


def variant_label(values, case_name=None) -> str:
    """A variant named by its varied values: ``zeta_plt=0.25, k_beta_strategy=zeta``.

    Parameters
    ----------
    values : dict
        Dotted case field -> value. A field is named by its last part unless two varied
        fields share it (then in full).
    case_name : str, optional
        The base case, put first (studies with several base cases).

    Returns
    -------
    str
        ``"base case"`` when nothing is varied and no case name is given.
    """
    last = [key.rsplit(".", 1)[-1] for key in values]
    parts = [f"{short if last.count(short) == 1 else key}={_text(value)}"
             for key, short, value in zip(values, last, values.values())]
    if case_name is not None:
        parts.insert(0, str(case_name))
    return ", ".join(parts) or "base case"


def _text(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_text(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


def load_study(path) -> Study:
    """Read a study file and expand its variants.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Study

    Raises
    ------
    InputError
        For unknown keys or field paths, empty value lists, zipped lists of unequal length,
        unreadable base cases.
    """
    from .case import _check_keys, field_paths, load_case, read_yaml, with_overrides

    path = Path(path)
    data = read_yaml(path, "study file")
    _check_keys(data or {}, STUDY_KEYS, "", path)
    data = data or {}
    names = data.get("cases", data.get("case"))
    if names is None:
        raise InputError("give the base case(s): case: FILE or cases: [FILE, ...]", path=path)
    names = names if isinstance(names, list) else [names]
    cases = [load_case((path.parent / str(n)) if not Path(str(n)).is_absolute() else n)
             for n in names]
    seen = {}
    for i, case in enumerate(cases):
        name = safe_name(case.name)
        if name in seen:  # the variant folders are named after the case
            raise InputError(f"cases {seen[name] + 1} and {i + 1} ({names[seen[name]]} and "
                             f"{names[i]}) share the name '{case.name}': give each base case "
                             "its own name: (its variant folders are named after it)",
                             path=path, field="cases")
        seen[name] = i
    mode = data.get("mode", "grid")
    if mode not in ("grid", "zip"):
        raise InputError(f"expected grid or zip, got {mode!r}", path=path, field="mode")
    vary_spec = data.get("vary") or {}
    if not isinstance(vary_spec, dict):
        raise InputError("expected a mapping of dotted case fields to values", path=path,
                         field="vary")
    known = field_paths()
    vary = {}
    for key, spec in vary_spec.items():
        if key not in known:
            raise InputError(f"unknown case field '{key}' (e.g. control.zeta_plt, "
                             "control.nu_rot, platform.pitch_stiffness)", path=path,
                             field=f"vary.{key}")
        vary[key] = range_values(spec, f"vary.{key}", path)
    if mode == "zip" and len({len(v) for v in vary.values()}) > 1:
        lengths = ", ".join(f"{k}: {len(v)}" for k, v in vary.items())
        raise InputError(f"zipped lists must have equal lengths ({lengths})", path=path,
                         field="vary")
    keys = list(vary)
    from .limits import MAX_VARIANTS, check_count

    size = len(cases) * (math.prod(len(v) for v in vary.values()) if mode == "grid"
                         else (len(next(iter(vary.values()))) if vary else 1))
    check_count(size, MAX_VARIANTS, "variants", "vary", path)
    if mode == "grid":
        combos = list(itertools.product(*(vary[k] for k in keys))) if keys else [()]
    else:
        combos = list(zip(*(vary[k] for k in keys))) if keys else [()]

    # validate each distinct (field, value) once; a bad value fails its variants only
    bad = {}
    for key in keys:
        for value in vary[key]:
            token = (key, json.dumps(value, default=repr))
            for case in cases:
                try:
                    with_overrides(case, {key: value}, where=str(path))
                except InputError as exc:
                    bad[token] = exc.message
                    break
    variants = []
    tokens = {k: [json.dumps(v, default=repr) for v in vary[k]] for k in keys}
    if mode == "grid":
        index_combos = itertools.product(*(range(len(vary[k])) for k in keys))
    else:
        index_combos = zip(*(range(len(vary[k])) for k in keys))
    index_combos = list(index_combos) if keys else [()]
    for b, case in enumerate(cases):
        for combo, indices in zip(combos, index_combos):
            values = dict(zip(keys, combo))
            errors = [f"{k} = {values[k]!r}: {bad[(k, tokens[k][i])]}"
                      for k, i in zip(keys, indices) if (k, tokens[k][i]) in bad]
            # = json.dumps(values, sort_keys=True), without re-encoding every value
            text = "{" + ", ".join(f"{json.dumps(k)}: {tokens[k][i]}" for k, i in
                                   sorted(zip(keys, indices))) + "}"
            digest = hashlib.sha1(text.encode()).hexdigest()[:10]
            label = variant_label(values, case.name if len(cases) > 1 else None)
            variants.append(Variant(f"{safe_name(case.name)}-{digest}", b, values,
                                    "; ".join(errors) or None, label))
    ids = [v.id for v in variants]
    if len(set(ids)) != len(ids):
        raise InputError("two variants have the same values (repeated entries in vary?)",
                         path=path, field="vary")
    return Study(path=path, cases=cases, vary=vary, mode=mode, variants=variants)
