"""Writing output files safely: refuse to overwrite without ``force``, write atomically."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from ..inputs.errors import InputError, read_user_text


def check_writable(paths, force: bool) -> None:
    """Raise if any output exists already (and ``force`` is not set) or is a folder.

    Parameters
    ----------
    paths : iterable of Path
    force : bool
        Allow replacing existing files.

    Raises
    ------
    InputError
    """
    for path in paths:
        path = Path(path)
        if path.is_dir():
            raise InputError("is a folder, expected a file path", path=path)
        # a symbolic link counts as existing even when it points nowhere (or at itself)
        if (path.is_symlink() or path.exists()) and not force:
            raise InputError("exists already; use --force to overwrite it", path=path)


@contextlib.contextmanager
def atomic_target(path):
    """A temporary path beside ``path`` that replaces it on success (removed on error), so
    a reader never sees a half-written file.

    Parameters
    ----------
    path : str or Path

    Yields
    ------
    Path
        Write the content here.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = create_beside(path, ".tmp" + path.suffix)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def create_beside(path, suffix):
    """Create a new, empty, hidden file in ``path``'s folder, named after it, for writing.

    The name (``.<name>.<process id><random hex><suffix>``) is new: the file is created
    exclusively, so no other file is ever opened. Its mode is that of any new file (0666
    less the umask), so the file that replaces ``path`` has the usual permissions.

    Parameters
    ----------
    path : Path
        The file it stands in for.
    suffix : str

    Returns
    -------
    fd : int
        Open for writing (binary).
    staged : Path
    """
    flags = (os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
             | getattr(os, "O_BINARY", 0))
    while True:
        staged = path.with_name(f".{path.name}.{os.getpid()}{os.urandom(4).hex()}{suffix}")
        try:
            return os.open(staged, flags, 0o666), staged
        except FileExistsError:
            continue


def remove_stale_staging(path) -> list:
    """Remove what a killed fowt-tune left staged beside ``path``: the hidden files
    :func:`create_beside` names after it, of processes that no longer run (``kill -9``
    leaves them; Ctrl-C and errors remove their own).

    Parameters
    ----------
    path : str or Path
        A file about to be written.

    Returns
    -------
    list of Path
        The files removed.
    """
    import glob
    import re

    path = Path(path)
    removed = []
    try:
        candidates = list(path.parent.glob(f".{glob.escape(path.name)}.*.tmp*"))
    except OSError:
        return removed
    pattern = re.compile(re.escape(f".{path.name}.") + r"(\d+)[0-9a-f]{8}\.tmp")
    for staged in candidates:
        match = pattern.match(staged.name)
        if match is None or int(match.group(1)) == os.getpid() or _running(int(match.group(1))):
            continue
        with contextlib.suppress(OSError):
            staged.unlink()
            removed.append(staged)
    return removed


