"""Sensitivities from OpenFAST linearization files (``*.lin``, text format), read with
NREL's openfast-io (``FAST_linearization_reader``; the ``openfast`` extra).

OpenFAST writes one file per linearization time, ``<root>.<k>.lin``; a periodic steady state
is usually linearized at several rotor azimuths (k = 1..12 here), and each wind speed is a
separate run (``<root>``). :func:`operating_points_from_lin` groups the files of a run,
averages the rotor-level entries over azimuth and reads:

- ``dFa/dV``, ``dTa/dV``: D[RtAeroFxh, HWindSpeed], D[RtAeroMxh, HWindSpeed] (the
  InflowWind extended input "horizontal wind speed (steady/uniform wind)");
- ``dFa/dbeta``, ``dTa/dbeta``: D[., collective blade-pitch command] (ElastoDyn extended
  input);
- ``dFa/dOmega``, ``dTa/dOmega``: C[., first time derivative of the variable-speed
  generator DOF (DOF_GeAz)].

The ElastoDyn generator DOF is the generator azimuth referred to the **low-speed** shaft:
ElastoDyn computes the rotor power as ``(QD(DOF_GeAz) + QD(DOF_DrTr)) * LSShftMxa`` and the
HSS power as ``HSShftTq * GBRatio * QD(DOF_GeAz)``, so its rate is the rotor (LSS) speed
(plus the drivetrain-torsion rate, which is a separate state), and C[., QD_GeAz] is already a
derivative per rotor speed: no gearbox conversion is applied. (The state's operating point
equals the header's rotor speed, e.g. 0.3516 rad/s in the IEA-15 files.)

Rows and columns are found by their descriptions, never by position. Outputs in kN or kN-m
are converted to N, N-m.
"""

from __future__ import annotations

import glob
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, read_user_text
from .table import OperatingPoints

#: Descriptions (lower case, substring match) of the columns we need.
WIND_INPUT = ("extended input: horizontal wind speed", "hwindspeed")
PITCH_INPUT = ("extended input: collective blade-pitch command",)
GENERATOR_SPEED_STATE = ("first time derivative of variable speed generator dof",)
THRUST_OUTPUT = "RtAeroFxh"
TORQUE_OUTPUT = "RtAeroMxh"

_UNIT_SCALE = {"n": 1.0, "kn": 1e3, "mn": 1e6, "n-m": 1.0, "n*m": 1.0, "nm": 1.0,
               "n.m": 1.0, "kn-m": 1e3, "kn*m": 1e3, "knm": 1e3, "kn.m": 1e3, "mn-m": 1e6}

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
        value = int(value)
    return _HEADER_KEYS[key], value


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
        order[i] = int(match.group(4))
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
    from .errors import require_extra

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
    _check_shapes(lin, nx, nu, ny)
    return lin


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


# --------------------------------------------------------------------------- lookup


def _find(descriptions, patterns, what, path, hint):
    for i, desc in enumerate(descriptions):
        low = desc.lower()
        if any(p in low for p in patterns):
            return i
    raise InputError(f"no {what} whose description contains '{patterns[0]}' ({hint})",
                     path=path)


def _find_output(lin: LinFile, name: str):
    """Row index of output ``name`` (e.g. RtAeroFxh) and its scale to N or N-m."""
    if lin.y is None:
        raise InputError(f"the file has no outputs; '{name}' is needed (set LinOutputs = 1 "
                         f"and add it to AeroDyn's OutList)", path=lin.path)
    for i, desc in enumerate(lin.y.description):
        label, _, unit = desc.partition(",")
        if label.split() and label.split()[-1].lower() == name.lower():
            unit = unit.strip().strip("()").strip().lower().replace(" ", "")
            if unit not in _UNIT_SCALE:
                raise InputError(f"output '{desc}': unknown unit '{unit}' (expected N, kN, "
                                 f"N-m or kN-m)", path=lin.path)
            return i, _UNIT_SCALE[unit]
    raise InputError(f"no output '{name}' (add {name} to AeroDyn's OutList and "
                     f"relinearize with LinOutputs = 1)", path=lin.path)


def _input_scale(desc: str, path):
    unit = desc.rsplit(",", 1)[-1].strip().lower() if "," in desc else ""
    if unit in ("rad", "m/s"):
        return 1.0
    if unit == "deg":
        return 180.0 / np.pi  # d(out)/d(deg) -> d(out)/d(rad)
    raise InputError(f"input '{desc}': unexpected unit '{unit}'", path=path)


