"""Speed of the 2-DOF simulation with ROSCO's libdiscon in the loop (issue 29).

Run on demand: ``python benchmarks/bench_simulate.py [--profile] [--record]
[--against TREE --repeat N]``. Prints each figure against its target:

1. ``steady``: the README quick start for 600 s at dt = 0.01 s (60 000 ROSCO calls) in
   steady 14 m/s wind with regular 2 m, 10 s waves; wall time including the set-up, ratio to
   real time (target >= 60x, aim 200x). The tuning and the model are the frozen ones of the
   snapshot test (tests/data/simulate_snapshot: the quick start's DISCON.IN and the example's
   model parameters at 2098f21), so every tree flies the same inputs;
2. ``turbulent``: the same in ``kaimal:14,B,seed=1`` wind with ``jonswap:1.5,11,2,seed=1``
   waves (same target);
3. ``sweep``: 12 wind speeds x 2 tunings x 1 seed of 600 s on all cores (target <= 120 s).

``--profile`` adds the profile summary of the steady flight: the functions with the most
own time in the child's time loop and in the parent's set-up (cProfile), so the next
regression is visible. ``--against TREE`` times the two single flights of this checkout and
of another source tree (e.g. ``git archive 2098f21 | tar -x -C TREE``) in interleaved
child processes, ``--repeat`` times each, and prints the medians. ``--record`` appends the
rows, with their provenance, to ``benchmarks/results/simulate.csv`` and rewrites the
measured-speed table of the README from it (``readme_table``).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
CASE = EXAMPLE / "case.yaml"
WAMIT = EXAMPLE / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3"
SNAPSHOT = ROOT / "tests" / "data" / "simulate_snapshot"
QUICKSTART = SNAPSHOT / "quickstart_DISCON.IN"
SWEEP_TUNINGS = [ROOT / "schedules" / "iea15_reference" / "DISCON.IN",
                 ROOT / "schedules" / "iea15_zeta_0.25" / "DISCON.IN"]
RESULTS = ROOT / "benchmarks" / "results" / "simulate.csv"
README = ROOT / "README.md"
DURATION, DT = 600.0, 0.01
#: figure -> (wind, waves) of the single flights.
FLIGHTS = {"steady": ("14", "regular:2,10"),
           "turbulent": ("kaimal:14,B,seed=1", "jonswap:1.5,11,2,seed=1")}
#: figure -> (what, target, unit, larger is better).
TARGETS = {"steady": ("600 s quick start, steady wind, regular waves", 60.0, "x real time", True),
           "turbulent": ("600 s quick start, turbulent wind, JONSWAP waves", 60.0,
                         "x real time", True),
           "sweep": ("sweep 12 speeds x 2 tunings x 600 s, all cores", 120.0, "s wall", False)}
AIM = 200.0
COLUMNS = ["date", "figure", "tree", "value", "unit", "target", "wall_s", "cpu_s",
           "simulated_s", "repeats", "load_1min", "cpus", "discon_sha256", "commit",
           "numpy_version", "rosco_version", "fowt-tune_version"]


def _cpu():
    import resource

    own, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                  resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def one_flight(figure, workdir=None):
    """Fly one single-flight figure in this process; wall and CPU seconds incl. set-up.

    Uses only the API every version of the simulator has, so ``--against`` can time an
    older tree with this function.
    """
    try:
        from fowt_tune.readers.wamit import read_wamit_excitation
    except ImportError:                     # a tree from before the readers package
        from fowt_tune.simulate.environment import read_wamit_excitation
    from fowt_tune.simulate import environment as env
    from fowt_tune.simulate.model import FowtModel
    from fowt_tune.simulate.run import simulate

    wind, waves = FLIGHTS[figure]
    start, cpu = time.perf_counter(), _cpu()
    params = json.loads((SNAPSHOT / "snapshot.json").read_text())["model"]
    model = FowtModel.from_dict(dict(params, performance_file=str(
        ROOT / params["performance_file"])))
    extra = {} if workdir is None else {"workdir": workdir}
    run = simulate(model, QUICKSTART, env.parse_wind(wind), env.parse_waves(waves),
                   duration=DURATION, dt=DT, excitation=read_wamit_excitation(WAMIT),
                   **extra)
    if not run.ok:
        raise RuntimeError(f"{figure}: the flight stopped: {run.error}")
    return dict(wall=time.perf_counter() - start, cpu=_cpu() - cpu, child=run.wall_time)


def sweep():
    """The 12 x 2 sweep on all cores; wall seconds and completed runs."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.wamit import read_wamit_excitation
    from fowt_tune.simulate import environment as env
    from fowt_tune.simulate.model import FowtModel
    from fowt_tune.simulate.run import sweep as run_sweep

    model = FowtModel.from_case(load_case(CASE))
    speeds = [4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 24.0]
    tunings = {p.parent.name: p for p in SWEEP_TUNINGS}
    start, cpu = time.perf_counter(), _cpu()
    table = run_sweep(model, tunings, speeds, [1], waves_text="jonswap:1.5,11,2",
                      excitation=read_wamit_excitation(WAMIT), duration=DURATION, dt=DT)
    return dict(wall=time.perf_counter() - start, cpu=_cpu() - cpu,
                ok=int((table.status == "ok").sum()), runs=len(table))