def _running(pid: int) -> bool:
    """Whether a process with this id exists (signal 0 checks without sending)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # another user's process, or not a process id we can judge: keep
    return True


def write_atomic(path, text: str) -> None:
    """Write ``text`` to ``path`` through :func:`atomic_target`.

    Parameters
    ----------
    path : str or Path
    text : str
    """
    with atomic_target(path) as tmp:
        try:
            with open(tmp, "w", encoding="utf-8", newline="") as handle:
                handle.write(text)
        except OSError as exc:
            raise _naming(exc, path) from None


def write_outputs(files: dict, force: bool = False) -> list:
    """Write several rendered files: all are checked first, then each is written atomically.

    Parameters
    ----------
    files : dict of Path -> str or bytes
        Output path and its full text or bytes (rendered before anything is written).
    force : bool
        Overwrite existing files.

    Returns
    -------
    list of Path
        The files written.
    """
    check_writable(files, force)
    for path in files:
        remove_stale_staging(path)
    staged, made = [], []
    try:
        # every file is written in full beside its target first (a full disk or a read-only
        # folder fails here, before any old file is replaced); the renames cannot run out
        # of space
        for path, text in files.items():
            path = Path(path)
            missing = [p for p in [path.parent, *path.parent.parents] if not p.exists()]
            path.parent.mkdir(parents=True, exist_ok=True)
            made += missing  # deepest first
            fd, tmp = create_beside(path, ".tmp")
            staged.append((tmp, path))
            try:
                if isinstance(text, bytes):
                    with os.fdopen(fd, "wb") as handle:
                        handle.write(text)
                else:
                    with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
                        handle.write(text)
            except OSError as exc:
                # a full disk fails the write through a descriptor, which names no file
                raise _naming(exc, path) from None
        for tmp, path in staged:
            os.replace(tmp, path)
    except BaseException:
        for tmp, _ in staged:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        for folder in made:  # the folders this call created, if still empty
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise
    return list(files)


def _naming(exc: OSError, path) -> OSError:
    """``exc`` with ``path`` as its file name when it names none (ENOSPC on a write)."""
    if exc.filename is not None:
        return exc
    return OSError(exc.errno, exc.strerror or str(exc), str(path))


def shown_path(path, outdir) -> str:
    """``path`` relative to the output folder, so files written there name their inputs the
    same way wherever the project is checked out (absolute if on another drive).

    Parameters
    ----------
    path : str or Path
        An input file.
    outdir : str or Path
        The folder the naming file is written to.
    """
    try:
        return Path(os.path.relpath(Path(path).resolve(), Path(outdir).resolve())).as_posix()
    except ValueError:
        return str(path)


def tuning_files(result, outdir, *, schedule=True, report=True, discon=True, template=None,
                 force_template=False, perf_file="copy", gate=True, reference=True,
                 staged_into=None) -> dict:
    """Render the files of one tuning (nothing is written here).

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
    outdir : Path
    schedule, report, discon : bool
        Which of schedule.csv, report.md and DISCON.IN to render. DISCON.IN needs the case's
        ``performance_file`` (ROSCO's Cp/Ct/Cq file); without one it is skipped and the
        result gets a ``no_discon`` warning.
    template : Path, optional
        An existing DISCON.IN whose lines we do not own are kept byte-identical.
    force_template : bool
        Accept a template written for another ROSCO version.
    perf_file : {"copy", "keep", "absolute"}
        How DISCON.IN names ROSCO's rotor performance (Cp/Ct/Cq) file, which ROSCO resolves
        relative to DISCON.IN's folder: ``copy`` (default) writes a copy beside DISCON.IN and
        names it by its file name, so the pair works from any folder it is copied to;
        ``keep`` names the case's file relative to DISCON.IN (with ``template``: keeps the
        template's PerfFileName); ``absolute`` names it by its absolute path. The named file
        must exist, else InputError.
    gate : bool
        Replace ``result.diagnostics`` by the findings of the rendered DISCON.IN on the
        result's case (:func:`fowt_tune.rosco.verify.gate`, what ``check --case`` reports)
        before report.md is rendered; the DISCON.IN header then lists the same findings.
    reference : bool
        Compare with ROSCO's own tuning of the turbine in report.md when the case is that
        turbine (:func:`fowt_tune.outputs.reference.load_reference`).
    staged_into : dict, optional
        Filled with the Cp copies about to be written (target -> source), for a gate run
        on the rendered DISCON.IN later (:func:`gated_diagnostics`; batch gates many files
        at once).

    Returns
    -------
    dict of Path -> str
    """
    from .._version import __version__
    from ..readers.discon import parse_discon
    from ..rosco.writer import (PERF_FILE_MODES, patch_template, perf_file_name, render_discon,
                                template_header)
    from ..tuning.rosco_parameters import owned_parameters, rosco_parameters
    from .report import render_report
    from .tables import render_schedule_csv

    if perf_file not in PERF_FILE_MODES:
        raise InputError(f"--perf-file {perf_file!r}: expected one of {', '.join(PERF_FILE_MODES)}")
    outdir = Path(outdir)
    files = {}
    staged = {}  # Cp copies about to be written: target -> source
    case_shown = shown_path(result.case.path, outdir)
    # the DISCON.IN values, once per tuning (the file and the report's filter section)
    ours = ours_error = None
    if discon or report:
        try:
            ours = owned_parameters(result)
        except InputError as exc:
            ours_error = exc
    if discon:
        path = outdir / "DISCON.IN"
        if template is not None:
            text = read_user_text(template, "template")
            if "\x00" in text:
                raise InputError("cannot read the template: a binary file, expected a "
                                 "DISCON.IN text file", path=template)
            if ours_error is not None:
                raise ours_error
            source, name = _template_perf_file(text, Path(template), result.case, path,
                                               perf_file)
            perf_name = None if perf_file == "keep" else name

            def patched():
                # the header declares what the file was designed for (check --case reads it)
                plain = patch_template(text, ours, force=force_template, perf_name=perf_name)
                kept = parse_discon(plain, path)
                values = {k: kept[k] for k in ("F_FlCornerFreq", "F_FlHighPassFreq",
                                               "PerfFileName")}
                return patch_template(text, ours, force=force_template, perf_name=perf_name,
                                      header=template_header(result, values,
                                                             tool_version=__version__,
                                                             case_path=case_shown))

            files[path] = patched()
            copy = _perf_copy(source, outdir, name, perf_file)
            files.update(copy)
            staged.update({target: source for target in copy})
        elif result.case.performance_file is None:
            from ..tuning.diagnostics import Diagnostic

            result.diagnostics.append(Diagnostic(
                "no_discon", "", "DISCON.IN not written: the case names no ROSCO "
                "performance file (set performance_file: Cp_Ct_Cq.txt, or use cp_surface:)"))
        else:
            if ours_error is not None:
                raise ours_error
            source = Path(result.case.performance_file)
            name = perf_file_name(source, path, perf_file)
            values = rosco_parameters(result, perf_file=source, perf_name=name, ours=ours)
            files[path] = render_discon(result, values, tool_version=__version__,
                                        case_path=case_shown)
            copy = _perf_copy(source, outdir, name, perf_file)
            files.update(copy)
            staged.update({target: source for target in copy})
    gated = None
    if gate and outdir / "DISCON.IN" in files:
        # one verdict: the findings of the file as check --case finds them (report.md too)
        from ..rosco.verify import gate as file_gate

        path = outdir / "DISCON.IN"
        gated = parse_discon(files[path], path)
        table, found = file_gate(gated, result.case, path=path, staged=staged,
                                 as_frame=False, inputs=result.inputs, index=result.index)
        result.diagnostics = gated_diagnostics(result, found)
        with_full_order_columns(result, table)
        if report:
            # the header lists the gate's findings, as report.md does (comments only: the
            # verdict stands); batch (no report) keeps its one render per variant
            first = files[path]
            files[path] = (patched() if template is not None else
                           render_discon(result, values, tool_version=__version__,
                                         case_path=case_shown))
            result.diagnostics = _moved_lines(result.diagnostics, first, files[path])
    if staged_into is not None:
        staged_into.update(staged)
    if schedule:
        files[outdir / "schedule.csv"] = render_schedule_csv(result)
    if report:
        disc = ref = None
        if outdir / "DISCON.IN" in files:
            # the gate's parse holds the same values (the re-render changes comments only)
            disc = gated if gated is not None else parse_discon(files[outdir / "DISCON.IN"],
                                                                outdir / "DISCON.IN")
            if reference:
                from .reference import load_reference

                ref = load_reference(result.case, inputs=result.inputs, index=result.index)
                result.reference = ref  # the figures of `schedule --plots` reuse it
        files[outdir / "report.md"] = render_report(result, case_shown=case_shown, ours=ours,
                                                    disc=disc, reference=ref)
    return files



def gated_diagnostics(result, findings) -> list:
    """A tuning's diagnostics once its DISCON.IN is gated: the gate's findings, and the
    ``no_discon`` warning if the file was not written.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
    findings : list of fowt_tune.findings.Finding
        :func:`fowt_tune.rosco.verify.gate` of the rendered DISCON.IN.

    Returns
    -------
    list
    """
    return findings + [d for d in result.diagnostics if d.code == "no_discon"]


def with_full_order_columns(result, table):
    """Add the gate's full-order columns (cases with a plant model) to a tuning's
    schedule, after its 2-DOF ones: schedule.csv carries the analysis of record.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        Changed in place (its columns; NaN, or False, below rated).
    table : dict of str -> numpy.ndarray or None
        :func:`fowt_tune.rosco.verify.gate`'s table of its DISCON.IN (above-rated rows).

    Returns
    -------
    bool
        True when the table had full-order columns (the result changed).
    """
    import numpy as np

    from ..tuning.full_order import FULL_ORDER_COLUMNS

    if not table or "zeta_plt_full_order" not in table:
        return False
    above = np.asarray(result.columns["above_rated"], bool)
    for name in FULL_ORDER_COLUMNS:
        column = (np.zeros(len(above), bool) if name == "stable_full_order"
                  else np.full(len(above), np.nan))
        column[above] = np.asarray(table[name])
        result.columns[name] = column
    result._frame = None
    return True


def _moved_lines(findings, before: str, after: str) -> list:
    """The findings of DISCON.IN text ``before`` with their lines in ``after``, the same file
    with a longer header (its findings listed): every line below the header moves down by
    the lines the header gained, so the JSON, the GitHub annotations and ``check`` name the
    line of the file as written.

    Parameters
    ----------
    findings : list of fowt_tune.findings.Finding
    before, after : str
        The DISCON.IN text the findings were computed on, and the one written.

    Returns
    -------
    list of Finding
    """
    import dataclasses

    old, new = before.split("\n"), after.split("\n")
    shift = len(new) - len(old)
    body = next((i for i, text in enumerate(old) if text.startswith("!---")), len(old))
    if shift == 0 or old[body:] != new[body + shift:]:
        return findings  # unchanged, or not a header-only change: nothing to move
    return [dataclasses.replace(f, line=f.line + shift)
            if getattr(f, "line", None) is not None and f.line > body else f for f in findings]


def _template_perf_file(text, template, case, discon_path, mode):
    """(Cp file to read or copy, PerfFileName to write) for a template-patched DISCON.IN.

    The Cp file is the case's ``performance_file`` if it names one, else the template's
    PerfFileName resolved against the template's folder (as ROSCO resolves it). ``keep``
    keeps the template's name, which must then resolve from the new DISCON.IN's folder.
    """
    from ..readers.discon import parse_discon
    from ..rosco.writer import check_perf_name, perf_file_name

    kept = parse_discon(text, template).get("PerfFileName")
    if mode == "keep":
        if not kept:
            raise InputError("the template names no PerfFileName to keep", path=template)
        target = Path(kept) if Path(kept).is_absolute() else discon_path.parent / kept
        if not target.is_file():
            raise InputError(f"--perf-file keep: the template's PerfFileName {kept!r} does not "
                             f"exist relative to {discon_path} (ROSCO resolves it from the "
                             "DISCON.IN's folder); use --perf-file copy or absolute",
                             path=template)
        return target, check_perf_name(kept, template)
    if case.performance_file is not None:
        source = Path(case.performance_file)
    elif kept:
        source = Path(kept) if Path(kept).is_absolute() else template.parent / kept
    else:
        raise InputError("no rotor performance file: the case names no performance_file and "
                         "the template no PerfFileName", path=template)
    if not source.is_file():
        raise InputError("rotor performance file (PerfFileName) not found", path=source)
    return source, perf_file_name(source, discon_path, mode)


def _perf_copy(source, outdir, name, mode) -> dict:
    """The Cp file's copy beside DISCON.IN (``copy`` mode), unless it is that file already."""
    source = Path(source)
    if not source.is_file():
        raise InputError("rotor performance file (PerfFileName) not found", path=source)
    if mode != "copy":
        return {}
    target = Path(outdir) / name
    if target.resolve() == source.resolve():
        return {}
    return {target: read_user_text(source, "rotor performance file")}

def write_tuning(result, outdir, *, force=False, schedule=True, report=True, discon=True,
                 template=None, force_template=False, perf_file="copy") -> list:
    """Write the files of one tuning (DISCON.IN, schedule.csv, report.md) into ``outdir``.

    All files are rendered and checked before any is written; each is written atomically.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
    outdir : str or Path
    force : bool
        Overwrite existing files.
    schedule, report, discon, template, force_template, perf_file
        As :func:`tuning_files`. With ``template``, tune with the same template
        (``tune(case, template=...)``, its values by ROSCO name) so that the design is of the
        loop the patched file flies.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    InputError
        When a file exists (without ``force``) or cannot be written, or the template is bad.
    """
    files = tuning_files(result, Path(outdir), schedule=schedule, report=report,
                         discon=discon, template=template, force_template=force_template,
                         perf_file=perf_file)
    return write_outputs(files, force=force)

