"""External executables (OpenFAST, TurbSim): finding them, their failures, their logs."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from ..inputs.errors import InputError

#: Lines of a failed run's log quoted in the error.
LOG_LINES = 20


class OpenFastError(InputError):
    """An OpenFAST (or TurbSim) run failed; ``folder`` is kept and ``log`` quotes its end.

    Parameters
    ----------
    message : str
    folder : Path, optional
        The run folder (kept for inspection).
    log : str
        The last lines of the program's screen output.
    """

    def __init__(self, message, *, folder=None, log=""):
        self.folder = Path(folder) if folder is not None else None
        self.log = log
        super().__init__(message + (f"\n--- last lines of the log ---\n{log}" if log else ""))


# --------------------------------------------------------------------------- executables
def find_executable(path, env, names, what, option, *, required=True):
    """An executable given by option, environment variable or PATH (in that order).

    Parameters
    ----------
    path : str or Path or None
        The option's value.
    env : str
        Environment variable name.
    names : tuple of str
        Names to look for on PATH.
    what : str
        The program, for the message.
    option : str
        The command-line option, for the message.
    required : bool
        Raise InputError when not found (else return None).

    Returns
    -------
    Path or None
    """
    given = path or os.environ.get(env) or None
    if given:
        p = Path(given).expanduser()
        if p.is_file() and os.access(p, os.X_OK):
            return p.resolve()
        found = shutil.which(str(given))
        if found:
            return Path(found)
        if required:
            src = option if path else f"${env}"
            raise InputError(f"{what} executable not found: {src} = {given} is not an "
                             f"executable file")
        return None
    for name in names:
        found = shutil.which(name)
        if found:
            return Path(found)
    if required:
        raise InputError(f"{what} not found: give {option} PATH or set ${env} (or put "
                         f"{names[0]} on PATH)")
    return None


def log_tail(path, n=LOG_LINES) -> str:
    """The last ``n`` non-empty lines of a log file ("" when unreadable).

    Parameters
    ----------
    path : str or Path
    n : int

    Returns
    -------
    str
    """
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    lines = [ln.rstrip() for ln in lines if ln.strip()]
    return "\n".join(lines[-n:])
