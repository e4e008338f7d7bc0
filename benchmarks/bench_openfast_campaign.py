"""The committed OpenFAST comparison of fowt-tune's recommended tuning against ROSCO 2.10.6's
shipped IEA-15 UMaineSemi tuning, on OpenFAST and on the 2-DOF engine (issue 16, item 3).

Slow (about 45 min of wall time on two cores); CI does not run it. Run on demand::

    FOWT_TUNE_OPENFAST=/path/to/openfast FOWT_TUNE_TURBSIM=/path/to/turbsim \\
        python benchmarks/bench_openfast_campaign.py [--rundir DIR] [--workers 2]

It writes ``examples/iea15_volturnus/openfast/{results.csv, summary.csv, *.png}`` (the
README there is written by hand from them). Run folders (``.outb``, logs, TurbSim fields)
go to ``--rundir`` (default ``examples/iea15_volturnus/openfast/runs``, ignored by git);
finished flights are kept as result files there, so a rerun resumes.

Matrix (both tunings, both engines):

- DLC-1.2-like: 14, 18, 22 m/s; seeds 1-3 of IEC Kaimal class B (TurbSim on OpenFAST, the
  2-DOF engine's own Kaimal generator); JONSWAP sea, Hs/Tp per wind speed from :data:`SEA`,
  wave seed = wind seed; 700 s, statistics over 100-700 s.
- Free decays at 12, 16, 20 m/s: steady wind, still water, platform pitch released
  :data:`DECAY_OFFSET_DEG` above its steady tilt; 200 s; damping ratio and frequency fitted.

OpenFAST flights start from OpenFAST's own steady state at that wind speed (the operating
point of ROSCO's shipped linearizations ``lin_<V-5>.*.lin``: surge, heave, pitch, rotor
speed, blade pitch), so no slow surge transient enters the statistics.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

EXAMPLE = ROOT / "examples" / "iea15_volturnus"
OUT = EXAMPLE / "openfast"
CASE = EXAMPLE / "case.yaml"
WAMIT = EXAMPLE / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3"
TUNINGS = {
    "recommended": EXAMPLE / "recommended_nu_rot_0.2_DISCON.IN",
    "rosco": EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN",
}
SPEEDS = (14.0, 18.0, 22.0)
SEEDS = (1, 2, 3)
TURBULENCE = "B"
#: JONSWAP sea per wind speed: (Hs [m], Tp [s]), the defaults of WEIS 2.0's
#: ``DLC_driver.metocean_conditions`` (``weis/inputs/modeling_schema.yaml``: wind 4-24 m/s,
#: wave_height_NSS 1.10-4.52 m, wave_period_NSS 8.52-9.45 s); its 4 m/s entry (1.10 m,
#: 8.52 s) is the sea of ROSCO's shipped UMaineSemi SeaState file. WEIS's own IEA-15
#: UMaineSemi example uses a milder table (14/18/22 m/s: 1.34/1.86/2.62 m, 7.43/7.94/8.63 s).
SEA = {4.0: (1.10, 8.52), 6.0: (1.18, 8.31), 8.0: (1.32, 8.01), 10.0: (1.54, 7.65),
       12.0: (1.84, 7.44), 14.0: (2.19, 7.46), 16.0: (2.60, 7.64), 18.0: (3.06, 8.05),
       20.0: (3.62, 8.52), 22.0: (4.03, 8.99), 24.0: (4.52, 9.45)}
#: The 2-DOF engine's tower-base moment adds the rigid RNA and tower inertia and gravity
#: terms (approximate IEA-15 / VolturnUS-S values, as the simulation example: tower base
#: 15 m above SWL, RNA 1,017 t at the hub, tower 1,263 t at 71 m) to thrust x height, so
#: its DEL is comparable with OpenFAST's TwrBsMyt. [m, kg, kg, m]
TOWER = dict(tower_base_height=15.0, rna_mass=1.017e6, tower_mass=1.263e6,
             tower_cm_height=71.0)
GAMMA = 3.3
DURATION = 700.0
SKIP = 100.0
#: TurbSim fields are made this long whatever the flight length (one field per seed). [s]
FIELD_DURATION = 700.0
DT_OUT = 0.05
DECAY_SPEEDS = (12.0, 16.0, 20.0)
DECAY_OFFSET_DEG = 2.0
DECAY_DURATION = 200.0
#: Start of the decay fit window after release (the rotor and filter transients). [s]
DECAY_FIT_START = 5.0
DEL_M = 3.0


def waves_text(v, seed):
    hs, tp = SEA[float(v)]
    return f"jonswap:{hs:g},{tp:g},{GAMMA:g},seed={seed}"


def lin_files(v):
    """ROSCO's shipped linearizations of the UMaineSemi model at wind speed v (5..24 m/s)."""
    from fowt_tune.simulate.openfast_deck import rosco_example_model

    files = sorted((rosco_example_model().parent / "linearizations")
                   .glob(f"lin_{round(v) - 5:02d}.*.lin"))
    if not files:
        raise SystemExit(f"no linearization files for {v} m/s")
    return tuple(str(p) for p in files)


