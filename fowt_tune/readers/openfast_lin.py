"""OpenFAST linearization files (``*.lin``, text format), read with NREL's openfast-io
(``FAST_linearization_reader``; the ``openfast`` extra).

OpenFAST writes one file per linearization time, ``<root>.<k>.lin``; a periodic steady state
is usually linearized at several rotor azimuths (k = 1..12 here), and each wind speed is a
separate run (``<root>``, :func:`run_key`). :func:`read_lin_file` returns the header values,
the variable tables and the state-space matrices of one file, in the units of the
descriptions; what fowt-tune derives from them is in :mod:`fowt_tune.inputs.lin_sensitivities`.
"""

from __future__ import annotations

import glob
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError, read_user_text

_ROW = re.compile(r"^\s*(\d+)\s+(\S+?,\s*\S+?,\s*\S+|\S+)\s+([TF])\s+(-?\d+)\s+(.*?)\s*$")
_MATRIX = re.compile(r"^\s*(A|B|C|D|dUdu|dUdy)\s*:\s*(\d+)\s*x\s*(\d+)\s*$")
_TABLES = {
    "order of continuous states:": "x",
    "order of continuous state derivatives:": "xdot",
    "order of inputs:": "u",
    "order of outputs:": "y",
}
_HEADER_KEYS = {
    "rotor speed": "rotor_speed",
    "azimuth": "azimuth",
    "wind speed": "wind_speed",
    "number of continuous states": "nx",
    "number of inputs": "nu",
    "number of outputs": "ny",
}


@dataclass
class Variables:
    """One ``Order of ...`` table of a .lin file.

    Attributes
    ----------
    op : numpy.ndarray
        Operating-point value of each variable (first value for orientations).
    rotating : numpy.ndarray of bool
        True for variables in the rotating frame.
    derivative_order : numpy.ndarray of int
    description : list of str
    """

    op: np.ndarray
    rotating: np.ndarray
    derivative_order: np.ndarray
    description: list


@dataclass
class LinFile:
    """An OpenFAST linearization file.

    Attributes
    ----------
    path : Path
    wind_speed : float or None
        Header "Wind Speed". [m/s]
    rotor_speed : float or None
        Header "Rotor Speed". [rad/s]
    azimuth : float or None
        Header "Azimuth". [rad]
    x, xdot, u, y : Variables or None
        States, state derivatives, inputs, outputs (None when the file has none).
    A, B, C, D : numpy.ndarray or None
        State-space matrices (nx x nx, nx x nu, ny x nx, ny x nu), in the units of the
        descriptions.
    extra : dict of str -> numpy.ndarray
        Other matrices present (``dUdu``, ``dUdy``).
    """

    path: Path
    wind_speed: float | None
    rotor_speed: float | None
    azimuth: float | None
    x: Variables | None
    xdot: Variables | None
    u: Variables | None
    y: Variables | None
    A: np.ndarray | None = None
    B: np.ndarray | None = None
    C: np.ndarray | None = None
    D: np.ndarray | None = None
    extra: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- reading


def _header_value(line: str, path, lineno):
    key, _, rest = line.partition(":")
    key = key.strip().lower()
    if key not in _HEADER_KEYS:
        return None, None
    token = rest.split()[0] if rest.split() else ""
    try:
        value = float(token)
    except ValueError:
        raise InputError(f"'{key}' value '{token}' is not a number", path=path,
                         line=lineno) from None
    if _HEADER_KEYS[key] in ("nx", "nu", "ny"):
        if not (value.is_integer() and 0 <= value <= _MAX_SIZE):
            raise InputError(f"'{key}' value '{token}' is not a count of 0 to {_MAX_SIZE}",
                             path=path, line=lineno)
        value = int(value)
    return _HEADER_KEYS[key], value


#: Largest state, input or output count of a .lin file read (OpenFAST's full IEA-15 models
#: have a few hundred; a larger count would only make openfast-io allocate for it).
_MAX_SIZE = 100_000


