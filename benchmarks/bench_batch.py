"""Batch speed against issue 29's targets, and against ROSCO's own toolbox.

Run on demand: ``python benchmarks/bench_batch.py [--quick] [--full] [--profile]
[--against TREE [--label NAME] [--rounds N]] [--record] [--rosco]``.
Prints each figure against its target (on the example case, 20 operating points):

* ``written``: a ``zeta_plt`` × ``nu_rot`` grid with the ``zeta`` strategy on the loop ROSCO
  runs, full analysis + DISCON.IN + schedule.csv, scaled linearly to 1,000 variants (target
  ≤ 5 s), and ``resume``: a resume of that finished batch (target ≤ 1 s for 1,000);
* ``ideal``: ``--screen ideal --analysis-only`` of the same grid (target ≥ 5× faster than
  ``written``);
* ``analysis``: ``--analysis-only`` on the real loop, scaled to 100,000 variants (target
  ≤ 60 s; ``--full`` runs the 100,000 themselves as a process and prints its peak memory);
* ``recommended``: the written batch with the case's own strategy (``recommended``: each
  variant's floating-feedback filter search), scaled to 1,000 variants (same target as
  ``written``);
* with ``--rosco``: ROSCO's toolbox (``tune_controller`` + ``write_DISCON``) per variant, and
  ``fowt-tune schedule`` end to end as a process against ROSCO's toolbox as a process.

Each figure is timed in a child process after a warm-up batch (imports paid): its value is
CPU seconds (both threads; on a shared machine wall time measures the others' load), the
wall seconds are printed and recorded beside.
``--against TREE`` times the same figures with another source tree (e.g. ``git archive
c02b45f | tar -x -C TREE``) in child processes interleaved with this tree's, ``--rounds``
times each, and prints the medians. ``--record`` appends the rows, with their provenance,
to ``benchmarks/results/batch.csv`` and rewrites the README's batch table from it
(:func:`readme_table`). ``--profile`` adds the functions with the most own time in a written
batch (the summary committed with a measurement, so that the next regression is visible).
"""

from __future__ import annotations

import contextlib
import io
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"


def study(folder, vary):
    import yaml

    path = Path(folder) / "study.yaml"
    path.write_text(yaml.safe_dump({"case": str(CASE), "vary": vary}))
    return path


def timed(func):
    start = time.perf_counter()
    out = func()
    return time.perf_counter() - start, out


def rosco_toolbox_per_variant(repeat=3):
    """Seconds per variant for ROSCO's tune_controller + write_DISCON on its IEA-15 example."""
    import rosco
    from rosco.toolbox import controller as rosco_controller
    from rosco.toolbox import turbine as rosco_turbine
    from rosco.toolbox import utilities as rosco_utilities
    from rosco.toolbox.inputs.validation import load_rosco_yaml

    examples = Path(rosco.__file__).resolve().parents[1] / "Examples"
    tune_yaml = examples / "Tune_Cases" / "IEA15MW.yaml"
    with contextlib.redirect_stdout(io.StringIO()):
        inps = load_rosco_yaml(str(tune_yaml))
        paths = inps["path_params"]
        folder = tune_yaml.parent
        turbine = rosco_turbine.Turbine(inps["turbine_params"])
        turbine.load_from_fast(paths["FAST_InputFile"], os.path.join(folder, paths["FAST_directory"]),
                               rot_source="txt",
                               txt_filename=os.path.join(folder, paths["rotor_performance_filename"]))
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeat):
            params = dict(inps["controller_params"])
            params["zeta_pc"] = [1.0]
            params["omega_pc"] = [0.05 + 0.05 * k]
            with contextlib.redirect_stdout(io.StringIO()):
                start = time.perf_counter()
                controller = rosco_controller.Controller(params)
                controller.tune_controller(turbine)
                rosco_utilities.write_DISCON(turbine, controller,
                                             param_file=os.path.join(tmp, f"DISCON_{k}.IN"),
                                             txt_filename=paths["rotor_performance_filename"])
                times.append(time.perf_counter() - start)
    return min(times)