# ----------------------------------------------------------------------------- metrics

def metrics(data, *, skip=SKIP):
    """Campaign statistics of one turbulent flight (SI series of either engine).

    Parameters
    ----------
    data : pandas.DataFrame
        ``time`` [s], ``phi`` [rad], ``rotor_speed`` [rad/s], ``pitch`` [rad],
        ``power`` [W], ``tower_base_moment`` [N·m].
    skip : float
        Start-up left out. [s]

    Returns
    -------
    dict
        Platform-pitch std [deg], tower-base DEL (m=3, 1 Hz) [MN·m], rotor-speed std and
        max [rpm], mean power [MW], pitch travel [deg/h].
    """
    import numpy as np

    from fowt_tune.simulate.stats import damage_equivalent_load, pitch_travel

    d = data[data.time >= skip]
    t = d.time.to_numpy()
    rpm = d.rotor_speed.to_numpy() * 30 / math.pi
    return {
        "ptfm_pitch_std_deg": float(np.degrees(np.std(d.phi.to_numpy()))),
        "ptfm_pitch_max_deg": float(np.degrees(np.max(d.phi.to_numpy()))),
        "twr_del_MNm": float(damage_equivalent_load(d.tower_base_moment.to_numpy(),
                                                    t[-1] - t[0], m=DEL_M) / 1e6),
        "rotor_speed_std_rpm": float(np.std(rpm)),
        "rotor_speed_max_rpm": float(np.max(rpm)),
        "rotor_speed_min_rpm": float(np.min(rpm)),
        "power_mean_MW": float(np.mean(d.power.to_numpy()) / 1e6),
        "pitch_travel_deg_per_h": float(np.degrees(pitch_travel(t, d.pitch.to_numpy()))),
    }


def decay_metrics(data, *, start=DECAY_FIT_START):
    """Damping ratio [-] and frequency [rad/s] fitted to the platform pitch of a free decay."""
    from fowt_tune.simulate.decay import fit_damped_oscillation

    d = data[data.time >= start]
    zeta, nu = fit_damped_oscillation(d.time.to_numpy(), d.phi.to_numpy())
    return {"decay_zeta": float(zeta), "decay_nu_rad_s": float(nu)}


def _trace(data):
    return {"t": data.time.to_numpy()[::4].tolist(), "phi_deg":
            (data.phi.to_numpy()[::4] * 180 / math.pi).tolist()}


# ----------------------------------------------------------------------------- OpenFAST

def turbulent_task(setup, label, discon, wind_speed, seed, folder, wind_folder, skip):
    """The :func:`openfast_task` tuple of one turbulent flight in the campaign's wind and sea.

    Parameters
    ----------
    setup : FlightSetup
    label : str
    discon : Path or str
        The DISCON.IN flown.
    wind_speed : float
        Hub-height mean wind speed of the Kaimal field. [m/s]
    seed : int
        TurbSim and wave seed.
    folder : Path or str
        The flight's run folder.
    wind_folder : Path or str
        Where the TurbSim field is made or reused.
    skip : float
        Start of the statistics window. [s]

    Returns
    -------
    tuple
    """
    return ("turb", setup, label, str(discon),
            f"kaimal:{wind_speed:g},{TURBULENCE},seed={seed}", waves_text(wind_speed, seed),
            str(folder), wind_folder, skip)


