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