@dataclass
class _Point:
    wind_speed: float
    rotor_speed: float
    pitch: float
    values: dict
    path: Path


def _point_of(lin: LinFile) -> _Point:
    """The six derivatives of one file (SI, per rotor speed)."""
    path = lin.path
    if lin.u is None or lin.D is None:
        raise InputError("the file has no inputs / D matrix (linearize with LinInputs = 1)",
                         path=path)
    if lin.x is None or lin.C is None:
        raise InputError("the file has no continuous states / C matrix", path=path)
    iv = _find(lin.u.description, WIND_INPUT, "input", path,
               "InflowWind's extended input HWindSpeed; linearize with LinInputs = 1")
    ib = _find(lin.u.description, PITCH_INPUT, "input", path,
               "ElastoDyn's extended collective-pitch input; linearize with LinInputs = 1")
    iw = _find(lin.x.description, GENERATOR_SPEED_STATE, "state", path,
               "ElastoDyn's generator DOF must be enabled: GenDOF = True")
    fx, fx_scale = _find_output(lin, THRUST_OUTPUT)
    mx, mx_scale = _find_output(lin, TORQUE_OUTPUT)
    v_scale = _input_scale(lin.u.description[iv], path)
    b_scale = _input_scale(lin.u.description[ib], path)
    pitch = lin.u.op[ib] / b_scale if b_scale != 1.0 else lin.u.op[ib]
    wind = lin.wind_speed if lin.wind_speed is not None else lin.u.op[iv]
    rotor = lin.rotor_speed if lin.rotor_speed is not None else lin.x.op[iw]
    values = {
        "dTa_dOmega": lin.C[mx, iw] * mx_scale,
        "dTa_dV": lin.D[mx, iv] * mx_scale * v_scale,
        "dTa_dbeta": lin.D[mx, ib] * mx_scale * b_scale,
        "dFa_dOmega": lin.C[fx, iw] * fx_scale,
        "dFa_dV": lin.D[fx, iv] * fx_scale * v_scale,
        "dFa_dbeta": lin.D[fx, ib] * fx_scale * b_scale,
    }
    return _Point(float(wind), float(rotor), float(pitch), values, path)


_RUN = re.compile(r"^(.*)\.(\d+)\.lin$", re.IGNORECASE)


def _run_key(path: Path) -> str:
    match = _RUN.match(path.name)
    return str(path.parent / match.group(1)) if match else str(path)