def openfast_task(task):
    """One OpenFAST flight -> metrics (worker side). A turbulent flight first makes (or
    reuses) its TurbSim field, under a file lock: the tunings of one (wind speed, seed) share
    it.

    Parameters
    ----------
    task : tuple
        ``(kind, setup, label, discon, wind_text, waves_text, folder, wind_folder,
        skip [s])``.

    Returns
    -------
    dict
    """
    from fowt_tune.simulate.openfast_runs import fly_task

    kind, setup, label, discon, wind_text, wave_text, folder, wind_folder, skip = task
    bts = shared_wind_field(setup, wind_text, wind_folder)
    res = fly_task((setup, label, discon, wind_text, wave_text, folder, bts))
    out = {"wall_time": res["wall_time"], "folder": res["folder"]}
    out.update(flight_provenance(setup, discon, turbulent=wind_folder is not None))
    data = res["data"]
    if kind == "decay":
        out.update(decay_metrics(data))
        out["trace"] = _trace(data)
    else:
        out.update(metrics(data, skip=skip))
    return out


def shared_wind_field(setup, wind_text, wind_folder):
    """The TurbSim field of a turbulent flight, made or reused under a file lock (the
    flights of one wind speed and seed share it); None for a steady wind.

    Parameters
    ----------
    setup : fowt_tune.simulate.openfast_runs.FlightSetup
        The field lasts at least :data:`FIELD_DURATION` [s] (and the flight).
    wind_text : str
        The flight's wind (``kaimal:...``).
    wind_folder : str or Path or None
        Where the fields are kept (None: a steady wind).

    Returns
    -------
    str or None
        The ``.bts`` file.
    """
    import fcntl
    from dataclasses import replace

    from fowt_tune.simulate.openfast_runs import field_task

    if wind_folder is None:
        return None
    Path(wind_folder).mkdir(parents=True, exist_ok=True)
    lock = Path(wind_folder) / (wind_text.replace(":", "_").replace(",", "_") + ".lock")
    with open(lock, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        return field_task((replace(setup, duration=max(FIELD_DURATION, setup.duration)),
                           wind_text, wind_folder))


def flight_provenance(setup, discon, *, turbulent):
    """The provenance columns of one OpenFAST flight, recorded when it is flown.

    Parameters
    ----------
    setup : fowt_tune.simulate.openfast_runs.FlightSetup
    discon : str
        The DISCON.IN flown.
    turbulent : bool
        Record the TurbSim build as well.

    Returns
    -------
    dict
        :func:`fowt_tune.provenance.provenance` (commit, DISCON.IN sha256, OpenFAST version
        and sha256, package versions) with ``turbsim_version`` and ``turbsim_sha256``
        (empty for a steady-wind flight).
    """
    from fowt_tune.provenance import file_sha256, openfast_version, provenance
    from fowt_tune.simulate.openfast import find_openfast

    row = provenance(discon=discon, openfast=find_openfast(setup.openfast))
    row["turbsim_version"] = row["turbsim_sha256"] = ""
    if turbulent:
        from fowt_tune.simulate.turbsim import find_turbsim

        exe = find_turbsim(setup.turbsim)
        row["turbsim_version"] = openfast_version(str(exe))
        row["turbsim_sha256"] = file_sha256(exe)
    return row


def flight_order(turbulent, decays, n_speeds):
    """Tasks, result keys and result rows in flying order: the first seed at every wind speed
    (the tunings side by side, so a campaign cut short keeps paired comparisons), then the
    decays, then the other seeds.

    Parameters
    ----------
    turbulent, decays : list of (task, key, row)
        The turbulent flights (seed by seed, wind speed by wind speed, tuning by tuning) and
        the decays.
    n_speeds : int
        Wind speeds of the turbulent flights.

    Returns
    -------
    tasks, keys, rows : list
    """
    first = len(TUNINGS) * n_speeds
    order = turbulent[:first] + decays + turbulent[first:]
    return [t for t, _, _ in order], [k for _, k, _ in order], [r for _, _, r in order]


def run_openfast(rundir, matrix, *, workers=2, progress=print, collect=False):
    """Fly the OpenFAST matrix; rows of results.csv.

    Order: the two tunings of one wind speed side by side (a campaign cut short keeps paired
    comparisons); seed 1 at every wind speed, then the decays, then the other seeds.

    Parameters
    ----------
    rundir : Path
    matrix : dict
        ``speeds``, ``seeds``, ``duration``, ``skip``, ``decay_speeds``, ``decay_duration``.
    workers : int
        OpenFAST processes at once.
    progress : callable
    collect : bool
        Only read finished flights (the rest are reported ``not run``).

    Returns
    -------
    rows : list of dict
    traces : dict
    """
    from fowt_tune.parallel import map_tasks
    from fowt_tune.simulate.openfast_deck import rosco_example_model
    from fowt_tune.simulate.openfast_runs import FlightSetup

    model = str(rosco_example_model())
    rundir = Path(rundir).resolve()
    wind_folder = str(rundir / "openfast" / "wind")
    base = dict(model=model, case=str(CASE), dt_out=DT_OUT, minimal_outputs=True)
    dur, skip = matrix["duration"], matrix["skip"]
    turbulent, decays = [], []
    for s in matrix["seeds"]:
        for v in matrix["speeds"]:
            setup = FlightSetup(duration=dur, init_lin=lin_files(v), **base)
            hs, tp = SEA[v]
            for label, path in TUNINGS.items():
                key = f"turb_{label}_V{v:g}_s{s}_T{dur:g}"
                turbulent.append((turbulent_task(setup, label, path, v, s,
                                                 rundir / "openfast" / key, wind_folder, skip),
                                  key,
                                  dict(engine="openfast", kind="turbulent", tuning=label,
                                       wind_speed=v, seed=s, Hs=hs, Tp=tp, duration=dur,
                                       skip=skip)))
    for v in matrix["decay_speeds"]:
        setup = FlightSetup(duration=matrix["decay_duration"], phi0=DECAY_OFFSET_DEG,
                            init_lin=lin_files(v), **base)
        for label, path in TUNINGS.items():
            key = f"decay_{label}_V{v:g}_T{matrix['decay_duration']:g}"
            decays.append((("decay", setup, label, str(path), f"{v:g}", "none",
                            str(rundir / "openfast" / key), None, 0.0), key,
                           dict(engine="openfast", kind="decay", tuning=label, wind_speed=v,
                                seed=0, Hs=0.0, Tp=0.0, duration=matrix["decay_duration"],
                                skip=0.0)))
    tasks, keys, rows = flight_order(turbulent, decays, len(matrix["speeds"]))
    if collect:
        return _collect(rows, keys, rundir / "openfast" / "results")

    from fowt_tune.cli.progress import flight_line

    def report(r):
        progress(flight_line(r, "openfast", simulated=rows[r.index]["duration"]))

    out = map_tasks(openfast_task, tasks, workers=workers, processes=False, progress=report,
                    result_dir=rundir / "openfast" / "results", keys=keys)
    return _rows(rows, out)


def _collect(rows, keys, folder):
    """Rows from the finished flights' result files only."""
    import pickle

    from fowt_tune.parallel import TaskResult

    out = []
    for i, key in enumerate(keys):
        path = Path(folder) / f"{key}.pkl"
        if path.is_file():
            with open(path, "rb") as f:
                out.append(TaskResult(i, key, True, pickle.load(f)))
        else:
            out.append(TaskResult(i, key, False, None, "not run"))
    return _rows(rows, out)


def _rows(rows, out):
    traces = {}
    for row, r in zip(rows, out):
        row["status"] = "ok" if r.ok else "failed"
        if r.ok:
            value = dict(r.value)
            trace = value.pop("trace", None)
            row.update(value)
            if trace is not None:
                traces[(row["engine"], row["tuning"], row["wind_speed"])] = trace
        else:
            row["status"] = "not run" if r.error == "not run" else "failed"
            row["error"] = str(r.error).splitlines()[0] if r.error else ""
    return rows, traces


# ----------------------------------------------------------------------------- 2-DOF

def twodof_task(task):
    """One 2-DOF flight (ROSCO's libdiscon in the loop) -> metrics (worker side).

    Parameters
    ----------
    task : tuple
        ``(kind, label, discon, wind_text, waves_text, duration [s], phi0 [deg], skip [s])``.

    Returns
    -------
    dict
    """
    import time

    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.wamit import read_wamit_excitation
    from fowt_tune.simulate import environment as env
    from fowt_tune.simulate.model import FowtModel, Structure
    from fowt_tune.simulate.run import simulate

    kind, label, discon, wind_text, wave_text, duration, phi0, skip = task
    model = FowtModel.from_case(load_case(CASE), structure=Structure(**TOWER))
    excitation = read_wamit_excitation(WAMIT) if wave_text != "none" else None
    start = time.perf_counter()
    run = simulate(model, discon, env.parse_wind(wind_text), env.parse_waves(wave_text),
                   duration=duration, dt=0.01, excitation=excitation,
                   phi_offset=math.radians(phi0), timeout=7200.0)  # a loaded machine
    if not run.ok:
        raise RuntimeError(f"2-DOF simulation failed: {run.error}")
    data = run.data
    out = {"wall_time": time.perf_counter() - start}
    from fowt_tune.provenance import provenance

    out.update(provenance(discon=discon))
    if kind == "decay":
        out.update(decay_metrics(data))
        out["trace"] = _trace(data)
    else:
        out.update(metrics(data, skip=skip))
    return out


def run_twodof(rundir, matrix, *, workers=2, progress=print, collect=False):
    """The same matrix on the 2-DOF engine (same order as :func:`run_openfast`).

    Parameters
    ----------
    rundir : Path
    matrix : dict
    workers : int
    progress : callable
    collect : bool

    Returns
    -------
    rows : list of dict
    traces : dict
    """
    from fowt_tune.parallel import map_tasks

    rundir = Path(rundir).resolve()
    dur, skip, ddur = matrix["duration"], matrix["skip"], matrix["decay_duration"]
    turbulent, decays = [], []
    for s in matrix["seeds"]:
        for v in matrix["speeds"]:
            hs, tp = SEA[v]
            for label, path in TUNINGS.items():
                turbulent.append((
                    ("turb", label, str(path), f"kaimal:{v:g},{TURBULENCE},seed={s}",
                     waves_text(v, s), dur, 0.0, skip), f"turb_{label}_V{v:g}_s{s}_T{dur:g}",
                    dict(engine="2dof", kind="turbulent", tuning=label, wind_speed=v, seed=s,
                         Hs=hs, Tp=tp, duration=dur, skip=skip)))
    for v in matrix["decay_speeds"]:
        for label, path in TUNINGS.items():
            decays.append((("decay", label, str(path), f"{v:g}", "none", ddur,
                            DECAY_OFFSET_DEG, 0.0), f"decay_{label}_V{v:g}_T{ddur:g}",
                           dict(engine="2dof", kind="decay", tuning=label, wind_speed=v,
                                seed=0, Hs=0.0, Tp=0.0, duration=ddur, skip=0.0)))
    tasks, keys, rows = flight_order(turbulent, decays, len(matrix["speeds"]))
    if collect:
        return _collect(rows, keys, rundir / "2dof" / "results")

    from fowt_tune.cli.progress import flight_line

    def report(r):
        progress(flight_line(r, "2dof", simulated=rows[r.index]["duration"]))

    out = map_tasks(twodof_task, tasks, workers=workers, progress=report,
                    result_dir=rundir / "2dof" / "results", keys=keys)
    return _rows(rows, out)


# ----------------------------------------------------------------------------- main

def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rundir", type=Path, default=OUT / "runs")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--engines", default="openfast,2dof")
    parser.add_argument("--speeds", default=",".join(f"{v:g}" for v in SPEEDS))
    parser.add_argument("--seeds", type=int, default=len(SEEDS), help="seeds 1..N")
    parser.add_argument("--duration", type=float, default=DURATION, help="[s]")
    parser.add_argument("--skip", type=float, default=SKIP, help="start-up [s]")
    parser.add_argument("--decay-speeds", default=",".join(f"{v:g}" for v in DECAY_SPEEDS))
    parser.add_argument("--decay-duration", type=float, default=DECAY_DURATION, help="[s]")
    parser.add_argument("--twodof-duration", type=float, help="[s] (default: --duration)")
    parser.add_argument("--twodof-skip", type=float, help="[s] (default: --skip)")
    parser.add_argument("--twodof-speeds", help="(default: --speeds)")
    parser.add_argument("--twodof-seeds", type=int, help="(default: --seeds)")
    parser.add_argument("--part", action="append", default=[],
                        help="ENGINE:DURATION:SKIP:SPEEDS:SEEDS:DECAY_SPEEDS:DECAY_DURATION "
                             "(speeds '/'-separated; repeatable; replaces the options above)")
    parser.add_argument("--collect", action="store_true",
                        help="write the outputs from the finished flights only")
    args = parser.parse_args(argv)
    matrix = dict(speeds=[float(x) for x in args.speeds.split(",") if x],
                  seeds=list(range(1, args.seeds + 1)), duration=args.duration, skip=args.skip,
                  decay_speeds=[float(x) for x in args.decay_speeds.split(",") if x],
                  decay_duration=args.decay_duration)
    engines = [e.strip() for e in args.engines.split(",")]
    rows, traces = [], {}
    if args.part:
        for part in args.part:
            engine, dur, skip, speeds, seeds, dspeeds, ddur = part.split(":")
            m = dict(speeds=[float(x) for x in speeds.split("/") if x],
                     seeds=list(range(1, int(seeds) + 1)), duration=float(dur),
                     skip=float(skip), decay_speeds=[float(x) for x in dspeeds.split("/") if x],
                     decay_duration=float(ddur))
            run = run_openfast if engine == "openfast" else run_twodof
            r, t = run(args.rundir, m, workers=args.workers, collect=args.collect)
            rows += r
            traces.update(t)
        write_outputs(rows, traces, None)
        return
    if "openfast" in engines:
        r, t = run_openfast(args.rundir, matrix, workers=args.workers, collect=args.collect)
        rows += r
        traces.update(t)
    if "2dof" in engines:
        twodof = dict(matrix)
        if args.twodof_duration is not None:
            twodof["duration"] = args.twodof_duration
        if args.twodof_skip is not None:
            twodof["skip"] = args.twodof_skip
        if args.twodof_speeds is not None:
            twodof["speeds"] = [float(x) for x in args.twodof_speeds.split(",") if x]
        if args.twodof_seeds is not None:
            twodof["seeds"] = list(range(1, args.twodof_seeds + 1))
        r, t = run_twodof(args.rundir, twodof, workers=args.workers, collect=args.collect)
        rows += r
        traces.update(t)
    write_outputs(rows, traces, matrix)


