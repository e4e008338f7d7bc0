"""Provenance of a committed result: the commit, the tool versions and the file hashes.

Every benchmark and campaign row records where it came from (:func:`provenance`), so a table
in a README can be traced to the code, the DISCON.IN and the OpenFAST that made it. This
module imports nothing from the package: every layer may use it.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["file_sha256", "git_commit", "package_versions", "openfast_version", "provenance"]

#: The packages whose versions a result row records (absent ones are recorded as "").
PACKAGES = ("fowt-tune", "numpy", "scipy", "rosco", "openfast_io", "control")


def file_sha256(path) -> str:
    """The sha256 of a file's bytes, as 64 hexadecimal digits.

    Parameters
    ----------
    path : str or Path
        The file (e.g. a DISCON.IN flown or analysed).

    Returns
    -------
    str
    """
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@functools.lru_cache(maxsize=None)
def git_commit(where=None) -> str:
    """The commit of the checkout that holds ``where``, with ``+dirty`` for uncommitted changes.

    Parameters
    ----------
    where : str or Path, optional
        A path inside the checkout (default: this package's folder).

    Returns
    -------
    str
        The 40-digit commit, ``<commit>+dirty`` when tracked files under the checkout differ
        from it, or ``"unknown"`` outside a git checkout (an installed wheel).
    """
    folder = Path(where) if where is not None else Path(__file__).resolve().parent
    if folder.is_file():
        folder = folder.parent

    def git(*args):
        return subprocess.run(["git", "-C", str(folder), *args], capture_output=True,
                              text=True, timeout=30)

    try:
        head = git("rev-parse", "HEAD")
        if head.returncode != 0:
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    commit = head.stdout.strip()
    return commit + ("+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")


def package_versions(packages=PACKAGES) -> dict:
    """Installed versions of ``packages`` (distribution names), ``""`` for an absent one.

    Parameters
    ----------
    packages : sequence of str

    Returns
    -------
    dict of str -> str
    """
    out = {}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = ""
    return out


@functools.lru_cache(maxsize=None)
def openfast_version(executable) -> str:
    """The version an OpenFAST (or TurbSim) executable prints of itself with ``-v``.

    Parameters
    ----------
    executable : str or Path

    Returns
    -------
    str
        What follows ``OpenFAST-`` or ``TurbSim-`` on the line naming the build (``v5.0.0``;
        ``HEAD-HASH-NOTFOUND`` for a build from a source tree without git), or ``""`` when the
        executable does not run or says neither. The executable's sha256 identifies it
        either way (:func:`provenance`).
    """
    import re

    try:
        run = subprocess.run([str(executable), "-v"], capture_output=True, text=True,
                             timeout=60)
    except (OSError, subprocess.SubprocessError):
        return ""
    match = re.search(r"^\s*(?:OpenFAST|TurbSim)-(\S+)\s*$", run.stdout + run.stderr,
                      re.MULTILINE)
    return match.group(1) if match else ""


@functools.lru_cache(maxsize=None)
def _executable_sha256(executable) -> str:
    try:
        return file_sha256(executable)
    except OSError:
        return ""


def provenance(*, discon=None, openfast=None, where=None) -> dict:
    """The provenance columns of one result row.

    Parameters
    ----------
    discon : str or Path, optional
        The DISCON.IN the row is about (its sha256 is recorded).
    openfast : str or Path, optional
        The OpenFAST executable that flew it (its version is recorded).
    where : str or Path, optional
        A path in the checkout whose commit is recorded (default: this package's).

    Returns
    -------
    dict
        ``commit``, ``discon_sha256`` (``""`` without ``discon``), ``openfast_version`` and
        ``openfast_sha256`` (``""`` without ``openfast``) and ``<package>_version`` for each
        of :data:`PACKAGES`.
    """
    row = {"commit": git_commit(where),
           "discon_sha256": file_sha256(discon) if discon is not None else "",
           "openfast_version": openfast_version(str(openfast)) if openfast is not None else "",
           "openfast_sha256": _executable_sha256(str(openfast)) if openfast is not None else ""}
    for name, version in package_versions().items():
        row[f"{name.replace('-', '_')}_version"] = version
    return row
