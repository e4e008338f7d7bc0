"""Several OpenFAST flights: tunings side by side, and DLC-1.2-like sweeps, on
:func:`fowt_tune.parallel.map_tasks`.

Every flight runs in its own folder under a root folder (kept: outputs, logs, inputs)::

    ROOT/<label>/                      one flight per tuning (:func:`fly_tunings`)
    ROOT/wind/                         TurbSim inputs and fields, shared by all tunings
    ROOT/<label>_V<speed>_s<seed>/     sweep flights (:func:`sweep`)
    ROOT/results/                      per-task result files (a rerun resumes)

All tunings of a (wind speed, seed) pair fly the same TurbSim field and the same sea.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..inputs.errors import InputError


@dataclass(frozen=True)
class FlightSetup:
    """What every flight of a study shares (picklable, sent to the workers).

    Attributes
    ----------
    model : str
        The OpenFAST ``.fst``.
    case : str or None
        fowt-tune case file for the steady initial state (None: the model's own).
    duration, dt : float
        TMax and the OpenFAST step (dt None: the model's). [s]
    dt_out : float or None
        Output step (None: dt). [s]
    phi0 : float
        Initial platform pitch offset from the steady state. [deg]
    openfast, turbsim : str or None
        Executables (None: environment variable or PATH).
    minimal_outputs : bool
        Only the channels the statistics need.
    grid_points : int
        TurbSim grid points per side. [-]
    timeout : float or None
        Per flight. [s]
    init_lin : tuple of str
        Linearization files whose operating point is the initial state (instead of the
        case's steady point).
    init_deflections : bool
        With ``init_lin``: also start the tower and blades deflected as in that steady
        state (:func:`fowt_tune.simulate.openfast_deck.initial_state_from_lin`).
    channels : tuple of (str, str)
        More output channels, (module outlist, OpenFAST name)
        (:func:`fowt_tune.simulate.openfast_deck.prepare_run`).
    initial : fowt_tune.simulate.openfast_deck.InitialState or None
        The initial state, used as it is (instead of ``init_lin`` or the case's steady
        point; ``phi0`` is not added).
    extra : dict
        Reserved.
    """

    model: str
    case: str | None = None
    duration: float = 600.0
    dt: float | None = None
    dt_out: float | None = None
    phi0: float = 0.0
    openfast: str | None = None
    turbsim: str | None = None
    minimal_outputs: bool = False
    grid_points: int = 15
    timeout: float | None = None
    init_lin: tuple = ()
    init_deflections: bool = False
    channels: tuple = ()
    initial: object = None
    extra: dict = field(default_factory=dict)


def _initial(setup: FlightSetup, discon, mean_speed):
    from .openfast_deck import initial_state_from_lin, steady_initial_state

    if setup.initial is not None:
        return setup.initial
    if setup.init_lin:
        return initial_state_from_lin(setup.init_lin, phi_offset=math.radians(setup.phi0),
                                      deflections=setup.init_deflections)
    if setup.case is None:
        return None
    from ..inputs.case import load_case

    return steady_initial_state(load_case(setup.case), discon, mean_speed,
                                phi_offset=math.radians(setup.phi0))


def _field_mean(path) -> float:
    """Mean longitudinal speed of a TurbSim field (for the initial state). [m/s]"""
    import numpy as np
    from openfast_io.turbsim_file import TurbSimFile

    try:
        return float(np.mean(TurbSimFile(str(path))["u"][0]))
    except Exception as exc:  # noqa: BLE001 - any unreadable field is the user's file
        raise InputError(f"cannot read the TurbSim field: {type(exc).__name__}: {exc}",
                         path=path) from None


def fly_task(task):
    """Worker side of one flight: ``(setup, label, discon, wind_text, waves_text, folder,
    bts)`` -> the time series (pandas.DataFrame, SI channels + OpenFAST channels).

    Parameters
    ----------
    task : tuple

    Returns
    -------
    dict
        ``data`` (DataFrame), ``wall_time`` [s], ``folder`` (str).
    """
    from .environment import parse_waves
    from .openfast import fly
    from .openfast_deck import parse_openfast_wind as parse_wind

    setup, label, discon, wind_text, waves_text, folder, bts = task
    wind = parse_wind(wind_text)
    waves = parse_waves(waves_text)
    mean = wind.mean if wind.kind != "file" else _field_mean(wind.path)
    res = fly(setup.model, discon, folder, wind=wind, waves=waves, duration=setup.duration,
              dt=setup.dt, dt_out=setup.dt_out, initial=_initial(setup, discon, mean),
              openfast=setup.openfast, turbsim=setup.turbsim, bts=bts,
              minimal_outputs=setup.minimal_outputs, channels=setup.channels,
              timeout=setup.timeout,
              grid_points=setup.grid_points)
    return {"data": res.data, "wall_time": res.wall_time, "folder": str(res.run.root)}


def field_task(task):
    """Worker side of one TurbSim field: ``(setup, wind_text, folder)`` -> ``.bts`` path.

    Parameters
    ----------
    task : tuple

    Returns
    -------
    str
    """
    from .environment import parse_wind
    from .openfast import make_turbulent_field

    setup, wind_text, folder = task
    return str(make_turbulent_field(setup.model, parse_wind(wind_text), setup.duration, folder,
                                    turbsim=setup.turbsim, grid_points=setup.grid_points))


def _fields(setup, winds, root, *, scheduler, workers, progress):
    """TurbSim fields for the turbulent winds (one per distinct wind text)."""
    from ..parallel import map_tasks

    turbulent = sorted({w for w in winds if w.strip().lower().startswith("kaimal:")})
    if not turbulent:
        return {}
    from .openfast import find_openfast
    from .turbsim import find_turbsim

    find_openfast(setup.openfast)
    find_turbsim(setup.turbsim)
    out = map_tasks(field_task, [(setup, w, str(root / "wind")) for w in turbulent],
                    scheduler=scheduler, workers=workers, processes=False, progress=progress)
    bts = {}
    for w, r in zip(turbulent, out):
        if not r.ok:
            raise InputError(f"TurbSim failed for '{w}': {r.error}")
        bts[w] = r.value
    return bts


def fly_tunings(setup: FlightSetup, tunings: dict, *, wind: str, waves: str = "none", root,
                scheduler=None, workers=None, progress=None) -> dict:
    """Fly each DISCON.IN in the same wind and sea, in parallel.

    Parameters
    ----------
    setup : FlightSetup
    tunings : dict of str -> Path
        Label -> DISCON.IN.
    wind, waves : str
        ``--wind`` / ``--waves`` texts (:mod:`.environment`).
    root : str or Path
        Root of the run folders.
    scheduler : str, optional
        Dask scheduler address.
    workers : int, optional
    progress : callable, optional
        Called with each finished :class:`~fowt_tune.parallel.TaskResult`.

    Returns
    -------
    dict of str -> TaskResult
        Per label; ``value`` as :func:`fly_task` returns, or ``error`` (the run folder kept).
    """
    from ..parallel import map_tasks
    from .openfast import find_openfast

    find_openfast(setup.openfast)
    root = Path(root).resolve()
    bts = _fields(setup, [wind], root, scheduler=scheduler, workers=workers, progress=None)
    tasks = [(setup, label, str(Path(path).resolve()), wind, waves, str(root / label),
              bts.get(wind)) for label, path in tunings.items()]
    out = map_tasks(fly_task, tasks, scheduler=scheduler, workers=workers, processes=False,
                    progress=progress)
    return dict(zip(tunings, out))


def sweep(setup: FlightSetup, tunings: dict, wind_speeds, seeds, *, turbulence="B",
          waves_text="none", root, skip=0.0, knee_range=None, scheduler=None, workers=None,
          progress=None):
    """A DLC-1.2-like OpenFAST sweep: wind speeds × seeds × tunings (TurbSim Kaimal wind).

    Each flight's statistics are kept in ``root/results`` (a rerun skips finished flights).

    Parameters
    ----------
    setup : FlightSetup
    tunings : dict of str -> Path
    wind_speeds : iterable of float
        [m/s]
    seeds : iterable of int
    turbulence : str
        IEC category (A, B, C) or ``ti=0.1``.
    waves_text : str or dict of float -> str
        Waves, or waves per wind speed [m/s] (every speed of ``wind_speeds``); a JONSWAP sea
        takes each flight's seed.
    root : str or Path
    skip : float
        Start-up time left out of the statistics. [s]
    knee_range : float, optional
        Bilinear S-N knee range. [N·m]
    scheduler : str, optional
    workers : int, optional
    progress : callable, optional

    Returns
    -------
    pandas.DataFrame
        One row per flight: tuning, wind_speed, seed, status, error, wall_time, folder and
        :func:`~.stats.run_summary` columns (NaN for failed flights).
    """
    import pandas as pd

    from ..parallel import map_tasks

    root = Path(root).resolve()
    runs = [(label, Path(path).resolve(), float(v), int(s)) for v in wind_speeds for s in seeds
            for label, path in tunings.items()]
    by_speed = (waves_text if isinstance(waves_text, dict)
                else {v: waves_text for _, _, v, _ in runs})

    def wind_of(v, s):
        return f"kaimal:{v:g},{turbulence},seed={s}"

    def waves_of(s, v):
        wave_base = ",".join(p for p in str(by_speed[v]).split(",")
                             if not p.strip().startswith("seed="))
        plain = wave_base.strip().lower() in ("none", "") or wave_base.startswith("file:")
        return wave_base if plain else f"{wave_base},seed={s}"

    bts = _fields(setup, [wind_of(v, s) for _, _, v, s in runs], root, scheduler=scheduler,
                  workers=workers, progress=None)
    tasks = [((setup, label, str(path), wind_of(v, s), waves_of(s, v),
               str(root / f"{label}_V{v:g}_s{s}"), bts[wind_of(v, s)]), skip, knee_range)
             for label, path, v, s in runs]
    keys = [f"{label}_V{v:g}_s{s}" for label, _, v, s in runs]
    out = map_tasks(summary_task, tasks, scheduler=scheduler, workers=workers, processes=False,
                    progress=progress, result_dir=root / "results", keys=keys)
    rows = []
    for (label, _, v, s), r in zip(runs, out):
        row = dict(tuning=label, wind_speed=v, seed=s, status="ok" if r.ok else "failed",
                   error=r.error.splitlines()[0] if r.error else "")
        if r.ok:
            row.update(r.value)
        rows.append(row)
    return pd.DataFrame(rows)


def summary_task(task):
    """Worker side of a sweep flight: the flight's statistics (:func:`~.stats.run_summary`).

    Parameters
    ----------
    task : tuple
        ``(fly_task tuple, skip [s], knee_range [N·m] or None)``.

    Returns
    -------
    dict
    """
    from .stats import run_summary

    flight, skip, knee_range = task
    res = fly_task(flight)
    row = {"wall_time": res["wall_time"], "folder": res["folder"]}
    row.update(run_summary(res["data"], skip=skip, knee_range=knee_range))
    return row