#: Turbulent metrics of the summary: column -> (target kind, limit). "lower": recommended
#: below ROSCO; "rel_max": recommended/ROSCO - 1 <= limit; "abs_rel": |ratio - 1| <= limit;
#: None: reported only.
TARGETS = {
    "ptfm_pitch_std_deg": ("lower", 0.0),
    "twr_del_MNm": ("lower", 0.0),
    "rotor_speed_std_rpm": ("rel_max", 0.10),
    "rotor_speed_max_rpm": ("rel_max", 0.02),
    "power_mean_MW": ("abs_rel", 0.005),
    "pitch_travel_deg_per_h": (None, None),
    "ptfm_pitch_max_deg": (None, None),
    "rotor_speed_min_rpm": (None, None),
}


def summarize(results):
    """Per engine and wind speed: seed means of both tunings, the change and the target.

    Parameters
    ----------
    results : pandas.DataFrame
        results.csv.

    Returns
    -------
    pandas.DataFrame
        One row per (engine, kind, wind speed, metric): ``rosco``, ``recommended``,
        ``change`` (recommended/rosco - 1), ``target``, ``met``, ``seeds``.
    """
    import numpy as np
    import pandas as pd

    ok = results[results.status == "ok"]
    rows = []
    for (engine, kind, dur, v), g in ok.groupby(["engine", "kind", "duration", "wind_speed"],
                                                sort=True):
        # paired: only seeds flown by both tunings
        seeds = sorted(set(g[g.tuning == "rosco"].seed) & set(g[g.tuning == "recommended"].seed))
        g = g[g.seed.isin(seeds)]
        if not seeds:
            continue
        metrics_ = (list(TARGETS) if kind == "turbulent" else ["decay_zeta", "decay_nu_rad_s"])
        for m in metrics_:
            ros = float(g[g.tuning == "rosco"][m].mean())
            rec = float(g[g.tuning == "recommended"][m].mean())
            change = rec / ros - 1 if ros != 0 else np.nan
            kind_, limit = TARGETS.get(m, (None, None))
            if kind_ == "lower":
                target, met = "lower than ROSCO", rec < ros
            elif kind_ == "rel_max":
                target, met = f"<= +{limit:.0%}", change <= limit
            elif kind_ == "abs_rel":
                target, met = f"within {limit:.1%}", abs(change) <= limit
            else:
                target, met = "reported", None
            rows.append(dict(engine=engine, kind=kind, duration=dur,
                             skip=float(g.skip.iloc[0]), wind_speed=v, metric=m, rosco=ros,
                             recommended=rec, change=change, target=target,
                             met="" if met is None else ("yes" if met else "NO"),
                             seeds=len(seeds)))
    return pd.DataFrame(rows)


