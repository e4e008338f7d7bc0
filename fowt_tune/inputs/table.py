"""Operating points and their aerodynamic sensitivities: the table every source produces.

The table (CSV, ``#`` comment lines allowed) has one row per operating point and the columns
of :data:`COLUMNS`, in SI by default. Derivatives with respect to speed are per **rotor**
(LSS) speed, as aero tools and OpenFAST give them (method.md §1). Other units are declared
either by a header suffix (``dTa_dV [kN.s]``) or by a units row right under the header
(``m/s,rad,kN.m.s/rad,...``), so tables printed in kN load as printed.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, read_user_text
from .units import format_dims, parse_unit

#: Required columns, their SI unit and (force, length, time) dimension.
COLUMNS = {
    "wind_speed": ("m/s", (0, 1, -1)),
    "pitch": ("rad", (0, 0, 0)),
    "dTa_dOmega": ("N.m.s/rad", (1, 1, 1)),
    "dTa_dV": ("N.s", (1, 0, 1)),
    "dTa_dbeta": ("N.m/rad", (1, 1, 0)),
    "dFa_dOmega": ("N.s/rad", (1, 0, 1)),
    "dFa_dV": ("N.s/m", (1, -1, 1)),
    "dFa_dbeta": ("N/rad", (1, 0, 0)),
}
#: Optional numeric columns.
OPTIONAL_COLUMNS = {
    "rotor_speed": ("rad/s", (0, 0, -1)),
}
#: Optional text column naming each row (e.g. the paper's case names).
LABEL_COLUMNS = ("label", "case")

DERIVATIVES = ("dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega", "dFa_dV", "dFa_dbeta")


@dataclass
class OperatingPoints:
    """Steady operating points and the linearized aerodynamics at each (all SI).

    Attributes
    ----------
    wind_speed : numpy.ndarray
        Hub-height wind speed, strictly increasing. [m/s]
    pitch : numpy.ndarray
        Steady collective blade pitch, positive to feather. [rad]
    rotor_speed : numpy.ndarray
        Steady rotor (LSS) speed, NaN where unknown. [rad/s]
    dTa_dOmega : numpy.ndarray
        Aerodynamic torque per rotor speed. [N·m·s/rad]
    dTa_dV : numpy.ndarray
        Aerodynamic torque per relative wind speed. [N·s]
    dTa_dbeta : numpy.ndarray
        Aerodynamic torque per blade pitch. [N·m/rad]
    dFa_dOmega : numpy.ndarray
        Rotor thrust per rotor speed. [N·s/rad]
    dFa_dV : numpy.ndarray
        Rotor thrust per relative wind speed. [N·s/m]
    dFa_dbeta : numpy.ndarray
        Rotor thrust per blade pitch. [N/rad]
    labels : list of str, optional
        A name per row (e.g. a case name), empty when the table has none.
    source : str
        Where the numbers came from (file path, generator), for report headers.
    """

    wind_speed: np.ndarray
    pitch: np.ndarray
    rotor_speed: np.ndarray
    dTa_dOmega: np.ndarray
    dTa_dV: np.ndarray
    dTa_dbeta: np.ndarray
    dFa_dOmega: np.ndarray
    dFa_dV: np.ndarray
    dFa_dbeta: np.ndarray
    labels: list = field(default_factory=list)
    source: str = ""

    def __len__(self) -> int:
        return len(self.wind_speed)

    def to_frame(self):
        """The table as a pandas DataFrame with the columns of :data:`COLUMNS` (SI)."""
        import pandas as pd

        data = {"wind_speed": self.wind_speed, "rotor_speed": self.rotor_speed,
                "pitch": self.pitch}
        data.update({name: getattr(self, name) for name in DERIVATIVES})
        return pd.DataFrame(data)

    @classmethod
    def from_columns(cls, columns: dict, *, source: str = "", labels=None,
                     lines=None, path=None, row_paths=None) -> "OperatingPoints":
        """Build and validate operating points from SI columns.

        Parameters
        ----------
        columns : dict of str -> array_like
            The columns of :data:`COLUMNS` and optionally ``rotor_speed`` (SI).
        source : str
            Provenance text.
        labels : list of str, optional
            Row names.
        lines : list of int, optional
            File line number of each row, for error messages.
        path : str or Path, optional
            File the rows came from, for error messages.
        row_paths : list of Path, optional
            The file of each row (rows from several files, e.g. OpenFAST .lin runs), for
            error messages; overrides ``path``.

        Raises
        ------
        InputError
            On a missing column, a non-finite value, empty or non-increasing wind speeds,
            or ``dFa_dbeta == 0`` (the zeta_plt formula divides by it).
        """
        for name in COLUMNS:
            if name not in columns:
                raise InputError(f"missing column '{name}' (required: {', '.join(COLUMNS)})",
                                 path=path)
        arrays = {name: np.asarray(columns[name], dtype=float).ravel() for name in COLUMNS}
        n = len(arrays["wind_speed"])
        if "rotor_speed" in columns and columns["rotor_speed"] is not None:
            arrays["rotor_speed"] = np.asarray(columns["rotor_speed"], dtype=float).ravel()
        else:
            arrays["rotor_speed"] = np.full(n, np.nan)
        if n == 0:
            raise InputError("the table has no operating points", path=path)
        line_of = (lambda i: lines[i]) if lines is not None else (lambda i: None)
        file_of = (lambda i: row_paths[i]) if row_paths is not None else (lambda i: path)
        for name, values in arrays.items():
            if len(values) != n:
                raise InputError(f"column '{name}' has {len(values)} values, expected {n}",
                                 path=path)
            bad = ~np.isfinite(values)
            if name == "rotor_speed":
                bad &= ~np.isnan(values)  # NaN = unknown is allowed; inf is not
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise InputError(f"value {values[i]!r} is not a finite number",
                                 path=file_of(i), line=line_of(i), column=name)
        from .limits import TABLE_LIMITS

        for name, (lo, hi) in TABLE_LIMITS.items():
            values = arrays.get(name)
            if values is None:
                continue
            out = (values < lo) | (values > hi)  # NaN (unknown rotor speed) passes
            if out.any():
                i = int(np.flatnonzero(out)[0])
                unit = {**COLUMNS, **OPTIONAL_COLUMNS}.get(name, ("-",))[0]
                raise InputError(f"value {values[i]:g} {unit} is outside the plausible "
                                 f"[{lo:g}, {hi:g}] (docs/limits.md)", path=file_of(i),
                                 line=line_of(i), column=name)
        wind = arrays["wind_speed"]
        steps = np.diff(wind)
        if (steps <= 0).any():
            i = int(np.flatnonzero(steps <= 0)[0]) + 1
            what = "duplicated" if steps[i - 1] == 0 else "not increasing"
            raise InputError(f"wind speed {wind[i]:g} m/s is {what} (previous row "
                             f"{wind[i - 1]:g} m/s); wind speeds must be strictly increasing",
                             path=file_of(i), line=line_of(i), column="wind_speed")
        if (wind <= 0).any():
            i = int(np.flatnonzero(wind <= 0)[0])
            raise InputError(f"wind speed {wind[i]:g} m/s must be positive",
                             path=file_of(i), line=line_of(i), column="wind_speed")
        zero = arrays["dFa_dbeta"] == 0
        if zero.any():
            i = int(np.flatnonzero(zero)[0])
            raise InputError("dFa_dbeta = 0: the zeta_plt formula divides by it; "
                             "expected a non-zero thrust sensitivity to pitch",
                             path=file_of(i), line=line_of(i), column="dFa_dbeta")
        return cls(**arrays, labels=list(labels or []), source=source)


def _unit_scale(column: str, unit: str, path, line) -> float:
    expected_unit, expected_dims = {**COLUMNS, **OPTIONAL_COLUMNS}[column]
    try:
        scale, dims = parse_unit(unit)
    except ValueError as exc:
        raise InputError(str(exc), path=path, line=line, column=column) from None
    if dims != expected_dims:
        raise InputError(f"unit '{unit}' has dimension {format_dims(dims)}, expected a unit "
                         f"of {format_dims(expected_dims)} (SI: {expected_unit})",
                         path=path, line=line, column=column)
    return scale


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def csv_rows(text: str, path=None) -> list:
    """The rows of a CSV text, without ``#`` comment lines and blank lines.

    Parameters
    ----------
    text : str
        The file's text.
    path : str or Path, optional
        The file, for messages.

    Returns
    -------
    list of (int, list of str)
        (1-based line number, the row's cells stripped of surrounding blanks).

    Raises
    ------
    InputError
        Text the csv module cannot read (e.g. a NUL byte), or a cell longer than
        :data:`fowt_tune.inputs.limits.MAX_TABLE_CELL` (the line named).
    """
    from .limits import MAX_TABLE_CELL

    rows = []
    lineno = 0
    try:
        for lineno, cells in enumerate(csv.reader(text.splitlines()), start=1):
            if not cells or all(not c.strip() for c in cells) \
                    or cells[0].lstrip().startswith("#"):
                continue
            if max(len(c) for c in cells) > MAX_TABLE_CELL:
                raise InputError(f"a cell has more than {MAX_TABLE_CELL} characters", path=path,
                                 line=lineno)
            rows.append((lineno, [c.strip() for c in cells]))
    except csv.Error as exc:
        raise InputError(f"not a readable CSV table: {exc}", path=path,
                         line=lineno + 1) from None
    return rows


def read_sensitivity_table(path) -> OperatingPoints:
    """Read a sensitivity table CSV into SI operating points.

    Parameters
    ----------
    path : str or Path
        CSV file: ``#`` comment lines, one header row naming the columns of
        :data:`COLUMNS` (any order, optional ``rotor_speed`` and a ``label``/``case`` text
        column), an optional units row, then one row per operating point.

    Returns
    -------
    OperatingPoints
        Values converted to SI; derivatives per rotor speed.

    Raises
    ------
    InputError
        Naming the file, line and column of any unreadable, missing, non-numeric or
        non-finite cell, an unknown column or unit.
    """
    path = Path(path)
    text = read_user_text(path, "sensitivity table", encoding="utf-8-sig")
    rows = csv_rows(text, path)
    if not rows:
        raise InputError("the file has no header row and no data", path=path)

    header_line, header = rows[0]
    names, units = [], []
    unit_lines = [header_line] * len(header)
    for cell in header:
        name, unit = cell, None
        if "[" in cell and cell.endswith("]"):
            name, unit = cell[:-1].split("[", 1)
            name, unit = name.strip(), unit.strip()
        names.append(name)
        units.append(unit)
    known = set(COLUMNS) | set(OPTIONAL_COLUMNS) | set(LABEL_COLUMNS)
    for j, name in enumerate(names):
        if name not in known:
            raise InputError(f"unknown column '{name}' (expected: {', '.join(known_sorted())})",
                             path=path, line=header_line, column=j + 1)
        if names.count(name) > 1:
            raise InputError(f"column '{name}' appears twice", path=path, line=header_line)
    for name in COLUMNS:
        if name not in names:
            raise InputError(f"missing column '{name}' (required: {', '.join(COLUMNS)})",
                             path=path, line=header_line)
    label_col = next((j for j, n in enumerate(names) if n in LABEL_COLUMNS), None)

    data_rows = rows[1:]
    if data_rows:
        units_line, first = data_rows[0]
        numeric_cells = [c for j, c in enumerate(first) if j != label_col]
        if numeric_cells and not any(_is_number(c) for c in numeric_cells if c):
            for j, unit in enumerate(first):
                if j == label_col or j >= len(names):
                    continue
                if units[j] is not None and unit and unit != units[j]:
                    raise InputError(f"unit '{unit}' in the units row disagrees with the "
                                     f"header's '{units[j]}'", path=path, line=units_line,
                                     column=names[j])
                if units[j] is None and unit:
                    units[j], unit_lines[j] = unit, units_line
            data_rows = data_rows[1:]

    scales = {}
    for j, name in enumerate(names):
        if j == label_col:
            continue
        scales[name] = 1.0 if units[j] is None else _unit_scale(name, units[j], path,
                                                                 unit_lines[j])

    columns = {name: [] for name in names if name not in LABEL_COLUMNS}
    labels, lines = [], []
    for lineno, cells in data_rows:
        if len(cells) != len(names):
            raise InputError(f"row has {len(cells)} cells, the header has {len(names)}",
                             path=path, line=lineno)
        for j, (name, cell) in enumerate(zip(names, cells)):
            if j == label_col:
                labels.append(cell)
                continue
            if name == "rotor_speed" and cell == "":
                columns[name].append(math.nan)
                continue
            try:
                value = float(cell)
            except ValueError:
                raise InputError(f"value '{cell}' is not a number", path=path, line=lineno,
                                 column=name) from None
            columns[name].append(value * scales[name])
        lines.append(lineno)
    return OperatingPoints.from_columns(columns, source=str(path), labels=labels,
                                        lines=lines, path=path)


def known_sorted():
    """Column names accepted in a sensitivity table, in display order."""
    return list(COLUMNS) + list(OPTIONAL_COLUMNS) + list(LABEL_COLUMNS)


def format_sensitivity_table(points, comments=()) -> str:
    """The table as CSV text: ``#`` comment lines, a header row, SI values.

    Parameters
    ----------
    points : OperatingPoints
    comments : iterable of str
        Lines written as ``# ...`` before the header.

    Returns
    -------
    str
        Readable back by :func:`fowt_tune.inputs.table.read_sensitivity_table`.
    """
    names = ["wind_speed", "rotor_speed", "pitch", *DERIVATIVES]
    units = {**COLUMNS, **OPTIONAL_COLUMNS}
    lines = [f"# {c}" for c in comments]
    lines.append("# SI units: " + ", ".join(f"{n} {units[n][0]}" for n in names)
                 + " (derivatives per rotor (LSS) speed)")
    lines.append(",".join(names))
    arrays = [np.asarray(getattr(points, n), dtype=float) for n in names]
    for row in zip(*arrays):
        lines.append(",".join("" if math.isnan(x) else repr(float(x)) for x in row))
    return "\n".join(lines) + "\n"
