"""CSV (and Parquet) tables people and programs read: schedule.csv, a study's summary.csv.

Numbers are written with the one number formatter of the project
(:func:`fowt_tune.rosco.writer.format_number`, the DISCON.IN rule) at a tighter tolerance:
the shortest text that reads back within :data:`TABLE_RTOL` (a few units in the last place)
of the value, so ``7.12512`` rather than ``7.125120000000001``. The
first line is a comment naming each column's unit, in column order::

    # units: m/s,rad/s,rad,bool,s,...

``pandas.read_csv(path, comment="#")`` skips it; a program that wants the units reads that
line and splits it at the commas (docs/outputs.md lists every column).
"""

from __future__ import annotations

import csv
import io

import numpy as np

#: Largest relative change a table cell makes to a float: a few units in the last place of
#: a double (2.2e-16), so 7.125120000000001 is written 7.12512 and nothing else is lost.
TABLE_RTOL = 1e-15
#: The prefix of a table's unit line.
UNITS_PREFIX = "# units: "


def csv_number(value) -> str:
    """One number as a CSV cell.

    Parameters
    ----------
    value : int, float or numpy scalar
        The value (SI).

    Returns
    -------
    str
        :func:`fowt_tune.rosco.writer.format_number` (at :data:`TABLE_RTOL`) for finite
        numbers, an empty cell for
        NaN (as pandas writes and reads it), ``inf`` / ``-inf`` for infinities.
    """
    from ..rosco.writer import format_number

    if isinstance(value, (bool, np.bool_)):
        return "True" if value else "False"
    if isinstance(value, (float, np.floating)):
        f = float(value)
        if f != f:
            return ""
        if f in (float("inf"), float("-inf")):
            return "inf" if f > 0 else "-inf"
    return format_number(value, rtol=TABLE_RTOL)


def csv_numbers(values) -> list:
    """:func:`csv_number` of every float of an array (one vectorised
    :func:`fowt_tune.rosco.writer.format_numbers` for the finite ones).

    Parameters
    ----------
    values : array_like of float
        (SI)

    Returns
    -------
    list of str
    """
    from ..rosco.writer import format_numbers

    x = np.asarray(values, float).ravel()
    finite = np.isfinite(x)
    if finite.all():
        return format_numbers(x, rtol=TABLE_RTOL)
    cells = ["" if f != f else "inf" if f > 0 else "-inf" for f in x.tolist()]
    for i, text in zip(np.flatnonzero(finite).tolist(),
                       format_numbers(x[finite], rtol=TABLE_RTOL)):
        cells[i] = text
    return cells


def _text_cell(value) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="").writerow([value])
    return buffer.getvalue()


def _exact_number(x: float) -> str:
    # shortest text that reads back as the same double (what pandas writes); NaN empty
    return "" if x != x else repr(x)


def _cells(values, exact=False) -> list:
    """A column's CSV cells (``exact``: floats as their shortest round-trip text)."""
    values = np.asarray(values)
    if values.dtype.kind == "b":
        return ["True" if x else "False" for x in values.tolist()]
    if exact and values.dtype.kind == "f":
        return [_exact_number(x) for x in values.tolist()]
    if values.dtype.kind == "f":
        return csv_numbers(values)
    if values.dtype.kind in "iu":
        return [csv_number(x) for x in values.tolist()]
    out = []
    for x in values.tolist():
        if x is None or (isinstance(x, float) and x != x):
            out.append("")
        elif isinstance(x, (bool, int, float, np.number)):
            out.append(csv_number(x))
        else:
            out.append(_text_cell(str(x)))
    return out


def short_unit(unit: str) -> str:
    """The unit alone, without its note: ``'N.m.s/rad (HSS)'`` -> ``'N.m.s/rad'``.

    Parameters
    ----------
    unit : str
        A unit as documented (e.g. in :data:`fowt_tune.tuning.schedule.SCHEDULE_COLUMNS`).

    Returns
    -------
    str
        The text before the first `` (``, stripped, in ASCII (``N·m`` -> ``N.m``); ``-``
        when empty.
    """
    text = unit.split(" (")[0].strip().replace("·", ".").replace("²", "^2")
    return text or "-"