def winners(summary):
    """Per engine and wind speed: which tuning has the lower platform-pitch std and DEL."""
    out = {}
    turb = summary[summary.kind == "turbulent"]
    for (engine, dur, v), g in turb.groupby(["engine", "duration", "wind_speed"]):
        g = g.set_index("metric")
        out[engine, dur, v] = {m: ("recommended" if g.loc[m, "recommended"] < g.loc[m, "rosco"]
                              else "rosco") for m in ("ptfm_pitch_std_deg", "twr_del_MNm")}
    return out


def write_outputs(rows, traces, matrix):
    """results.csv, summary.csv and the plots (see the module docstring)."""
    import pandas as pd

    OUT.mkdir(parents=True, exist_ok=True)
    results = pd.DataFrame(rows)
    results = results.drop(columns=[c for c in ("folder",) if c in results])
    results.to_csv(OUT / "results.csv", index=False, float_format="%.6g")
    summary = summarize(results)
    summary.to_csv(OUT / "summary.csv", index=False, float_format="%.6g")
    if (summary.kind == "turbulent").any():
        plot_metrics(summary, OUT / "turbulent_metrics.png")
    if traces:
        plot_decays(traces, OUT / "free_decays.png")
    print(markdown(summary))
    for key, w in winners(summary).items():
        print(key, w)


