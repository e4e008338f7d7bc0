"""Design studies: many variants of base cases, analysed together, summarised, resumable.

A study file names base cases and a ``vary:`` block over dotted case fields, expanded as a
full grid or zipped. All variants of one base case and k_beta strategy are analysed in one
vectorised call of :func:`fowt_tune.tuning.schedule.analyse` (variants × operating points).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..inputs.errors import InputError

#: Per-variant summary columns (after id, case, status, error and the varied fields).
SUMMARY_COLUMNS = {
    "n_points": "above-rated operating points analysed",
    "zeta_plt_coupled_min": "worst coupled platform damping ratio [-]",
    "zeta_plt_coupled_min_wind_speed": "where it occurs [m/s]",
    "n_unstable": "operating points with an unstable closed loop",
    "n_phi_nmpz": "operating points with a phi-NMPZ",
    "n_omega_nmpz": "operating points with an omega-NMPZ",
    "max_abs_Fl_Kp": "largest |Fl_Kp| [s]",
    "max_torque_comp_fraction": "largest torque compensation / rated torque [-]",
    "k_beta_reachable": "the strategy reached its target at every point",
}
STUDY_KEYS = ("case", "cases", "mode", "vary", "name", "description")
#: Closed loops analysed per vectorised call (variants × operating points).
CHUNK_POINTS = 20_000


@dataclass
class Variant:
    """One design variant.

    Attributes
    ----------
    id : str
        Stable id: base case name and a hash of the varied values.
    base : int
        Index of the base case in the study.
    values : dict
        Varied dotted fields and their values.
    error : str or None
        Why the variant is invalid (then it is not analysed).
    """

    id: str
    base: int
    values: dict
    error: str | None = None


@dataclass
class Study:
    """A parsed study file."""

    path: Path
    cases: list
    vary: dict
    mode: str
    variants: list = field(default_factory=list)


def _expand_values(spec, where, path):
    """A list, or {start, stop, step} (stop included) / {start, stop, num}."""
    if isinstance(spec, list):
        if not spec:
            raise InputError("empty list of values", path=path, field=where)
        return spec
    if isinstance(spec, dict):
        keys = set(spec)
        if keys == {"start", "stop", "num"}:
            num = spec["num"]
            if not isinstance(num, int) or num < 1:
                raise InputError(f"num must be a positive integer, got {num!r}", path=path,
                                 field=where)
            return [float(v) for v in np.linspace(spec["start"], spec["stop"], num)]
        if keys == {"start", "stop", "step"}:
            start, stop, step = (float(spec[k]) for k in ("start", "stop", "step"))
            if not step > 0 or stop < start:
                raise InputError("need step > 0 and stop >= start", path=path, field=where)
            count = int(round((stop - start) / step))
            if abs(start + count * step - stop) > 1e-9 * max(1.0, abs(stop)):
                raise InputError("(stop - start) must be a whole number of steps", path=path,
                                 field=where)
            return [start + i * step for i in range(count + 1)]
        raise InputError("expected a list of values or a range {start, stop, step} or "
                         "{start, stop, num}", path=path, field=where)
    return [spec]


def load_study(path) -> Study:
    """Read a study file and expand its variants.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Study

    Raises
    ------
    InputError
        For unknown keys or field paths, empty value lists, zipped lists of unequal length,
        unreadable base cases.
    """
    from ..inputs.case import _check_keys, field_paths, load_case, read_yaml, with_overrides

    path = Path(path)
    data = read_yaml(path, "study file")
    _check_keys(data or {}, STUDY_KEYS, "", path)
    data = data or {}
    names = data.get("cases", data.get("case"))
    if names is None:
        raise InputError("give the base case(s): case: FILE or cases: [FILE, ...]", path=path)
    names = names if isinstance(names, list) else [names]
    cases = [load_case((path.parent / str(n)) if not Path(str(n)).is_absolute() else n)
             for n in names]
    mode = data.get("mode", "grid")
    if mode not in ("grid", "zip"):
        raise InputError(f"expected grid or zip, got {mode!r}", path=path, field="mode")
    vary_spec = data.get("vary") or {}
    if not isinstance(vary_spec, dict):
        raise InputError("expected a mapping of dotted case fields to values", path=path,
                         field="vary")
    known = field_paths()
    vary = {}
    for key, spec in vary_spec.items():
        if key not in known:
            raise InputError(f"unknown case field '{key}' (e.g. control.zeta_plt, "
                             "control.nu_rot, platform.pitch_stiffness)", path=path,
                             field=f"vary.{key}")
        vary[key] = _expand_values(spec, f"vary.{key}", path)
    if mode == "zip" and len({len(v) for v in vary.values()}) > 1:
        lengths = ", ".join(f"{k}: {len(v)}" for k, v in vary.items())
        raise InputError(f"zipped lists must have equal lengths ({lengths})", path=path,
                         field="vary")
    keys = list(vary)
    if mode == "grid":
        combos = list(itertools.product(*(vary[k] for k in keys))) if keys else [()]
    else:
        combos = list(zip(*(vary[k] for k in keys))) if keys else [()]

    # validate each distinct (field, value) once; a bad value fails its variants only
    bad = {}
    for key in keys:
        for value in vary[key]:
            token = (key, json.dumps(value, default=repr))
            for case in cases:
                try:
                    with_overrides(case, {key: value}, where=str(path))
                except InputError as exc:
                    bad[token] = exc.message
                    break
    variants = []
    tokens = {k: [json.dumps(v, default=repr) for v in vary[k]] for k in keys}
    if mode == "grid":
        index_combos = itertools.product(*(range(len(vary[k])) for k in keys))
    else:
        index_combos = zip(*(range(len(vary[k])) for k in keys))
    index_combos = list(index_combos) if keys else [()]
    for b, case in enumerate(cases):
        for combo, indices in zip(combos, index_combos):
            values = dict(zip(keys, combo))
            errors = [f"{k} = {values[k]!r}: {bad[(k, tokens[k][i])]}"
                      for k, i in zip(keys, indices) if (k, tokens[k][i]) in bad]
            # = json.dumps(values, sort_keys=True), without re-encoding every value
            text = "{" + ", ".join(f"{json.dumps(k)}: {tokens[k][i]}" for k, i in
                                   sorted(zip(keys, indices))) + "}"
            variants.append(Variant(f"{case.name}-{hashlib.sha1(text.encode()).hexdigest()[:10]}",
                                    b, values, "; ".join(errors) or None))
    ids = [v.id for v in variants]
    if len(set(ids)) != len(ids):
        raise InputError("two variants have the same values (repeated entries in vary?)",
                         path=path, field="vary")
    return Study(path=path, cases=cases, vary=vary, mode=mode, variants=variants)


def _source_files(case):
    files = [case.path]
    if case.source_kind == "openfast_lin":
        from .inputs import expand_lin_globs

        files += expand_lin_globs(case.source)
    else:
        files.append(Path(case.source))
    if case.performance_file is not None:
        files.append(Path(case.performance_file))
    return files


def case_input_hash(case) -> str:
    """SHA-256 of a base case's files (case, sensitivity source, performance file) and the
    tool version: a changed input changes every variant's hash."""
    digest = hashlib.sha256(__version__.encode())
    for file in _source_files(case):
        digest.update(str(Path(file).name).encode())
        digest.update(Path(file).read_bytes())
    return digest.hexdigest()