def _in_child(tree, figure):
    """one_flight of ``figure`` with the simulator of ``tree``, in a fresh interpreter."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    code = (f"import sys, json; sys.path.insert(0, {str(ROOT / 'benchmarks')!r}); "
            f"from bench_simulate import one_flight; "
            f"print(json.dumps(one_flight({figure!r})))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=tempfile.gettempdir())
    return json.loads(out.stdout.strip().splitlines()[-1])


def verdict(figure, value):
    """'meets' / 'MISSES' the figure's target (and whether it reaches the aim)."""
    _, target, _, larger = TARGETS[figure]
    ok = value >= target if larger else value <= target
    aim = f", aim {AIM:g}x {'reached' if value >= AIM else 'not reached'}" if larger else ""
    return ("meets" if ok else "MISSES") + aim


def print_figure(figure, value, detail=""):
    what, target, unit, larger = TARGETS[figure]
    sign = ">=" if larger else "<="
    print(f"{figure:10s} {what}: {value:.0f} {unit} (target {sign} {target:g}): "
          f"{verdict(figure, value)}{detail}")


def _top(stats_text, n):
    return "\n".join(stats_text.splitlines()[:n])


def profile_summary(n=12):
    """Top functions by own time: the child's time loop and the parent's set-up (steady)."""
    import cProfile
    import pstats

    with tempfile.TemporaryDirectory() as tmp:
        parent = cProfile.Profile()
        parent.enable()
        one_flight("steady", workdir=tmp)
        parent.disable()
        subprocess.run([sys.executable, "-m", "cProfile", "-o", "child.prof", "-m",
                        "fowt_tune.simulate.run", "settings.json"], cwd=tmp, check=True,
                       capture_output=True)
        for title, stats in (("child: the time loop (60 000 steps)",
                              pstats.Stats(str(Path(tmp) / "child.prof"))),
                             ("parent: set-up and reading the results", pstats.Stats(parent))):
            buffer = io.StringIO()
            stats.stream = buffer
            stats.sort_stats("tottime").print_stats(n)
            body = buffer.getvalue()
            table = body[body.index("ncalls"):] if "ncalls" in body else body
            print(f"\nprofile, {title}: {stats.total_tt:.2f} s, top {n} by own time")
            print(_top(table.replace(str(ROOT) + "/", ""), n + 1))


def _provenance():
    from fowt_tune.provenance import provenance

    p = provenance(discon=QUICKSTART)
    keys = ("discon_sha256", "commit", "numpy_version", "rosco_version", "fowt-tune_version")
    return {k: p.get(k.replace("-", "_"), "") for k in keys}


def _results_table():
    """benchmarks/results_table.py of this checkout, however this file was started (appended
    to the path: never in front of the fowt_tune already imported)."""
    if str(ROOT) not in sys.path:
        sys.path.append(str(ROOT))
    from benchmarks import results_table

    return results_table


