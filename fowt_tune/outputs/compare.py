"""Compare a committed output file with a fresh rendering of it: numbers within a stated
tolerance, text exactly, versions and dates in headers ignored.

Two renderings of the same design on different numpy, scipy or BLAS builds differ in the
last digits of their numbers (``33.60341727185276`` against ``33.6034172718514``). A check
that compares bytes fails on them, and one that ignores them would miss a design that
changes. :func:`first_difference` splits every line into text and numbers: the text must be
identical, and two numbers ``a`` and ``b`` are equal when

    |a - b| <= RTOL * max(|a|, |b|) + ATOL

(:data:`RTOL` = 1e-9, :data:`ATOL` = 1e-12, the same test as ``math.isclose``). The
numbers of a DISCON.IN carry at least the 12 significant digits the writer keeps
(:data:`fowt_tune.rosco.writer.FORMAT_RTOL`), so round-off of 1e-12 relative passes and a
design that moves by more than 1e-9 fails. In the header of each file (a DISCON.IN's leading
``!`` lines, a table's ``#`` lines, report.md above its first section) version numbers
(``0.1.0``, ``2.10.6``) and dates are not compared.

A difference is reported where a reviewer looks for it: the DISCON.IN parameter and, for a
scheduled array, the wind speed of the entry; the column and wind speed of a table row.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

#: Relative tolerance under which two numbers of a committed file count as equal. [-]
RTOL = 1e-9
#: Absolute floor of that tolerance, for numbers that are round-off of zero. [unit of the number]
ATOL = 1e-12

# A number that stands alone: not part of a name (IEA15MW, F_FlCornerFreq) or of a version.
_NUMBER = re.compile(r"(?<![\w.])([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)(?![\w.])")
_VERSION = re.compile(r"(?<![\w.])v?\d+\.\d+\.\d+(?:[.+-]?[0-9A-Za-z]+)*")
_DATE = re.compile(r"\d{4}-\d{2}-\d{2}(?:[T ]\d{2}:\d{2}(?::\d{2}(?:\.\d+)?)?"
                   r"(?:Z|[+-]\d{2}:?\d{2})?)?")

# A DISCON.IN array and the array that holds the wind speed of each of its entries.
_WIND_OF = {"Fl_Kp": "Fl_U", "FT_TauG_Kp": "FT_TauG_U", "WE_FOPoles": "WE_FOPoles_v",
            "PS_BldPitchMin": "PS_WindSpeeds"}


@dataclass(frozen=True)
class Difference:
    """The first place where a committed file and its fresh rendering differ.

    Attributes
    ----------
    path : Path
        The committed file.
    line : int or None
        1-based line number in the committed file (None: the file is missing).
    where : str
        What differs: a DISCON.IN parameter (with the wind speed of a scheduled entry), a
        table column and wind speed, or ``text``.
    committed, fresh : str
        The differing value (or line) in each.
    more : int
        How many further lines differ.
    """

    path: Path
    line: int | None
    where: str
    committed: str
    fresh: str
    more: int = 0

    def __str__(self) -> str:
        if self.line is None:
            return f"{self.path}: missing"
        more = f" (and {self.more} more line{'s' if self.more != 1 else ''})" if self.more else ""
        return (f"{self.path}:{self.line}: {self.where}: committed {self.committed!r}, "
                f"fresh {self.fresh!r}{more}")

    def as_dict(self) -> dict:
        """The difference as JSON-able values."""
        return {"file": str(self.path), "line": self.line, "where": self.where,
                "committed": self.committed, "fresh": self.fresh, "more_lines": self.more}


def numbers_equal(a: float, b: float, *, rtol: float = RTOL, atol: float = ATOL) -> bool:
    """Whether two numbers agree within ``rtol`` relative (``atol`` absolute floor).

    Parameters
    ----------
    a, b : float
        The two numbers. [any unit, the same for both]
    rtol : float
        Relative tolerance. [-]
    atol : float
        Absolute tolerance. [unit of a]

    Returns
    -------
    bool
    """
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b or math.isclose(a, b, rel_tol=rtol, abs_tol=atol)


def _pieces(line: str) -> list:
    """The line as alternating text and number strings (text first)."""
    return _NUMBER.split(line)


def _masked(line: str) -> str:
    return _DATE.sub("<date>", _VERSION.sub("<version>", line))


def _same_line(a: str, b: str, rtol: float) -> tuple:
    """(equal, index of the first differing piece) of two lines."""
    pa, pb = _pieces(a), _pieces(b)
    for k, (x, y) in enumerate(zip(pa, pb)):
        if k % 2 == 0:
            if x != y:
                return False, k
        elif not numbers_equal(float(x), float(y), rtol=rtol):
            return False, k
    if len(pa) != len(pb):
        return False, min(len(pa), len(pb))
    return True, None


def _header_lines(path: Path, lines: list) -> int:
    """How many leading lines are the file's header (where versions and dates are masked)."""
    name = path.name.lower()
    n = 0
    if path.suffix.lower() == ".in":
        while n < len(lines) and lines[n].startswith("!") and not lines[n].startswith("!---"):
            n += 1
    elif name.endswith(".csv"):
        while n < len(lines) and lines[n].startswith("#"):
            n += 1
    elif name.endswith(".md"):
        while n < len(lines) and not lines[n].startswith("## "):
            n += 1
    return n


