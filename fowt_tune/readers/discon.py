"""Read a DISCON.IN the way ROSCO 2.10's Fortran reader does, keeping what it hides.

ROSCO (``ReadSetParameters.f90`` / ``ROSCO_Helpers.f90``, version 2.10.6) reads the whole file,
splits each line into words at blanks, tabs, ``,``, ``;``, ``!``, ``'`` and ``"``, and finds a
parameter as the **last** line whose word number ``n + 1`` (``n`` = expected array length, 1 for
a scalar) equals the parameter name, case-insensitively. Lines are cut at 2048 characters and
words at 200. Unknown lines are ignored; a line whose array has the wrong length is simply not
found ("missing"). :func:`read_discon` reproduces that lookup for every parameter ROSCO 2.10
reads (:data:`ROSCO_PARAMETERS`, from :data:`PARAMETER_TABLE`) and also keeps, for the
checker, every name-like entry with its line number, so duplicates and unknown names can be
reported. It never raises on bad content: problems are stored on each :class:`Parameter`
(``error``) for :mod:`fowt_tune.rosco.check`.

ROSCO's rotor performance text file (``Cp_Ct_Cq.*.txt``) has one reader,
:func:`fowt_tune.readers.cp_surface.read_cp_surface` (``strict=True`` reads it as ROSCO does).
"""

from __future__ import annotations

import csv
import functools
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

from .cp_surface import fortran_real as _parse_float
from ..inputs.errors import InputError

#: Line length ROSCO keeps (``MaxLineLength``). [characters]
MAX_LINE_LENGTH = 2048
#: Word (and string value) length ROSCO keeps (``MaxParamLength``). [characters]
MAX_PARAM_LENGTH = 200
_SEPARATORS = re.compile(r"[ ,!;'\"\t]+")
_VERSION = re.compile(r"ROSCO\s+version\s+v?([0-9]+(?:\.[0-9]+)*)", re.IGNORECASE)

#: The parameter table (a data file beside this module): one row per DISCON.IN line in the
#: order ROSCO 2.10.6's toolbox writes them, with its section, the value's type (``int``,
#: ``float``, ``str``, ``int[]``, ``float[]``), the array length (empty for a scalar, a number,
#: or the name of the count parameter), who reads it (``rosco``; ``retired``: written by the
#: toolbox, no longer read by ROSCO 2.10; ``fowt-tune``: the extra section ROSCO ignores),
#: ROSCO's reading order (``ReadSetParameters.f90``), the value fowt-tune writes where it
#: neither tunes nor derives one (``default``: ROSCO 2.10 toolbox/schema defaults, features
#: off; array entries space-separated) and the toolbox's description.
PARAMETER_TABLE = Path(__file__).with_name("discon_parameters.csv")


def _table() -> list:
    rows = list(csv.DictReader(io.StringIO(PARAMETER_TABLE.read_text(encoding="utf-8"))))
    for row in rows:
        length = row["length"]
        row["length"] = None if not length else int(length) if length.isdigit() else length
    return rows


_ROWS = _table()
#: Every parameter ROSCO 2.10 reads, in its reading order: name -> (type, length spec).
ROSCO_PARAMETERS = {r["name"]: (r["kind"], r["length"]) for r in sorted(
    (r for r in _ROWS if r["read_by"] == "rosco"), key=lambda r: int(r["read_order"]))}
#: The fowt-tune extra section (ignored by ROSCO): the generator-torque gain on the platform
#: pitch rate, scheduled on wind speed: name -> (type, length spec).
EXTRA_PARAMETERS = {r["name"]: (r["kind"], r["length"]) for r in _ROWS
                    if r["read_by"] == "fowt-tune"}
#: Title of the extra section (the last).
EXTRA_SECTION = next(r["section"] for r in _ROWS if r["read_by"] == "fowt-tune")
#: Names ROSCO's toolbox still writes but the 2.10 controller no longer reads.
RETIRED_PARAMETERS = tuple(r["name"] for r in _ROWS if r["read_by"] == "retired")
_KIND_TYPES = {"int": int, "float": float, "str": str, "int[]": int, "float[]": float}


def _default(row):
    convert = _KIND_TYPES[row["kind"]]
    if row["kind"].endswith("[]"):
        return tuple(convert(w) for w in row["default"].split())
    return convert(row["default"])