def _check_sizes(lines, path):
    """The header's state, input and output counts, checked before openfast-io allocates
    arrays of those sizes: whole numbers, and no more than the file has lines for their
    tables."""
    for k, line in enumerate(lines[:60]):
        if ":" not in line:
            continue
        key, value = _header_value(line, path, k + 1)
        if key in ("nx", "nu", "ny") and value > len(lines):
            raise InputError(f"the header gives {value} {key[1:]} entries, but the file has "
                             f"only {len(lines)} lines", path=path, line=k + 1)


def _read_table(lines, start, n, path, title):
    """Parse the table whose title is on line index ``start``; return (Variables, next)."""
    header_index = start + 1
    if header_index >= len(lines):
        raise InputError(f"'{title}' table ends the file", path=path, line=start + 1)
    column_header = lines[header_index]
    if "description" not in column_header.lower():
        raise InputError(f"unsupported .lin format: expected the column header of '{title}'",
                         path=path, line=header_index + 1)
    if "derivative order" not in column_header.lower():
        raise InputError(f"unsupported .lin format version: the '{title}' table has no "
                         f"'Derivative Order' column (an older FAST/OpenFAST format); this "
                         f"reader supports the OpenFAST 2.x/3.x text format",
                         path=path, line=header_index + 1)
    op, rot, order, desc = np.empty(n), np.empty(n, dtype=bool), np.empty(n, dtype=int), []
    first = header_index + 2  # skip the dashes line
    for i in range(n):
        k = first + i
        match = _ROW.match(lines[k]) if k < len(lines) else None
        if match is None:
            raise InputError(f"row {i + 1} of {n} of '{title}' is missing or malformed "
                             f"(expected: index, operating point, T/F, derivative order, "
                             f"description)", path=path, line=k + 1)
        try:
            op[i] = float(match.group(2).split(",")[0])
        except ValueError:
            raise InputError(f"operating point '{match.group(2)}' is not a number",
                             path=path, line=k + 1) from None
        rot[i] = match.group(3) == "T"
        try:
            order[i] = int(match.group(4))
        except (ValueError, OverflowError):
            raise InputError(f"derivative order '{match.group(4)}' is not a small integer",
                             path=path, line=k + 1) from None
        desc.append(match.group(5))
    return Variables(op, rot, order, desc), first + n


def _read_matrix(lines, start, rows, cols, path, name):
    block = lines[start + 1:start + 1 + rows]
    try:
        values = np.array(" ".join(block).split(), dtype=float)
    except ValueError:
        for k, line in enumerate(block):
            for token in line.split():
                try:
                    float(token)
                except ValueError:
                    raise InputError(f"'{token}' in matrix {name} is not a number",
                                     path=path, line=start + 2 + k) from None
        raise
    if values.size != rows * cols or len(block) != rows:
        for k, line in enumerate(block):
            if len(line.split()) != cols:
                raise InputError(f"row {k + 1} of matrix {name} ({rows} x {cols}) has "
                                 f"{len(line.split())} values", path=path, line=start + 2 + k)
        raise InputError(f"matrix {name} has {len(block)} rows, expected {rows}",
                         path=path, line=start + 1)
    matrix = values.reshape(rows, cols)
    if not np.isfinite(matrix).all():
        r, c = np.argwhere(~np.isfinite(matrix))[0]
        raise InputError(f"non-finite value in matrix {name} row {r + 1}, column {c + 1}",
                         path=path, line=start + 2 + int(r))
    return matrix, start + 1 + rows


def _variables(op, info) -> Variables:
    return Variables(op=np.asarray(op, float),
                     rotating=np.array([str(r).upper() == "T" for r in info["RotatingFrame"]],
                                       dtype=bool),
                     derivative_order=np.array(info["DerivativeOrder"], dtype=int),
                     description=list(info["Description"]))