def render_csv(columns: dict, units: dict | None = None, exact: bool = False) -> str:
    """A table as CSV text: an optional ``# units:`` line, the header, one row per entry.

    Parameters
    ----------
    columns : dict of str -> array_like
        Column name -> values (all the same length), in order.
    units : dict of str -> str, optional
        Column name -> unit (a missing column gets ``-``). Without it no unit line is
        written.
    exact : bool
        Floats as the shortest text that reads back as the same double (``repr``, as pandas
        writes them; time series) instead of :func:`csv_number`'s (within
        :data:`TABLE_RTOL`, e.g. 7.12512 for 7.125120000000001; tables people read).

    Returns
    -------
    str
        The CSV text (``\\n`` line ends).
    """
    names = list(columns)
    lines = []
    if units is not None:
        lines.append(UNITS_PREFIX + ",".join(short_unit(units.get(n, "-")) for n in names))
    lines.append(",".join(_text_cell(n) for n in names))
    arrays = {n: np.asarray(columns[n]) for n in names}
    # every float column's cells in one vectorised call (a table is many short columns)
    floats = [] if exact else [n for n in names if arrays[n].dtype.kind == "f"]
    cells = {}
    if floats:
        texts = csv_numbers(np.concatenate([arrays[n].ravel() for n in floats]))
        start = 0
        for n in floats:
            cells[n] = texts[start:start + arrays[n].size]
            start += arrays[n].size
    cells = [cells[n] if n in cells else _cells(arrays[n], exact) for n in names]
    lines += [",".join(row) for row in zip(*cells)]
    return "\n".join(lines) + "\n"


def read_units(path) -> dict:
    """The units a table written by :func:`render_csv` declares.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    dict of str -> str
        Column name -> unit; empty when the file has no ``# units:`` line.
    """
    with open(path, encoding="utf-8") as handle:
        first = handle.readline().rstrip("\n")
        if not first.startswith(UNITS_PREFIX):
            return {}
        header = next(csv.reader([handle.readline()]))
    return dict(zip(header, first[len(UNITS_PREFIX):].split(",")))


#: Cells read as True / False in a flag column (pandas writes ``True`` / ``False``).
TRUE_CELLS = ("true", "1", "yes")
FALSE_CELLS = ("false", "0", "no", "")


def read_csv_columns(source, path=None, flags=()) -> dict:
    """A table written by :func:`render_csv` (or pandas) as numpy columns, without pandas.

    ``#`` comment lines (the unit line) are skipped. A column the unit line calls ``bool``,
    or named in ``flags``, becomes a bool array; every other column a float array (empty
    cell: NaN), or an array of str when a cell is not a number.

    Parameters
    ----------
    source : str or Path
        A path, or the table's text when it contains a newline.
    path : str or Path, optional
        The file named in messages (default ``source`` when it is a path).
    flags : iterable of str
        Columns read as bool even without a unit line.

    Returns
    -------
    dict of str -> numpy.ndarray
        Column name -> values, in the file's order.

    Raises
    ------
    InputError
        Text the csv module cannot read, no header, a row with the wrong number of cells,
        or a flag cell that is not True/False (file, line and column named).
    """
    from ..inputs.errors import InputError, read_user_text
    from ..inputs.table import csv_rows

    if isinstance(source, str) and "\n" in source:
        text = source
    else:
        path = source if path is None else path
        text = read_user_text(source, "table")
    units = next((line[len(UNITS_PREFIX):].split(",") for line in text.splitlines()
                  if line.startswith(UNITS_PREFIX)), [])
    rows = csv_rows(text, path)
    if not rows:
        raise InputError("no header line: expected a CSV table", path=path)
    header, rows = rows[0][1], rows[1:]
    for number, cells in rows:
        if len(cells) != len(header):
            raise InputError(f"{len(cells)} cells, expected {len(header)} (one per column of "
                             "the header)", path=path, line=number)
    flags = set(flags) | {n for n, u in zip(header, units) if u.strip() == "bool"}
    columns = {}
    for j, name in enumerate(header):
        cells = [r[j] for _, r in rows]
        if name in flags:
            low = [c.lower() for c in cells]
            for (number, _), cell, c in zip(rows, cells, low):
                if c not in TRUE_CELLS and c not in FALSE_CELLS:
                    raise InputError(f"column '{name}': {cell!r} is not True or False",
                                     path=path, line=number, column=j + 1)
            columns[name] = np.array([c in TRUE_CELLS for c in low], bool)
            continue
        try:
            columns[name] = np.array([float(c) if c else np.nan for c in cells], float)
        except ValueError:
            columns[name] = np.array(cells, str)
    return columns


def schedule_units(names) -> dict:
    """The unit of each schedule column (``label``: ``-``).

    Parameters
    ----------
    names : iterable of str
        The column names.

    Returns
    -------
    dict of str -> str
    """
    from ..tuning.full_order import FULL_ORDER_COLUMNS
    from ..tuning.schedule import SCHEDULE_COLUMNS

    units = {**SCHEDULE_COLUMNS, **FULL_ORDER_COLUMNS}
    return {n: units.get(n, "-") for n in names}