def _piece_value(pieces: list, k: int) -> str:
    return pieces[k] if k < len(pieces) else "(nothing)"


# --------------------------------------------------------------------------- locating
def _discon_arrays(lines: list) -> dict:
    """name -> list of the numbers on its DISCON.IN line (parameter lines only)."""
    out = {}
    for line in lines:
        if line.startswith("!") or "!" not in line:
            continue
        values, _, rest = line.partition("!")
        name = rest.split()[0] if rest.split() else ""
        out[name] = [float(t) for t in _NUMBER.findall(values)]
    return out


def _above_rated_wind(lines: list) -> list:
    """The wind speeds of the PC_GS_* entries: the above-rated rows of the header table."""
    winds, inside = [], False
    for line in lines:
        if not line.startswith("!"):
            break
        words = line[1:].split()
        if line.startswith("!    operating points:"):
            inside = True
        elif inside and len(words) >= 2 and words[1] in ("yes", "no"):
            if words[1] == "yes":
                winds.append(float(words[0]))
        elif inside:
            inside = False
    return winds


def _where_discon(lines: list, i: int, k: int) -> str:
    """What differs on DISCON.IN line i at piece k: the parameter and the wind speed of its
    entry, or the header's operating point and column."""
    line = lines[i]
    if line.startswith("!"):
        columns = _header_columns(lines, i)
        if columns:
            cell = len("".join(_pieces(line)[:k])[1:].split())
            words = line[1:].split()
            column = columns[cell] if 0 <= cell < len(columns) else "row"
            return f"header operating point U = {words[0]} m/s, column {column}"
        return "header"
    values, _, rest = line.partition("!")
    name = rest.split()[0] if rest.split() else "?"
    n_values = len(_NUMBER.findall(values))
    entry = (k - 1) // 2
    if k % 2 == 0 or entry >= n_values:
        return name
    if n_values == 1:
        return name
    wind = None
    arrays = _discon_arrays(lines)
    if name.startswith("PC_GS_"):
        winds = _above_rated_wind(lines)
    else:
        winds = arrays.get(_WIND_OF.get(name, ""), [])
    if len(winds) == n_values:
        wind = winds[entry]
    at = f" at {wind:g} m/s" if wind is not None else ""
    return f"{name}{at} (entry {entry + 1} of {n_values})"


def _header_columns(lines: list, i: int) -> list:
    """The column names of the DISCON.IN header table that line i belongs to (else [])."""
    for j in range(i, -1, -1):
        text = lines[j]
        if text.startswith("!    operating points:"):
            return text.split(":", 1)[1].split()
        words = text[1:].split()
        if not (len(words) >= 2 and words[1] in ("yes", "no")):
            return []
    return []


def _where_csv(lines: list, i: int, line: str, piece: int) -> str:
    start = next((j for j, text in enumerate(lines) if not text.startswith("#")), None)
    if start is None or i == start:
        return "column names"
    columns = lines[start].split(",")
    cells = line.split(",")
    cell = "".join(_pieces(line)[:piece]).count(",")
    column = columns[cell] if cell < len(columns) else "?"
    k = columns.index("wind_speed") if "wind_speed" in columns else None
    if k is not None and k < len(cells) and cells[k]:
        return f"{column} at {cells[k]} m/s"
    return column


