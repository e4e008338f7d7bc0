"""Errors raised for user mistakes (bad files, fields, values) and how they are worded."""

from __future__ import annotations

from pathlib import Path


class InputError(Exception):
    """A problem with the user's input, reported without a traceback (CLI exit code 2).

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    path : str or Path, optional
        The file the problem is in.
    line : int, optional
        1-based line number in ``path``.
    column : str or int, optional
        Column name or 1-based column number.
    field : str, optional
        Dotted field path in a YAML file (e.g. ``platform.pitch_stiffness``).
    """

    def __init__(self, message, *, path=None, line=None, column=None, field=None):
        self.message = message
        self.path = Path(path) if path is not None else None
        self.line = line
        self.column = column
        self.field = field
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = []
        if self.path is not None:
            where.append(str(self.path))
        if self.line is not None:
            where.append(f"line {self.line}")
        if self.column is not None:
            where.append(f"column {self.column}")
        if self.field is not None:
            where.append(f"field '{self.field}'")
        prefix = ", ".join(where)
        return f"{prefix}: {self.message}" if prefix else self.message
