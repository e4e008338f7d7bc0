"""Writing a study's files: each variant's DISCON.IN (and schedule.csv), resumably, with a
manifest of what is complete."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._version import __version__
from ..inputs.errors import InputError
from ..tuning.batch import (BatchResult, analyse_study, case_input_hash, summary_frame,
                            variant_hash, variant_result)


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
        if self.path.exists():
            try:
                self.entries = json.loads(self.path.read_text())["variants"]
            except (ValueError, KeyError):
                raise InputError("manifest is not readable; remove it or use another "
                                 "output folder", path=self.path) from None
        if self.journal_path.exists():
            for line in self.journal_path.read_text().splitlines():
                try:
                    entry = json.loads(line)
                except ValueError:
                    continue  # a line cut by an interruption
                self.entries[entry["id"]] = entry
        self._journal = None

    def is_complete(self, variant_id, input_hash, files) -> bool:
        entry = self.entries.get(variant_id)
        return (entry is not None and entry.get("status") == "complete"
                and entry.get("hash") == input_hash and all(Path(f).exists() for f in files))

    def record(self, entry: dict) -> None:
        self.entries[entry["id"]] = entry
        if self._journal is None:
            self.outdir.mkdir(parents=True, exist_ok=True)
            self._journal = open(self.journal_path, "a", encoding="utf-8")
        self._journal.write(json.dumps(entry, default=repr) + "\n")
        self._journal.flush()

    def close(self, study_path) -> None:
        """Write manifest.json atomically and drop the journal."""
        from .files import write_atomic

        if self._journal is not None:
            self._journal.close()
            self._journal = None
        text = json.dumps({"tool": f"fowt-tune {__version__}", "study": str(study_path),
                           "variants": self.entries}, indent=1, sort_keys=True, default=repr)
        write_atomic(self.path, text + "\n")
        if self.journal_path.exists():
            self.journal_path.unlink()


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
    from ..core.model import Gains
    from ..tuning.inputs import load_operating_points
    from .files import tuning_files, write_outputs
    from ..core.stability import stable_k_beta_interval

    outdir = Path(outdir)
    points_by_case = [load_operating_points(c) for c in study.cases]
    summaries, groups = analyse_study(study, points_by_case=points_by_case,
                                      keep_columns=not analysis_only, screen=screen)
    frame = summary_frame(study, summaries)
    result = BatchResult(summary=frame, failed=int((frame.status != "ok").sum()))
    if analysis_only:
        return result
    if outdir.exists() and any(outdir.iterdir()) and not (outdir / "manifest.json").exists() \
            and not (outdir / "manifest.journal").exists() and not force:
        raise InputError("output folder exists and is not a batch folder (no manifest); "
                         "use --force to write into it", path=outdir)
    manifest = Manifest(outdir)
    base_hashes = [case_input_hash(c) for c in study.cases]
    options = f"schedules={schedules}"
    errors = {}
    names = ["DISCON.IN"] + (["schedule.csv"] if schedules else [])
    jobs = []
    for members, inputs, columns in groups:
        todo = []
        for i, v in enumerate(members):
            digest = variant_hash(base_hashes[v.base], v, options)
            if manifest.is_complete(v.id, digest, [outdir / v.id / n for n in names]):
                result.skipped += 1
            else:
                todo.append((i, digest))
        if not todo:
            continue
        rows = np.array([i for i, _ in todo])
        full = {k: np.broadcast_to(columns[k], inputs.shape)[rows]
                for k in ("k_P", "k_I", "k_beta", "k_tau_g")}
        lo, hi = stable_k_beta_interval(inputs.plant.take(rows), Gains(**full), full["k_beta"])
        jobs += [(members, inputs, columns, i, digest, (lo[j], hi[j]))
                 for j, (i, digest) in enumerate(todo)]
    iterator = progress(jobs, len(jobs)) if progress else jobs
    try:
        for v in study.variants:
            if v.error:
                manifest.record({"id": v.id, "status": "invalid", "error": v.error,
                                 "values": v.values})
        for members, inputs, columns, i, digest, interval in iterator:
            v = members[i]
            vdir = outdir / v.id
            try:
                res = variant_result(study, v, inputs, columns, i, interval)
                files = tuning_files(res, vdir, schedule=schedules, report=False)
                write_outputs(files, force=True)
            except InputError as exc:
                if fail_fast:
                    raise
                errors[v.id] = exc.message
                manifest.record({"id": v.id, "status": "failed", "error": exc.message,
                                 "hash": digest, "values": v.values})
                continue
            manifest.record({"id": v.id, "status": "complete", "hash": digest,
                             "values": v.values, "files": names})
            result.written += 1
    finally:
        manifest.close(study.path)
    for vid, message in errors.items():
        frame.loc[frame.id == vid, ["status", "error"]] = ["failed", message]
    result.failed = int((frame.status != "ok").sum())
    return result