def variant_hash(base_hash, variant, options="") -> str:
    """Hash of one variant's inputs: its base case's hash, its values and output options.

    Parameters
    ----------
    base_hash : str
        :func:`case_input_hash` of the variant's base case.
    variant : Variant
    options : str
        Output options that change the files (e.g. whether schedule.csv is written).
    """
    text = json.dumps(variant.values, sort_keys=True, default=repr)
    return hashlib.sha256(f"{base_hash}|{text}|{options}".encode()).hexdigest()


PLANT_FIELDS = {"turbine": ("rotor_inertia", "gearbox_ratio", "hub_height",
                            "rated_rotor_speed", "rated_power", "generator_efficiency"),
                "platform": ("pitch_inertia", "pitch_damping", "pitch_stiffness")}
SCHEDULE_FIELDS = ("zeta_rot", "nu_rot", "zeta_plt", "m_tau_g", "k_beta")


def _group_inputs(study, points, variants):
    """Plant and control arrays, shape (V, n), for variants of one base case and strategy.

    Values were validated per distinct value in :func:`load_study`; here each field becomes
    one array over variants where it is varied and the base value elsewhere, with no
    per-variant Case.
    """
    from types import SimpleNamespace

    from ..core.plant import plant_from_inputs
    from .schedule import above_rated_rows, per_point

    base = study.cases[variants[0].base]
    ws = points.wind_speed

    def column(key, default):
        if key not in study.vary:
            return np.array([[np.nan if default is None else float(default)]])
        return np.array([float(v.values[key]) for v in variants])[:, None]

    turbine = SimpleNamespace(**{n: column(f"turbine.{n}", getattr(base.turbine, n))
                                 for n in PLANT_FIELDS["turbine"]})
    platform = SimpleNamespace(**{n: column(f"platform.{n}", getattr(base.platform, n))
                                  for n in PLANT_FIELDS["platform"]})
    # one row per variant even where nothing of the plant varies (broadcast views, no copy)
    turbine.rotor_inertia = np.broadcast_to(turbine.rotor_inertia, (len(variants), 1))
    plant = plant_from_inputs(points, turbine, platform)

    def schedule(name):
        key = f"control.{name}"
        base_value = getattr(base.control, name)
        if key not in study.vary:
            return None if base_value is None else per_point(base_value, ws, key,
                                                             base.path)[None, :]
        # one per-point array per distinct value, then picked per variant
        distinct = {}
        for value in study.vary[key]:
            token = json.dumps(value, default=repr)
            distinct[token] = (len(distinct), per_point(value, ws, key, study.path))
        table = np.stack([row for _, row in distinct.values()])
        scalar = all(isinstance(x, (int, float)) for x in study.vary[key])
        index = {repr(float(x)) if scalar else json.dumps(x, default=repr): i
                 for (i, _), x in zip(distinct.values(), study.vary[key])}
        pick = [index[repr(float(v.values[key])) if scalar
                      else json.dumps(v.values[key], default=repr)] for v in variants]
        return table[np.array(pick)]

    limit = base.control.torque_compensation_limit
    rated_torque = (turbine.rated_power / (turbine.generator_efficiency
                                           * turbine.rated_rotor_speed * turbine.gearbox_ratio))
    limit_key = "control.torque_compensation_limit."
    controls = dict(
        zeta_rot=schedule("zeta_rot"), nu_rot=schedule("nu_rot"),
        zeta_plt=schedule("zeta_plt"), m_tau_g=schedule("m_tau_g"),
        strategy=_strategy_of(study, variants[0]),
        k_beta_value=schedule("k_beta"), rated_generator_torque=rated_torque,
        max_torque_fraction=column(limit_key + "max_torque_fraction",
                                   limit.max_torque_fraction if limit else None),
        pitch_amplitude=column(limit_key + "pitch_amplitude",
                               limit.pitch_amplitude if limit else np.radians(2.0)),
    )
    rws_key = "turbine.rated_wind_speed"
    rrs = np.broadcast_to(turbine.rated_rotor_speed[:, 0], (len(variants),))
    if rws_key not in study.vary and "turbine.rated_rotor_speed" not in study.vary:
        row = above_rated_rows(points, SimpleNamespace(
            rated_wind_speed=base.turbine.rated_wind_speed, rated_rotor_speed=float(rrs[0])))
        return plant, controls, np.broadcast_to(row, (len(variants), len(points)))
    above_cache, above = {}, []
    for v, speed in zip(variants, rrs):
        rws = v.values.get(rws_key, base.turbine.rated_wind_speed)
        if (rws, speed) not in above_cache:
            above_cache[(rws, speed)] = above_rated_rows(
                points, SimpleNamespace(rated_wind_speed=rws, rated_rotor_speed=speed))
        above.append(above_cache[(rws, speed)])
    return plant, controls, np.stack(above)