#: ROSCO 2.10 values for everything fowt-tune neither tunes nor derives: name -> value.
DEFAULTS = {r["name"]: _default(r) for r in _ROWS if r["default"]}
#: The file's layout: (section title, ((name, type, description), ...)), in file order.
LAYOUT = tuple((title, tuple((r["name"], r["kind"], r["description"]) for r in _ROWS
                             if r["section"] == title))
               for title in dict.fromkeys(r["section"] for r in _ROWS))
# ROSCO reads these index arrays only when their count is > 0.
_ONLY_IF_POSITIVE = {"F_GenSpdNotch_Ind": "F_GenSpdNotch_N", "F_TwrTopNotch_Ind": "F_TwrTopNotch_N"}


@dataclass(frozen=True)
class Entry:
    """One line that looks like a parameter (values, then a name).

    Attributes
    ----------
    name : str
        The name as written.
    line : int
        1-based line number.
    values : tuple of str
        The words before the name (quotes removed).
    text : str
        The whole line, without its line end.
    """

    name: str
    line: int
    values: tuple
    text: str


@dataclass
class Parameter:
    """What ROSCO reads for one parameter.

    Attributes
    ----------
    name : str
        ROSCO's spelling.
    kind : str
        ``int``, ``float``, ``str``, ``int[]`` or ``float[]``.
    length : int or None
        Array length ROSCO expects (None for scalars, or when its count could not be read).
    line : int or None
        1-based line ROSCO takes the value from (the last match), None if not found.
    value : int, float, str, tuple or None
        The parsed value (a tuple for arrays), None if missing or unparsable.
    error : str or None
        Why the value is missing or unusable, in words.
    """

    name: str
    kind: str
    length: int | None
    line: int | None = None
    value: object = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        """True when ROSCO gets a usable value."""
        return self.error is None


@dataclass
class DisconFile:
    """A DISCON.IN as ROSCO 2.10 sees it, plus what its reader would not tell.

    Attributes
    ----------
    path : Path
        The file read.
    lines : list of str
        Its lines, without line ends.
    entries : list of Entry
        Every name-like line, in file order (duplicates and unknown names included).
    parameters : dict
        ROSCO parameter name -> :class:`Parameter`, in ROSCO's reading order.
    extras : dict
        fowt-tune extra-section name -> :class:`Parameter` (see :data:`EXTRA_PARAMETERS`).
    rosco_version : str or None
        Version in a ``ROSCO version X`` header comment, if any.
    """

    path: Path
    lines: list
    entries: list
    parameters: dict
    extras: dict = field(default_factory=dict)
    rosco_version: str | None = None

    def __getitem__(self, name):
        """Value ROSCO reads for ``name`` (ROSCO or extra parameter); KeyError if unusable."""
        par = self.parameters.get(name) or self.extras.get(name)
        if par is None:
            up = name.upper()
            par = next((p for n, p in {**self.parameters, **self.extras}.items()
                        if n.upper() == up), None)
        if par is None or par.error is not None:
            raise KeyError(name)
        return par.value

    def get(self, name, default=None):
        """Value ROSCO reads for ``name``, or ``default`` when missing or unusable."""
        try:
            return self[name]
        except KeyError:
            return default

    def duplicates(self) -> dict:
        """Names (upper case) written more than once -> their entries; ROSCO uses the last."""
        seen = {}
        for e in self.entries:
            seen.setdefault(e.name.upper(), []).append(e)
        return {k: v for k, v in seen.items() if len(v) > 1}

    def names_a_parameter(self) -> bool:
        """True when an entry names a ROSCO 2.10 (or fowt-tune extra, or retired) parameter:
        the file is a DISCON.IN, however old or broken."""
        return len(self.unknown()) < len(self.entries)

    def unknown(self) -> list:
        """Entries whose name neither ROSCO 2.10 nor fowt-tune knows (ROSCO ignores them)."""
        known = {n.upper() for n in ROSCO_PARAMETERS}
        known |= {n.upper() for n in EXTRA_PARAMETERS}
        known |= {n.upper() for n in RETIRED_PARAMETERS}
        return [e for e in self.entries if e.name.upper() not in known]


