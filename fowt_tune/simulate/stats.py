"""Statistics of simulated time series: min/mean/max/std, rainflow DEL and S-N damage.

Fatigue (rainflow counting by the ``rainflow`` package, ASTM E1049 four-point method, half
cycles counted as 0.5)::

    DEL = (Σ_i n_i·S_i^m / N_ref)^(1/m)          Wöhler slope m = 3, N_ref = f_ref·T
                                                  (f_ref = 1 Hz: the 1-Hz equivalent load
                                                  over the analysed time T, as in MLife)

    bilinear S-N (DNV-style, knee at N_k = 1e6 cycles, range S_k):
        N(S) = N_k·(S_k/S)^3   for S >= S_k  (fewer than 1e6 cycles to failure)
        N(S) = N_k·(S_k/S)^5   for S <  S_k
        D    = Σ_i n_i / N(S_i)                  (Palmgren-Miner)

Ranges are moment ranges [N·m]; without a section modulus the damage is relative: compare
tunings with the same S_k (the CLI uses the reference tuning's DEL unless told otherwise).
"""

from __future__ import annotations

import numpy as np

#: Channels of the paper-style table, with their units and a scale for printing.
TABLE_CHANNELS = {
    "phi": ("platform pitch", "deg", np.degrees(1.0)),
    "tower_base_moment": ("tower-base moment", "MN.m", 1e-6),
    "power": ("generator power", "MW", 1e-6),
    "pitch": ("blade pitch", "deg", np.degrees(1.0)),
    "rotor_speed": ("rotor speed", "rpm", 30.0 / np.pi),
}
#: Knee of the bilinear S-N curve. [cycles]
KNEE_CYCLES = 1e6
#: Start-up transient the statistics leave out by default (the OpenFAST campaign's). [s]
DEFAULT_SKIP = 100.0
#: Row of :func:`comparison_table` that names the statistics window.
WINDOW_ROW = "statistics window [s]"


def default_skip(duration: float) -> float:
    """The start-up time the statistics leave out unless told: :data:`DEFAULT_SKIP`, or a
    fifth of a flight shorter than five times that.

    Both engines start from a steady state (OpenFAST's own or the 2-DOF model's), which a
    turbulent wind and the waves then disturb; the first minutes are that transient.

    Parameters
    ----------
    duration : float
        Simulated time. [s]

    Returns
    -------
    float
        [s]
    """
    return min(DEFAULT_SKIP, 0.2 * float(duration))


def window(data, *, skip=0.0) -> tuple:
    """The times the statistics after ``skip`` cover: first and last sample.

    Parameters
    ----------
    data : pandas.DataFrame
        A time series (column ``time``).
    skip : float
        [s]

    Returns
    -------
    tuple of float
        (start, end) [s]; NaN when no sample is left.
    """
    t = np.asarray(data["time"], float)
    t = t[t >= skip]
    return (float(t[0]), float(t[-1])) if t.size else (float("nan"), float("nan"))


def rainflow_cycles(series):
    """Rainflow ranges and counts of a series.

    Parameters
    ----------
    series : array_like

    Returns
    -------
    ranges : numpy.ndarray
        Cycle ranges (unit of the series).
    counts : numpy.ndarray
        1 for full cycles, 0.5 for half cycles.
    """
    from ..inputs.errors import require_extra

    rainflow = require_extra("rainflow", "rosco", "fatigue statistics (rainflow counting)")
    x = np.asarray(series, float)
    x = x[np.isfinite(x)]
    if len(x) < 3:
        return np.zeros(0), np.zeros(0)
    cycles = list(rainflow.extract_cycles(x))
    if not cycles:
        return np.zeros(0), np.zeros(0)
    arr = np.array([(c[0], c[2]) for c in cycles])
    return arr[:, 0], arr[:, 1]


def damage_equivalent_load(series, duration, *, m=3.0, f_ref=1.0):
    """Damage-equivalent load range (module docstring).

    Parameters
    ----------
    series : array_like
        Load time series, e.g. tower-base moment. [N·m]
    duration : float
        Time the series covers. [s]
    m : float
        Wöhler slope. [-]
    f_ref : float
        Reference frequency: N_ref = f_ref·duration cycles. [Hz]

    Returns
    -------
    float
        DEL (range). [unit of the series]
    """
    ranges, counts = rainflow_cycles(series)
    n_ref = f_ref * duration
    if n_ref <= 0 or len(ranges) == 0:
        return 0.0
    return float((np.sum(counts * ranges**m) / n_ref) ** (1.0 / m))