def summarise(columns, above, wind_speed):
    """Per-variant summary over above-rated points (arrays over variants).

    Parameters
    ----------
    columns : dict of str -> numpy.ndarray, shape (V, n)
        From :func:`fowt_tune.tuning.schedule.analyse`.
    above : numpy.ndarray of bool, shape (V, n)
    wind_speed : numpy.ndarray, shape (n,)

    Returns
    -------
    dict of str -> numpy.ndarray, shape (V,)
    """
    zeta = np.where(above, columns["zeta_plt_coupled"], np.inf)
    worst = np.argmin(zeta, axis=1)
    has = above.any(axis=1)
    rows = np.arange(len(worst))
    return {
        "n_points": above.sum(axis=1),
        "zeta_plt_coupled_min": np.where(has, zeta[rows, worst], np.nan),
        "zeta_plt_coupled_min_wind_speed": np.where(has, wind_speed[worst], np.nan),
        "n_unstable": (above & ~columns["stable"]).sum(axis=1),
        "n_phi_nmpz": (above & columns["phi_nmpz"]).sum(axis=1),
        "n_omega_nmpz": (above & columns["omega_nmpz"]).sum(axis=1),
        "max_abs_Fl_Kp": np.where(above, np.abs(columns["Fl_Kp"]), 0.0).max(axis=1),
        "max_torque_comp_fraction": np.where(above, columns["torque_comp_fraction"],
                                             0.0).max(axis=1),
        "k_beta_reachable": (~above | columns["k_beta_reachable"]).all(axis=1),
    }