def written_batch(n_a, n_b, strategy=None):
    """Seconds of a written batch (n_a × n_b variants) and of its resume, in this process.

    Parameters
    ----------
    n_a, n_b : int
        Values of control.zeta_plt and control.nu_rot (a grid).
    strategy : str, optional
        control.k_beta_strategy of every variant (default: the case's).

    Returns
    -------
    dict
        ``variants``, ``write`` [s], ``resume`` [s].
    """
    from fowt_tune.inputs.study import load_study
    from fowt_tune.outputs.batch import run_batch

    vary = {"control.zeta_plt": {"start": 0.05, "stop": 0.5, "num": n_a},
            "control.nu_rot": {"start": 0.01, "stop": 0.2, "num": n_b}}
    if strategy:
        vary["control.k_beta_strategy"] = [strategy]
    with tempfile.TemporaryDirectory() as tmp:
        s = study(tmp, vary)
        t_write, result = timed(lambda: run_batch(load_study(s), Path(tmp) / "out"))
        t_resume, again = timed(lambda: run_batch(load_study(s), Path(tmp) / "out"))
        assert again.written == 0 and again.skipped == len(result.summary)
    return {"variants": len(result.summary), "write": t_write, "resume": t_resume}


def profile_summary(n_a, n_b, strategy=None, n=15):
    """The functions with the most own time in a written batch (text lines)."""
    import cProfile
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    written_batch(n_a, n_b, strategy)
    profiler.disable()
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(n)
    lines = out.getvalue().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("ncalls"))
    return [line.replace(str(ROOT) + "/", "") for line in lines[start:start + n + 1]]


#: figure -> (what, target, unit, variants it is scaled to).
TARGETS = {
    "written": ("1,000 variants x 20 points, zeta strategy, DISCON.IN + schedule.csv", 5.0,
                "s", 1_000),
    "resume": ("resume of that finished batch", 1.0, "s", 1_000),
    "ideal": ("--screen ideal --analysis-only, same grid", 5.0, "x faster than written", None),
    "analysis": ("100,000 variants --analysis-only (real loop)", 60.0, "s", 100_000),
    "recommended": ("1,000 variants, the case's recommended strategy, written", 5.0, "s",
                    1_000),
}
RESULTS = ROOT / "benchmarks" / "results" / "batch.csv"
README = ROOT / "README.md"
TABLE_BEGIN = "<!-- bench_batch: begin (generated from benchmarks/results/batch.csv) -->"
TABLE_END = "<!-- bench_batch: end -->"
COLUMNS = ["date", "figure", "tree", "value", "unit", "target", "variants", "wall_s", "cpu_s",
           "repeats", "load_1min", "cpus", "commit", "numpy_version", "fowt-tune_version"]
#: The grids of the figures: (zeta_plt values, nu_rot values) and the strategy.
GRIDS = {"quick": (5, 4), "default": (10, 10), "recommended": (5, 4)}


def _cpu():
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime


def figures(n_a, n_b, n_rec_a, n_rec_b):
    """Every figure of this file's targets, timed in this process (one child of main).

    Uses only ``load_study`` and ``run_batch`` (every tree since issue 5 has them), so
    ``--against`` can time an older tree with this function.

    Returns
    -------
    dict of figure -> dict
        ``wall`` [s], ``cpu`` [s], ``variants``.
    """
    from fowt_tune.inputs.study import load_study
    from fowt_tune.outputs.batch import run_batch

    def timed_run(s, out, **kwargs):
        start, cpu = time.perf_counter(), _cpu()
        result = run_batch(load_study(s), out, **kwargs)
        return {"wall": time.perf_counter() - start, "cpu": _cpu() - cpu,
                "variants": len(result.summary)}

    grid = {"control.zeta_plt": {"start": 0.05, "stop": 0.5, "num": n_a},
            "control.nu_rot": {"start": 0.01, "stop": 0.2, "num": n_b}}
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in ("z", "r", "warm"):
            (tmp / name).mkdir()
        # imports and first-use caches are paid once, before any figure is timed
        warm = study(tmp / "warm", {"control.zeta_plt": [0.1],
                                    "control.k_beta_strategy": ["zeta"]})
        run_batch(load_study(warm), tmp / "warm_out")
        zeta = study(tmp / "z", dict(grid, **{"control.k_beta_strategy": ["zeta"]}))
        out["written"] = timed_run(zeta, tmp / "written")
        out["resume"] = timed_run(zeta, tmp / "written")
        out["ideal"] = timed_run(zeta, tmp / "ideal", analysis_only=True, screen="ideal")
        out["analysis"] = timed_run(zeta, tmp / "analysis", analysis_only=True)
        rec = study(tmp / "r", {"control.zeta_plt": {"start": 0.05, "stop": 0.5,
                                                     "num": n_rec_a},
                                "control.nu_rot": {"start": 0.1, "stop": 0.2,
                                                   "num": n_rec_b}})
        out["recommended"] = timed_run(rec, tmp / "recommended")
    return out