def bilinear_damage(series, knee_range, *, m1=3.0, m2=5.0, knee_cycles=KNEE_CYCLES):
    """Miner damage with the bilinear S-N curve (module docstring).

    Parameters
    ----------
    series : array_like
        Load time series. [N·m]
    knee_range : float
        Range S_k at the knee (N_k cycles to failure). [N·m]
    m1, m2 : float
        Slopes above and below the knee range. [-]
    knee_cycles : float
        N_k. [cycles]

    Returns
    -------
    float
        Damage D. [-]
    """
    ranges, counts = rainflow_cycles(series)
    if len(ranges) == 0 or not knee_range > 0:
        return 0.0
    ratio = np.maximum(ranges, 0.0) / knee_range
    slope = np.where(ratio >= 1.0, m1, m2)
    return float(np.sum(counts * ratio**slope) / knee_cycles)


def summary(data, *, skip=0.0, channels=None) -> dict:
    """Min, mean, max and std of channels after a start-up time.

    Parameters
    ----------
    data : pandas.DataFrame
        A simulation's time series (column ``time``).
    skip : float
        Leading time left out (start-up transient). [s]
    channels : iterable of str, optional
        Default: :data:`TABLE_CHANNELS`.

    Returns
    -------
    dict
        ``{channel: {"min", "mean", "max", "std"}}`` in SI.
    """
    part = data[data["time"] >= skip]
    out = {}
    for name in channels or TABLE_CHANNELS:
        x = np.asarray(part[name], float)
        out[name] = {"min": float(np.min(x)), "mean": float(np.mean(x)),
                     "max": float(np.max(x)), "std": float(np.std(x))}
    return out


def fatigue(data, *, skip=0.0, channel="tower_base_moment", m=3.0, f_ref=1.0,
            knee_range=None) -> dict:
    """Tower-base DEL and bilinear damage after a start-up time.

    Parameters
    ----------
    data : pandas.DataFrame
    skip : float
        [s]
    channel : str
    m, f_ref : float
        See :func:`damage_equivalent_load`.
    knee_range : float, optional
        S_k of :func:`bilinear_damage`; default this run's DEL. [N·m]

    Returns
    -------
    dict
        ``DEL`` [N·m], ``damage`` [-], ``knee_range`` [N·m], ``n_ref`` [cycles].
    """
    part = data[data["time"] >= skip]
    x = np.asarray(part[channel], float)
    duration = float(part["time"].iloc[-1] - part["time"].iloc[0]) if len(part) > 1 else 0.0
    del_ = damage_equivalent_load(x, duration, m=m, f_ref=f_ref)
    knee = knee_range if knee_range is not None else del_
    return {"DEL": del_, "damage": bilinear_damage(x, knee), "knee_range": knee,
            "n_ref": f_ref * duration}