def _locate_problem(lines, path):
    """Find, with its line number, what made openfast-io's reader fail (or refuse a file it
    read); raises the InputError, or returns when the file looks well formed."""
    header, k = {}, 0
    while k < len(lines):
        line = lines[k]
        stripped = line.strip().lower()
        if stripped in _TABLES:
            key = _TABLES[stripped]
            count = header.get("ny" if key == "y" else "nu" if key == "u" else "nx")
            if count is None:
                raise InputError(f"'{line.strip()}' before the header gives its size",
                                 path=path, line=k + 1)
            _, k = _read_table(lines, k, count, path, line.strip())
            continue
        match = _MATRIX.match(line)
        if match:
            name, rows, cols = match.group(1), int(match.group(2)), int(match.group(3))
            _, k = _read_matrix(lines, k, rows, cols, path, name)
            continue
        if ":" in line and k < 40:
            key, value = _header_value(line, path, k + 1)
            if key is not None:
                header[key] = value
        k += 1
    for key, what in (("nx", "Number of continuous states"), ("nu", "Number of inputs"),
                      ("ny", "Number of outputs")):
        if key not in header:
            raise InputError(f"unsupported .lin format: no '{what}:' line in the header",
                             path=path)


def read_lin_file(path) -> LinFile:
    """Read an OpenFAST text linearization file with openfast-io's reader.

    The file is parsed by ``openfast_io.FAST_linearization_reader.FASTLinearizationFile``;
    when that fails or the file lacks what fowt-tune relies on, the file is scanned again
    here to name the line at fault.

    Parameters
    ----------
    path : str or Path
        A ``*.lin`` file written by OpenFAST (2.x-5.x text format: "Order of ..." tables
        with a "Derivative Order" column, matrices headed ``A: n x m``).

    Returns
    -------
    LinFile
        Header values (wind speed [m/s], rotor speed [rad/s], azimuth [rad]), the
        variable tables and the A, B, C, D matrices.

    Raises
    ------
    InputError
        For a missing file, a file that is not an OpenFAST linearization, another format
        version, or a table or matrix that does not match the header's sizes; with the line
        where possible. Also when openfast-io is not installed (``fowt-tune[openfast]``).
    """
    from ..inputs.errors import require_extra

    path = Path(path)
    text = read_user_text(path, "linearization file", errors="replace")
    lines = text.split("\n")
    first = next((k for k, line in enumerate(lines) if line.strip()), None)
    if first is None or not lines[first].lstrip().startswith("Linearized model"):
        raise InputError("not an OpenFAST linearization file (expected 'Linearized model:' "
                         "on the first line)", path=path, line=None if first is None
                         else first + 1)
    reader = require_extra("openfast_io.FAST_linearization_reader", "openfast",
                           "reading OpenFAST .lin files")
    _check_sizes(lines, path)
    try:
        raw = reader.FASTLinearizationFile(str(path))
    except Exception as exc:  # openfast-io raises bare exceptions, without line numbers
        _locate_problem(lines, path)
        message = " ".join(str(exc).split())
        raise InputError(f"openfast-io could not read the file: {message}", path=path) from None
    tables = {key: _variables(raw[key], raw[f"{key}_info"]) for key in ("x", "xdot", "u", "y")
              if key in raw}
    if any((t.derivative_order < 0).any() for t in tables.values()):
        _locate_problem(lines, path)  # names the table without a "Derivative Order" column
    matrices = {name: np.asarray(raw[name], float) for name in _MATRIX_NAMES if name in raw}
    for name, matrix in matrices.items():
        if matrix.ndim == 1:  # a one-row (or one-column) matrix comes back flat
            matrices[name] = matrix.reshape(_expected_shape(name, raw, tables))

    def header(key):
        value = raw.get(key)
        return None if value is None else float(value)

    lin = LinFile(path=path, wind_speed=header("WindSpeed"), rotor_speed=header("RotSpeed"),
                  azimuth=header("Azimuth"), x=tables.get("x"), xdot=tables.get("xdot"),
                  u=tables.get("u"), y=tables.get("y"), A=matrices.get("A"),
                  B=matrices.get("B"), C=matrices.get("C"), D=matrices.get("D"),
                  extra={n: m for n, m in matrices.items() if n not in "ABCD"})
    nx = len(lin.x.op) if lin.x is not None else 0
    nu = len(lin.u.op) if lin.u is not None else 0
    ny = len(lin.y.op) if lin.y is not None else 0
    _check_declared_sizes(lines, matrices, path)
    _check_shapes(lin, nx, nu, ny)
    return lin