@dataclass
class BatchResult:
    """What a batch run produced: the summary table and the variants' statuses."""

    summary: object
    written: int = 0
    skipped: int = 0
    failed: int = 0


def analyse_study(study, *, points_by_case=None, keep_columns=True):
    """Analyse every valid variant; returns per-variant summaries and the raw columns.

    Parameters
    ----------
    study : Study
    points_by_case : list of OperatingPoints, optional
        The base cases' operating points (loaded if not given).
    keep_columns : bool
        Keep every chunk's per-point columns for writing files; without it memory stays
        bounded by one chunk (summaries only).

    Returns
    -------
    summaries : dict of variant id -> dict
    groups : list of (variants, columns, above, points, plant)
        For writing files; columns, above and the plant have shape (len(variants), n).
    """
    from concurrent.futures import ThreadPoolExecutor

    from .schedule import analyse, load_operating_points

    if points_by_case is None:
        points_by_case = [load_operating_points(c) for c in study.cases]
    valid = [v for v in study.variants if v.error is None]
    keyfunc = lambda v: (v.base, _strategy_of(study, v))  # noqa: E731
    chunks = []
    for (b, _), members in itertools.groupby(sorted(valid, key=keyfunc), key=keyfunc):
        members = list(members)
        # chunks keep the batched arrays (variants x points x 4 x 4) in cache-sized blocks
        size = max(1, CHUNK_POINTS // max(1, len(points_by_case[b])))
        chunks += [(members[i:i + size], points_by_case[b])
                   for i in range(0, len(members), size)]

    def run(job):
        chunk, points = job
        plant, controls, above = _group_inputs(study, points, chunk)
        columns = analyse(plant, **controls, intervals=False)
        summary = summarise(columns, above, points.wind_speed)
        return chunk, points, plant, columns, above, summary

    summaries, groups = {}, []
    # numpy's batched LAPACK and array arithmetic release the GIL: two threads use both cores
    workers = min(2, os.cpu_count() or 1, len(chunks)) or 1
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for chunk, points, plant, columns, above, summary in pool.map(run, chunks):
            lists = {k: a.tolist() for k, a in summary.items()}
            for i, v in enumerate(chunk):
                summaries[v.id] = {k: values[i] for k, values in lists.items()}
            if keep_columns:
                groups.append((chunk, columns, above, points, plant))
    return summaries, groups


def _strategy_of(study, variant):
    return variant.values.get("control.k_beta_strategy",
                              study.cases[variant.base].control.k_beta_strategy)


def summary_frame(study, summaries):
    """The summary table: one row per variant (failed ones with their error).

    Parameters
    ----------
    study : Study
    summaries : dict of variant id -> dict
        From :func:`analyse_study`.
    """
    import pandas as pd

    rows = []
    for v in study.variants:
        row = {"id": v.id, "case": study.cases[v.base].name,
               "status": "invalid" if v.error else "ok", "error": v.error or ""}
        row.update(v.values)
        row.update(summaries.get(v.id, {k: np.nan for k in SUMMARY_COLUMNS}))
        rows.append(row)
    columns = ["id", "case", "status", "error", *study.vary, *SUMMARY_COLUMNS]
    return pd.DataFrame(rows, columns=columns)


def variant_result(study, variant, columns, index, above, points, interval):
    """The TuningResult of one analysed variant (what ``fowt-tune schedule`` would give).

    Parameters
    ----------
    study : Study
    variant : Variant
    columns : dict of str -> numpy.ndarray, shape (V, n)
    index : int
        Row of the variant in ``columns``.
    above : numpy.ndarray of bool, shape (n,)
    points : OperatingPoints
    interval : tuple of numpy.ndarray
        The variant's stable k_beta interval (lo, hi) per point (computed for all written
        variants of a chunk at once). [s]

    Returns
    -------
    fowt_tune.tuning.schedule.TuningResult
    """

    from ..inputs.case import with_overrides
    from ..core.plant import plant_from_inputs
    from .schedule import TuningResult, control_arrays, diagnose, schedule_columns

    base = study.cases[variant.base]
    case = with_overrides(base, variant.values, where=str(study.path)) if variant.values else base
    n = len(points)
    row = {k: v[index] if np.ndim(v) == 2 and len(v) > index else
           np.broadcast_to(v, (index + 1, n))[index] for k, v in columns.items()}
    plant = plant_from_inputs(points, case.turbine, case.platform)
    row["k_beta_stable_min"], row["k_beta_stable_max"] = interval
    columns = schedule_columns(points, above, row)
    nu_rot = control_arrays(case, points.wind_speed)["nu_rot"]
    return TuningResult(case=case, points=points, plant=plant, columns=columns,
                        diagnostics=diagnose(columns, case, points, nu_rot))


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
        from ..outputs.files import write_atomic

        if self._journal is not None:
            self._journal.close()
            self._journal = None
        text = json.dumps({"tool": f"fowt-tune {__version__}", "study": str(study_path),
                           "variants": self.entries}, indent=1, sort_keys=True, default=repr)
        write_atomic(self.path, text + "\n")
        if self.journal_path.exists():
            self.journal_path.unlink()


def run_batch(study, outdir, *, analysis_only=False, schedules=True, fail_fast=False,
              force=False, progress=None):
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

    Returns
    -------
    BatchResult
        ``summary`` is the pandas summary table (unsorted, unfiltered).
    """
    from ..core.model import Gains
    from ..outputs.files import tuning_files, write_outputs
    from .schedule import load_operating_points
    from ..core.stability import stable_k_beta_interval

    outdir = Path(outdir)
    points_by_case = [load_operating_points(c) for c in study.cases]
    summaries, groups = analyse_study(study, points_by_case=points_by_case,
                                      keep_columns=not analysis_only)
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
    for members, columns, above, points, plant in groups:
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
        full = {k: np.broadcast_to(columns[k], plant.shape)[rows]
                for k in ("k_P", "k_I", "k_beta", "k_tau_g")}
        lo, hi = stable_k_beta_interval(plant.take(rows), Gains(**full), full["k_beta"])
        jobs += [(members, columns, above, points, i, digest, (lo[j], hi[j]))
                 for j, (i, digest) in enumerate(todo)]
    iterator = progress(jobs, len(jobs)) if progress else jobs
    try:
        for v in study.variants:
            if v.error:
                manifest.record({"id": v.id, "status": "invalid", "error": v.error,
                                 "values": v.values})
        for members, columns, above, points, i, digest, interval in iterator:
            v = members[i]
            vdir = outdir / v.id
            try:
                res = variant_result(study, v, columns, i, above[i], points, interval)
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