def record(rows):
    """Append rows to the results csv and rewrite the README's table from it."""
    table = _results_table()
    table.append_rows(RESULTS, COLUMNS, rows)
    table.replace_block(README, TABLE_BEGIN, TABLE_END, readme_table())


TABLE_BEGIN = "<!-- bench_simulate: begin (generated from benchmarks/results/simulate.csv) -->"
TABLE_END = "<!-- bench_simulate: end -->"


def readme_table(path=RESULTS):
    """The README's measured-speed block: the newest row per figure and tree, with targets.

    Parameters
    ----------
    path : Path
        The results csv.

    Returns
    -------
    str
        The block from :data:`TABLE_BEGIN` to just before :data:`TABLE_END`.
    """
    def cells(figure, row, code, median):
        what, target, unit, larger = TARGETS[figure]
        return [what, code, f"{float(row['value']):.0f} {unit}{median}",
                f"{'>=' if larger else '<='} {target:g}", f"{float(row['wall_s']):.1f}",
                f"{float(row['cpu_s']):.1f}",
                f"{row['date']}, {float(row['load_1min']):.1f} on {row['cpus']} cores"]

    return _results_table().readme_block(
        path, TABLE_BEGIN, TARGETS, ["figure", "code", "measured", "target", "wall [s]",
                                     "CPU [s]", "date, load"], cells)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--record", action="store_true")
    parser.add_argument("--against", type=Path, help="another source tree to interleave")
    parser.add_argument("--label", help="name of the --against tree (default its folder)")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--no-sweep", action="store_true")
    args = parser.parse_args(argv)
    prov = _provenance()
    base = dict(date=date.today().isoformat(), cpus=os.cpu_count(), **prov)
    rows = []
    trees = {"this": ROOT}
    if args.against is not None:
        trees[args.label or args.against.name] = args.against.resolve()
    for figure in FLIGHTS:
        runs = {label: [] for label in trees}
        for _ in range(args.repeat):
            for label, tree in trees.items():        # interleaved: same load for both
                runs[label].append(_in_child(tree, figure))
        for label, measured in runs.items():
            wall = statistics.median(r["wall"] for r in measured)
            cpu = statistics.median(r["cpu"] for r in measured)
            ratio = DURATION / wall
            print_figure(figure, ratio, f"; {label}: wall {wall:.2f} s (child "
                         f"{statistics.median(r['child'] for r in measured):.2f} s), CPU "
                         f"{cpu:.2f} s" + (f", median of {len(measured)}"
                                           if len(measured) > 1 else ""))
            rows.append(dict(base, figure=figure, tree=label, value=f"{ratio:.4g}",
                             unit="x real time", target=TARGETS[figure][1],
                             wall_s=f"{wall:.4g}", cpu_s=f"{cpu:.4g}", simulated_s=DURATION,
                             repeats=len(measured), load_1min=f"{os.getloadavg()[0]:.2f}"))
            if label != "this":
                rows[-1].update(commit=label)
    if not args.no_sweep:
        s = sweep()
        print_figure("sweep", s["wall"], f" ({s['ok']}/{s['runs']} complete, CPU "
                     f"{s['cpu']:.0f} s, {s['runs'] * DURATION / s['wall']:.0f}x real time "
                     "overall)")
        rows.append(dict(base, figure="sweep", tree="this", value=f"{s['wall']:.4g}",
                         unit="s wall", target=TARGETS["sweep"][1], wall_s=f"{s['wall']:.4g}",
                         cpu_s=f"{s['cpu']:.4g}", simulated_s=s["runs"] * DURATION,
                         repeats=1, load_1min=f"{os.getloadavg()[0]:.2f}"))
    if args.profile:
        profile_summary()
    if args.record:
        record(rows)
        print(f"\nrecorded {len(rows)} rows in {RESULTS.relative_to(ROOT)} and the README table")


if __name__ == "__main__":
    main()