def _check_declared_sizes(lines, matrices, path):
    """Each matrix as large as its own ``A: n x m`` line says (openfast-io sizes a matrix by
    the rows it reads, so a header of 106 x 105 over 106 columns would pass unnoticed)."""
    for k, line in enumerate(lines):
        if ":" not in line:
            continue
        match = _MATRIX.match(line)
        if match is None or match.group(1) not in matrices:
            continue
        declared = (int(match.group(2)), int(match.group(3)))
        shape = matrices[match.group(1)].shape
        if shape != declared:
            raise InputError(f"matrix {match.group(1)}: the line says {declared[0]} x "
                             f"{declared[1]}, the file holds {shape[0]} x {shape[1]}",
                             path=path, line=k + 1)


_MATRIX_NAMES = ("A", "B", "C", "D", "dUdu", "dUdy")


def _expected_shape(name, raw, tables):
    n = {k: len(t.op) for k, t in tables.items()}
    return {"A": (n.get("x", 0), n.get("x", 0)), "B": (n.get("x", 0), n.get("u", 0)),
            "C": (n.get("y", 0), n.get("x", 0)), "D": (n.get("y", 0), n.get("u", 0)),
            "dUdu": (n.get("u", 0), n.get("u", 0)), "dUdy": (n.get("u", 0), n.get("y", 0))}[name]


def _check_shapes(lin: LinFile, nx, nu, ny):
    expected = {"A": (nx, nx), "B": (nx, nu), "C": (ny, nx), "D": (ny, nu)}
    for name, shape in expected.items():
        matrix = getattr(lin, name)
        if matrix is not None and matrix.shape != shape:
            raise InputError(f"matrix {name} is {matrix.shape[0]} x {matrix.shape[1]}, the "
                             f"header's sizes give {shape[0]} x {shape[1]}", path=lin.path)


_RUN = re.compile(r"^(.*)\.(\d+)\.lin$", re.IGNORECASE)


def run_key(path: Path) -> str:
    """The run a linearization file belongs to: ``<folder>/<root>`` of ``<root>.<k>.lin``.

    Parameters
    ----------
    path : Path

    Returns
    -------
    str
        The path without the ``.<k>.lin`` suffix (the path itself for other names).
    """
    match = _RUN.match(path.name)
    return str(path.parent / match.group(1)) if match else str(path)


def run_groups(paths) -> list:
    """The linearization files of each run: runs in the order of :func:`run_key`, each run's
    files in the order of their azimuth index ``k``.

    Parameters
    ----------
    paths : iterable of str or Path

    Returns
    -------
    list of list of str
    """
    groups = {}
    for p in map(Path, paths):
        match = _RUN.match(p.name)
        groups.setdefault(run_key(p), []).append((int(match.group(2)) if match else 0, str(p)))
    return [[f for _, f in sorted(v)] for _, v in sorted(groups.items())]


def map_lin_files(function, paths, *, progress=None) -> list:
    """``function(read_lin_file(path))`` for every path, in order.

    Parameters
    ----------
    function : callable
        Takes a :class:`LinFile`.
    paths : sequence of Path
    progress : callable, optional
        ``progress(1)`` after each file (a progress bar's ``advance``).

    Returns
    -------
    list
        What ``function`` returned for each file.

    Raises
    ------
    InputError
        That of the first bad file in order, as :func:`read_lin_file` or ``function``
        raised it.
    """
    values = []
    for path in paths:
        values.append(function(read_lin_file(path)))
        if progress is not None:
            progress(1)
    return values


def expand_lin_globs(patterns):
    """Expand shell-style patterns into a sorted list of existing .lin files.

    Parameters
    ----------
    patterns : iterable of str or Path

    Returns
    -------
    list of Path

    Raises
    ------
    InputError
        When a pattern matches nothing or a plain path does not exist.
    """
    files = []
    for pattern in patterns:
        text = str(pattern)
        if glob.has_magic(text):
            matches = sorted(glob.glob(text))
            if not matches:
                raise InputError(f"no files match '{text}'")
            files.extend(Path(m) for m in matches)
        else:
            if not Path(text).is_file():
                raise InputError("linearization file not found", path=text)
            files.append(Path(text))
    # the same file given twice (two overlapping globs) counts once
    return list(dict.fromkeys(files))
