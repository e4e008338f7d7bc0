"""Writing a study's files: each variant's DISCON.IN (and schedule.csv), resumably, with a
manifest of what is complete."""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

import numpy as np

from .._version import __version__
from ..inputs.errors import InputError
from ..tuning.batch import (BatchResult, analyse_study, case_input_hash, finding_summary,
                            summary_frame, variant_hash)


class Manifest:
    """Which variants are complete, with the hash of their inputs.

    ``manifest.json`` is rewritten atomically at the end of a run; while running, each
    finished variant is appended as one line to ``manifest.journal`` (flushed), so an
    interrupted run still says what is complete. Reading merges both.
    """

    def __init__(self, outdir):
        self.outdir = Path(outdir)
        self.path = self.outdir / "manifest.json"
        self.journal_path = self.outdir / "manifest.journal"
        self.entries = {}
        self._study = None          # the study manifest.json names
        self._changed = False       # an entry recorded that manifest.json does not hold
        if self.path.exists():
            try:
                content = json.loads(self.path.read_text(encoding="utf-8"))
                self.entries, self._study = content["variants"], content.get("study")
                if not isinstance(self.entries, dict) or not all(
                        isinstance(e, dict) for e in self.entries.values()):
                    raise ValueError("variants is not a mapping of entries")
            except (ValueError, KeyError, TypeError, OSError):
                raise InputError("manifest is not readable; remove it or use another "
                                 "output folder", path=self.path) from None
        if self.journal_path.exists():
            try:
                lines = self.journal_path.read_text(encoding="utf-8",
                                                    errors="replace").splitlines()
            except OSError as exc:
                raise InputError(f"cannot read the journal: {exc.strerror or exc}",
                                 path=self.journal_path) from None
            for line in lines:
                try:
                    entry = json.loads(line)
                    self.entries[str(entry["id"])] = entry
                except (ValueError, KeyError, TypeError):
                    continue  # a line cut by an interruption (or damaged): redo that variant
        self._journal = None

    def is_complete(self, variant_id, input_hash, files) -> bool:
        entry = self.entries.get(variant_id)
        return (entry is not None and entry.get("status") == "complete"
                and entry.get("hash") == input_hash and all(Path(f).exists() for f in files))

    def record(self, entry: dict) -> None:
        text = json.dumps(entry, default=repr)
        known = self.entries.get(entry["id"])
        if known is not None and known == json.loads(text):
            return  # the manifest holds it as it is (an invalid variant, resumed)
        self.entries[entry["id"]] = entry
        self._changed = True
        if self._journal is None:
            self.outdir.mkdir(parents=True, exist_ok=True)
            self._journal = open(self.journal_path, "a", encoding="utf-8")
        self._journal.write(text + "\n")
        self._journal.flush()

    def discard(self) -> None:
        """Drop this run's journal (nothing was completed; there was no manifest before)."""
        if self._journal is not None:
            self._journal.close()
            self._journal = None
        with contextlib.suppress(OSError):
            self.journal_path.unlink()

    def close(self, study_path) -> None:
        """Write manifest.json atomically and drop the journal."""
        from .files import write_atomic

        if self._journal is not None:
            self._journal.close()
            self._journal = None
        if (not self._changed and self._study == str(study_path) and self.path.exists()
                and not self.journal_path.exists()):
            return  # a resume that completed nothing new: manifest.json is already this
        text = json.dumps({"tool": f"fowt-tune {__version__}", "study": str(study_path),
                           "variants": self.entries}, indent=1, sort_keys=True, default=repr)
        write_atomic(self.path, text + "\n")
        if self.journal_path.exists():
            self.journal_path.unlink()


#: The lock file a running batch holds in its output folder (ignored by the empty check).
LOCK_NAME = ".fowt-tune.lock"


def variant_dir(outdir, variant_id, resolved=None) -> Path:
    """The folder of one variant, proven to be a direct child of ``outdir``.

    Parameters
    ----------
    outdir : Path
    variant_id : str
    resolved : Path, optional
        ``outdir.resolve()``, when the caller has it (many variants of one folder).

    Raises
    ------
    InputError
        If the id would leave ``outdir`` (a path separator, '..', an absolute name).
    """
    outdir = Path(outdir)
    vdir = outdir / variant_id
    if (os.sep in variant_id or "/" in variant_id or variant_id in ("", ".", "..")
            or vdir.resolve().parent != (resolved or outdir.resolve())):
        raise InputError(f"variant id {variant_id!r} is not a plain folder name", path=outdir)
    return vdir


