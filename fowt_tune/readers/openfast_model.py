"""An OpenFAST model's input files (``.fst`` and the module files it names), read with NREL's
openfast-io (``FAST_reader``; the ``openfast`` extra): the one wrapper of that reader.

:func:`read_model` reads the main input, ElastoDyn (with its blade and tower files) and,
when the main input enables them, InflowWind, ServoDyn, HydroDyn and SeaState: what fowt-tune
derives a case from (:mod:`fowt_tune.inputs.openfast_model`) and what a flight rewrites
(:mod:`fowt_tune.simulate.openfast_deck`). AeroDyn (its airfoil tables take seconds), MoorDyn
and ROSCO's DISCON.IN are not read.
"""

from __future__ import annotations

import contextlib
import copy
import io
import os
import sys
from pathlib import Path

from ..inputs.errors import InputError, require_extra

__all__ = ["read_model", "resolve"]

#: Models kept read in this process (path, mtime) -> fst_vt; the oldest is dropped first.
_CACHE: dict = {}
_CACHE_SIZE = 8


def resolve(base, name) -> Path:
    """A file named in an OpenFAST input, resolved against the folder of that input.

    Parameters
    ----------
    base : str or Path
        Folder of the file that names it.
    name : str
        The name as written (quotes allowed; absolute or relative).

    Returns
    -------
    Path
    """
    name = str(name).strip().strip('"').strip("'")
    return Path(name) if os.path.isabs(name) else Path(os.path.normpath(Path(base) / name))


#: fowt-tune's own copy of ``openfast_io.FAST_reader`` (:func:`_fast_reader_module`).
_READER = None
#: Reads past the end of a file after which openfast-io is looping (it reads an OutList or
#: a table until an END line, with ``readline`` returning "" forever at the end of a file).
EOF_READS = 1000


class _EndedFile:
    """A text file for openfast-io whose ``readline`` raises :class:`InputError` once the
    reader keeps reading past the file's end (a file cut before its END line)."""

    def __init__(self, handle, path):
        self._handle, self._path, self._eof_reads = handle, path, 0

    def readline(self, *args):
        line = self._handle.readline(*args)
        if not line:
            self._eof_reads += 1
            if self._eof_reads > EOF_READS:
                raise InputError("the file ends before the END line that closes its output "
                                 "list (OutList) or table", path=self._path)
        return line

    def __getattr__(self, name):
        return getattr(self._handle, name)

    def __iter__(self):
        return iter(self._handle)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._handle.close()
        return False


def _bounded_open(file, mode="r", *args, **kwargs):
    """``open`` for openfast-io's reader: text files read through :class:`_EndedFile`."""
    handle = open(file, mode, *args, **kwargs)
    if "b" in mode or any(c in mode for c in "wax+"):
        return handle
    return _EndedFile(handle, Path(os.fsdecode(file)) if not isinstance(file, int) else file)


def _fast_reader_module():
    """fowt-tune's own copy of ``openfast_io.FAST_reader``: without its optional ROSCO-toolbox
    import, and reading files that end before their END line as an error, not forever.

    FAST_reader imports ``rosco.toolbox.utilities`` (the whole toolbox: seconds) only to read
    a DISCON.IN, which fowt-tune does not need from it; blocking that import makes the copy
    fall back to ``ROSCO = False``. The copy is never in ``sys.modules``: ROSCO's own toolbox
    (``turbine.load_from_fast`` -> ``read_DISCON_in``) needs the whole module, and imports it
    in the same process.
    """
    global _READER
    if _READER is None:
        import importlib.util

        require_extra("openfast_io", "openfast", "reading an OpenFAST model")
        spec = importlib.util.find_spec("openfast_io.FAST_reader")
        if spec is None:  # not importable: the extra's error
            require_extra("openfast_io.FAST_reader", "openfast", "reading an OpenFAST model")
        module = importlib.util.module_from_spec(spec)
        name = "rosco.toolbox.utilities"
        blocked = name not in sys.modules
        if blocked:
            sys.modules[name] = None  # "import rosco.toolbox.utilities" raises ImportError
        try:
            spec.loader.exec_module(module)
        finally:
            if blocked:
                del sys.modules[name]
        module.open = _bounded_open
        _READER = module
    return _READER


def _read(fst: Path, reader_module) -> dict:
    reader = reader_module.InputReader_OpenFAST()
    reader.FAST_InputFile = fst.name
    reader.FAST_directory = str(fst.parent)
    vt = reader.fst_vt
    step = fst
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            reader.read_MainInput()
            main = vt["Fst"]
            ed = step = resolve(fst.parent, main["EDFile"])
            reader.read_ElastoDyn(str(ed))
            blade = step = resolve(ed.parent, vt["ElastoDyn"]["BldFile1"])
            if main["CompElast"] == 1 or blade.is_file():
                reader.read_ElastoDynBlade(str(blade), BladeNumber=0)
            tower = step = resolve(ed.parent, vt["ElastoDyn"]["TwrFile"])
            reader.read_ElastoDynTower(str(tower))
            if main.get("CompInflow") == 1:
                step = resolve(fst.parent, main["InflowFile"])
                reader.read_InflowWind()
            if main.get("CompServo") == 1:
                step = resolve(fst.parent, main["ServoFile"])
                reader.read_ServoDyn()
            if main.get("CompHydro") == 1:
                step = resolve(fst.parent, main["HydroFile"])
                reader.read_HydroDyn(str(step))
            if main.get("CompSeaSt") == 1:
                step = resolve(fst.parent, main["SeaStFile"])
                reader.read_SeaState(str(step))
    except FileNotFoundError as exc:
        raise InputError(f"file named in the OpenFAST model not found: {exc.filename}",
                         path=step) from None
    except InputError:
        raise
    except Exception as exc:  # openfast-io raises bare exceptions on malformed files
        message = " ".join(str(exc).split())
        raise InputError(f"openfast-io could not read this file: {type(exc).__name__}: "
                         f"{message}", path=step) from None
    blades = vt["ElastoDynBlade"]
    vt["ElastoDynBlade"] = blades[0] if isinstance(blades, list) and blades else blades
    return vt


def read_model(fst) -> dict:
    """An OpenFAST model as openfast-io's ``fst_vt`` (see the module docstring for the files).

    Read once per process and file version; every call returns a deep copy, which the caller
    may change.

    Parameters
    ----------
    fst : str or Path
        The model's main input file (``*.fst``).

    Returns
    -------
    dict
        ``fst_vt``: ``Fst``, ``ElastoDyn``, ``ElastoDynBlade`` (blade 1), ``ElastoDynTower``,
        ``InflowWind``, ``ServoDyn``, ``HydroDyn``, ``SeaState`` (empty when not enabled),
        ``outlist``.

    Raises
    ------
    InputError
        If openfast-io is missing, or a file is missing or malformed (naming that file).
    """
    reader_module = _fast_reader_module()
    fst = Path(fst).resolve()
    if not fst.is_file():
        raise InputError("OpenFAST input file (.fst) not found", path=fst)
    key = (str(fst), fst.stat().st_mtime_ns)
    if key not in _CACHE:
        while len(_CACHE) >= _CACHE_SIZE:
            del _CACHE[next(iter(_CACHE))]
        _CACHE[key] = _read(fst, reader_module)
    return copy.deepcopy(_CACHE[key])
