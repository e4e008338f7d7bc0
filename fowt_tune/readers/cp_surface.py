"""The ROSCO rotor-performance file (``Cp_Ct_Cq.*.txt``): the one reader of Cp, Ct and Cq.

The file holds the power, thrust and torque coefficients of the rotor on a grid of blade
pitch (degrees in the file) and tip-speed ratio. :func:`read_cp_surface` reads it into a
:class:`CpSurface` (SI); ``strict=True`` reads it by line position the way ROSCO 2.10's Fortran does (the
three tables required, their sizes those of the two vectors, Fortran reals), as ``fowt-tune
check`` and the DISCON.IN writer need. The rotor
model built on the surface is :mod:`fowt_tune.aero.rotor`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError, read_user_text

#: Section headers of the file (matched case-insensitively in ``#`` comment lines).
_SECTIONS = (
    ("pitch", "pitch angle"),
    ("tsr", "tsr"),
    ("wind", "wind speed"),
    ("cp", "power coef"),
    ("ct", "thrust coef"),
    ("cq", "torque coef"),
)
_NAMES = {"pitch": "pitch angle vector", "tsr": "TSR vector", "wind": "wind speed vector",
          "cp": "power coefficient matrix", "ct": "thrust coefficient matrix",
          "cq": "torque coefficient matrix"}


@dataclass
class CpSurface:
    """A rotor-performance surface.

    Attributes
    ----------
    pitch : numpy.ndarray, shape (n_pitch,)
        Blade pitch grid, strictly increasing, positive to feather. [rad]
    tsr : numpy.ndarray, shape (n_tsr,)
        Tip-speed-ratio grid, strictly increasing. [-]
    cp, ct : numpy.ndarray, shape (n_tsr, n_pitch)
        Power and thrust coefficients; ``cp[i, j]`` is at ``tsr[i]``, ``pitch[j]`` (rows TSR,
        columns pitch, as in the file). [-]
    cq : numpy.ndarray or None, shape (n_tsr, n_pitch)
        Torque coefficient, same axis order; None when the file has no torque table. [-]
    wind_speed : numpy.ndarray or None
        The file's wind-speed vector (the speed the surface was computed at). [m/s]
    path : Path or None
        The file it was read from.
    """

    pitch: np.ndarray
    tsr: np.ndarray
    cp: np.ndarray
    ct: np.ndarray
    cq: np.ndarray | None = None
    wind_speed: np.ndarray | None = None
    path: Path | None = None

    @property
    def table_size(self) -> tuple:
        """ROSCO's PerfTableSize: (number of pitch angles, number of tip-speed ratios)."""
        return (len(self.pitch), len(self.tsr))


# --------------------------------------------------------------------------- reading


#: No rotor extracts more than 16/27 of the wind's power (Betz). [-]
BETZ_LIMIT = 16.0 / 27.0
#: Largest Cp surface (TSR entries × pitch entries) accepted.
MAX_SURFACE_POINTS = 1_000_000


def _section_of(comment: str):
    text = comment.lower()
    for key, marker in _SECTIONS:
        if marker in text:
            return key
    return None


def _numbers(line: str, lineno: int, path, what: str) -> np.ndarray:
    tokens = line.split()
    try:
        values = np.array([float(t) for t in tokens])
    except ValueError:
        bad = next(t for t in tokens if not _is_float(t))
        raise InputError(f"'{bad}' in the {what} is not a number", path=path,
                         line=lineno) from None
    bad = ~np.isfinite(values)
    if bad.any():
        raise InputError(f"non-finite value {tokens[int(np.flatnonzero(bad)[0])]!r} in the "
                         f"{what}; the surface must be complete", path=path, line=lineno)
    return values


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _split_sections(text: str, path):
    """Map section key -> (header line, header text, [(line number, text), ...])."""
    sections = {}
    current = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key = _section_of(line)
            if key is not None:
                if key in sections:
                    raise InputError(f"second '{_NAMES[key]}' header (first on line "
                                     f"{sections[key][0]})", path=path, line=lineno)
                sections[key] = (lineno, line, [])
                current = key
            continue
        if current is None:
            raise InputError("data before the first section header (expected '# Pitch angle "
                             "vector ...')", path=path, line=lineno)
        sections[current][2].append((lineno, line))
    return sections