def _in_child(tree, grids):
    """:func:`figures` with the fowt_tune of ``tree``, in a fresh interpreter."""
    import json

    script = ("import importlib.util, json; spec = importlib.util.spec_from_file_location("
              f"'bench_batch', {str(Path(__file__).resolve())!r}); "
              "bench = importlib.util.module_from_spec(spec); spec.loader.exec_module(bench); "
              f"print(json.dumps(bench.figures(*{tuple(grids)!r})))")
    env = dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True,
                         text=True, env=env, cwd=tree).stdout
    return json.loads(out.splitlines()[-1])


def figure_value(name, runs):
    """The figure's value from the median run(s): CPU seconds (the machine is shared: its
    wall time is the load's) scaled to its variant count, or (``ideal``) the ratio of CPU
    to ``written``'s."""
    import statistics

    if name == "ideal":
        return (statistics.median(r["written"]["cpu"] for r in runs)
                / statistics.median(r["ideal"]["cpu"] for r in runs))
    scale = TARGETS[name][3] / runs[0][name]["variants"]
    return statistics.median(r[name]["cpu"] for r in runs) * scale


def verdict(name, value):
    """'meets' or 'MISSES' the figure's target."""
    target = TARGETS[name][1]
    return "meets" if (value >= target if name == "ideal" else value <= target) else "MISSES"


def _provenance():
    from fowt_tune.provenance import provenance

    p = provenance()
    return {k: p.get(k.replace("-", "_"), "") for k in ("commit", "numpy_version",
                                                         "fowt-tune_version")}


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


def readme_table(path=RESULTS):
    """The README's batch block: the newest row per figure and tree, with its target.

    Parameters
    ----------
    path : Path
        The results csv.

    Returns
    -------
    str
        The block from :data:`TABLE_BEGIN` to just before :data:`TABLE_END`.
    """
    def cells(name, row, code, median):
        what, target, unit, _ = TARGETS[name]
        sign = ">=" if name == "ideal" else "<="
        return [what, code, f"{float(row['value']):.3g} {unit}{median}", f"{sign} {target:g}",
                f"{row['variants']} variants", f"{float(row['wall_s']):.2f}",
                f"{float(row['cpu_s']):.2f}",
                f"{row['date']}, {float(row['load_1min']):.1f} on {row['cpus']} cores"]

    return _results_table().readme_block(
        path, TABLE_BEGIN, TARGETS, ["figure", "code", "measured", "target", "from",
                                     "wall [s]", "CPU [s]", "date, load"], cells)


