"""Design studies: many variants of base cases, analysed together, summarised, resumable.

A study (:mod:`fowt_tune.inputs.study`) names base cases and a ``vary:`` block over dotted
case fields. All variants of one base case and k_beta strategy get their inputs from the one
builder :func:`fowt_tune.tuning.inputs.analysis_inputs` and are tuned by
:func:`fowt_tune.tuning.schedule.tune_variants` (what ``fowt-tune schedule`` does, in batched
calls over variants × operating points); a variant's summary, gate and files all come from
that one TuningResult.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._version import __version__
from ..inputs.case import REAL_LOOP_STRATEGIES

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
    "n_errors": "error findings of the variant's DISCON.IN on its case (docs/findings.md)",
    "n_warnings": "warning findings",
    "codes": "the distinct finding codes, ';'-separated",
}
#: The unit of each summary.csv column (its ``# units:`` line; a varied case field
#: ``section.key`` has the unit of that field).
SUMMARY_UNITS = {
    "id": "-", "case": "-", "status": "-", "error": "-", "n_points": "-",
    "zeta_plt_coupled_min": "-", "zeta_plt_coupled_min_wind_speed": "m/s",
    "n_unstable": "-", "n_phi_nmpz": "-", "n_omega_nmpz": "-", "max_abs_Fl_Kp": "s",
    "max_torque_comp_fraction": "-", "k_beta_reachable": "bool", "n_errors": "-",
    "n_warnings": "-", "codes": "-",
}
#: Summary columns that come from the findings (the gate), not from :func:`summarise`.
FINDING_COLUMNS = ("n_errors", "n_warnings", "codes")
#: Closed loops analysed per vectorised call (variants × operating points).
CHUNK_POINTS = 20_000


def _source_files(case):
    files = [case.path]
    if case.source_kind == "openfast_lin":
        from ..readers.openfast_lin import expand_lin_globs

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
    findings: dict = None


#: Summary screens: ``real`` analyses every variant on the loop ROSCO runs with the file it
#: would write (filters decided per variant as ``fowt-tune schedule`` does); ``ideal`` on the
#: paper's unfiltered loop (the damping columns only: every variant is still tuned on the
#: real loop for its gate and files).
SCREENS = ("real", "ideal")


#: Case fields whose variants have operating points of their own (not the base case's).
OWN_POINTS_FIELDS = ("turbine.", "cp_surface", "sensitivities", "openfast_lin",
                     "performance_file")


def own_points(variant) -> bool:
    """Whether a variant changes a field its operating points are computed from
    (:data:`OWN_POINTS_FIELDS`), so that its base case's points are not its own."""
    return any(k.startswith(OWN_POINTS_FIELDS) for k in variant.values)


def tune_chunk(study, chunk, points, inputs=None):
    """The TuningResult of every variant of a chunk (one base case and strategy): what
    ``fowt-tune schedule`` gives for each variant's case, tuned in batched calls
    (:func:`fowt_tune.tuning.schedule.tune_variants`); a variant with operating points of its
    own (:func:`own_points`) is tuned from them.

    Parameters
    ----------
    study : Study
    chunk : list of Variant
        Of one base case and k_beta strategy.
    points : OperatingPoints
        The base case's operating points.
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
        :func:`fowt_tune.tuning.inputs.analysis_inputs` of the chunk (built if not given).

    Returns
    -------
    list of fowt_tune.tuning.schedule.TuningResult
        In the order of ``chunk``.
    """
    from ..inputs.case import with_overrides
    from .inputs import analysis_inputs
    from .schedule import tune, tune_variants

    base = study.cases[chunk[0].base]
    cases = [with_overrides(base, v.values, where=str(study.path)) if v.values else base
             for v in chunk]
    shared = [i for i, v in enumerate(chunk) if not own_points(v)]
    results = [None] * len(chunk)
    if shared:
        if inputs is None or len(shared) < len(chunk):
            inputs = analysis_inputs(base, [chunk[i].values for i in shared], points=points,
                                     where=str(study.path))
        for i, res in zip(shared, tune_variants(inputs, [cases[i] for i in shared])):
            results[i] = res
    for i, v in enumerate(chunk):
        if results[i] is None:
            results[i] = tune(cases[i])
    return results