def _has_section(sections, key, path, required):
    """Whether a section is present; a missing required one is an error."""
    if key in sections:
        return True
    if required:
        raise InputError(f"no '{_NAMES[key]}' section (a '# ...' header line naming it)",
                         path=path)
    return False


def _read_vector(sections, key, path, required=True):
    if not _has_section(sections, key, path, required):
        return None
    header_line, header, rows = sections[key]
    if not rows:
        raise InputError(f"the {_NAMES[key]} is empty", path=path, line=header_line)
    if len(rows) > 1:
        raise InputError(f"the {_NAMES[key]} must be on one line; unexpected data",
                         path=path, line=rows[1][0])
    lineno, line = rows[0]
    values = _numbers(line, lineno, path, _NAMES[key])
    declared = re.search(r"(\d+)\s+entries", header)
    if declared and int(declared.group(1)) != len(values):
        raise InputError(f"the {_NAMES[key]} has {len(values)} entries, its header says "
                         f"{declared.group(1)}", path=path, line=lineno)
    return values, lineno


def _check_increasing(values, lineno, path, what):
    steps = np.diff(values)
    if (steps <= 0).any():
        j = int(np.flatnonzero(steps <= 0)[0])
        raise InputError(f"the {what} must be strictly increasing: entry {j + 2} "
                         f"({values[j + 1]:g}) follows {values[j]:g}", path=path, line=lineno)


def _read_matrix(sections, key, n_rows, n_cols, path, required=True):
    if not _has_section(sections, key, path, required):
        return None
    header_line, _, rows = sections[key]
    what = _NAMES[key]
    matrix = np.empty((n_rows, n_cols))
    for i, (lineno, line) in enumerate(rows):
        if i >= n_rows:
            raise InputError(f"the {what} has more than {n_rows} rows (one per TSR entry)",
                             path=path, line=lineno)
        values = _numbers(line, lineno, path, what)
        if len(values) != n_cols:
            raise InputError(f"row {i + 1} of the {what} has {len(values)} values, expected "
                             f"{n_cols} (one per pitch entry)", path=path, line=lineno)
        matrix[i] = values
    if len(rows) < n_rows:
        last = rows[-1][0] if rows else header_line
        raise InputError(f"the {what} has {len(rows)} rows, expected {n_rows} (one per TSR "
                         f"entry)", path=path, line=last)
    return matrix


_FORTRAN_REAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def fortran_real(word: str):
    """Parse a Fortran REAL literal (``1.5``, ``1.5e3``, ``1.5D3``); None if not one.

    Parameters
    ----------
    word : str
        One token.

    Returns
    -------
    float or None
    """
    w = word.strip().replace("d", "e").replace("D", "e")
    return float(w) if _FORTRAN_REAL.fullmatch(w) else None


#: A line of whitespace-separated Fortran REAL literals (exponent letter already ``e``).
_FORTRAN_LINE = re.compile(rf"\s*(?:{_FORTRAN_REAL.pattern}(?:\s+|$))+")


def fortran_reals(line: str):
    """The Fortran REAL literals of one line as floats (:func:`fortran_real` of each
    whitespace-separated token, at the cost of one match); None if a token is not one or
    the line is empty.

    Parameters
    ----------
    line : str

    Returns
    -------
    numpy.ndarray or None
    """
    text = line.replace("d", "e").replace("D", "e")
    if not _FORTRAN_LINE.fullmatch(text):
        return None
    return np.array(text.split(), float)


def _read_rosco_layout(path: Path) -> CpSurface:
    """The file read by position, as ROSCO's ``ReadCpFile`` does: pitch [deg] on line 5, TSR
    on line 7, then the Cp, Ct and Cq tables from line 13, each ``len(TSR)`` rows of
    ``len(pitch)`` Fortran reals followed by 4 lines. Sizes come from the two vectors, so a
    table of the wrong size, a missing table or a non-numeric token is an error."""
    lines = read_user_text(path, "rotor performance (Cp) file", errors="replace").splitlines()

    def numbers(i, what):
        if i >= len(lines):
            raise InputError(f"file ends before the {what}", path=path, line=i + 1)
        vals = fortran_reals(lines[i])
        if vals is None:
            raise InputError(f"expected the {what} (numbers) here", path=path, line=i + 1)
        return vals

    pitch = np.deg2rad(numbers(4, "pitch angle vector"))
    tsr = numbers(6, "TSR vector")
    tables, i = [], 12
    for what in ("Cp", "Ct", "Cq"):
        rows = [numbers(i + k, f"{what} table row {k + 1}") for k in range(len(tsr))]
        for k, r in enumerate(rows):
            if len(r) != len(pitch):
                raise InputError(f"{what} table row {k + 1} has {len(r)} values, expected "
                                 f"{len(pitch)} (one per pitch angle)", path=path, line=i + k + 1)
        tables.append(np.vstack(rows))
        i += len(tsr) + 4
    return CpSurface(pitch=pitch, tsr=tsr, cp=tables[0], ct=tables[1], cq=tables[2], path=path)