def full_analysis():
    """The 100,000 variants themselves, ``--analysis-only``, as a process: wall, peak MB."""
    with tempfile.TemporaryDirectory() as tmp:
        s = study(tmp, {"control.zeta_plt": {"start": 0.05, "stop": 0.5, "num": 100},
                        "control.nu_rot": {"start": 0.01, "stop": 0.2, "num": 100},
                        "control.m_tau_g": {"start": 0.0, "stop": 0.9, "num": 10},
                        "control.k_beta_strategy": ["zeta"]})
        cmd = [sys.executable, "-m", "fowt_tune", "batch", str(s), "-o",
               str(Path(tmp) / "big"), "-q", "--analysis-only"]
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        wall = time.perf_counter() - start
    return wall, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def rosco_comparison():
    """ROSCO's toolbox per variant and as a process against ``fowt-tune schedule``."""
    try:
        per_rosco = rosco_toolbox_per_variant()
    except ImportError:
        print("rosco not installed: no toolbox comparison")
        return
    print(f"ROSCO toolbox tune_controller + write_DISCON: {per_rosco * 1e3:.0f} ms/variant")
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run(["fowt-tune", "schedule", str(CASE), "-o", tmp, "--force", "-q"],
                       check=True, capture_output=True)
        t_cli = time.perf_counter() - start
        script = ("import sys; sys.argv=['x'];"
                  "from benchmarks.bench_batch import rosco_toolbox_per_variant as f; f(1)")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", script], check=True, capture_output=True,
                       cwd=ROOT)
        t_rosco = time.perf_counter() - start
    print(f"fowt-tune schedule (process, end to end): {t_cli:.2f} s; ROSCO toolbox as a "
          f"process on the same case: {t_rosco:.2f} s; ratio {t_rosco / t_cli:.1f}x")


def main(argv=None):
    import argparse
    import statistics
    from datetime import date

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller grids")
    parser.add_argument("--full", action="store_true", help="the 100,000 variants themselves")
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--against", type=Path, help="another source tree to interleave")
    parser.add_argument("--label", help="name of the --against tree (default its folder)")
    parser.add_argument("--rounds", "--repeat", type=int, default=1, dest="rounds")
    parser.add_argument("--record", action="store_true")
    parser.add_argument("--rosco", action="store_true", help="ROSCO's toolbox comparison")
    args = parser.parse_args(argv)
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if args.profile:
        print("written batch, 20 variants (zeta), top functions by own time:")
        print("\n".join(profile_summary(5, 4, "zeta")))
    grids = (*GRIDS["quick" if args.quick else "default"], *GRIDS["recommended"])
    trees = {"this": ROOT}
    if args.against is not None:
        trees[args.label or args.against.name] = args.against.resolve()
    runs = {label: [] for label in trees}
    loads = []
    for _ in range(args.rounds):
        for label, tree in trees.items():  # interleaved: the same load for both
            runs[label].append(_in_child(tree, grids))
            loads.append(os.getloadavg()[0])
    base = dict(date=date.today().isoformat(), cpus=os.cpu_count(),
                load_1min=f"{statistics.median(loads):.2f}", **_provenance())
    rows = []
    for label, measured in runs.items():
        for name, (what, target, unit, _) in TARGETS.items():
            value = figure_value(name, measured)
            wall = statistics.median(r[name]["wall"] for r in measured)
            cpu = statistics.median(r[name]["cpu"] for r in measured)
            n = measured[0][name]["variants"]
            print(f"{label:>10s} {name:12s} {what}: {value:.3g} {unit} (target "
                  f"{'>=' if name == 'ideal' else '<='} {target:g}): {verdict(name, value)}; "
                  f"{n} variants in {wall:.2f} s wall, {cpu:.2f} s CPU"
                  + (f", median of {len(measured)}" if len(measured) > 1 else ""))
            rows.append(dict(base, figure=name, tree=label, value=f"{value:.4g}", unit=unit,
                             target=target, variants=n, wall_s=f"{wall:.4g}",
                             cpu_s=f"{cpu:.4g}", repeats=len(measured)))
            if label != "this":
                rows[-1]["commit"] = label
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")
    if args.full:
        wall, peak = full_analysis()
        print(f"batch --analysis-only, 100,000 variants (process): {wall:.1f} s (target "
              f"<= 60 s): {'meets' if wall <= 60 else 'MISSES'}; peak memory {peak:.0f} MB")
    if args.rosco:
        rosco_comparison()
    if args.record:
        record(rows)
        print(f"recorded {len(rows)} rows in {RESULTS.relative_to(ROOT)} and the README table")


if __name__ == "__main__":
    main()