def split_words(line: str) -> list:
    """Split a line into words the way ROSCO's ``GetWords`` does.

    Parameters
    ----------
    line : str
        One line of the file.

    Returns
    -------
    list of str
        Words, each cut at :data:`MAX_PARAM_LENGTH` characters.
    """
    return [w[:MAX_PARAM_LENGTH] for w in _SEPARATORS.split(line) if w]


@functools.lru_cache(maxsize=1 << 16)
def _scan_text(text: str):
    """A line's text scanned once: ((name, values) or None, the words of its first
    :data:`MAX_LINE_LENGTH` characters, those words upper-cased), memoised (the files of a
    batch share most of their lines). The entry: values first, then the first word of the
    comment; '!' is a separator, so the words are those before it and after it."""
    left, bang, right = text.partition("!")
    values = split_words(left)
    names = split_words(right) if bang else []
    words = values + names if len(text) <= MAX_LINE_LENGTH else split_words(
        text[:MAX_LINE_LENGTH])
    words = tuple(words)
    upper = tuple(w.upper() for w in words)
    stripped = text.strip()
    if not stripped or stripped.startswith("!") or stripped.startswith("#"):
        return None, words, upper
    if bang:
        if not values or not names:
            return None, words, upper
        return (names[0], tuple(values)), words, upper
    for i, w in enumerate(values):
        if i > 0 and _parse_float(w) is None:
            return (w, tuple(values[:i])), words, upper
    return None, words, upper


_INTEGER = re.compile(r"[+-]?\d+")
_LIST_SEPARATORS = re.compile(r"[ ,\t]+")
_REPEAT = re.compile(r"(\d+)\*(.+)")


def _parse_int(word: str):
    """Parse a Fortran INTEGER literal; None if not one (``2.0`` is not an integer)."""
    return int(word) if _INTEGER.fullmatch(word.strip()) else None


def _list_directed(line: str, n: int):
    """The first ``n`` items of a Fortran list-directed read (``r*value`` repeats allowed)."""
    items = []
    for tok in _LIST_SEPARATORS.split(line.strip()):
        if not tok:
            continue
        if tok.startswith("/"):
            break
        m = _REPEAT.fullmatch(tok) if "*" in tok else None
        items.extend([m.group(2)] * int(m.group(1)) if m else [tok])
        if len(items) >= n:
            break
    return items[:n]


class _LineIndex:
    """Upper-cased words per line, indexed by position for ROSCO's ``FindLine``."""

    def __init__(self, words_per_line, original=None):
        self.words_per_line = words_per_line
        self.original = original  # the same words as written (string values keep their case)
        self._by_position = {}

    def find(self, name: str, word_index: int):
        """Last line whose word ``word_index`` (1-based) is ``name`` (None if none)."""
        table = self._by_position.get(word_index)
        if table is None:
            table = {words[word_index - 1]: i for i, words in enumerate(self.words_per_line)
                     if len(words) >= word_index}
            self._by_position[word_index] = table
        return table.get(name.upper())


def _find_line(words_per_line, name: str, word_index: int):
    """ROSCO's ``FindLine``: last line whose word ``word_index`` (1-based) is ``name``."""
    if isinstance(words_per_line, _LineIndex):
        return words_per_line.find(name, word_index)
    return _LineIndex(words_per_line).find(name, word_index)


def _read_parameter(lines, name, kind, length_spec, counts, words_per_line=None) -> Parameter:
    """Read one parameter following ROSCO's rules; ``counts`` holds count values read so far."""
    if length_spec is None:
        length = None
    elif isinstance(length_spec, int):
        length = length_spec
    else:
        length = counts.get(length_spec)
        if length is None:
            return Parameter(name, kind, None,
                             error=f"its length {length_spec} is missing or unusable")
        if length_spec == "Fl_n" and length == 0:
            length = 1  # ROSCO: "Default is 1"
    par = Parameter(name, kind, length)
    word_index = 2 if length is None else max(length, 0) + 1
    if words_per_line is None:
        words_per_line = [[w.upper() for w in split_words(t[:MAX_LINE_LENGTH])] for t in lines]
    idx = _find_line(words_per_line, name, word_index)
    if idx is None:
        if length is not None:
            par.error = (f"no line with {length} value(s) followed by the name {name} "
                         f"(missing, or the array length disagrees with the count)")
        else:
            par.error = "missing"
        return par
    par.line = idx + 1
    text = lines[idx][:MAX_LINE_LENGTH]
    if length is None:
        original = getattr(words_per_line, "original", None)
        word = original[idx][0] if original is not None else split_words(text)[0]
        if kind == "str":
            par.value = word
        else:
            value = _parse_int(word) if kind == "int" else _parse_float(word)
            if value is None:
                ftype = "INTEGER" if kind == "int" else "REAL"
                par.error = f"value {word!r} is not a valid {ftype}"
            par.value = value
        return par
    items, values = _array_values(text, max(length, 1), kind)
    bad = [w for w, v in zip(items, values) if v is None]
    if bad or len(values) < max(length, 1):
        par.error = f"array values {bad[:3] if bad else list(items)} are not all valid numbers"
        return par
    par.value = values
    return par