def render_schedule_csv(result) -> str:
    """The schedule table as CSV text (SI, one row per point) with its unit line.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        The tuning.

    Returns
    -------
    str
        ``# units: ...``, the header, one row per operating point.
    """
    return render_csv(result.columns, schedule_units(result.columns))


def render_summary_csv(table) -> str:
    """A study's summary table as CSV text (the formatter of schedule.csv).

    Parameters
    ----------
    table : pandas.DataFrame
        The summary (:func:`fowt_tune.tuning.batch.summary_frame` columns).

    Returns
    -------
    str
        ``# units: ...``, the header, one row per variant.
    """
    columns = {name: table[name].to_numpy() for name in table.columns}
    return render_csv(columns, {n: summary_unit(n) for n in table.columns})


def summary_unit(name: str) -> str:
    """The unit of a summary.csv column or a varied case field ``section.key``.

    Parameters
    ----------
    name : str

    Returns
    -------
    str
        As in summary.csv's ``# units:`` line (``-`` when dimensionless or unknown).
    """
    from ..inputs.case import SCHEMA
    from ..tuning.batch import SUMMARY_UNITS

    if name in SUMMARY_UNITS:
        return SUMMARY_UNITS[name]
    section, _, key = name.partition(".")
    spec = SCHEMA.get(section, {}).get(key)
    return (spec.unit or "-") if spec is not None else "-"


def require_parquet() -> None:
    """Raise InputError when pyarrow (the ``parquet`` extra) is not installed.

    Raises
    ------
    fowt_tune.inputs.errors.InputError
        Naming the extra to install.
    """
    from ..inputs.errors import InputError

    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise InputError("--format parquet needs pyarrow, which is not installed: "
                         "pip install 'fowt-tune[parquet]'") from None


def schedule_parquet(result) -> bytes:
    """The schedule table as Parquet bytes, each column's unit in its field metadata.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        The tuning.

    Returns
    -------
    bytes
        A Parquet file (field metadata ``unit``; ``pyarrow.parquet.read_schema(path)``).

    Raises
    ------
    fowt_tune.inputs.errors.InputError
        When pyarrow (the ``parquet`` extra) is not installed.
    """
    require_parquet()
    import pyarrow as pa
    import pyarrow.parquet as pq

    units = schedule_units(result.columns)
    fields, arrays = [], []
    for name, values in result.columns.items():
        array = pa.array(np.asarray(values).tolist() if np.asarray(values).dtype == object
                         else np.asarray(values))
        fields.append(pa.field(name, array.type,
                               metadata={"unit": short_unit(units[name]),
                                         "description": units[name]}))
        arrays.append(array)
    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_arrays(arrays, schema=pa.schema(fields)), sink)
    return sink.getvalue().to_pybytes()


def describe_tables() -> str:
    """The column tables of docs/outputs.md (Markdown), from the code's own unit tables.

    Returns
    -------
    str
        One Markdown table per file: column, unit (as in the ``# units:`` line), notes.
    """
    from ..tuning.batch import SUMMARY_COLUMNS, SUMMARY_UNITS
    from ..tuning.full_order import FULL_ORDER_COLUMNS
    from ..tuning.schedule import SCHEDULE_COLUMNS

    lines = ["## schedule.csv", "", "| column | unit | note |", "|---|---|---|",
             "| `label` (when the table names its rows) | - | the row's name |"]
    for name, unit in {**SCHEDULE_COLUMNS, **FULL_ORDER_COLUMNS}.items():
        note = unit[len(short_unit(unit)):].strip().strip("()") if " (" in unit else ""
        lines.append(f"| `{name}` | {short_unit(unit)} | {note} |")
    lines += ["", "## summary.csv (batch)", "", "| column | unit | meaning |", "|---|---|---|",
              "| `id`, `case`, `status`, `error` | - | the variant, its case, ok/invalid/"
              "failed and why |",
              "| one column per varied field `section.key` | that field's unit "
              "(docs/case-file.md) | its value |"]
    for name, meaning in SUMMARY_COLUMNS.items():
        lines.append(f"| `{name}` | {short_unit(SUMMARY_UNITS[name])} | {meaning} |")
    return "\n".join(lines)


if __name__ == "__main__":  # python -m fowt_tune.outputs.tables >> docs/outputs.md
    print(describe_tables())