def comparison_table(results: dict, *, skip=0.0, knee_range=None) -> "object":
    """The paper-style table: statistics per tuning with % change against the first.

    Parameters
    ----------
    results : dict of str -> pandas.DataFrame
        Tuning label -> time series; the first entry is the reference.
    skip : float
        [s]
    knee_range : float, optional
        Bilinear S-N knee range; default the reference's DEL. [N·m]

    Returns
    -------
    pandas.DataFrame
        Rows ``(quantity, statistic)``, the first two the window the statistics cover
        (:data:`WINDOW_ROW`, ``from`` / ``to``: first and last sample after ``skip`` [s]),
        columns per tuning (values in printing units) and ``<label> %`` (change against the
        reference; NaN for the reference and the window).
    """
    import pandas as pd

    labels = list(results)
    rows, index = [], []
    ref_fatigue = fatigue(results[labels[0]], skip=skip, knee_range=knee_range)
    knee = ref_fatigue["knee_range"]
    stats = {lab: summary(df, skip=skip) for lab, df in results.items()}
    fat = {lab: fatigue(df, skip=skip, knee_range=knee) for lab, df in results.items()}
    for name, (title, unit, scale) in TABLE_CHANNELS.items():
        for stat in ("min", "mean", "max", "std"):
            index.append((f"{title} [{unit}]", stat))
            rows.append([stats[lab][name][stat] * scale for lab in labels])
    index.append(("tower-base DEL [MN.m]", f"m=3, N_ref={ref_fatigue['n_ref']:.0f}"))
    rows.append([fat[lab]["DEL"] * 1e-6 for lab in labels])
    index.append(("tower-base damage [-]", f"bilinear 3/5, S_k={knee * 1e-6:.4g} MN.m"))
    rows.append([fat[lab]["damage"] for lab in labels])
    spans = [window(results[lab], skip=skip) for lab in labels]
    index[:0] = [(WINDOW_ROW, "from"), (WINDOW_ROW, "to")]
    rows[:0] = [[a for a, _ in spans], [b for _, b in spans]]
    table = pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(index), columns=labels)
    ref = table[labels[0]]
    # a % change is meaningless against a value that is zero up to round-off (e.g. the
    # minimum pitch at fine pitch): compare with the row's largest magnitude
    scale = table[labels].abs().max(axis=1)
    meaningful = ref.abs() > 1e-6 * scale
    for lab in labels[1:]:
        with np.errstate(divide="ignore", invalid="ignore"):
            table[f"{lab} %"] = np.where(meaningful, 100.0 * (table[lab] - ref) / ref.abs(),
                                         np.nan)
        table.loc[WINDOW_ROW, f"{lab} %"] = np.nan
    return table


def table_records(table) -> list:
    """:func:`comparison_table` as JSON-able records, index columns included.

    Parameters
    ----------
    table : pandas.DataFrame

    Returns
    -------
    list of dict
        One per row: ``level_0`` (quantity), ``level_1`` (statistic) and the columns.
    """
    import json

    return json.loads(table.reset_index().to_json(orient="records"))


def table_window(table, label) -> dict:
    """The statistics window of one tuning of :func:`comparison_table`.

    Parameters
    ----------
    table : pandas.DataFrame
    label : str
        The tuning's column.

    Returns
    -------
    dict
        ``{"from": t0, "to": t1}``. [s]
    """
    return {"from": float(table.loc[(WINDOW_ROW, "from"), label]),
            "to": float(table.loc[(WINDOW_ROW, "to"), label])}


def run_summary(data, *, skip=0.0, knee_range=None) -> dict:
    """One flat row of statistics for a sweep table.

    Parameters
    ----------
    data : pandas.DataFrame
    skip : float
        [s]
    knee_range : float, optional
        Bilinear S-N knee range (default: this run's DEL). [N·m]

    Returns
    -------
    dict
        ``window_start``, ``window_end`` (:func:`window`) [s],
        ``<channel>_<min|mean|max|std>`` for :data:`TABLE_CHANNELS` (SI), ``DEL`` [N·m],
        ``damage`` [-], ``knee_range`` [N·m].
    """
    row = dict(zip(("window_start", "window_end"), window(data, skip=skip)))
    for name, values in summary(data, skip=skip).items():
        for stat, value in values.items():
            row[f"{name}_{stat}"] = value
    fat = fatigue(data, skip=skip, knee_range=knee_range)
    row.update(DEL=fat["DEL"], damage=fat["damage"], knee_range=fat["knee_range"])
    return row


def pitch_travel(time, pitch, *, per=3600.0) -> float:
    """Blade-pitch travel (actuator duty): the summed absolute pitch change per unit time.

    ``travel = Σ_k |β_{k+1} − β_k| · per / (t_end − t_0)``; for β = A·sin(2π·f·t) over whole
    periods it is 4·A·f·per.

    Parameters
    ----------
    time : array_like
        Sample times, increasing. [s]
    pitch : array_like
        Blade pitch. [rad] (or any unit: the travel has the same one)
    per : float
        Time the travel is normalised to (3600: per hour). [s]

    Returns
    -------
    float
        Travel per ``per`` seconds. [rad]
    """
    t = np.asarray(time, dtype=float)
    b = np.asarray(pitch, dtype=float)
    span = t[-1] - t[0]
    if t.size < 2 or span <= 0:
        raise ValueError("pitch_travel: need at least two increasing sample times")
    return float(np.abs(np.diff(b)).sum() * per / span)