#: Surfaces already read in this process, by (path, strict, mtime, size): one command reads
#: the same file for the operating points, the toolbox defaults, the writer and the check.
_READ = {}


def read_cp_surface(path, strict: bool = False) -> CpSurface:
    """Read a ROSCO rotor-performance text file (once per process while it is unchanged).

    Parameters
    ----------
    path : str or Path
        ``Cp_Ct_Cq.*.txt`` as written by ROSCO's toolbox: ``#`` comment headers naming each
        section, the pitch vector [deg], the TSR vector [-], the wind-speed vector [m/s],
        then the power, thrust and (optional) torque coefficient matrices, one row per TSR
        and one column per pitch.
    strict : bool
        Read by line position as ROSCO 2.10's ``ReadCpFile`` does (pitch on line 5, TSR on
        line 7, the three tables from line 13, 4 lines between them; Fortran reals such as
        ``1.5D0`` accepted), rejecting what ROSCO would not read: a table row whose length
        is not the pitch count, fewer rows than TSR entries, a missing Cq table or a
        non-numeric token. The surface has no wind-speed vector then (ROSCO ignores it).

    Returns
    -------
    CpSurface
        Pitch converted to [rad]; matrices with rows = TSR, columns = pitch.

    Raises
    ------
    InputError
        For a missing or unreadable file, a missing section, a non-numeric or non-finite
        value, a matrix whose shape does not match the vectors, or a pitch or TSR grid that is
        not strictly increasing; with the file and line number.
    """
    path = Path(path)
    try:
        stat = path.stat()
        key = (str(path), bool(strict), stat.st_mtime_ns, stat.st_size)
    except OSError:
        key = None  # the reader below reports it
    if key is not None and key in _READ:
        return _READ[key]
    surface = _read_rosco_layout(path) if strict else _read_toolbox_layout(path)
    if key is not None:
        if len(_READ) >= 16:
            _READ.clear()
        _READ[key] = surface
    return surface


def _read_toolbox_layout(path: Path) -> CpSurface:
    """:func:`read_cp_surface` of a file with the toolbox's ``#`` section headers."""
    text = read_user_text(path, "Cp surface file", errors="replace")
    sections = _split_sections(text, path)
    pitch_deg, pitch_line = _read_vector(sections, "pitch", path)
    tsr, tsr_line = _read_vector(sections, "tsr", path)
    wind = _read_vector(sections, "wind", path, required=False)
    _check_increasing(pitch_deg, pitch_line, path, "pitch angle vector")
    _check_increasing(tsr, tsr_line, path, "TSR vector")
    shape = (len(tsr), len(pitch_deg))
    cp = _read_matrix(sections, "cp", *shape, path)
    ct = _read_matrix(sections, "ct", *shape, path)
    cq = _read_matrix(sections, "cq", *shape, path, required=False)
    if cp.max() > BETZ_LIMIT:
        i, j = np.unravel_index(int(np.argmax(cp)), cp.shape)
        raise InputError(f"Cp = {cp[i, j]:.4g} at TSR {tsr[i]:g}, pitch {pitch_deg[j]:g} deg "
                         f"exceeds the Betz limit 16/27 = {BETZ_LIMIT:.4f}: not a physical "
                         "rotor", path=path)
    if not cp.max() > 0:
        raise InputError(f"no positive Cp (largest {cp.max():.4g}): the surface describes a "
                         "rotor that extracts no power from the wind", path=path)
    if len(tsr) * len(pitch_deg) > MAX_SURFACE_POINTS:
        raise InputError(f"the surface has {len(tsr) * len(pitch_deg)} points, more than "
                         f"{MAX_SURFACE_POINTS}", path=path)
    return CpSurface(pitch=np.radians(pitch_deg), tsr=tsr, cp=cp, ct=ct, cq=cq,
                     wind_speed=None if wind is None else wind[0], path=path)