@contextlib.contextmanager
def folder_lock(outdir):
    """Hold an exclusive lock on a batch output folder for the duration of a run.

    A second run into the same folder fails at once instead of interleaving its files. The
    folder is created if needed and removed again if the run fails and left it empty.

    Parameters
    ----------
    outdir : Path

    Raises
    ------
    InputError
        When another process holds the lock, or the folder cannot be created.
    """
    outdir = Path(outdir)
    created = not outdir.exists()
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        fd = os.open(outdir / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise InputError(f"cannot use the output folder: {exc.strerror or exc}",
                         path=outdir) from None
    ok = False
    try:
        try:
            import fcntl
        except ImportError:  # Windows: no advisory locks; runs are not guarded
            fcntl = None
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                raise InputError("another fowt-tune batch is writing into this folder; wait "
                                 "for it to finish or use another folder", path=outdir) from None
        yield
        ok = True
    finally:
        # removed while still held, so a finished folder holds only results (a run that
        # opened the file in the microseconds before the unlink could lock the orphan)
        with contextlib.suppress(OSError):
            (outdir / LOCK_NAME).unlink()
        os.close(fd)
        if created and not ok:
            with contextlib.suppress(OSError):
                outdir.rmdir()


def batch_folder_study(outdir):
    """The study file a batch folder belongs to (from manifest.json), or None.

    Parameters
    ----------
    outdir : Path

    Returns
    -------
    str or None
        The study path as recorded; ``""`` for a folder with a journal but no manifest.
    """
    path = Path(outdir) / "manifest.json"
    if path.exists():
        try:
            return str(json.loads(path.read_text(encoding="utf-8")).get("study", ""))
        except (ValueError, OSError, AttributeError):
            raise InputError("manifest is not readable; remove it or use another output "
                             "folder", path=path) from None
    if (Path(outdir) / "manifest.journal").exists():
        return ""
    return None


#: The files of the study itself, rewritten by every run of the same study.
STUDY_FILES = ("summary.csv", "report.md", "report.html", "study_damping.png")


def check_summary_target(outdir, study_path, force: bool) -> None:
    """Refuse to replace a summary.csv or report that is not this study's (unless ``force``).

    Parameters
    ----------
    outdir : Path
    study_path : Path
        The study being run.
    force : bool

    Raises
    ------
    InputError
        When one of :data:`STUDY_FILES` exists in ``outdir`` and the folder's manifest names
        another study, or there is no manifest.
    """
    existing = [Path(outdir) / n for n in STUDY_FILES if (Path(outdir) / n).exists()]
    if force or not existing:
        return
    summary = existing[0]
    owner = batch_folder_study(outdir)
    if owner == "":
        return  # an interrupted run of some study: its journal, resumed by this run
    if owner is None:
        raise InputError("exists already and the folder is not a batch folder (no "
                         "manifest.json); use --force to overwrite it", path=summary)
    if not _same_study(owner, study_path):
        raise InputError(f"exists already and belongs to study '{owner}'; use --force to "
                         "overwrite it or choose another folder", path=summary)


def is_study_folder(outdir, study_path) -> bool:
    """Whether ``outdir`` is already the batch folder of this study (its manifest says so).

    Parameters
    ----------
    outdir : Path
    study_path : Path

    Returns
    -------
    bool
    """
    owner = batch_folder_study(outdir)
    return bool(owner) and _same_study(owner, study_path)


def _same_study(owner: str, study_path) -> bool:
    """Whether the study a manifest records is ``study_path`` (as given, or resolved)."""
    if owner == str(study_path):
        return True
    with contextlib.suppress(OSError):
        return Path(owner).resolve() == Path(study_path).resolve()
    return False


def stale_study_files(outdir, written) -> list:
    """The :data:`STUDY_FILES` in ``outdir`` that this run did not write (a report.html or
    figure of an earlier run with other options), to be removed.

    Parameters
    ----------
    outdir : Path
    written : iterable of Path
        The study files this run wrote.

    Returns
    -------
    list of Path
    """
    written = {Path(p).name for p in written}
    return [Path(outdir) / n for n in STUDY_FILES
            if n not in written and (Path(outdir) / n).is_file()]


#: Variants rendered and gated together (their loops in one batched analysis).
GATE_BLOCK = 100


def variant_files(results, vdirs, *, schedule=True) -> list:
    """The files of many variants, as ``fowt-tune schedule`` renders them (no report), their
    DISCON.IN gated together: :func:`fowt_tune.rosco.verify.gates` analyses the loops the
    files fly in batched calls, and each result's diagnostics become its file's findings.

    Parameters
    ----------
    results : list of fowt_tune.tuning.schedule.TuningResult
    vdirs : list of Path
        Each variant's folder (where PerfFileName is resolved from).
    schedule : bool
        Render schedule.csv too.

    Returns
    -------
    list
        Per variant its files (dict of Path -> str), or the InputError that stopped them.
    """
    from ..readers.discon import parse_discon
    from ..rosco.verify import gates
    from .files import gated_diagnostics, tuning_files, with_full_order_columns
    from .tables import render_schedule_csv

    out, staged = [], []
    for res, vdir in zip(results, vdirs):
        staged.append({})
        try:
            out.append(tuning_files(res, vdir, schedule=schedule, report=False, gate=False,
                                    staged_into=staged[-1]))
        except InputError as exc:
            out.append(exc)
    # one gate call per analysis the results come from (a chunk's, or a variant's own)
    by_inputs = {}
    for k, (res, vdir) in enumerate(zip(results, vdirs)):
        if isinstance(out[k], dict) and vdir / "DISCON.IN" in out[k]:
            by_inputs.setdefault(id(res.inputs), []).append(k)
    for members in by_inputs.values():
        paths = [vdirs[k] / "DISCON.IN" for k in members]
        discs = [parse_discon(out[k][p], p) for k, p in zip(members, paths)]
        gated = gates(discs, [results[k].case for k in members],
                      inputs=results[members[0]].inputs,
                      indices=[results[k].index for k in members], paths=paths,
                      staged=[staged[k] for k in members])
        for k, g in zip(members, gated):
            if isinstance(g, InputError):
                out[k] = g
            else:
                results[k].diagnostics = gated_diagnostics(results[k], g[1])
                if schedule and with_full_order_columns(results[k], g[0]):
                    # the gate's full-order columns (a plant_model case), as schedule writes
                    out[k][vdirs[k] / "schedule.csv"] = render_schedule_csv(results[k])
    return out


def variant_findings(results, vdirs) -> list:
    """The gate of each variant: its DISCON.IN (rendered, not written) checked on its case,
    as ``fowt-tune schedule`` and ``fowt-tune check --case`` do (:func:`variant_files`).

    Parameters
    ----------
    results : list of fowt_tune.tuning.schedule.TuningResult
        The variants' tunings (:func:`fowt_tune.tuning.batch.tune_chunk`).
    vdirs : list of Path
        Each variant's folder (where PerfFileName is resolved from).

    Returns
    -------
    list of list of fowt_tune.findings.Finding
        Per variant; empty when its DISCON.IN cannot be rendered (its row says why).
    """
    findings = []
    for start in range(0, len(results), GATE_BLOCK):
        block = results[start:start + GATE_BLOCK]
        files = variant_files(block, vdirs[start:start + GATE_BLOCK], schedule=False)
        findings += [[] if isinstance(f, InputError) else list(res.diagnostics)
                     for res, f in zip(block, files)]
    return findings


def _finding_from_dict(entry: dict):
    from ..findings import Finding

    return Finding(entry["code"], entry["severity"], entry["message"],
                   tuple(entry["wind_speeds"]), entry["line"], entry["name"])


def _reused(entry: dict, screen: str):
    """A complete manifest entry's summary row (with its findings), when it holds one
    computed on ``screen``; else None."""
    row = entry.get("summary")
    if not isinstance(row, dict) or entry.get("screen") != screen:
        return None
    try:
        findings = [_finding_from_dict(f) for f in entry.get("findings", [])]
    except (KeyError, TypeError, ValueError):
        return None
    return {**row, "findings": findings}


def _summary_entry(summary: dict) -> dict:
    """A summary row as the manifest keeps it (JSON values; findings as dicts)."""
    row = {k: v for k, v in summary.items() if k != "findings"}
    return {"summary": row, "findings": [f.to_dict() for f in summary.get("findings", [])]}


def run_batch(study, outdir, *, analysis_only=False, schedules=True, fail_fast=False,
              force=False, progress=None, screen="real"):
    """Analyse a study and write each variant's files, resumably.

    Parameters
    ----------
    study : Study
    outdir : Path
    analysis_only : bool
        Write only summary.csv.
    schedules : bool
        Write each variant's schedule.csv beside its DISCON.IN.
    fail_fast : bool
        Stop at the first failing variant (raise its error).
    force : bool
        Allow an existing output folder that has no manifest.
    progress : callable, optional
        ``progress(iterable, length)`` wrapping the write loop (a progress bar).
    screen : str
        Loop of the summaries, ``real`` or ``ideal``
        (:data:`fowt_tune.tuning.batch.SCREENS`).

    Returns
    -------
    BatchResult
        ``summary`` is the pandas summary table (unsorted, unfiltered).
    """
    from ..tuning.inputs import load_operating_points
    from .files import tuning_files, write_outputs

    outdir = Path(outdir)
    points_by_case = [load_operating_points(c) for c in study.cases]
    if analysis_only:
        summaries, _ = analyse_study(
            study, points_by_case=points_by_case, keep_results=False, screen=screen,
            findings_of=lambda chunk, results: variant_findings(
                results, [outdir / v.id for v in chunk]))
        frame = summary_frame(study, summaries)
        return BatchResult(summary=frame, failed=int((frame.status != "ok").sum()),
                           findings={k: s.get("findings", []) for k, s in summaries.items()})
    if outdir.exists() and any(p.name != LOCK_NAME for p in outdir.iterdir()) \
            and not (outdir / "manifest.json").exists() \
            and not (outdir / "manifest.journal").exists() and not force:
        raise InputError("output folder exists and is not a batch folder (no manifest); "
                         "use --force to write into it", path=outdir)
    had_manifest = (outdir / "manifest.json").exists() or (outdir / "manifest.journal").exists()
    manifest = Manifest(outdir)
    base_hashes = [case_input_hash(c) for c in study.cases]
    # a floor set on the command line changes the design and the gate, not the case files
    floors = [getattr(c.control, "zeta_plt_floor", None) for c in study.cases]
    options = f"schedules={schedules}" + (f"|zeta_plt_floor={floors}" if any(
        f is not None for f in floors) else "")
    names = ["DISCON.IN"] + (["schedule.csv"] if schedules else [])
    digests = {v.id: variant_hash(base_hashes[v.base], v, options)
               for v in study.variants if v.error is None}
    # a resumed run takes a complete variant's summary and findings from its manifest entry
    done = {}
    root = outdir.resolve()
    for vid, digest in digests.items():
        if manifest.is_complete(vid, digest, [variant_dir(outdir, vid, root) / n
                                              for n in names]):
            row = _reused(manifest.entries[vid], screen)
            if row is not None:
                done[vid] = row
    # the gate of each written variant is that of the files written (one tune per variant)
    summaries, results = analyse_study(study, points_by_case=points_by_case, screen=screen,
                                       skip=done)
    summaries.update(done)
    result = BatchResult(summary=None, skipped=len(done))
    errors = {}
    jobs = [v for v in study.variants if v.id in results]
    iterator = progress(jobs, len(jobs)) if progress else jobs
    rendered = {}
    try:
        for v in study.variants:
            if v.error:
                manifest.record({"id": v.id, "status": "invalid", "error": v.error,
                                 "values": v.values})
        for position, v in enumerate(iterator):
            digest = digests[v.id]
            if v.id not in rendered:  # the next block: rendered, then gated together
                block = jobs[position:position + GATE_BLOCK]
                tuned = [results.pop(m.id) for m in block]
                files = variant_files(tuned, [variant_dir(outdir, m.id, root) for m in block],
                                      schedule=schedules)
                rendered = {m.id: (res, f) for m, res, f in zip(block, tuned, files)}
            res, files = rendered.pop(v.id)
            try:
                if isinstance(files, InputError):
                    raise files
                summaries[v.id].update(finding_summary(res.diagnostics))
                write_outputs(files, force=True)
            except InputError as exc:
                if fail_fast:
                    raise
                errors[v.id] = exc.message
                summaries[v.id].update(finding_summary([]))
                manifest.record({"id": v.id, "status": "failed", "error": exc.message,
                                 "hash": digest, "values": v.values})
                continue
            manifest.record({"id": v.id, "status": "complete", "hash": digest,
                             "values": v.values, "files": names, "screen": screen,
                             **_summary_entry(summaries[v.id])})
            result.written += 1
    except OSError:
        # a full disk or a read-only folder: keep what earlier runs and this one completed
        # (resumable); if nothing was completed, leave no bookkeeping behind either
        if result.written or had_manifest:
            manifest.close(study.path)
        else:
            manifest.discard()
        raise
    except BaseException:
        manifest.close(study.path)
        raise
    manifest.close(study.path)
    frame = summary_frame(study, summaries)
    for vid, message in errors.items():
        frame.loc[frame.id == vid, ["status", "error"]] = ["failed", message]
    result.summary = frame
    result.findings = {k: s.get("findings", []) for k, s in summaries.items()}
    result.failed = int((frame.status != "ok").sum())
    return result
