"""OpenFAST comparisons of fowt-tune's tunings on the other turbines (issue 35): the NREL 5 MW
on the OC3-Hywind spar and the IEA-22-280-RWT on its semi-submersible, with the method of
the IEA-15 campaign (benchmarks/bench_openfast_campaign.py, whose flight task, statistics,
sea table and provenance this script uses).

Slow (hours of one core); CI does not run it. Run on demand::

    FOWT_TUNE_OPENFAST=/path/to/openfast FOWT_TUNE_TURBSIM=/path/to/turbsim \\
        python benchmarks/bench_openfast_turbines.py oc3 [--rundir DIR] [--workers 1]
    python benchmarks/bench_openfast_turbines.py iea22 ...
    python benchmarks/bench_openfast_turbines.py oc3 --collect     # tables from what flew
    python benchmarks/bench_openfast_turbines.py iea22 --linearize 14,18   # .lin files

It writes ``examples/<turbine>/openfast/{results.csv, summary.csv, tables.md, *.png}``
(``tables.md`` is what the README there quotes; tests/test_turbine_campaigns.py checks it
against summary.csv and summary.csv against results.csv). Run folders and per-flight
result files go to ``--rundir`` (default ``examples/<turbine>/openfast/runs``, ignored by
git): a rerun resumes from them. Flights are the tool's own OpenFAST engine
(:func:`fowt_tune.simulate.openfast_runs.fly_task`, what ``fowt-tune simulate --engine
openfast`` runs) on :func:`fowt_tune.parallel.map_tasks` (Dask or a process pool; one
OpenFAST process per worker).

Matrix per turbine (:data:`TURBINES`): DLC-1.2-like flights at 14, 18, 22 m/s, IEC Kaimal
class B seeds 1-3 (TurbSim), JONSWAP sea of the IEA-15 campaign's table, 700 s (the OC3
spar: 400 s), statistics from 100 s; free decays (steady wind, still water, platform pitch released 2 deg above
its steady tilt, 200 s) at 12, 16, 20 m/s. Flights start from the case's steady operating
point (rotor speed, blade pitch, platform pitch) with the platform surged to the static
equilibrium of the MoorDyn lines under that point's thrust (MoorPy), so no slow surge
transient enters the statistics (these models ship no linearization to start from).
``--collect`` also reads each flown run folder's OpenFAST and ROSCO debug outputs for the
operating state it ran (mean pitch, rotor speed, power, ROSCO's wind estimate, how often the
speed PI sat at the file's minimum pitch) beside the model's trim (:func:`add_trim_columns`).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import bench_openfast_campaign as campaign  # noqa: E402

EXAMPLES = ROOT / "examples"


@dataclass(frozen=True)
class Turbine:
    """One turbine's comparison.

    Attributes
    ----------
    name : str
    folder : Path
        The example folder (outputs go to ``folder/openfast``).
    model : Path
        The OpenFAST ``.fst`` flown.
    case : Path
        The fowt-tune case (steady initial state).
    tunings : dict
        Label -> DISCON.IN, the reference first.
    speeds, seeds, decay_speeds : tuple
    duration : float
        Turbulent flights. [s]
    dt : float or None
        OpenFAST step (None: the model's). [s]
    model_note : str
        What the flown model changes against the published one.
    """

    name: str
    folder: Path
    model: Path
    case: Path
    tunings: dict
    speeds: tuple = (14.0, 18.0, 22.0)
    seeds: tuple = (1, 2, 3)
    decay_speeds: tuple = (12.0, 16.0, 20.0)
    duration: float = 700.0
    dt: float | None = None
    model_note: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def out(self) -> Path:
        return self.folder / "openfast"

    @property
    def reference(self) -> str:
        return next(iter(self.tunings))


OC3 = EXAMPLES / "nrel5mw_oc3spar"
IEA22 = EXAMPLES / "iea22_semi"
TURBINES = {
    "oc3": Turbine(
        name="NREL 5 MW on the OC3-Hywind spar", folder=OC3,
        model=OC3 / "model_coarse" / "NREL5MW_OC3Spar" / "NREL5MW_OC3Spar.fst",
        case=OC3 / "case.yaml",
        tunings={"toolbox_slow_fl": OC3 / "ROSCO_toolbox_slow_Fl_DISCON.IN",
                 "recommended": ROOT / "schedules" / "oc3_recommended" / "DISCON.IN",
                 "toolbox": OC3 / "ROSCO_toolbox_DISCON.IN",
                 "toolbox_fl": OC3 / "ROSCO_toolbox_Fl_DISCON.IN"},
        model_note="HydroDyn members divided every 4 m instead of 0.5 m (drag only: the "
                   "potential flow is WAMIT's)",
        # 400 s (statistics over 100-400 s), not the IEA-15 campaign's 700 s: ~600 s of CPU
        # per flight, so that the comparisons of one seed fit a shared 2-core machine
        duration=400.0,
        # the unstable case is flown to show it oscillates: one seed is enough
        extra={"seeds": {"toolbox": (1,), "toolbox_fl": ()}}),
    "iea22": Turbine(
        name="IEA-22-280-RWT on its semi-submersible", folder=IEA22,
        model=IEA22 / "model_coarse" / "IEA-22-280-RWT-Semi" / "IEA-22-280-RWT-Semi.fst",
        case=IEA22 / "case.yaml",
        tunings={"shipped": IEA22 / "IEA-22-280-RWT-Semi_DISCON.IN",
                 "recommended": ROOT / "schedules" / "iea22_recommended" / "DISCON.IN"},
        model_note="HydroDyn members divided every 2 m instead of 0.5 m (drag only: the "
                   "potential flow is WAMIT's)"),
}
DECAY_OFFSET_DEG = campaign.DECAY_OFFSET_DEG
DECAY_DURATION = 200.0


# ----------------------------------------------------------------------------- initial state

def steady_state(turbine: Turbine, discon, wind_speed, *, phi_offset_deg=0.0):
    """The case's steady operating point with the surge of the moored static equilibrium.

    Parameters
    ----------
    turbine : Turbine
    discon : str or Path
    wind_speed : float
        [m/s]
    phi_offset_deg : float
        Added platform pitch (free decay). [deg]

    Returns
    -------
    fowt_tune.simulate.openfast_deck.InitialState
    """
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.simulate.model import FowtModel
    from fowt_tune.simulate.openfast_deck import InitialState
    from fowt_tune.simulate.run import initial_state

    model = FowtModel.from_case(load_case(turbine.case))
    point = initial_state(model, read_discon(discon), float(wind_speed),
                          phi_offset=math.radians(phi_offset_deg))
    return InitialState(rotor_speed=float(point.rotor_speed), pitch=float(point.pitch),
                        phi=float(point.phi),
                        surge=moored_surge(*mooring_of(turbine.model), float(point.thrust),
                                           pitch=float(point.phi)))


def mooring_of(fst):
    """The MoorDyn file of an OpenFAST model and its water depth [m]."""
    from fowt_tune.readers.openfast_model import read_model, resolve

    vt = read_model(fst)
    return resolve(Path(fst).parent, vt["Fst"]["MooringFile"]), float(vt["Fst"]["WtrDpth"])


def moored_surge(moordyn, depth, thrust, *, pitch=0.0) -> float:
    """Surge of the platform reference point where the MoorDyn lines hold ``thrust`` with the
    platform pitched by ``pitch``. [m]

    Parameters
    ----------
    moordyn : Path
        A MoorDyn v2 input file (:func:`mooring_of`).
    depth : float
        Water depth. [m]
    thrust : float
        Steady rotor thrust. [N]
    pitch : float
        Platform pitch, positive nose-down (the fairleads below move upwind). [rad]
    """
    import contextlib
    import io

    from scipy.optimize import brentq

    from fowt_tune.inputs.openfast_model import moored_body

    system, body = moored_body(moordyn, depth)
    with contextlib.redirect_stdout(io.StringIO()):
        def force(x):
            body.setPosition([x, 0, 0, 0, pitch, 0])
            system.solveEquilibrium()
            return float(body.getForces(lines_only=True)[0]) + thrust

        return float(brentq(force, 0.0, 200.0, xtol=1e-3))


def moordyn_tables(path) -> dict:
    """The LINE TYPES, POINTS and LINES tables of a MoorDyn v2 input file.

    Parameters
    ----------
    path : Path

    Returns
    -------
    dict
        Section name (``LINE TYPES``, ``POINTS``, ``LINES``) -> list of dict (column name ->
        text), the units row skipped.
    """
    tables, name, head, skip = {}, None, None, 0
    for text in Path(path).read_text().splitlines():
        if text.lstrip().startswith("---"):
            title = text.strip("- \t").upper()
            name = next((k for k in ("LINE TYPES", "POINTS", "LINES") if title == k
                         or title.startswith(k + " ")), None)
            head, skip = None, 0
            continue
        if name is None or not text.strip():
            continue
        if head is None:
            head, skip = text.split(), 1
            tables[name] = []
        elif skip:
            skip = 0          # the units row
        else:
            tables[name].append(dict(zip(head, text.split())))
    return tables


def map_from_moordyn(moordyn, depth) -> str:
    """A MAP++ input file with the lines of a MoorDyn v2 file, quasi-static (what OpenFAST's
    linearization of a floater needs: MoorDyn's line states make it take hours).

    Each line keeps its type (diameter, mass per length in air, axial stiffness), anchor,
    fairlead and unstretched length; MAP++ neglects the lines' drag and inertia and adds
    seabed friction (CB 1, as ROSCO's IEA-15 MAP file).

    Parameters
    ----------
    moordyn : Path
    depth : float
        Water depth. [m]

    Returns
    -------
    str
    """
    t = moordyn_tables(moordyn)
    kinds = {"fixed": "fix", "anchor": "fix", "vessel": "Vessel", "coupled": "Vessel",
             "body1": "Vessel"}
    out = ["---------------------- LINE DICTIONARY ---------------------------------------",
           "LineType     Diam     MassDenInAir    EA        CB   CIntDamp  Ca   Cdn  Cdt",
           "(-)          (m)      (kg/m)         (N)       (-)   (Pa-s)   (-)  (-)  (-)"]
    for r in t["LINE TYPES"]:
        out.append(f"{r['Name']}  {float(r['Diam']):.6g}  {float(r['MassDen']):.8g}  "
                   f"{float(r['EA']):.8g}  1.0  0  0  0  0")
    out += ["---------------------- NODE PROPERTIES ---------------------------------------",
            "Node Type       X        Y        Z      M     B     FX    FY    FZ",
            "(-)  (-)       (m)      (m)      (m)    (kg)  (m^3)  (N)   (N)   (N)"]
    for r in t["POINTS"]:
        kind = kinds.get(r["Attachment"].lower())
        if kind is None:
            raise ValueError(f"{moordyn}: point {r['ID']} is {r['Attachment']}: only anchors "
                             "and fairleads (fixed, vessel) convert to MAP++")
        z = "depth" if kind == "fix" and abs(float(r["Z"]) + depth) < 1e-6 else r["Z"]
        out.append(f"{r['ID']}  {kind}  {r['X']}  {r['Y']}  {z}  0  0  0  0  0")
    out += ["---------------------- LINE PROPERTIES ---------------------------------------",
            "Line   LineType  UnstrLen    NodeAnch  NodeFair  Flags",
            "(-)      (-)       (m)         (-)       (-)       (-)"]
    for r in t["LINES"]:
        out.append(f"{r['Line']}  {r['LineType']}  {r['UnstrLen']}  {r['AttachA']}  "
                   f"{r['AttachB']}")
    out += ["---------------------- SOLVER OPTIONS-----------------------------------------",
            "Option", "(-)", "help", "outer_tol 1e-5", ""]
    return "\n".join(out)


# ----------------------------------------------------------------------------- flights

def flight_task(task):
    """One flight (worker side): ``(turbine key, kind, label, discon, wind text, waves text,
    folder, wind folder, skip, duration, phi0 [deg], dt)`` -> metrics and provenance."""
    import resource

    from fowt_tune.simulate.executables import OpenFastError
    from fowt_tune.simulate.openfast_runs import FlightSetup, fly_task

    key, kind, label, discon, wind_text, wave_text, folder, wind_folder, skip, duration, \
        phi0, dt = task
    t = TURBINES[key]
    speed = float(wind_text.split(":")[-1].split(",")[0])
    setup = FlightSetup(model=str(t.model), case=str(t.case), duration=duration, dt=dt,
                        dt_out=campaign.DT_OUT, minimal_outputs=True,
                        initial=steady_state(t, discon, speed, phi_offset_deg=phi0))
    bts = campaign.shared_wind_field(setup, wind_text, wind_folder)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    try:
        res = fly_task((setup, label, discon, wind_text, wave_text, folder, bts))
    except OpenFastError as exc:
        # an unstable tuning may end the flight (OpenFAST stops at a tower strike): its
        # record up to there is the evidence
        res = _partial(setup, folder, exc)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # OpenFAST's CPU time (one flight at a time per worker process: --workers 1)
    out = {"wall_time": res["wall_time"], "stopped_at": res.get("stopped_at", ""),
           "cpu_time": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)}
    out.update(campaign.flight_provenance(setup, discon, turbulent=wind_folder is not None))
    data = res["data"]
    if kind == "decay":
        out.update(campaign.decay_metrics(data))
        out["trace"] = campaign._trace(data)
    else:
        stopped = out["stopped_at"]
        if stopped != "" and stopped < skip + 200.0:
            skip = stopped / 3.0   # a flight that stopped early: its statistics from there
        out.update(campaign.metrics(data, skip=skip))
        out["oscillation"] = oscillation(data, skip=skip)
        out["statistics_from"] = skip
    return out


def _partial(setup, folder, exc):
    """The time series of a flight OpenFAST stopped, when it wrote one (else re-raise)."""
    from fowt_tune.readers.openfast_output import read_outb

    outb = Path(folder) / Path(setup.model).parent.name / (Path(setup.model).stem + ".outb")
    if not outb.is_file():
        raise exc
    data = read_outb(outb)
    data = data[data.time <= data.time.iloc[-1]]
    return {"data": data, "wall_time": float("nan"),
            "stopped_at": float(data.time.iloc[-1])}


def oscillation(data, *, skip):
    """Platform-pitch std of the last 200 s over that of the 200 s after ``skip`` [-]: above 1
    a growing oscillation."""
    import numpy as np

    d = data[data.time >= skip]
    t = d.time.to_numpy()
    late = d.phi.to_numpy()[t >= t[-1] - 200.0]
    early = d.phi.to_numpy()[t < t[0] + 200.0]
    return float(np.std(late) / np.std(early)) if np.std(early) > 0 else float("nan")


def plan(turbine_key, rundir, *, duration=None, skip=100.0, tunings=None, kinds=None,
         speeds=None, seeds=None):
    """The flights in flying order: seed 1 at every wind speed, the decays, the other seeds;
    the tunings of one (speed, seed) side by side.

    ``tunings`` (labels), ``kinds`` (``turbulent``, ``decay``), ``speeds`` [m/s] and
    ``seeds`` select part of the matrix (None: all); the run keys stay those of the whole
    matrix, so selections resume and collect together."""
    t = TURBINES[turbine_key]
    duration = t.duration if duration is None else duration
    labels = list(tunings or t.tunings)
    rundir = Path(rundir).resolve()
    wind_folder = str(rundir / "wind")
    first, later, decays = [], [], []
    seeds_of = t.extra.get("seeds", {})
    for s in t.seeds:
        for v in t.speeds:
            hs, tp = campaign.SEA[v]
            for label in labels:
                if s not in seeds_of.get(label, t.seeds):
                    continue
                key = f"turb_{label}_V{v:g}_s{s}_T{duration:g}"
                item = ((turbine_key, "turb", label, str(t.tunings[label]),
                         f"kaimal:{v:g},{campaign.TURBULENCE},seed={s}",
                         campaign.waves_text(v, s), str(rundir / key), wind_folder, skip,
                         duration, 0.0, t.dt), key,
                        dict(engine="openfast", turbine=turbine_key, kind="turbulent",
                             tuning=label,
                             wind_speed=v, seed=s, Hs=hs, Tp=tp, duration=duration,
                             skip=skip))
                (first if s == t.seeds[0] else later).append(item)
    for v in t.decay_speeds:
        for label in labels:
            key = f"decay_{label}_V{v:g}_T{DECAY_DURATION:g}"
            decays.append(((turbine_key, "decay", label, str(t.tunings[label]), f"{v:g}",
                            "none", str(rundir / key), None, 0.0, DECAY_DURATION,
                            DECAY_OFFSET_DEG, t.dt), key,
                           dict(engine="openfast", turbine=turbine_key, kind="decay",
                                tuning=label,
                                wind_speed=v, seed=0, Hs=0.0, Tp=0.0,
                                duration=DECAY_DURATION, skip=0.0)))
    items = first + decays + later
    return [x for x in items
            if (kinds is None or x[2]["kind"] in kinds)
            and (speeds is None or x[2]["wind_speed"] in speeds)
            and (seeds is None or x[2]["kind"] == "decay" or x[2]["seed"] in seeds)]


def run(turbine_key, rundir, *, workers=1, collect=False, scheduler=None, progress=print,
        **kwargs):
    """Fly (or only collect) the plan; rows of results.csv and the decay traces."""
    from fowt_tune.parallel import map_tasks

    items = plan(turbine_key, rundir, **kwargs)
    tasks, keys, rows = ([x[0] for x in items], [x[1] for x in items],
                         [dict(x[2]) for x in items])
    results = Path(rundir) / "results"
    if collect:
        return campaign._collect(rows, keys, results)

    def report(r):
        progress(f"{turbine_key} {r.key}: {'ok' if r.ok else 'FAILED ' + str(r.error)[:300]}"
                 f"{' (resumed)' if getattr(r, 'resumed', False) else ''}")

    out = map_tasks(flight_task, tasks, workers=workers, processes=False, progress=report,
                    result_dir=results, keys=keys, scheduler=scheduler, backend="dask")
    return campaign._rows(rows, out)


# ----------------------------------------------------------------------------- linearizations

def linearize(turbine_key, wind_speeds, rundir, *, aero="quasi-steady", settle=20.0,
              progress=print):
    """OpenFAST linearizations of the flown model with the engine of ``fowt-tune linearize``
    (:func:`fowt_tune.simulate.linearize.linearize_task`): MAP++'s quasi-static lines in
    place of MoorDyn (:func:`map_from_moordyn`), no trim (``trim="initial"``): started at
    the reference tuning's steady point (:func:`steady_state`) and linearized over one rotor
    revolution after ``settle`` seconds.

    Parameters
    ----------
    turbine_key : str
    wind_speeds : iterable of float
        [m/s]
    rundir : Path
        Run folders ``rundir/linearize/<aero>/V<speed>`` (one done before is kept).
    aero : str
        Aerodynamic setting (:data:`fowt_tune.simulate.linearize.AERO_SETTINGS`).
    settle : float
        [s]
    progress : callable

    Returns
    -------
    list of dict
        Per wind speed: ``wind_speed``, ``files`` (the ``.lin`` paths), ``cpu_time`` (OpenFAST's
        user + system CPU time [s], 0 for a folder done before).
    """
    import resource

    from fowt_tune.simulate.linearize import LinearizationSetup, linearize_task

    t = TURBINES[turbine_key]
    base = Path(rundir).resolve() / "linearize" / aero
    base.mkdir(parents=True, exist_ok=True)
    mapfile = base / "MAP.dat"
    mapfile.write_text(map_from_moordyn(*mooring_of(t.model)))
    setup = LinearizationSetup(model=str(t.model), aero=aero, mooring=str(mapfile),
                               trim="initial", settle=settle)
    out = []
    for v in wind_speeds:
        folder = base / f"V{v:g}"
        done = sorted(folder.glob(f"*/{t.model.stem}.*.lin"))
        if len(done) >= setup.azimuths:
            progress(f"{turbine_key} linearization at {v:g} m/s: done before")
            out.append(dict(wind_speed=v, files=[str(f) for f in done], cpu_time=0.0))
            continue
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        files = linearize_task((setup, float(v), str(folder),
                                steady_state(t, t.tunings[t.reference], v)))
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        progress(f"{turbine_key} linearization at {v:g} m/s: {len(files)} .lin files, "
                 f"{cpu:.0f} s of CPU")
        out.append(dict(wind_speed=v, files=files, cpu_time=cpu))
    return out


# ----------------------------------------------------------------------------- tables

def summarize(results, reference):
    """Per kind, wind speed and tuning: seed means over the seeds flown by the tuning and
    the reference, the change against the reference and the campaign's target.

    Parameters
    ----------
    results : pandas.DataFrame
        results.csv.
    reference : str
        The reference tuning's label.

    Returns
    -------
    pandas.DataFrame
        Rows (kind, duration, skip, wind_speed, tuning, metric, reference, value, change,
        target, met, seeds).
    """
    import numpy as np
    import pandas as pd

    ok = results[results.status == "ok"]
    rows = []
    for (kind, dur, v), g in ok.groupby(["kind", "duration", "wind_speed"], sort=True):
        ref = g[g.tuning == reference]
        for tuning in [t for t in dict.fromkeys(g.tuning) if t != reference]:
            mine = g[g.tuning == tuning]
            seeds = sorted(set(ref.seed) & set(mine.seed))
            if not seeds:
                continue
            metrics = (list(campaign.TARGETS) + ["oscillation"] if kind == "turbulent"
                       else ["decay_zeta", "decay_nu_rad_s"])
            for m in metrics:
                a = float(ref[ref.seed.isin(seeds)][m].mean())
                b = float(mine[mine.seed.isin(seeds)][m].mean())
                change = b / a - 1 if a != 0 else np.nan
                target_kind, limit = campaign.TARGETS.get(m, (None, None))
                if target_kind == "lower":
                    target, met = f"lower than {reference}", b < a
                elif target_kind == "rel_max":
                    target, met = f"<= +{limit:.0%}", change <= limit
                elif target_kind == "abs_rel":
                    target, met = f"within {limit:.1%}", abs(change) <= limit
                else:
                    target, met = "reported", None
                rows.append(dict(kind=kind, duration=dur, skip=float(g.skip.iloc[0]),
                                 wind_speed=v, tuning=tuning, metric=m, reference=a,
                                 value=b, change=change, target=target,
                                 met="" if met is None else ("yes" if met else "NO"),
                                 seeds=len(seeds)))
    return pd.DataFrame(rows)


LABELS = {**campaign.LABELS, **campaign.EXTRA_LABELS,
          "oscillation": "pitch std, last 200 s / first 200 s [-]"}
FORMATS = {"ptfm_pitch_std_deg": "{:.3f}", "twr_del_MNm": "{:.2f}",
           "rotor_speed_std_rpm": "{:.3f}", "rotor_speed_max_rpm": "{:.2f}",
           "power_mean_MW": "{:.3f}", "pitch_travel_deg_per_h": "{:.0f}",
           "ptfm_pitch_max_deg": "{:.2f}", "rotor_speed_min_rpm": "{:.2f}",
           "decay_zeta": "{:.3f}", "decay_nu_rad_s": "{:.4f}", "oscillation": "{:.2f}"}


def markdown(summary, reference):
    """tables.md: one table per (kind, tuning), from summary.csv alone."""
    lines = []
    for (kind, dur, tuning), g in summary.groupby(["kind", "duration", "tuning"], sort=False):
        window = (f"statistics over {g.skip.iloc[0]:g}-{dur:g} s" if kind == "turbulent"
                  else f"{dur:g} s")
        lines += ["", f"**{tuning} against {reference}, {kind}, {window}**", "",
                  f"| wind [m/s] | seeds | metric | {reference} | {tuning} | change | target "
                  "| met |", "|---|---|---|---|---|---|---|---|"]
        for _, r in g.sort_values(["wind_speed"], kind="stable").iterrows():
            f = FORMATS.get(r.metric, "{:.4g}")
            lines.append(f"| {r.wind_speed:g} | {r.seeds} | {LABELS.get(r.metric, r.metric)} | "
                         f"{f.format(r.reference)} | {f.format(r.value)} | {r.change:+.1%} | "
                         f"{r.target} | {r.met if isinstance(r.met, str) else ''} |")
    return "\n".join(lines).lstrip("\n") + "\n"


README_BEGIN = ("<!-- bench_openfast_turbines: begin (generated from openfast/results.csv and "
                "openfast/summary.csv by benchmarks/bench_openfast_turbines.py TURBINE "
                "--collect) -->")
README_END = "<!-- bench_openfast_turbines: end -->"
#: Window at the start and at the end of a free decay whose platform-pitch range is reported. [s]
DECAY_WINDOW = 50.0


def model_damping(turbine_key, tuning, wind_speed):
    """The linear model's platform mode of a tuning at one wind speed: ``fowt-tune check FILE
    --case CASE``'s coupled loop (ROSCO's loop with the file's gains and filters).

    Returns
    -------
    zeta : float
        ``zeta_plt_coupled``. [-]
    nu : float
        ``nu_plt_coupled``. [rad/s]
    """
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import verify_discon

    t = TURBINES[turbine_key]
    path = t.tunings[tuning]
    columns, _ = verify_discon(read_discon(path), load_case(t.case), path=path,
                               as_frame=False)
    at = [float(v) for v in columns["wind_speed"]].index(float(wind_speed))
    return float(columns["zeta_plt_coupled"][at]), float(columns["nu_plt_coupled"][at])


def pitch_ranges(trace, window=DECAY_WINDOW):
    """Peak-to-peak platform pitch of a decay trace over its first and its last ``window``
    seconds. [deg]"""
    import numpy as np

    t, phi = np.asarray(trace["t"], float), np.asarray(trace["phi_deg"], float)
    first, last = phi[t <= t[0] + window], phi[t >= t[-1] - window]
    return float(np.ptp(first)), float(np.ptp(last))


def add_decay_columns(turbine_key, results, traces):
    """The flown decays' model damping (:func:`model_damping`) and platform-pitch ranges
    (:func:`pitch_ranges`) as columns ``model_zeta_plt``, ``model_nu_plt_rad_s``,
    ``pitch_range_first_deg``, ``pitch_range_last_deg`` of results (NaN elsewhere)."""
    import numpy as np

    for col in ("model_zeta_plt", "model_nu_plt_rad_s", "pitch_range_first_deg",
                "pitch_range_last_deg"):
        results[col] = np.nan
    for i, r in results.iterrows():
        if r.kind != "decay" or r.status != "ok":
            continue
        zeta, nu = model_damping(turbine_key, r.tuning, r.wind_speed)
        first, last = pitch_ranges(traces[(r.engine, r.tuning, r.wind_speed)])
        results.loc[i, ["model_zeta_plt", "model_nu_plt_rad_s", "pitch_range_first_deg",
                        "pitch_range_last_deg"]] = [zeta, nu, first, last]
    return results


#: "The speed PI sits at ROSCO's minimum pitch": PC_PICommand within this of PC_MinPit. [rad]
FLOOR_TOLERANCE = 1e-3
#: The settled end of a free decay whose operating state is reported (trim columns). [s]
TRIM_WINDOW = 100.0
TRIM_COLUMNS = ("trim_pitch_deg", "pitch_floor_deg", "model_zeta0_plt", "flown_pitch_deg",
                "flown_rotor_speed_rpm", "flown_power_MW", "flown_wind_estimate_m_s",
                "pi_at_floor_share", "pi_above_floor_deg")


def model_trim(turbine_key, tuning, wind_speed):
    """The linear model's operating point of a tuning at one wind speed.

    Returns
    -------
    dict
        ``trim_pitch_deg``: the case's trim pitch [deg]; ``pitch_floor_deg``: the minimum
        pitch the tuning's DISCON.IN makes ROSCO apply there (PC_FinePit, or the peak-shaving
        table PS_BldPitchMin at that wind speed when PS_Mode is on) [deg];
        ``model_zeta0_plt``: the platform damping with the pitch fixed and the rotor at
        constant speed (``zeta0_plt`` of schedule.csv) [-].
    """
    import numpy as np

    from fowt_tune.core import laws
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.tuning.inputs import analysis_inputs
    from fowt_tune.tuning.optimize import pitch_floor

    t = TURBINES[turbine_key]
    inputs = analysis_inputs(load_case(t.case))
    points = inputs.points[0]
    at = [float(v) for v in points.wind_speed].index(float(wind_speed))
    zeta0 = np.broadcast_to(laws.open_loop_platform_damping(inputs.plant.take(0)),
                            np.shape(points.wind_speed))
    floor = pitch_floor(read_discon(t.tunings[tuning]), float(wind_speed))
    return {"trim_pitch_deg": math.degrees(float(points.pitch[at])),
            "pitch_floor_deg": math.degrees(float(floor)),
            "model_zeta0_plt": float(zeta0[at])}


def read_rosco_debug(path):
    """ROSCO's ``.RO.dbg`` text output as a DataFrame (its header row's names)."""
    import numpy as np
    import pandas as pd

    lines = Path(path).read_text().splitlines()
    names = lines[1].split()
    rows = [line.split()[:len(names)] for line in lines[3:] if line.strip()]
    return pd.DataFrame(np.asarray(rows, float), columns=names)


def operating_state(folder, model, start):
    """What a flight ran from ``start`` on: its OpenFAST outputs and ROSCO's debug file.

    Parameters
    ----------
    folder : Path
        The flight's run folder (the model's folder inside it holds ``.outb`` and
        ``.RO.dbg``).
    model : Path
        The ``.fst`` flown (its folder and file names).
    start : float
        [s]

    Returns
    -------
    dict
        ``flown_pitch_deg``, ``flown_rotor_speed_rpm``, ``flown_power_MW`` (means),
        ``flown_wind_estimate_m_s`` (ROSCO's wind-speed estimate WE_Vw, mean) and
        ``pi_at_floor_share``: the share of ROSCO's steps with its speed PI's output
        PC_PICommand within :data:`FLOOR_TOLERANCE` of the minimum pitch PC_MinPit (there the
        PI is saturated and the pitch loop the linear model analyses does not run) [-];
        ``pi_above_floor_deg``: PC_PICommand - PC_MinPit, mean [deg].
    """
    from fowt_tune.readers.openfast_output import read_outb

    run = Path(folder) / Path(model).parent.name
    data = read_outb(run / (Path(model).stem + ".outb"))
    data = data[data.time >= start]
    dbg = read_rosco_debug(run / (Path(model).stem + ".RO.dbg"))
    dbg = dbg[dbg.Time >= start]
    share, above = speed_pi_at_floor(dbg)
    return {"flown_pitch_deg": math.degrees(float(data.pitch.mean())),
            "flown_rotor_speed_rpm": float(data.rotor_speed.mean()) * 30.0 / math.pi,
            "flown_power_MW": float(data.power.mean()) / 1e6,
            "flown_wind_estimate_m_s": float(dbg.WE_Vw.mean()),
            "pi_at_floor_share": share, "pi_above_floor_deg": math.degrees(above)}


def speed_pi_at_floor(dbg):
    """How much of the time ROSCO's speed PI sat at the minimum pitch.

    Parameters
    ----------
    dbg : pandas.DataFrame
        ROSCO's debug output (:func:`read_rosco_debug`): PC_PICommand and PC_MinPit [rad].

    Returns
    -------
    share : float
        Steps with PC_PICommand - PC_MinPit below :data:`FLOOR_TOLERANCE`. [-]
    above : float
        PC_PICommand - PC_MinPit, mean. [rad]
    """
    gap = (dbg.PC_PICommand - dbg.PC_MinPit).to_numpy(float)
    return float((gap < FLOOR_TOLERANCE).mean()), float(gap.mean())


def add_trim_columns(turbine_key, results, rundir):
    """The model's operating point (:func:`model_trim`) and what each flown flight ran
    (:func:`operating_state`: a decay's last :data:`TRIM_WINDOW` seconds, a turbulent
    flight's statistics window) as the :data:`TRIM_COLUMNS` of results (NaN where a flight
    has not flown or its run folder is gone)."""
    import numpy as np

    t = TURBINES[turbine_key]
    for col in TRIM_COLUMNS:
        results[col] = np.nan
    for i, r in results.iterrows():
        if r.status != "ok":
            continue
        if r.kind == "decay":
            key, start = f"decay_{r.tuning}_V{r.wind_speed:g}_T{r.duration:g}", \
                r.duration - TRIM_WINDOW
        else:
            key, start = f"turb_{r.tuning}_V{r.wind_speed:g}_s{r.seed:g}_T{r.duration:g}", \
                r.skip
        values = model_trim(turbine_key, r.tuning, r.wind_speed)
        try:
            values.update(operating_state(Path(rundir) / key, t.model, start))
        except FileNotFoundError:
            pass
        for col, value in values.items():
            results.loc[i, col] = value
    return results


def readme_block(turbine_key, results, summary):
    """The README's generated block: what results.csv holds of the plan, OpenFAST's cost, the
    free decays against the linear model, the comparison tables (:func:`markdown`).

    Parameters
    ----------
    turbine_key : str
    results, summary : pandas.DataFrame
        results.csv and summary.csv.

    Returns
    -------
    str
        From :data:`README_BEGIN` to just before :data:`README_END`.
    """
    import numpy as np
    import pandas as pd

    t = TURBINES[turbine_key]
    flown = results[results.status == "ok"]
    counts = []
    for kind in ("turbulent", "decay"):
        n = int((results.kind == kind).sum())
        counts.append(f"{int((flown.kind == kind).sum())} of the {n} {kind} flights")
    lines = [README_BEGIN, "",
             f"`openfast/results.csv` holds {len(flown)} of the {len(results)} planned flights "
             f"({counts[0]}, {counts[1]}); the others are listed there as "
             f"`{'`, `'.join(sorted(set(results.status) - {'ok'}))}`. "
             f"Model flown: {t.model_note}."]
    if "cpu_time" in flown and flown.cpu_time.notna().any():
        timed = flown[flown.cpu_time.notna()]
        simulated = pd.to_numeric(timed.stopped_at, errors="coerce").fillna(timed.duration)
        rate = np.median(timed.cpu_time / simulated)
        lines.append(f"OpenFAST's CPU time: median {rate:.2f} s per simulated second "
                     f"({len(timed)} flights with a `cpu_time`).")
    decays = flown[flown.kind == "decay"]
    if len(decays):
        lines += ["", f"**Free decays** (steady wind, still water, platform pitch released "
                  f"{DECAY_OFFSET_DEG:g} deg above its steady tilt, {DECAY_DURATION:g} s): the "
                  "linear model's platform mode (`fowt-tune check FILE --case case.yaml`, "
                  "coupled loop) against the damping and frequency fitted to OpenFAST's "
                  f"platform pitch, and the pitch range over the first and the last "
                  f"{DECAY_WINDOW:g} s", "",
                  "| tuning | wind [m/s] | model ζ_plt | OpenFAST ζ | model ν_plt [rad/s] | "
                  "OpenFAST ν [rad/s] | pitch range, first / last [deg] |",
                  "|---|---|---|---|---|---|---|"]
        for _, r in decays.sort_values(["wind_speed"], kind="stable").iterrows():
            lines.append(f"| {r.tuning} | {r.wind_speed:g} | {r.model_zeta_plt:.3f} | "
                         f"{r.decay_zeta:.3f} | {r.model_nu_plt_rad_s:.3f} | "
                         f"{r.decay_nu_rad_s:.3f} | {r.pitch_range_first_deg:.2f} / "
                         f"{r.pitch_range_last_deg:.2f} |")
        lines += trim_table(decays, "decay", f"last {TRIM_WINDOW:g} s")
    turbulent = flown[flown.kind == "turbulent"]
    if len(turbulent):
        lines += trim_table(turbulent, "turbulent", "statistics window")
    if len(summary):
        lines += ["", markdown(summary, t.reference).rstrip("\n")]
    else:
        lines += ["", f"No turbulent flight pair (a tuning and {t.reference} on one seed) "
                  "has flown yet."]
    return "\n".join(lines) + "\n"


def trim_table(flights, kind, window):
    """README lines: the model's operating point beside what the flights ran (:data:`TRIM_COLUMNS`)."""
    import numpy as np

    if "flown_pitch_deg" not in flights or not flights.flown_pitch_deg.notna().any():
        return []
    lines = ["", f"**Operating state of the {kind} flights** ({window}): the linear model's "
             "trim pitch (the case's operating point) and the minimum pitch the file makes "
             "ROSCO apply (PC_FinePit or its peak-shaving table PS_BldPitchMin at that wind "
             "speed) against OpenFAST's mean pitch, rotor speed and power, ROSCO's mean "
             "wind-speed estimate, and the share of ROSCO's steps with its speed PI saturated "
             f"at the minimum pitch (PC_PICommand within {FLOOR_TOLERANCE:g} rad of "
             "PC_MinPit: there the pitch loop the model analyses does not run); model ζ0: "
             "the platform damping with the pitch fixed and the rotor at constant speed", "",
             "| tuning | wind [m/s] | seed | model trim pitch [deg] | file's minimum pitch "
             "[deg] | flown pitch [deg] | flown rotor speed [rpm] | flown power [MW] | "
             "ROSCO's wind estimate [m/s] | PI at minimum pitch | PI above it, mean [deg] | "
             "model ζ0 |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in flights.sort_values(["wind_speed", "seed"], kind="stable").iterrows():
        if not np.isfinite(r.flown_pitch_deg):
            continue
        seed = "–" if r.kind == "decay" else f"{r.seed:g}"
        lines.append(f"| {r.tuning} | {r.wind_speed:g} | {seed} | {r.trim_pitch_deg:.2f} | "
                     f"{r.pitch_floor_deg:.2f} | {r.flown_pitch_deg:.2f} | "
                     f"{r.flown_rotor_speed_rpm:.2f} | {r.flown_power_MW:.2f} | "
                     f"{r.flown_wind_estimate_m_s:.2f} | {r.pi_at_floor_share:.0%} | "
                     f"{r.pi_above_floor_deg:.2f} | "
                     f"{r.model_zeta0_plt:.3f} |")
    return lines


def write_readme(turbine_key, results, summary):
    """Replace the generated block of ``examples/<turbine>/README.md`` (if it has one)."""
    path = TURBINES[turbine_key].folder / "README.md"
    text = path.read_text()
    if README_BEGIN not in text:
        print(f"{path} has no generated block ({README_BEGIN}): not written")
        return
    begin, end = text.index(README_BEGIN), text.index(README_END)
    path.write_text(text[:begin] + readme_block(turbine_key, results, summary) + text[end:])


def write_outputs(turbine_key, rows, traces, rundir=None):
    """results.csv, summary.csv, tables.md, free_decays.png, the README's block (module
    docstring); ``rundir`` holds the flights' run folders (the trim columns)."""
    import pandas as pd

    t = TURBINES[turbine_key]
    t.out.mkdir(parents=True, exist_ok=True)
    results = add_decay_columns(turbine_key, pd.DataFrame(rows), traces)
    results = add_trim_columns(turbine_key, results, rundir or (t.out / "runs"))
    results.to_csv(t.out / "results.csv", index=False, float_format="%.6g")
    summary = summarize(results, t.reference)
    summary.to_csv(t.out / "summary.csv", index=False, float_format="%.6g")
    (t.out / "tables.md").write_text(markdown(summary, t.reference) if len(summary) else "")
    if traces:
        plot_decays(traces, t.out / "free_decays.png")
    results, summary = read_outputs(turbine_key)
    write_readme(turbine_key, results, summary)
    print(readme_block(turbine_key, results, summary))


def read_outputs(turbine_key):
    """results.csv and summary.csv as written (what the README's block is made from)."""
    import pandas as pd

    out = TURBINES[turbine_key].out
    summary = out / "summary.csv"
    return (pd.read_csv(out / "results.csv"),
            pd.read_csv(summary) if summary.stat().st_size > 1 else pd.DataFrame())


def plot_decays(traces, path):
    """Platform pitch of the free decays, every tuning, per wind speed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = sorted({k[2] for k in traces})
    tunings = list(dict.fromkeys(k[1] for k in traces))
    fig, axes = plt.subplots(1, len(speeds), figsize=(4 * len(speeds), 2.8), squeeze=False)
    for j, v in enumerate(speeds):
        ax = axes[0, j]
        for i, tuning in enumerate(tunings):
            tr = traces.get(("openfast", tuning, v))
            if tr is not None:
                ax.plot(tr["t"], tr["phi_deg"], color=f"C{i}", lw=1, label=tuning)
        ax.set_title(f"OpenFAST, {v:g} m/s, steady wind, still water", fontsize=8)
        ax.set_xlabel("time [s]", fontsize=8)
        ax.set_ylabel("platform pitch [deg]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("turbine", choices=sorted(TURBINES))
    parser.add_argument("--rundir", type=Path)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--scheduler", help="Dask scheduler address (tcp://HOST:8786)")
    parser.add_argument("--tunings", help="comma-separated labels (default: all)")
    parser.add_argument("--kinds", help="comma-separated: turbulent, decay (default: both)")
    parser.add_argument("--speeds", help="comma-separated wind speeds [m/s] (default: all)")
    parser.add_argument("--seeds", help="comma-separated turbulence seeds (default: all)")
    parser.add_argument("--collect", action="store_true",
                        help="write the outputs from the finished flights only")
    parser.add_argument("--linearize", metavar="SPEEDS",
                        help="comma-separated wind speeds [m/s]: linearize instead of flying")
    args = parser.parse_args(argv)
    t = TURBINES[args.turbine]
    rundir = args.rundir or (t.out / "runs")
    if args.linearize:
        linearize(args.turbine, [float(x) for x in args.linearize.split(",")], rundir)
        return
    def listed(text, kind=str):
        return [kind(x) for x in text.split(",")] if text else None

    if not args.collect:
        run(args.turbine, rundir, workers=args.workers, scheduler=args.scheduler,
            tunings=listed(args.tunings), kinds=listed(args.kinds),
            speeds=listed(args.speeds, float), seeds=listed(args.seeds, int))
    # the outputs hold every flight of the matrix that has flown (a selection included)
    rows, traces = run(args.turbine, rundir, collect=True)
    write_outputs(args.turbine, rows, traces, rundir)


if __name__ == "__main__":
    main()
