"""Bring an OpenFAST v4 model to the input format of OpenFAST v5.0.0, by text edits.

openfast-io (and OpenFAST v5.0.0 itself) cannot read a v4 deck: v5 reads lines that v4 decks
do not have, and reads them by position. :func:`upgrade_model` copies the model (the
``.fst``'s folder and every sibling folder its files name as ``../NAME/...``) and edits the
module files line by line, keeping every other byte:

* ``.fst``: ``ModCoupling`` after ``DT``; ``RhoInf``, ``ConvTol``, ``MaxConvIter`` after
  ``NumCrctn``; ``NRotors`` before ``CompElast``; ``CompSoil`` after ``CompIce``;
  ``MirrorRotor`` after ``MHK``; ``SoilFile`` after ``IceFile``;
* ElastoDyn: ``PitchDOF`` after ``EdgeDOF``; ``PtfmRefxt``, ``PtfmRefyt`` before
  ``PtfmRefzt``; ``PBrIner(1..3)``, ``BlPIner(1..3)`` after ``TipMass(3)``;
  ``HubIner_Teeter`` after ``HubIner``;
* ElastoDyn blade: the distributed-property table keeps the columns v5 reads, by header
  name (BlFract, StrcTwst, BMassDen, FlpStff, EdgStff): the v4 ``PitchAxis`` (or FAST 7
  ``AeroCent``) column goes, which openfast-io would otherwise read as twist, so that the
  twist is read as mass;
* AeroDyn: ``Buoyancy`` removed; the tower table gains ``TwrCp`` and ``TwrCa`` columns (0);
* HydroDyn: ``NAddDOF`` after ``PtfmCOByt``; ``HstMod`` after ``AMMod``;
* SeaState: ``WvCrntMod`` after ``WaveStMod``;
* ServoDyn: ``PitNeut(1..3)``, ``PitSpr(1..3)``, ``PitDamp(1..3)`` after ``TPCOn``;
* BeamDyn blade (read by openfast-io whenever the ``.fst`` names one, even with
  ``CompElast = 1``): the modal-damping block (``n_modes`` 1, ``zeta`` 0.01, used only with
  ``damp_type = 2``) after the stiffness-proportional damping coefficients.

Every added value is OpenFAST's neutral choice (the v4 behaviour: loose coupling, one
rotor, no pitch springs, no extra DOF, hydrostatics to the still-water level). A line is
added only where it is missing, so a v5 deck comes out unchanged. Decks older than v4 (no
``CompSeaSt`` in the ``.fst``: the sea state still inside HydroDyn) are refused with an
error naming the file.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputError

#: A folder bigger than this is not copied (the model is not a model folder). [bytes]
MAX_MODEL_BYTES = 2_000_000_000


@dataclass(frozen=True)
class Insert:
    """Add ``key`` (with ``value``) next to an anchor line when the file lacks it.

    Attributes
    ----------
    key : str
        The parameter name OpenFAST v5.0.0 reads.
    value : str
        Its neutral value (as written in the file).
    comment : str
        The description written after the name.
    after, before : str or None
        The anchor parameter (exactly one is given).
    """

    key: str
    value: str
    comment: str
    after: str | None = None
    before: str | None = None


@dataclass(frozen=True)
class Remove:
    """Remove the line of ``key`` (a parameter OpenFAST v5.0.0 no longer reads).

    Attributes
    ----------
    key : str
    why : str
    """

    key: str
    why: str


def _three(name, value, comment, after):
    """Inserts of ``name(1)``..``name(3)`` after ``after``, in order."""
    out, anchor = [], after
    for k in (1, 2, 3):
        out.append(Insert(f"{name}({k})", value, comment.format(k=k), after=anchor))
        anchor = f"{name}({k})"
    return out


#: Module -> the line edits that take its v4 file to v5.0.0 (in the order applied).
RULES = {
    "fst": (
        Insert("ModCoupling", "1", "Module coupling method (switch) {1=loose; 2=tight with "
               "fixed Jacobian updates (DT_UJac); 3=tight with automatic Jacobian updates}",
               after="DT"),
        Insert("RhoInf", "0.0", "Numerical damping parameter for tight coupling "
               "generalized-alpha integrator (-) [0.0 to 1.0]", after="NumCrctn"),
        Insert("ConvTol", "1e-4", "Convergence iteration error tolerance for tight coupling "
               "generalized alpha integrator (-)", after="RhoInf"),
        Insert("MaxConvIter", "6", "Maximum number of convergence iterations for tight "
               "coupling generalized alpha integrator (-)", after="ConvTol"),
        Insert("NRotors", "1", "Number of rotors in turbine (-)", before="CompElast"),
        Insert("CompSoil", "0", "Compute soil-structural dynamics (switch) {0=None; "
               "1=SoilDyn}", after="CompIce"),
        Insert("MirrorRotor", "F", "Flag to reverse rotor rotation direction [1 to NRotors] "
               "{F=Normal, T=Mirror}", after="MHK"),
        Insert("SoilFile", '"unused"', "Name of the file containing the SoilDyn input "
               "parameters (quoted string)", after="IceFile"),
    ),
    "ElastoDyn": (
        Insert("PitchDOF", "False", "Blade pitch DOF (flag)", after="EdgeDOF"),
        Insert("PtfmRefxt", "0.0", "Downwind distance from the ground level to the platform "
               "reference point (meters)", before="PtfmRefzt"),
        Insert("PtfmRefyt", "0.0", "Lateral distance from the ground level to the platform "
               "reference point (meters)", before="PtfmRefzt"),
        *_three("PBrIner", "0.0", "Pitch bearing inertia, blade {k} (kg m^2)", "TipMass(3)"),
        *_three("BlPIner", "0.0", "Blade pitch inertia, blade {k} (kg m^2)", "PBrIner(3)"),
        Insert("HubIner_Teeter", "0.0", "Hub inertia about teeter axis (2-blades) (kg m^2)",
               after="HubIner"),
    ),
    "AeroDyn": (
        Remove("Buoyancy", "AeroDyn v5 computes buoyancy only for MHK turbines"),
    ),
    "HydroDyn": (
        Insert("NAddDOF", "0", "Number of additional generalized DOF of each WAMIT body (-) "
               "[1 to NBody] [>=0; =0 if NBody>1; only used when PotMod=1]",
               after="PtfmCOByt"),
        Insert("HstMod", "0", "Method of computing hydrostatic loads. (0: Up to the still "
               "water level. 1: Up to the instantaneous free surface)", after="AMMod"),
    ),
    "SeaState": (
        Insert("WvCrntMod", "0", "Combined wave-current modeling option {0: simple "
               "superposition, 1: include Doppler effect, 2: include both Doppler effect and "
               "wave amplitude/spectrum scaling} (switch)", after="WaveStMod"),
    ),
    "ServoDyn": (
        *_three("PitNeut", "0.0", "Blade {k} neutral pitch position--pitch spring moment is "
                "zero at this pitch (degrees)", "TPCOn"),
        *_three("PitSpr", "0.0", "Blade {k} pitch spring constant (N-m/rad)", "PitNeut(3)"),
        *_three("PitDamp", "0.0", "Blade {k} pitch damping constant (N-m/(rad/s))",
                "PitSpr(3)"),
    ),
}

#: The ElastoDyn blade-table columns OpenFAST v5.0.0 reads, in its order.
BLADE_COLUMNS = ("BlFract", "StrcTwst", "BMassDen", "FlpStff", "EdgStff")
#: AeroDyn v5 tower-table columns after TwrCb (added as zeros where missing).
TOWER_EXTRA_COLUMNS = ("TwrCp", "TwrCa")

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\(\d+\))?$")


def line_key(line: str) -> str | None:
    """The parameter name of an OpenFAST input line ``VALUE(S)  NAME  - comment``.

    Parameters
    ----------
    line : str

    Returns
    -------
    str or None
        The name (as written), or None for a line with no parameter name (tables,
        separators, comments).
    """
    words = line.split()
    for i, word in enumerate(words[1:5], 1):
        if word.startswith("-") or word.startswith("!"):
            return None
        if _NAME.match(word) and not _is_value(word):
            prev = words[i - 1]
            if prev.endswith(",") or _is_value(prev) or i == 1:
                return word
    return None


def _is_value(word: str) -> bool:
    if word.lower() in ("true", "false", "t", "f", "default", "none", "unused", "ranlux"):
        return True
    try:
        float(word.rstrip(","))
        return True
    except ValueError:
        return False


def _key_lines(lines) -> dict:
    """Lower-case parameter name -> index of its (first) line."""
    out = {}
    for i, line in enumerate(lines):
        key = line_key(line)
        if key is not None:
            out.setdefault(key.lower(), i)
    return out


def _format(value, key, comment) -> str:
    return f"{value:<22} {key:<11} - {comment}"


def _newline(text: str) -> str:
    return "\r\n" if "\r\n" in text else "\n"


def apply_rules(module: str, text: str, path=None):
    """Apply :data:`RULES` of one module to a file's text.

    Parameters
    ----------
    module : str
        A key of :data:`RULES`.
    text : str
        The file's text.
    path : Path, optional
        For error messages.

    Returns
    -------
    text : str
        The edited text (``text`` itself when nothing applied).
    changes : list of str
        One line per edit, e.g. ``added ModCoupling = 1 after DT``.

    Raises
    ------
    InputError
        When an anchor line is missing (the file is not the module's v4 format).
    """
    nl = _newline(text)
    lines = text.split(nl)
    changes = []
    for rule in RULES[module]:
        keys = _key_lines(lines)
        if isinstance(rule, Remove):
            if rule.key.lower() in keys:
                del lines[keys[rule.key.lower()]]
                changes.append(f"removed {rule.key} ({rule.why})")
            continue
        if rule.key.lower() in keys:
            continue
        anchor = rule.after or rule.before
        if anchor.lower() not in keys:
            raise InputError(f"no {anchor} line, so {rule.key} cannot be placed: not an "
                             f"OpenFAST v4 {module} file", path=path)
        at = keys[anchor.lower()] + (1 if rule.after else 0)
        lines.insert(at, _format(rule.value, rule.key, rule.comment))
        where = f"after {rule.after}" if rule.after else f"before {rule.before}"
        changes.append(f"added {rule.key} = {rule.value} {where}")
    return (nl.join(lines) if changes else text), changes


def _table_start(lines, first_column):
    """Index of the header line whose first word is ``first_column`` (or None)."""
    for i, line in enumerate(lines):
        words = line.split()
        if words and words[0].lower() == first_column.lower():
            return i
    return None


def _count(lines, key, path):
    keys = _key_lines(lines)
    if key.lower() not in keys:
        raise InputError(f"no {key} line", path=path)
    word = lines[keys[key.lower()]].split()[0]
    try:
        return int(float(word))
    except ValueError:
        raise InputError(f"{key} = {word!r}: expected a whole number", path=path,
                         line=keys[key.lower()] + 1) from None


def upgrade_blade_table(text: str, path=None):
    """Keep the ElastoDyn blade-table columns OpenFAST v5.0.0 reads (:data:`BLADE_COLUMNS`).

    Parameters
    ----------
    text : str
        An ElastoDyn blade file.
    path : Path, optional

    Returns
    -------
    text : str
    changes : list of str

    Raises
    ------
    InputError
        When the table lacks one of the columns v5 reads, or a row is short.
    """
    nl = _newline(text)
    lines = text.split(nl)
    head = _table_start(lines, "BlFract")
    if head is None:
        raise InputError("no blade property table (a header line starting with BlFract)",
                         path=path)
    names = lines[head].split()
    if [n.lower() for n in names] == [c.lower() for c in BLADE_COLUMNS]:
        return text, []
    lower = [n.lower() for n in names]
    missing = [c for c in BLADE_COLUMNS if c.lower() not in lower]
    if missing:
        raise InputError(f"the blade table has columns {' '.join(names)}; OpenFAST v5 needs "
                         f"{', '.join(missing)}", path=path, line=head + 1)
    keep = [lower.index(c.lower()) for c in BLADE_COLUMNS]
    n_rows = _count(lines, "NBlInpSt", path)
    units = lines[head + 1].split()
    out = lines[:head]
    out.append("    " + "      ".join(BLADE_COLUMNS))
    out.append("    " + "      ".join(units[k] if k < len(units) else "(-)" for k in keep))
    for r in range(n_rows):
        i = head + 2 + r
        words = lines[i].split() if i < len(lines) else []
        if len(words) < len(names):
            raise InputError(f"blade table row {r + 1} has {len(words)} values, the header "
                             f"{len(names)}", path=path, line=i + 1)
        out.append(" " + "  ".join(words[k] for k in keep))
    out += lines[head + 2 + n_rows:]
    dropped = [n for k, n in enumerate(names) if k not in keep]
    return nl.join(out), [f"blade table: dropped column(s) {', '.join(dropped)} "
                          f"({n_rows} rows; v5 reads {' '.join(BLADE_COLUMNS)})"]


def upgrade_beamdyn_blade(text: str, path=None):
    """Add BeamDyn v5's modal-damping block to a v4 BeamDyn blade file where it is missing.

    Parameters
    ----------
    text : str
        A BeamDyn blade file.
    path : Path, optional

    Returns
    -------
    text : str
    changes : list of str

    Raises
    ------
    InputError
        When the file has no ``mu1`` damping-coefficient header.
    """
    nl = _newline(text)
    lines = text.split(nl)
    if "n_modes" in _key_lines(lines):
        return text, []
    head = _table_start(lines, "mu1")
    if head is None:
        raise InputError("no damping coefficients (a header line starting with mu1): not "
                         "a BeamDyn blade file", path=path)
    lines[head + 3:head + 3] = [
        "------ Modal Damping [used only if damp_type=2] --------------------------------",
        _format("1", "n_modes", "Number of modal damping coefficients (-)"),
        _format("0.01", "zeta", "Damping coefficients for mode 1 through n_modes"),
    ]
    return nl.join(lines), ["added the modal damping block (n_modes = 1, zeta = 0.01; "
                            "used only with damp_type = 2)"]


def upgrade_tower_table(text: str, path=None):
    """Add AeroDyn v5's ``TwrCp`` and ``TwrCa`` tower-table columns (zeros) where missing.

    Parameters
    ----------
    text : str
        An AeroDyn primary file.
    path : Path, optional

    Returns
    -------
    text : str
    changes : list of str
    """
    nl = _newline(text)
    lines = text.split(nl)
    head = _table_start(lines, "TwrElev")
    if head is None:
        return text, []
    names = [w for w in lines[head].split("!")[0].split()]
    lower = [n.lower() for n in names]
    extra = [c for c in TOWER_EXTRA_COLUMNS if c.lower() not in lower]
    if not extra or "twrcb" not in lower:
        return text, []
    n_rows = _count(lines, "NumTwrNds", path)
    note = lines[head][len(lines[head].split("!")[0]):]
    lines[head] = lines[head].split("!")[0].rstrip() + "".join(
        f"          {c}" for c in extra) + ("  " + note if note else "")
    lines[head + 1] = lines[head + 1].rstrip() + "            (-)" * len(extra)
    for r in range(n_rows):
        i = head + 2 + r
        if len(lines[i].split()) < len(names):
            raise InputError(f"tower table row {r + 1} has fewer values than the header",
                             path=path, line=i + 1)
        lines[i] = lines[i].rstrip() + "  0.000000000000000e+00" * len(extra)
    return nl.join(lines), [f"tower table: added column(s) {', '.join(extra)} = 0 "
                            f"({n_rows} rows)"]


def require_v5(fst) -> None:
    """Raise a clear error when an ``.fst`` is not in the OpenFAST v5.0.0 format.

    Only the main file is looked at (its v5 lines are the first a v4 deck lacks).

    Parameters
    ----------
    fst : str or Path

    Raises
    ------
    InputError
        Naming the first v5 line the file lacks and the command that converts the model.
    """
    path = Path(fst)
    if not path.is_file():
        return  # the reader reports the missing file
    keys = _key_lines(_read_text(path).splitlines())
    for rule in RULES["fst"]:
        if rule.key.lower() not in keys:
            raise InputError(f"no {rule.key} line: the model is in an OpenFAST format older "
                             f"than v5.0.0; convert it with 'fowt-tune upgrade-model "
                             f"{path.name} -o DIR'", path=path)


# --------------------------------------------------------------------------- the deck


@dataclass
class ModelUpgrade:
    """The upgraded copy of a model, ready to write.

    Attributes
    ----------
    source : Path
        The ``.fst`` given.
    base : Path
        The folder the copy mirrors (the parent of the ``.fst``'s folder).
    fst : Path
        The ``.fst`` relative to ``base``.
    files : dict
        Path relative to ``base`` -> content (str for the edited files, bytes otherwise).
    changes : dict
        Path relative to ``base`` -> list of the edits made to it.
    """

    source: Path
    base: Path
    fst: Path
    files: dict = field(default_factory=dict)
    changes: dict = field(default_factory=dict)

    @property
    def changed(self) -> bool:
        """True when any file was edited."""
        return any(self.changes.values())


def _read_text(path: Path) -> str:
    from .errors import read_user_text

    return read_user_text(path, "OpenFAST input file")


def _file_value(lines, key):
    """The (unquoted) file name on the line of ``key``, or None."""
    keys = _key_lines(lines)
    i = keys.get(key.lower())
    if i is None:
        return None
    word = lines[i].split()[0]
    if word[:1] in "\"'":
        match = re.match(r"\s*([\"'])(.*?)\1", lines[i])
        word = match.group(2) if match else word.strip("\"'")
    return word


def _is_file(name) -> bool:
    return bool(name) and name.strip().lower() not in ("none", "unused", "")


_SIBLING = re.compile(r"""["']?\.\.[/\\]([^/\\"'\s]+)[/\\]""")


def _deck_folders(folder: Path) -> list:
    """The model folder and the sibling folders its text files name as ``../NAME/``."""
    names = {folder.name}
    for path in folder.rglob("*"):
        if path.is_file() and path.suffix.lower() in (".fst", ".dat", ".in", ".txt", ".inp"):
            try:
                text = path.read_text(errors="replace")
            except OSError:
                continue
            names.update(m.group(1) for m in _SIBLING.finditer(text))
    folders = []
    for name in sorted(names):
        candidate = folder.parent / name
        if candidate.is_dir():
            folders.append(candidate)
    return folders


def upgrade_model(fst) -> ModelUpgrade:
    """Read a model and return its upgraded copy (nothing is written).

    Parameters
    ----------
    fst : str or Path
        The OpenFAST ``.fst`` (v4 or v5.0.0 format).

    Returns
    -------
    ModelUpgrade

    Raises
    ------
    InputError
        For a missing file, a deck older than v4, a module file without the lines the
        edits are anchored to, or a model folder larger than :data:`MAX_MODEL_BYTES`.
    """
    src = Path(fst)
    if not src.is_file():
        raise InputError("OpenFAST input file (.fst) not found", path=src)
    src = src.resolve()
    base = src.parent.parent
    up = ModelUpgrade(source=src, base=base, fst=src.relative_to(base))
    total = 0
    for folder in _deck_folders(src.parent):
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                total += path.stat().st_size
                if total > MAX_MODEL_BYTES:
                    raise InputError(f"the model folders hold more than "
                                     f"{MAX_MODEL_BYTES / 1e9:g} GB; copy the model folder "
                                     "alone beside its sibling folders", path=folder)
                up.files[path.relative_to(base)] = path.read_bytes()

    def edit(rel: Path, module: str):
        path = base / rel
        if rel not in up.files:
            raise InputError(f"{module} file not found (named in the model)", path=path)
        text = _read_text(path)
        new, changes = apply_rules(module, text, path) if module in RULES else (text, [])
        if module == "AeroDyn":
            new, more = upgrade_tower_table(new, path)
            changes += more
        if module == "ElastoDynBlade":
            new, changes = upgrade_blade_table(text, path)
        if module == "BeamDynBlade":
            new, changes = upgrade_beamdyn_blade(text, path)
        if changes:
            up.files[rel] = new
        up.changes[rel] = up.changes.get(rel, []) + changes
        return new

    main_lines = _read_text(src).splitlines()
    keys = _key_lines(main_lines)
    if "compseast" not in keys:
        raise InputError("no CompSeaSt line: the deck is older than OpenFAST v4 (sea state "
                         "inside HydroDyn); fowt-tune upgrades v4 decks to v5.0.0 only",
                         path=src)
    main_text = edit(up.fst, "fst")
    main_lines = main_text.splitlines()
    modules = {"EDFile": "ElastoDyn", "AeroFile": "AeroDyn", "ServoFile": "ServoDyn",
               "SeaStFile": "SeaState", "HydroFile": "HydroDyn"}
    switch = {"AeroFile": ("CompAero", 2), "ServoFile": ("CompServo", 1),
              "SeaStFile": ("CompSeaSt", 1), "HydroFile": ("CompHydro", 1),
              "EDFile": ("CompElast", None)}
    for key, module in modules.items():
        name = _file_value(main_lines, key)
        flag, wanted = switch[key]
        value = _file_value(main_lines, flag)
        if not _is_file(name) or (wanted is not None and value != str(wanted)):
            continue
        rel = Path(os.path.normpath(up.fst.parent / name))
        text = edit(rel, module)
        if module == "ElastoDyn":
            ed_lines = text.splitlines()
            seen = set()
            for k in (1, 2, 3):
                blade = _file_value(ed_lines, f"BldFile({k})") or _file_value(
                    ed_lines, f"BldFile{k}")
                if _is_file(blade) and blade not in seen:
                    seen.add(blade)
                    edit(Path(os.path.normpath(rel.parent / blade)), "ElastoDynBlade")
    seen = set()
    for k in (1, 2, 3):
        name = _file_value(main_lines, f"BDBldFile({k})")
        rel = Path(os.path.normpath(up.fst.parent / name)) if _is_file(name) else None
        if rel is None or rel in seen or rel not in up.files:
            continue  # openfast-io reads a BeamDyn file only when it exists
        seen.add(rel)
        blade = _file_value(_read_text(base / rel).splitlines(), "BldFile")
        if _is_file(blade):
            edit(Path(os.path.normpath(rel.parent / blade)), "BeamDynBlade")
    return up