def analyse_study(study, *, points_by_case=None, keep_results=True, findings_of=None,
                  screen="real", skip=()):
    """Tune and analyse every valid variant; returns per-variant summaries and the results.

    Parameters
    ----------
    study : Study
    points_by_case : list of OperatingPoints, optional
        The base cases' operating points (loaded if not given).
    keep_results : bool
        Keep every variant's TuningResult for writing files; without it memory stays
        bounded by a chunk (summaries and findings only).
    findings_of : callable, optional
        ``findings_of(variants, results)`` -> per variant a list of Finding, called for
        every chunk with its variants' TuningResults (the gates of their DISCON.IN files,
        batched); adds n_errors, n_warnings and codes to each summary.
    screen : str
        One of :data:`SCREENS`: the loop of the summaries (files and findings always come
        from the variant's TuningResult on the real loop).
    skip : collection of str
        Ids of variants not to analyse (a resumed batch's complete ones).

    Returns
    -------
    summaries : dict of variant id -> dict
    results : dict of variant id -> fowt_tune.tuning.schedule.TuningResult
        Empty without ``keep_results``.
    """
    from concurrent.futures import ThreadPoolExecutor

    from .inputs import analysis_inputs, load_operating_points
    from .schedule import analyse

    if points_by_case is None:
        points_by_case = [load_operating_points(c) for c in study.cases]
    valid = [v for v in study.variants if v.error is None and v.id not in skip]
    keyfunc = lambda v: (v.base, _strategy_of(study, v),  # noqa: E731
                         _control_of(study, v, "speed_pi"))
    chunks = []
    for (b, _, _), members in itertools.groupby(sorted(valid, key=keyfunc), key=keyfunc):
        members = list(members)
        # chunks keep the batched arrays (variants x points x states²) in bounded blocks
        size = max(1, CHUNK_POINTS // max(1, len(points_by_case[b])))
        chunks += [(members[i:i + size], points_by_case[b])
                   for i in range(0, len(members), size)]
    tuned = screen == "real" or keep_results or findings_of is not None

    def run(job):
        chunk, points = job
        case = study.cases[chunk[0].base]
        inputs = analysis_inputs(case, [v.values for v in chunk], points=points,
                                 where=str(study.path))
        results = tune_chunk(study, chunk, points, inputs) if tuned else None
        if screen == "real":
            columns = {k: np.stack([np.asarray(r.columns[k]) for r in results])
                       for k in results[0].columns if k != "label"}
            above = columns["above_rated"]
        else:
            columns = analyse(inputs.plant, **inputs.controls, intervals=False)
            above = inputs.above
        lists = {k: a.tolist() for k, a in summarise(columns, above, points.wind_speed).items()}
        rows = [{k: values[i] for k, values in lists.items()} for i in range(len(chunk))]
        if findings_of is not None:
            for row, found in zip(rows, findings_of(chunk, results)):
                row.update(finding_summary(found))
        return chunk, rows, results if keep_results else None

    summaries, results = {}, {}
    # numpy's batched LAPACK and array arithmetic release the GIL: two threads use both cores
    workers = min(2, os.cpu_count() or 1, len(chunks)) or 1
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for chunk, rows, kept in pool.map(run, chunks):
            summaries.update((v.id, row) for v, row in zip(chunk, rows))
            if kept is not None:
                results.update((v.id, res) for v, res in zip(chunk, kept))
    return summaries, results


def finding_summary(findings) -> dict:
    """n_errors, n_warnings, codes (and the findings themselves under ``findings``).

    Parameters
    ----------
    findings : list of fowt_tune.findings.Finding

    Returns
    -------
    dict
    """
    from ..findings import codes_text, counts

    n = counts(findings)
    return {"n_errors": n["error"], "n_warnings": n["warning"], "codes": codes_text(findings),
            "findings": list(findings)}


def _control_of(study, variant, name):
    """The variant's ``control.<name>``, or its base case's."""
    return variant.values.get(f"control.{name}",
                              getattr(study.cases[variant.base].control, name))


def _strategy_of(study, variant):
    return _control_of(study, variant, "k_beta_strategy")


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
        row.pop("findings", None)
        rows.append(row)
    columns = ["id", "case", "status", "error", *study.vary, *SUMMARY_COLUMNS]
    return pd.DataFrame(rows, columns=columns)
