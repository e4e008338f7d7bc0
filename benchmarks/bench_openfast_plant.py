"""OpenFAST flights that validate the full-order plant model (issue 31), with provenance.

Slow (hours of one core); CI does not run it. Run on demand, one OpenFAST process at a time::

    FOWT_TUNE_OPENFAST=/path/to/openfast FOWT_TUNE_TURBSIM=/path/to/turbsim \\
        nice -n 19 python benchmarks/bench_openfast_plant.py [--part NAME ...] [--rundir DIR]

Parts (without ``--part``, flown in the order of :data:`STAGES`: the 16 m/s decays, one
turbulent seed of ROSCO's file per wind speed, the other decays, then the rest):

- ``decays``: free decays at 16, 12 and 20 m/s (steady wind, still water), ROSCO's shipped file
  and the recommended file, platform pitch released 0.5 and 1 deg above OpenFAST's steady
  tilt (and 2 deg at 16 m/s, the committed campaign's release), 200 s.
- ``ratelimit``: the 2-deg decays at 16 m/s of both files again with PC_MaxRat raised to
  0.2 rad/s (the shipped 0.0349 rad/s is the suspect of the linear/nonlinear gap).
- ``rosco``: ROSCO's shipped file in DLC-1.2-like turbulence, 12/14/18/22 m/s x seeds 1-3,
  700 s (statistics over 100-700 s), the campaign's seas (:data:`SEA` of
  ``bench_openfast_campaign``: WEIS 2.0's defaults, 12 m/s included): the baseline of the
  ``optimize`` comparison and of the plant's turbulence proof.
- ``overspeed``: ``schedules/iea15_coupled_0.25`` (its speed PI at nu_rot 0.05 rad/s) at
  14 m/s, seeds 1-3, 700 s: what the gate's ``overspeed`` finding must fail.
- ``recommended``: the recommended file at 14/18/22 m/s x seeds 1-3 (the committed campaign
  again, now with provenance).
- ``linearize``: OpenFAST 5 linearizations of the flown model (``fowt-tune linearize``'s
  :func:`fowt_tune.simulate.linearize.linearize_task`, MAP++ for MoorDyn, over one rotor
  revolution from 20 s after a start at the trimmed state of ROSCO's shipped linearizations,
  whose blade pitch is the flown model's: 12.77 deg at 16 m/s in both) at the wind speeds
  of :data:`LINEARIZATIONS`, quasi-steady induction, and frozen-wake and dynamic-inflow ones
  at 16 m/s (their effect on platform damping).

Every flight starts from OpenFAST's steady state at its wind speed, the tower and blades
deflected as there (``FlightSetup.init_deflections``), so a release is not followed by the
tower springing back from zero. Every flight keeps its run folder (``.outb`` with the channels of :data:`CHANNELS`, logs) under
``--rundir`` (default ``examples/iea15_volturnus/openfast/runs/plant``, ignored by git) and a
result file there, so a rerun resumes. ``--collect`` writes
``examples/iea15_volturnus/openfast/plant/flights.csv``: one row per flight with its
statistics and its provenance (commit, DISCON.IN sha256, OpenFAST and TurbSim builds, package
versions), recorded by the worker when it flew. ``--traces`` writes
``examples/iea15_volturnus/openfast/plant/decay_traces.csv`` from the finished decays'
``.outb`` files: platform pitch, surge and rotor speed every :data:`TRACE_DT` s, with the
nacelle pitch rate (ROSCO's Fl_Mode 2 signal, averaged over each interval) and ROSCO's own
floating-feedback pitch command (``Fl_PitCom`` of its ``.RO.dbg``), each row with the
flight's provenance (the tests fit their modes against the closed-loop model's; the proof
separates the floating feedback's start-up offset from its response to the motion).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import bench_openfast_campaign as campaign  # noqa: E402

EXAMPLE = ROOT / "examples" / "iea15_volturnus"
OUT = EXAMPLE / "openfast" / "plant"
TUNINGS = {
    "rosco": EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN",
    "recommended": EXAMPLE / "recommended_nu_rot_0.2_DISCON.IN",
    "slow_pi": ROOT / "schedules" / "iea15_coupled_0.25" / "DISCON.IN",
}
#: Output channels beyond the statistics' own: platform DOFs and rates, the nacelle IMU
#: (ROSCO's Fl_Mode 2 signal), tower-top motion, rotor loads, the sea surface.
CHANNELS = tuple(("ElastoDyn", name) for name in (
    "PtfmSurge", "PtfmHeave", "PtfmRVyt", "PtfmTVxt", "NcIMURAys", "NcIMURVys", "NcIMUTAxs",
    "TTDspFA", "YawBrTAxp", "TwrBsFxt", "RotTorq", "GenSpeed")) + (
    ("SeaState", "Wave1Elev"), ("ServoDyn", "GenTq"))
#: Free decays: wind speed [m/s] -> releases [deg], flown in this order.
DECAYS = {16.0: (0.5, 1.0), 12.0: (0.5, 1.0), 20.0: (0.5, 1.0)}
#: The 2-deg releases (the committed campaign's) flown after the small ones. [m/s]
LARGE_RELEASE = {16.0: (2.0,)}
DECAY_DURATION = 200.0
TURB_DURATION = 700.0
SKIP = 100.0
SEEDS = (1, 2, 3)
#: Raised pitch-rate limit of the ``ratelimit`` experiment. [rad/s]
FAST_PITCH_RATE = 0.2


def _setup(v, *, duration, phi0=0.0):
    from fowt_tune.simulate.openfast_deck import rosco_example_model
    from fowt_tune.simulate.openfast_runs import FlightSetup

    return FlightSetup(model=str(rosco_example_model()), case=str(campaign.CASE),
                       duration=duration, dt_out=campaign.DT_OUT, phi0=phi0,
                       minimal_outputs=True, init_lin=campaign.lin_files(v),
                       init_deflections=True, channels=CHANNELS)


def with_pitch_rate(discon, rate, folder):
    """A copy of ``discon`` with PC_MaxRat set to ``rate`` [rad/s], written into ``folder``.

    Parameters
    ----------
    discon : Path
    rate : float
        [rad/s]
    folder : Path

    Returns
    -------
    Path
        The copy (its Cp file found through an absolute PerfFileName).
    """
    import re

    text = Path(discon).read_text()
    text, n = re.subn(r"^\s*\S+(\s+! PC_MaxRat\b)", f"{rate:.6f}\\1", text, count=1,
                      flags=re.MULTILINE)
    if n != 1:
        raise SystemExit(f"no PC_MaxRat line in {discon}")
    perf = re.search(r'^\s*"?([^"\s!]+)"?\s+! PerfFileName', text, re.MULTILINE)
    if perf:
        absolute = (Path(discon).parent / perf.group(1)).resolve()
        text = text.replace(perf.group(0), perf.group(0).replace(perf.group(1), str(absolute)))
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"{Path(discon).parent.name}_{Path(discon).stem}_maxrat{rate:g}.IN"
    out.write_text(text)
    return out


def flights(part, rundir):
    """The flights of one part: a list of (task, key, row).

    Parameters
    ----------
    part : str
        A part name (module docstring).
    rundir : Path

    Returns
    -------
    list of tuple
    """
    of = rundir / "flights"
    wind_folder = str(rundir / "wind")
    out = []
    if part in ("decays", "ratelimit"):
        pairs = ([(v, a) for v, r in DECAYS.items() for a in r]
                 + [(v, a) for v, r in LARGE_RELEASE.items() for a in r]
                 if part == "decays" else [(16.0, 2.0)])
        for v, a in pairs:
            setup = _setup(v, duration=DECAY_DURATION, phi0=a)
            for label in ("rosco", "recommended"):
                path = TUNINGS[label]
                name = label
                if part == "ratelimit":
                    path = with_pitch_rate(path, FAST_PITCH_RATE, rundir / "discon")
                    name = f"{label}_maxrat{FAST_PITCH_RATE:g}"
                key = f"decay_{name}_V{v:g}_A{a:g}_T{DECAY_DURATION:g}"
                out.append((("decay", setup, name, str(path), f"{v:g}", "none",
                             str(of / key), None, 0.0), key,
                            dict(kind="decay", tuning=name, wind_speed=v, seed=0,
                                 release_deg=a, Hs=0.0, Tp=0.0, duration=DECAY_DURATION,
                                 skip=0.0)))
        return out
    if part == "linearize":
        from fowt_tune.simulate.linearize import LinearizationSetup
        from fowt_tune.simulate.openfast_deck import rosco_example_model

        model = rosco_example_model()
        mapfile = str(model.parent / (model.stem + "_MAP.dat"))
        starts = {}
        for aero, speeds in LINEARIZATIONS:
            setup = LinearizationSetup(model=str(model), aero=aero, mooring=mapfile,
                                       trim="initial", settle=20.0)
            for v in speeds:
                if v not in starts:
                    from fowt_tune.simulate.openfast_deck import initial_state_from_lin
                    starts[v] = initial_state_from_lin(campaign.lin_files(v), deflections=True)
                key = f"lin_{aero}_V{v:g}"
                out.append((("linearize", setup, v, str(rundir / "linearizations" / aero
                                                        / f"V{v:g}"), starts[v]), key,
                            dict(kind="linearization", tuning=aero, wind_speed=v, seed=0,
                                 release_deg=0.0, Hs=0.0, Tp=0.0, duration=1500.0,
                                 skip=0.0)))
        return out
    labels, speeds, seeds = {
        "rosco": (("rosco",), (12.0, 14.0, 18.0, 22.0), SEEDS),
        "overspeed": (("slow_pi",), (14.0,), SEEDS),
        "recommended": (("recommended",), (14.0, 18.0, 22.0), SEEDS),
    }[part]
    for s in seeds:
        for v in speeds:
            setup = _setup(v, duration=TURB_DURATION)
            hs, tp = campaign.SEA[v]
            for label in labels:
                key = f"turb_{label}_V{v:g}_s{s}_T{TURB_DURATION:g}"
                out.append((campaign.turbulent_task(setup, label, TUNINGS[label], v, s, of / key,
                                                    wind_folder, SKIP), key,
                            dict(kind="turbulent", tuning=label, wind_speed=v, seed=s,
                                 release_deg=0.0, Hs=hs, Tp=tp, duration=TURB_DURATION,
                                 skip=SKIP)))
    return out


PARTS = ("decays", "ratelimit", "rosco", "overspeed", "recommended", "linearize")
#: OpenFAST 5 linearizations of the flown model: (aerodynamic setting, wind speeds [m/s]),
#: with MAP++'s quasi-static lines for MoorDyn (the model's own MAP input file).
LINEARIZATIONS = (("quasi-steady", (16.0, 12.0, 20.0, 14.0, 18.0, 22.0)),
                  ("frozen", (16.0,)), ("dynamic", (16.0,)))
#: The order flights are flown in when no --part is named: (part, key fragment) stages, so
#: each kind of evidence arrives early (the 16 m/s decays, one turbulent seed per wind speed)
#: and the rest follows.
STAGES = (("decays", "_V16_A0.5_"), ("linearize", "quasi-steady_V16"), ("decays", "_V16_A1_"),
          ("linearize", "quasi-steady_V12"), ("linearize", "quasi-steady_V20"),
          ("rosco", "_s1_"), ("linearize", "quasi-steady"), ("linearize", ""),
          ("decays", "_V12_"), ("decays", "_V20_"), ("decays", "_V16_A2_"), ("ratelimit", ""),
          ("rosco", "_s2_"), ("rosco", "_s3_"), ("overspeed", ""), ("recommended", ""))


def plant_task(task):
    """One task of the queue: a linearization (``("linearize", setup, v, folder, initial)``)
    or a flight (:func:`bench_openfast_campaign.openfast_task`), with its provenance.

    Parameters
    ----------
    task : tuple

    Returns
    -------
    dict
    """
    if task[0] != "linearize":
        return campaign.openfast_task(task)
    import time

    from fowt_tune.provenance import provenance
    from fowt_tune.simulate.linearize import linearize_task
    from fowt_tune.simulate.openfast import find_openfast

    _, setup, v, folder, initial = task
    start = time.perf_counter()
    files = linearize_task((setup, v, folder, initial))
    out = {"wall_time": time.perf_counter() - start, "folder": folder,
           "lin_files": ";".join(files)}
    out.update(provenance(openfast=find_openfast(setup.openfast)))
    return out


def ordered_flights(rundir, parts=None):
    """Every flight of ``parts`` (default: all, in :data:`STAGES` order), each once.

    Parameters
    ----------
    rundir : Path
    parts : sequence of str, optional

    Returns
    -------
    list of tuple
        (task, key, row) as :func:`flights`.
    """
    if parts:
        return [f for part in parts for f in flights(part, rundir)]
    every = {part: flights(part, rundir) for part in PARTS}
    out, seen = [], set()
    for part, fragment in STAGES + tuple((p, "") for p in PARTS):
        for f in every[part]:
            if fragment in f[1] and f[1] not in seen:
                seen.add(f[1])
                out.append(f)
    return out


#: Sample interval of the committed decay traces. [s]
TRACE_DT = 0.5
#: Channels of the committed decay traces: (OpenFAST channel, csv column).
TRACE_CHANNELS = (("PtfmPitch", "platform_pitch_deg"), ("PtfmSurge", "platform_surge_m"),
                  ("RotSpeed", "rotor_speed_rpm"))
#: Channels averaged over each trace interval (their content above the traces' Nyquist
#: frequency would alias): (OpenFAST channel, csv column).
TRACE_MEANS = (("NcIMURVys", "nacelle_pitch_rate_deg_s"),)
#: ROSCO debug channels of the traces: (``.RO.dbg`` column, csv column, scale).
TRACE_DEBUG = (("Fl_PitCom", "fl_pitch_command_deg", 180.0 / math.pi),)


def rosco_debug(path):
    """ROSCO's ``.RO.dbg`` debug output (a title line, names, units, then numbers).

    Parameters
    ----------
    path : Path

    Returns
    -------
    pandas.DataFrame
        One column per name (ROSCO's units: rad, rad/s, s).
    """
    import numpy as np
    import pandas as pd

    lines = Path(path).read_text().splitlines()
    names = lines[1].split()
    data = np.loadtxt(lines[3:], ndmin=2)
    return pd.DataFrame(data[:, :len(names)], columns=names[:data.shape[1]])


def interval_means(t, x, grid, dt):
    """Mean of samples ``x(t)`` over [g − dt/2, g + dt/2) around each grid time.

    Parameters
    ----------
    t, x : numpy.ndarray, shape (N,)
    grid : numpy.ndarray, shape (M,)
    dt : float
        [s]

    Returns
    -------
    numpy.ndarray, shape (M,)
        The interpolated value where an interval holds no sample.
    """
    import numpy as np

    edges = np.searchsorted(t, np.concatenate([grid - dt / 2.0, [grid[-1] + dt / 2.0]]))
    sums = np.concatenate([[0.0], np.cumsum(x)])
    count = np.diff(edges)
    mean = (sums[edges[1:]] - sums[edges[:-1]]) / np.maximum(count, 1)
    return np.where(count > 0, mean, np.interp(grid, t, x))


def decay_traces(rundir, out):
    """Write the finished decays' traces with their provenance (module docstring).

    A flight without a result file (flown by an older queue that did not record one) gets
    the provenance its run folder still proves: the source DISCON.IN's sha256 when the run's
    copy is that of a flight with a record, the OpenFAST build of its log; ``commit`` says
    it was not recorded.

    Parameters
    ----------
    rundir : Path
    out : Path
        The csv written.

    Returns
    -------
    pandas.DataFrame
    """
    import pickle

    import numpy as np
    import pandas as pd

    from fowt_tune.provenance import file_sha256
    from fowt_tune.readers.openfast_output import read_outb

    frames, known = [], {}
    flights_dir = rundir / "flights"
    folders = sorted(p for p in flights_dir.glob("decay_*") if p.is_dir())
    for folder in folders:
        record = rundir / "results" / f"{folder.name}.pkl"
        if record.exists():
            with open(record, "rb") as fh:
                r = pickle.load(fh)
            copy = next(folder.rglob("DISCON.IN"), None)
            if copy is not None:
                known[file_sha256(copy)] = r["discon_sha256"]
    for folder in folders:
        outb = next(folder.rglob("*.outb"), None)
        if outb is None:
            continue
        m = re.match(r"decay_(\w+?)_V([\d.]+)_A([\d.]+)_T(\d+)", folder.name)
        record = rundir / "results" / f"{folder.name}.pkl"
        if record.exists():
            with open(record, "rb") as fh:
                r = pickle.load(fh)
            prov = {k: r.get(k, "") for k in ("commit", "discon_sha256", "openfast_version",
                                              "openfast_sha256", "rosco_version")}
        else:
            copy = next(folder.rglob("DISCON.IN"), None)
            log = next(folder.rglob("openfast.log"), None)
            version = ""
            if log is not None:
                found = re.search(r"^\s*(OpenFAST-\S+)", log.read_text(errors="replace"),
                                  re.MULTILINE)
                version = found.group(1) if found else ""
            prov = {"commit": "not recorded (flown before result files carried provenance)",
                    "discon_sha256": known.get(file_sha256(copy), "") if copy else "",
                    "openfast_version": version, "openfast_sha256": "", "rosco_version": ""}
        data = read_outb(outb)
        t = np.asarray(data["Time"], float)
        grid = np.arange(0.0, t[-1] + 1e-9, TRACE_DT)
        frame = pd.DataFrame({"flight": folder.name, "tuning": m.group(1),
                              "wind_speed": float(m.group(2)), "release_deg": float(m.group(3)),
                              "time": grid})
        for channel, column in TRACE_CHANNELS:
            frame[column] = np.interp(grid, t, np.asarray(data[channel], float))
        for channel, column in TRACE_MEANS:
            frame[column] = interval_means(t, np.asarray(data[channel], float), grid, TRACE_DT)
        debug = next(folder.rglob("*.RO.dbg"), None)
        if debug is None:
            raise SystemExit(f"{folder}: no ROSCO debug output (.RO.dbg)")
        debug = rosco_debug(debug)
        for channel, column, scale in TRACE_DEBUG:
            frame[column] = scale * np.interp(grid, debug["Time"].to_numpy(),
                                              debug[channel].to_numpy())
        for k, v in prov.items():
            frame[k] = v
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(out, index=False, float_format="%.7g")
    return table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rundir", type=Path, default=EXAMPLE / "openfast" / "runs" / "plant")
    parser.add_argument("--part", action="append", choices=PARTS,
                        help="fly only these parts (repeatable; default: all, in order)")
    parser.add_argument("--collect", action="store_true",
                        help="write flights.csv from the finished flights only")
    parser.add_argument("--traces", action="store_true",
                        help="write decay_traces.csv from the finished decays only")
    args = parser.parse_args(argv)
    rundir = args.rundir.resolve()
    if args.traces:
        table = decay_traces(rundir, OUT / "decay_traces.csv")
        print(f"wrote {OUT / 'decay_traces.csv'} ({table.flight.nunique()} decays)")
        return 0
    order = ordered_flights(rundir, args.part)
    tasks = [t for t, _, _ in order]
    keys = [k for _, k, _ in order]
    rows = [dict(engine="openfast", **r) for _, _, r in order]
    results = rundir / "results"
    if args.collect:
        rows, _ = campaign._collect(rows, keys, results)
    else:
        from fowt_tune.parallel import map_tasks

        def report(r):
            print(f"openfast {r.key}: {'ok' if r.ok else 'FAILED ' + str(r.error)[:300]}"
                  f"{' (resumed)' if getattr(r, 'resumed', False) else ''}", flush=True)

        out = map_tasks(plant_task, tasks, workers=1, processes=False,
                        progress=report, result_dir=results, keys=keys)
        rows, _ = campaign._rows(rows, out)
    import pandas as pd

    for row, key in zip(rows, keys):
        row["key"] = key
        row["release_deg"] = row.get("release_deg", 0.0)
        if "folder" in row:
            row["folder"] = str(Path(row["folder"]).relative_to(rundir)) if str(
                row["folder"]).startswith(str(rundir)) else row["folder"]
    OUT.mkdir(parents=True, exist_ok=True)
    table = pd.DataFrame(rows)
    table.to_csv(OUT / "flights.csv", index=False, float_format="%.6g")
    print(f"wrote {OUT / 'flights.csv'} ({int((table.status == 'ok').sum())} of "
          f"{len(table)} flights finished)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
