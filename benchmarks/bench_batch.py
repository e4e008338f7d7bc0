"""Batch speed against issue 29's targets, and against ROSCO's own toolbox.

Run on demand: ``python benchmarks/bench_batch.py [--quick] [--full] [--profile]
[--against TREE]`` (``--full``: the 100,000 variants themselves, else 1,000 and the linear
extrapolation).
Prints each figure against its target:

* 1,000 variants × 20 operating points, full analysis + DISCON.IN + schedule.csv (target
  ≤ 5 s), and a resume of that finished batch (target ≤ 1 s);
* ``--screen ideal --analysis-only`` against the written batch (target ≥ 5× faster);
* 100,000 variants, ``--analysis-only`` (target ≤ 60 s) and its peak memory;
* ROSCO's toolbox (``tune_controller`` + ``write_DISCON``) per variant on the same machine, and
  the per-variant throughput ratio;
* ``fowt-tune schedule`` end to end as a process vs ROSCO's toolbox as a process on the same
  case.

``--profile`` adds the functions with the most own time in the written batch (the summary
committed with a measurement, so that the next regression is visible). ``--against TREE``
times the written batch and its resume in child processes of this tree and of TREE (another
checkout, e.g. ``git archive 2098f21``), interleaved, and prints their medians.
"""

from __future__ import annotations

import contextlib
import io
import os
import resource
import shutil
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


def against(tree, n_a, n_b, strategy, rounds=3):
    """Medians of interleaved child runs of :func:`written_batch` in this tree and ``tree``."""
    import json
    import statistics

    # this file's written_batch, on the fowt_tune of each tree (first on PYTHONPATH)
    script = ("import importlib.util, json; spec = importlib.util.spec_from_file_location("
              f"'bench_batch', {str(Path(__file__).resolve())!r}); "
              "bench = importlib.util.module_from_spec(spec); spec.loader.exec_module(bench); "
              f"print(json.dumps(bench.written_batch({n_a}, {n_b}, {strategy!r})))")
    times = {"this": [], "other": []}
    for _ in range(rounds):
        for label, path in (("other", Path(tree)), ("this", ROOT)):
            env = dict(os.environ, PYTHONPATH=str(path), PYTHONDONTWRITEBYTECODE="1")
            out = subprocess.run([sys.executable, "-c", script], check=True,
                                 capture_output=True, text=True, env=env, cwd=path).stdout
            times[label].append(json.loads(out.splitlines()[-1]))
    for label in ("other", "this"):
        w = statistics.median(r["write"] for r in times[label])
        r = statistics.median(r["resume"] for r in times[label])
        n = times[label][0]["variants"]
        print(f"{label:5s} ({tree if label == 'other' else ROOT}): {n} variants written "
              f"{w:.2f} s ({w / n * 1e3:.0f} ms/variant), resume {r:.2f} s "
              f"(median of {rounds}, interleaved)")


def main():
    quick = "--quick" in sys.argv
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if "--against" in sys.argv:
        tree = sys.argv[sys.argv.index("--against") + 1]
        against(tree, *((5, 4) if quick else (10, 10)), "zeta",
                rounds=int(sys.argv[sys.argv.index("--rounds") + 1]) if "--rounds" in sys.argv
                else 3)
        return
    if "--profile" in sys.argv:
        print("written batch, 20 variants (zeta), top functions by own time:")
        print("\n".join(profile_summary(5, 4, "zeta")))
    from fowt_tune.inputs.study import load_study
    from fowt_tune.outputs.batch import run_batch

    with tempfile.TemporaryDirectory() as tmp:
        n_a, n_b = (10, 10) if quick else (40, 25)
        s = study(tmp, {"control.zeta_plt": {"start": 0.05, "stop": 0.5, "num": n_a},
                        "control.nu_rot": {"start": 0.01, "stop": 0.2, "num": n_b}})
        t, result = timed(lambda: run_batch(load_study(s), Path(tmp) / "out"))
        n = len(result.summary)
        per_ours = t / n
        print(f"batch, {n} variants x 20 points, analysis + DISCON.IN + schedule.csv: "
              f"{t:.2f} s ({per_ours * 1e3:.2f} ms/variant; target 1000 in <= 5 s)")
        t_resume, _ = timed(lambda: run_batch(load_study(s), Path(tmp) / "out"))
        print(f"resume of that finished batch: {t_resume:.2f} s (target <= 1 s)")
        shutil.rmtree(Path(tmp) / "out")
        t_ideal, _ = timed(lambda: run_batch(load_study(s), Path(tmp) / "ideal",
                                             analysis_only=True, screen="ideal"))
        print(f"batch --screen ideal --analysis-only, {n} variants: {t_ideal:.2f} s "
              f"({t / t_ideal:.1f}x faster than the written batch; target >= 5x)")

        # 100,000 only with --full: at today's per-variant gate it runs for hours
        big = (100, 100, 10) if "--full" in sys.argv else (5, 4, 5) if quick else (10, 10, 10)
        s = study(tmp, {"control.zeta_plt": {"start": 0.05, "stop": 0.5, "num": big[0]},
                        "control.nu_rot": {"start": 0.01, "stop": 0.2, "num": big[1]},
                        "control.m_tau_g": {"start": 0.0, "stop": 0.9, "num": big[2]}})
        cmd = [sys.executable, "-m", "fowt_tune", "batch", str(s), "-o",
               str(Path(tmp) / "big"), "-q", "--analysis-only"]
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        t_big = time.perf_counter() - start
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        n_big = big[0] * big[1] * big[2]
        print(f"batch --analysis-only, {n_big} variants: {t_big:.2f} s "
              f"(linearly {t_big * 100_000 / n_big:.0f} s for 100,000; target <= 60 s), "
              f"peak memory {peak:.0f} MB")

    try:
        per_rosco = rosco_toolbox_per_variant()
    except ImportError:
        print("rosco not installed: no toolbox comparison")
        return
    print(f"ROSCO toolbox tune_controller + write_DISCON: {per_rosco * 1e3:.0f} ms/variant; "
          f"fowt-tune is {per_rosco / per_ours:.0f}x faster per variant (target >= 100x)")

    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run(["fowt-tune", "schedule", str(CASE), "-o", tmp, "--force", "-q"],
                       check=True, capture_output=True)
        t_cli = time.perf_counter() - start
        script = ("import time; t=time.perf_counter(); import sys; sys.argv=['x'];"
                  "from benchmarks.bench_batch import rosco_toolbox_per_variant as f; f(1)")
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", script], check=True, capture_output=True,
                       cwd=ROOT)
        t_rosco = time.perf_counter() - start
    print(f"fowt-tune schedule (process, end to end): {t_cli:.2f} s; ROSCO toolbox as a "
          f"process on the same case: {t_rosco:.2f} s; ratio {t_rosco / t_cli:.1f}x")


if __name__ == "__main__":
    main()