def operating_points_from_lin(paths, source: str = "", *, jobs=1) -> OperatingPoints:
    """Aerodynamic sensitivities from OpenFAST linearization files.

    Files named ``<root>.<k>.lin`` with the same ``<root>`` (one OpenFAST run, k = azimuth
    index) form one operating point; its entries are averaged over the files (azimuths).
    Points are sorted by wind speed.

    Parameters
    ----------
    paths : iterable of str or Path
        The ``*.lin`` files (globs already expanded).
    source : str
        Provenance text (default: a summary of the files).
    jobs : int, optional
        Processes reading the files at once (Linux; None: one per core;
        :func:`map_lin_files`). The points, and the error for a bad file, are the same for
        every value.

    Returns
    -------
    OperatingPoints
        Wind speed [m/s] (header), rotor speed [rad/s] (header, averaged), pitch [rad]
        (collective-pitch input operating point, averaged) and the six derivatives in SI,
        per rotor (LSS) speed (see the module docstring for the rows and columns used).

    Raises
    ------
    InputError
        For no files, an unreadable file or another format, a missing description (named),
        files of one run at different wind speeds, or two runs at the same wind speed.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no OpenFAST linearization files given")
    groups = {}
    ordered = sorted(paths, key=str)
    for path, point in zip(ordered, map_lin_files(_point_of, ordered, jobs=jobs)):
        groups.setdefault(_run_key(path), []).append(point)
    points = [_average(group) for group in groups.values()]
    points.sort(key=lambda p: p.wind_speed)
    for a, b in zip(points, points[1:]):
        if abs(a.wind_speed - b.wind_speed) < 1e-6:
            raise InputError(f"two runs at the same wind speed {a.wind_speed:g} m/s: {a.path} "
                             f"and {b.path}; give one run per operating point", path=b.path)
    columns = {
        "wind_speed": [p.wind_speed for p in points],
        "rotor_speed": [p.rotor_speed for p in points],
        "pitch": [p.pitch for p in points],
    }
    for name in points[0].values:
        columns[name] = [p.values[name] for p in points]
    if not source:
        n_files = len(paths)
        source = (f"OpenFAST linearization: {n_files} files, {len(points)} operating points "
                  f"(azimuth-averaged), e.g. {paths[0]}")
    return OperatingPoints.from_columns(columns, source=source)


def map_lin_files(function, paths, *, jobs=1) -> list:
    """``function(read_lin_file(path))`` for every path, in order, the files read in up to
    ``jobs`` processes at once.

    openfast-io parses a file's matrices with ``numpy.genfromtxt``, about 40 ms per IEA-15
    file, and the files are independent: the paths are split into contiguous chunks, each
    read in a forked child (:func:`fowt_tune.parallel.run_forked`, Linux).

    Parameters
    ----------
    function : callable
        Takes a :class:`LinFile`; what it returns must pickle (it comes back from a child).
    paths : sequence of Path
    jobs : int, optional
        Processes (None: one per core; 1: here, in turn). The values, and the error for a
        bad file (that of the first one in order), are the same for every value.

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
    from ..parallel import default_workers, run_chunked

    paths = list(paths)
    chunks = min(len(paths), default_workers() if jobs is None else max(1, jobs))
    if chunks > 1:
        try:  # imported once here, not in every child; a missing extra is the reader's error
            import openfast_io.FAST_linearization_reader  # noqa: F401
        except ImportError:
            pass
    return run_chunked(lambda chunk: [function(read_lin_file(path)) for path in chunk], paths,
                       chunks, jobs=jobs)


def _average(group) -> _Point:
    winds = np.array([p.wind_speed for p in group])
    if np.ptp(winds) > 1e-3:
        i = int(np.argmax(np.abs(winds - winds[0])))
        raise InputError(f"files of one run disagree on the wind speed: {winds[0]:g} m/s in "
                         f"{group[0].path}, {winds[i]:g} m/s here", path=group[i].path)
    values = {k: float(np.mean([p.values[k] for p in group])) for k in group[0].values}
    return _Point(float(winds.mean()), float(np.mean([p.rotor_speed for p in group])),
                  float(np.mean([p.pitch for p in group])), values, group[0].path)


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


#: Description (lower case, substring) of ElastoDyn's platform pitch state.
PLATFORM_PITCH_STATE = "platform pitch tilt rotation dof"


def platform_pitch_mode(lin: LinFile):
    """Frequency and damping ratio of the platform-pitch mode of a linearized model.

    The mode is the oscillatory eigenvalue of A whose eigenvector has the largest platform
    pitch share among the ElastoDyn position states (``ED ... DOF``, not their derivatives);
    A includes everything OpenFAST linearized (structure, hydrodynamic radiation states,
    mooring, aerodynamics).

    Parameters
    ----------
    lin : LinFile
        A linearization with its A matrix and state descriptions.

    Returns
    -------
    tuple of float
        (natural frequency |lambda| [rad/s], damping ratio -Re(lambda)/|lambda| [-]).

    Raises
    ------
    InputError
        If the file has no A matrix or no platform pitch state.
    """
    if lin.A is None or lin.x is None:
        raise InputError("the file has no A matrix / continuous states", path=lin.path)
    ip = next((i for i, d in enumerate(lin.x.description)
               if PLATFORM_PITCH_STATE in d.lower() and "derivative" not in d.lower()), None)
    if ip is None:
        raise InputError(f"no state whose description contains '{PLATFORM_PITCH_STATE}' "
                         "(enable ElastoDyn's PtfmPDOF)", path=lin.path)
    positions = [i for i, d in enumerate(lin.x.description)
                 if d.startswith("ED ") and "derivative" not in d.lower()]
    values, vectors = np.linalg.eig(lin.A)
    oscillatory = np.flatnonzero(values.imag > 1e-9)
    share = (np.abs(vectors[ip, oscillatory])
             / np.linalg.norm(vectors[np.ix_(positions, oscillatory)], axis=0))
    k = oscillatory[int(np.argmax(share))]
    return float(abs(values[k])), float(-values[k].real / abs(values[k]))