@functools.lru_cache(maxsize=1 << 14)
def _array_values(text: str, n: int, kind: str):
    """The first ``n`` list-directed items of a line and their values (None where one is not
    a number of ``kind``), memoised (the files of a batch share most of their lines)."""
    items = tuple(_list_directed(text, n))
    parse = _parse_int if kind == "int[]" else _parse_float
    return items, tuple(parse(w) for w in items)


def parse_discon(text: str, path="DISCON.IN") -> DisconFile:
    """Parse DISCON.IN text (see :func:`read_discon`).

    Parameters
    ----------
    text : str
        The file content.
    path : str or Path, optional
        The file's path, used to resolve relative file names and in messages.

    Returns
    -------
    DisconFile
    """
    lines = text.replace("\r\n", "\n").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    scanned = [_scan_text(t) for t in lines]
    entries = [Entry(found[0], i + 1, found[1], t)
               for i, ((found, _, _), t) in enumerate(zip(scanned, lines)) if found is not None]
    original = [line_words for _, line_words, _ in scanned]
    counts, params = {}, {}
    words = _LineIndex([upper for _, _, upper in scanned], original)
    for name, (kind, length) in ROSCO_PARAMETERS.items():
        gate = _ONLY_IF_POSITIVE.get(name)
        if gate is not None and not (counts.get(gate) or 0) > 0:
            continue
        par = _read_parameter(lines, name, kind, length, counts, words)
        params[name] = par
        if kind == "int" and par.ok:
            counts[name] = par.value
    extras, ecounts = {}, {}
    for name, (kind, length) in EXTRA_PARAMETERS.items():
        par = _read_parameter(lines, name, kind, length, ecounts, words)
        extras[name] = par
        if kind == "int" and par.ok:
            ecounts[name] = par.value
    version = None
    for t in lines[:10]:
        m = _VERSION.search(t) if t.lstrip().startswith("!") else None
        if m:
            version = m.group(1)
            break
    return DisconFile(Path(path), lines, entries, params, extras, version)


def read_discon(path) -> DisconFile:
    """Read a DISCON.IN with ROSCO 2.10's rules, keeping line numbers, duplicates, unknowns.

    Parameters
    ----------
    path : str or Path
        The DISCON.IN file.

    Returns
    -------
    DisconFile
        Each ROSCO parameter's value (or why it is unusable) and every entry of the file.

    Raises
    ------
    InputError
        If the file cannot be read, is not text, has more than
        :data:`~fowt_tune.inputs.errors.MAX_TEXT_BYTES` bytes or names no ROSCO parameter.
    """
    from ..inputs.errors import read_user_bytes

    path = Path(path)
    raw = read_user_bytes(path, "file")
    if b"\0" in raw:
        raise InputError("not a text file (it contains NUL bytes)", path=path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    disc = parse_discon(text, path)
    if not disc.names_a_parameter():
        raise InputError("not a DISCON.IN: no line names a ROSCO 2.10 parameter (a DISCON.IN "
                         "line is 'VALUE ! NAME - description', e.g. '1 ! LoggingLevel')",
                         path=path)
    return disc


def template_values(path):
    """A template DISCON.IN's values (ROSCO names), so that the loop designed for is the one
    the patched file flies.

    Parameters
    ----------
    path : str or Path or None

    Returns
    -------
    dict or None
        Name -> value for every parameter ROSCO 2.10 reads; None without a template or when
        it cannot be read (the writer then reports why).
    """
    if path is None:
        return None
    try:
        disc = read_discon(path)
    except (InputError, OSError, UnicodeError):
        return None
    return {name: disc.get(name) for name in ROSCO_PARAMETERS}
