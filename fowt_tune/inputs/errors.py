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


#: Bytes fowt-tune reads of one input text file (a DISCON.IN, Cp/Ct/Cq, .lin or table),
#: before it refuses it: a bound on memory for a device or a runaway file
#: (docs/limits.md). [bytes]
MAX_TEXT_BYTES = 200_000_000


def read_user_bytes(path, what: str, limit: int = MAX_TEXT_BYTES) -> bytes:
    """Read at most ``limit`` bytes of a user's file, turning every failure into one clear
    InputError (``/dev/zero`` or a FIFO is refused after ``limit`` bytes, not read forever).

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the message (e.g. ``"case file"``).
    limit : int, optional
        Largest size accepted. [bytes]

    Returns
    -------
    bytes

    Raises
    ------
    InputError
        ``<what> not found``, a folder given for a file, ``cannot read the <what>: ...``
        (also for a file name with a NUL character), or more than ``limit`` bytes.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            raw = f.read(limit + 1)
    except FileNotFoundError:
        raise InputError(f"{what} not found", path=path) from None
    except IsADirectoryError:
        raise InputError(f"cannot read the {what}: it is a folder", path=path) from None
    except OSError as exc:
        raise InputError(f"cannot read the {what}: {exc.strerror or exc}", path=path) from None
    except ValueError:  # what the OS cannot take as a file name
        raise InputError(f"cannot read the {what}: the file name {str(path)!r} contains a NUL "
                         "character", path=path) from None
    if len(raw) > limit:
        raise InputError(f"the {what} has more than {limit} bytes, the limit "
                         "(docs/limits.md): not a file fowt-tune reads", path=path)
    return raw


def read_user_text(path, what: str, *, encoding: str = "utf-8", errors: str = "strict",
                   limit: int = MAX_TEXT_BYTES) -> str:
    """Read a user's text file, turning every failure into one clear InputError.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the message (e.g. ``"case file"``).
    encoding, errors : str
        As for :meth:`bytes.decode`.
    limit : int, optional
        Largest size accepted (:func:`read_user_bytes`). [bytes]

    Returns
    -------
    str

    Raises
    ------
    InputError
        ``<what> not found``, a folder given for a file, ``cannot read the <what>: ...``
        (also for a file name with a NUL character), or more than ``limit`` bytes.
    """
    raw = read_user_bytes(path, what, limit)
    try:
        return raw.decode(encoding, errors).replace("\r\n", "\n").replace("\r", "\n")
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read the {what}: {exc}", path=path) from None


#: Distribution names of optional packages whose import name differs.
PACKAGE_NAMES = {"openfast_io": "openfast-io", "moorpy": "MoorPy", "distributed": "dask[distributed]"}


def require_extra(module: str, extra: str, what: str):
    """Import an optional dependency, or fail with the one ``pip install`` line that fixes it.

    Parameters
    ----------
    module : str
        Importable name of the optional package (e.g. ``"rosco"``).
    extra : str
        The fowt-tune extra that installs it (e.g. ``"rosco"``).
    what : str
        What needs it, for the message (e.g. ``"simulate"``).

    Returns
    -------
    module
        The imported package.

    Raises
    ------
    InputError
        ``<what> needs the '<extra>' extra: pip install "fowt-tune[<extra>]"``.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        cause = exc
        while cause is not None:  # a Ctrl-C that a package's import turned into ImportError
            if isinstance(cause, KeyboardInterrupt):
                raise KeyboardInterrupt from None
            cause = cause.__cause__ or cause.__context__
        package = PACKAGE_NAMES.get(module.split(".")[0], module.split(".")[0])
        raise InputError(f"{what} needs the '{extra}' extra (package '{package}' is not "
                         f"installed): pip install \"fowt-tune[{extra}]\"") from None
