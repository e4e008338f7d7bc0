"""Benchmark results as csv rows with their provenance, and the README blocks made from them.

Each benchmark that records (``--record``) appends its rows to one csv under
``benchmarks/results/`` and rewrites its block of the README from that csv, so the table a
reader sees is the csv's, and a test can regenerate it.
"""

from __future__ import annotations

import csv
from pathlib import Path


def append_rows(path, columns, rows) -> None:
    """Append rows to a results csv (with its header when the file is new).

    Parameters
    ----------
    path : Path
    columns : list of str
        The csv's columns, in order.
    rows : list of dict
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    new = not path.exists()
    with open(path, "a", newline="") as handle:
        writer = csv.DictWriter(handle, columns)
        if new:
            writer.writeheader()
        writer.writerows(rows)


def latest_rows(path) -> dict:
    """The newest row of each (figure, tree) of a results csv, in the csv's order.

    Parameters
    ----------
    path : Path

    Returns
    -------
    dict of (str, str) -> dict
    """
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    latest = {}
    for row in rows:
        latest[(row["figure"], row["tree"])] = row
    return latest


def replace_block(readme, begin: str, end: str, block: str) -> None:
    """Replace the README's text from the ``begin`` marker to just before ``end``.

    Parameters
    ----------
    readme : Path
    begin, end : str
        The markers (``block`` starts with ``begin``).
    block : str
    """
    readme = Path(readme)
    text = readme.read_text()
    first, last = text.index(begin), text.index(end)
    readme.write_text(text[:first] + block + text[last:])


def readme_block(path, begin: str, figures, header, cells) -> str:
    """A README block of a results csv: its newest row per figure and tree, one table line
    each, in the order of ``figures`` (this tree's row before another tree's).

    Parameters
    ----------
    path : Path
        The results csv.
    begin : str
        The block's begin marker (its first line).
    figures : sequence of str
        The figures, in table order.
    header : list of str
        The table's column titles.
    cells : callable
        ``cells(figure, row, code, median)`` -> the line's cells (list of str): ``code`` is
        the row's commit (7 characters) or the other tree's label, ``median`` the
        `` (median of N)`` note of a median ("" for one run).

    Returns
    -------
    str
        The block from ``begin`` to just before its end marker.
    """
    order = list(figures)
    lines = [begin, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for (figure, tree), row in sorted(latest_rows(path).items(), key=lambda kv: (
            order.index(kv[0][0]), kv[0][1] != "this")):
        code = row["commit"][:7] if tree == "this" else tree
        median = f" (median of {row['repeats']})" if int(row["repeats"]) > 1 else ""
        lines.append("| " + " | ".join(cells(figure, row, code, median)) + " |")
    return "\n".join(lines) + "\n\n"