def markdown(summary):
    """The README's tables: per engine and wind speed, both tunings and the target."""
    fmt = {"ptfm_pitch_std_deg": "{:.3f}", "twr_del_MNm": "{:.1f}",
           "rotor_speed_std_rpm": "{:.3f}", "rotor_speed_max_rpm": "{:.2f}",
           "power_mean_MW": "{:.3f}", "pitch_travel_deg_per_h": "{:.0f}",
           "ptfm_pitch_max_deg": "{:.2f}", "rotor_speed_min_rpm": "{:.2f}",
           "decay_zeta": "{:.3f}", "decay_nu_rad_s": "{:.4f}"}
    lines = []
    for (engine, kind, dur), g in summary.groupby(["engine", "kind", "duration"], sort=False):
        window = (f"statistics over {g.skip.iloc[0]:g}-{dur:g} s" if kind == "turbulent"
                  else f"{dur:g} s")
        lines += ["", f"**{engine}, {kind}, {window}**", "",
                  "| wind [m/s] | seeds | metric | ROSCO shipped | recommended | change | "
                  "target | met |", "|---|---|---|---|---|---|---|---|"]
        for _, r in g.sort_values(["wind_speed"], kind="stable").iterrows():
            f = fmt.get(r.metric, "{:.4g}")
            lines.append(f"| {r.wind_speed:g} | {r.seeds} | {LABELS.get(r.metric, EXTRA_LABELS.get(r.metric, r.metric))} | "
                         f"{f.format(r.rosco)} | {f.format(r.recommended)} | "
                         f"{r.change:+.1%} | {r.target} | {r.met} |")
    return "\n".join(lines)