def _where_md(lines: list, i: int, line: str, piece: int) -> str:
    if not line.startswith("|"):
        return "text"
    j = i
    while j > 0 and lines[j - 1].startswith("|"):
        j -= 1
    header = [c.strip() for c in lines[j].strip().strip("|").split("|")]
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    prefix = "".join(_pieces(line)[:piece])
    cell = max(prefix.count("|") - 1, 0)
    column = header[cell] if cell < len(header) else "?"
    if header and header[0].startswith("v [m/s]") and cells and i > j + 1:
        return f"table column {column!r} at {cells[0]} m/s"
    return f"table column {column!r}"


def _where(path: Path, lines: list, i: int, piece: int) -> str:
    line = lines[i]
    name = path.name.lower()
    if path.suffix.lower() == ".in":
        return _where_discon(lines, i, piece)
    if name.endswith(".csv"):
        if line.startswith("#"):
            return "header"
        return _where_csv(lines, i, line, piece)
    if name.endswith(".md"):
        return _where_md(lines, i, line, piece)
    return "text"


# --------------------------------------------------------------------------- comparing
def first_difference(path, committed: str | None, fresh: str, *,
                     rtol: float = RTOL) -> Difference | None:
    """The first difference between a committed file and its fresh rendering, or None.

    In a DISCON.IN the first differing parameter line is reported (its header only sums the
    parameters up); elsewhere the first differing line.

    Parameters
    ----------
    path : str or Path
        The committed file (names the result and decides the file kind by its suffix:
        ``.IN``, ``.csv``, ``.md``; anything else is compared as text and numbers).
    committed : str or None
        Its content (None: the file does not exist).
    fresh : str
        What a fresh run writes there.
    rtol : float
        Relative tolerance on numbers (:data:`RTOL`). [-]

    Returns
    -------
    Difference or None
        None when every line agrees: the text exactly, the numbers within the tolerance,
        versions and dates in the header ignored.
    """
    path = Path(path)
    if committed is None:
        return Difference(path, None, "file", "", "")
    old, new = committed.split("\n"), fresh.split("\n")
    n_head_old, n_head_new = _header_lines(path, old), _header_lines(path, new)
    found = []  # (line index, piece) of every differing line
    for i in range(max(len(old), len(new))):
        if i >= len(old) or i >= len(new):
            found.append((i, None))
            continue
        a, b = old[i], new[i]
        if i < n_head_old and i < n_head_new:
            a, b = _masked(a), _masked(b)
        equal, piece = _same_line(a, b, rtol)
        if not equal:
            found.append((i, piece))
    if not found:
        return None
    # in a DISCON.IN the first differing parameter says more than the header that sums it up
    is_parameter = (lambda i: i < len(old) and not old[i].startswith("!") and "!" in old[i]) \
        if path.suffix.lower() == ".in" else (lambda i: True)
    i, piece = next(((i, k) for i, k in found if k is not None and is_parameter(i)), found[0])
    more = len(found) - 1
    if piece is None:
        return Difference(path, i + 1, "lines", old[i] if i < len(old) else "(end of file)",
                          new[i] if i < len(new) else "(end of file)", more)
    a, b = old[i], new[i]
    if i < n_head_old and i < n_head_new:
        a, b = _masked(a), _masked(b)
    pa, pb = _pieces(a), _pieces(b)
    if piece % 2 == 0:
        # differing text: show the lines, not a fragment
        committed_text, fresh_text = a.strip(), b.strip()
    else:
        committed_text, fresh_text = _piece_value(pa, piece), _piece_value(pb, piece)
    return Difference(path, i + 1, _where(path, old, i, piece), committed_text, fresh_text, more)


def differences(files: dict, *, rtol: float = RTOL) -> list:
    """The first difference of every rendered file against the file on disk.

    Parameters
    ----------
    files : dict of Path -> str
        What a fresh run writes (path -> text).
    rtol : float
        Relative tolerance on numbers. [-]

    Returns
    -------
    list of Difference
        One per file that is missing or differs, in the order of ``files``.
    """
    out = []
    for path, text in files.items():
        path = Path(path)
        committed = (path.read_bytes().decode("utf-8", errors="surrogateescape")
                     if path.exists() else None)
        diff = first_difference(path, committed, text, rtol=rtol)
        if diff is not None:
            out.append(diff)
    return out