LABELS = {"ptfm_pitch_std_deg": "platform pitch std [deg]",
          "twr_del_MNm": "tower-base DEL m=3 [MN.m]",
          "rotor_speed_std_rpm": "rotor speed std [rpm]",
          "rotor_speed_max_rpm": "rotor speed max [rpm]",
          "power_mean_MW": "mean power [MW]",
          "pitch_travel_deg_per_h": "pitch travel [deg/h]"}
#: Table-only labels.
EXTRA_LABELS = {"ptfm_pitch_max_deg": "platform pitch max [deg]",
                "rotor_speed_min_rpm": "rotor speed min [rpm]",
                "decay_zeta": "decay damping ratio [-]",
                "decay_nu_rad_s": "decay frequency [rad/s]"}


def plot_metrics(summary, path):
    """Bars of each turbulent metric per wind speed, both tunings, both engines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    turb = summary[summary.kind == "turbulent"]
    groups = sorted({(e, d, k) for e, d, k in zip(turb.engine, turb.duration, turb.skip)},
                    key=lambda x: (x[0] != "openfast", x[1]))
    fig, axes = plt.subplots(len(groups), len(LABELS), figsize=(3.2 * len(LABELS),
                                                                3.0 * len(groups)),
                             squeeze=False)
    for i, (engine, dur, skip) in enumerate(groups):
        for j, (m, label) in enumerate(LABELS.items()):
            ax = axes[i, j]
            g = turb[(turb.engine == engine) & (turb.duration == dur)
                     & (turb.metric == m)].sort_values("wind_speed")
            x = np.arange(len(g))
            ax.bar(x - 0.2, g.rosco, 0.4, label="ROSCO 2.10.6 shipped", color="0.6")
            ax.bar(x + 0.2, g.recommended, 0.4, label="fowt-tune recommended", color="C0")
            for xi, met in zip(x, g.met):
                if met:
                    ax.annotate("ok" if met == "yes" else "miss", (xi + 0.2, 0),
                                xytext=(0, 2), textcoords="offset points", ha="center",
                                fontsize=7, color="k" if met == "yes" else "C3")
            ax.set_xticks(x, [f"{v:g}" for v in g.wind_speed])
            ax.set_title(f"{engine} {skip:g}-{dur:g} s: {label}", fontsize=8)
            ax.set_xlabel("wind speed [m/s]", fontsize=8)
            ax.tick_params(labelsize=7)
            if m in ("power_mean_MW", "rotor_speed_max_rpm") and len(g):
                lo = min(g.rosco.min(), g.recommended.min())
                ax.set_ylim(lo * 0.95, max(g.rosco.max(), g.recommended.max()) * 1.01)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_decays(traces, path):
    """Platform pitch of the free decays, both tunings, per engine and wind speed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    engines = [e for e in ("openfast", "2dof") if any(k[0] == e for k in traces)]
    speeds = sorted({k[2] for k in traces})
    fig, axes = plt.subplots(len(engines), len(speeds), figsize=(4 * len(speeds),
                                                                 2.8 * len(engines)),
                             squeeze=False, sharex=True)
    for i, engine in enumerate(engines):
        for j, v in enumerate(speeds):
            ax = axes[i, j]
            for tuning, color in (("rosco", "0.4"), ("recommended", "C0")):
                tr = traces.get((engine, tuning, v))
                if tr is not None:
                    ax.plot(tr["t"], tr["phi_deg"], color=color, lw=1, label=tuning)
            ax.set_title(f"{engine}, {v:g} m/s, steady wind, still water", fontsize=8)
            ax.set_ylabel("platform pitch [deg]", fontsize=8)
            ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
