"""Speed of the core analysis (on demand:
``python benchmarks/bench_schedule.py [N] [--startup | --plots | --lin]``).

Measures `tune` on the bundled IEA-15 example for each k_beta strategy, the batched
analysis over many design variants (operating points × variants in one numpy call), and
``fowt-tune schedule`` end to end as a process (median of N interleaved runs) beside
``python -c "import numpy"``, the floor no numpy program goes below: the target is
:data:`FLOOR_RATIO` times that floor (issue 30; the absolute start-up targets of issues 15
and 17 are retired), and beside ROSCO's toolbox (``tune_controller`` + ``write_DISCON``) as
a process on the same case. The process median is taken for the console script (when
installed beside this Python) and for ``python -m fowt_tune``. ``--startup`` measures only
those processes. ``--plots`` measures the figures: ``schedule --plots`` and ``plot OUTDIR``
as processes, beside ``schedule`` without figures and the import of numpy and matplotlib's
classes as the commands import them (their floor), and the five figures drawn with their data
ready. ``--lin`` measures the example tuned from the ``rosco`` wheel's 240 IEA-15 ``.lin``
files: reading them, and ``schedule`` on a case that names them. The machine's load average
is printed with the timings: they mean little on a busy machine; the child's CPU time is
printed too.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fowt_tune.inputs.case import load_case
from fowt_tune.core.laws import k_beta_zeta, speed_pi_gains
from fowt_tune.core.rosco_loop import build_loop, loop_modes
from fowt_tune.tuning.schedule import tune

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
#: ``fowt-tune schedule`` of the example, end to end, within this many times the median of
#: ``python -c "import numpy"`` run interleaved with it. [-]
FLOOR_RATIO = 3.0


def best_of(func, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    runs = int(args[0]) if args else 15
    if "--plots" in sys.argv:
        figures(runs)
        return
    if "--lin" in sys.argv:
        linearizations(runs)
        return
    if "--startup" not in sys.argv:
        in_process()
    cli = startup(runs)
    if "--startup" not in sys.argv:
        toolbox_comparison(runs, cli)


def in_process():
    for strategy in ("zeta", "coupled", "rosco", "none"):
        case = load_case(CASE, {"control.k_beta_strategy": strategy})
        print(f"tune(IEA-15, {strategy:8s}, 20 points): {best_of(lambda: tune(case)) * 1e3:7.1f} ms")
    result = tune(load_case(CASE))
    variants = 5000
    plant = result.plant.take((None, slice(None)))  # (1, 20) -> broadcast over variants
    zeta = np.linspace(0.05, 0.5, variants)[:, None]
    nu = np.linspace(0.01, 0.3, variants)[:, None]

    def batched():
        k_P, k_I = speed_pi_gains(plant, 1.0, nu)
        k_beta = k_beta_zeta(plant, zeta)
        return loop_modes(build_loop(plant, k_P, k_I, k_beta).A)

    t = best_of(batched, 3)
    print(f"modal analysis of {variants} variants x 20 points: {t * 1e3:.0f} ms "
          f"({t / (variants * 20) * 1e6:.2f} us per closed loop)")


def startup(runs):
    """Print and return the median [s] of ``fowt-tune schedule`` as a process, end to end.

    The commands run in turn, round after round, beside ``python -c "import numpy"``, so a
    machine whose speed drifts during the measurement shifts all of them alike; the ratio to
    that floor is printed too (the number to compare between machines), and the import of
    the core dependencies (numpy, click, yaml, pathlib) as the floor no start of ``schedule``
    goes below.
    """
    tail = ["schedule", str(CASE), "-o", "{tmp}", "--force", "-q"]
    commands = {"floor, python -c 'import numpy'": [sys.executable, "-c", "import numpy"],
                # what schedule cannot start without: its arrays, its command line (click), the
                # case file (yaml) and paths
                "floor of the core dependencies, python -c 'import numpy, click, yaml, pathlib'":
                    [sys.executable, "-c", "import numpy, click, yaml, pathlib"]}
    console = Path(sys.executable).with_name("fowt-tune")
    if console.exists():
        commands["fowt-tune schedule (console script, end to end)"] = [str(console), *tail]
    commands["python -m fowt_tune schedule (end to end)"] = [sys.executable, "-m", "fowt_tune",
                                                             *tail]
    walls = {name: [] for name in commands}
    cpus = {name: [] for name in commands}
    for _ in range(runs):
        for name, cmd in commands.items():
            cpu = []
            walls[name].append(median_process(cmd, 1, cpu))
            cpus[name].append(cpu[-1])
    floor = statistics.median(next(iter(walls.values())))
    for name in commands:
        wall = statistics.median(walls[name])
        met = "met" if wall <= FLOOR_RATIO * floor else "MISSED"
        target = "" if name.startswith("floor") else f", target <= {FLOOR_RATIO:g}x: {met}"
        print(f"{name}: median {wall:.3f} s (CPU {statistics.median(cpus[name]):.3f} s, "
              f"{wall / floor:.2f}x the floor{target}) of {runs} interleaved runs; "
              f"load average {os.getloadavg()[0]:.1f}")
    return statistics.median(walls[name])


def figures(runs):
    """Print the medians [s] of the figure commands and of drawing the figures in-process."""
    from fowt_tune.outputs import figure_data, plots
    from fowt_tune.outputs.files import tuning_files

    result = tune(load_case(CASE))
    with tempfile.TemporaryDirectory() as tmp:
        files = tuning_files(result, Path(tmp))
        data = figure_data.result_figure_data(result, files, Path(tmp))
        plots.write_plots(data, tmp, force=True)  # imports and caches warm
        draw, draw_cpu = [], []
        for _ in range(runs):
            start, cpu_start = time.perf_counter(), time.process_time()
            plots.write_plots(data, tmp, force=True)
            draw.append(time.perf_counter() - start)
            draw_cpu.append(time.process_time() - cpu_start)
        print(f"five figures, data ready (one reused Agg figure): median "
              f"{statistics.median(draw):.3f} s (CPU {statistics.median(draw_cpu):.3f} s) of "
              f"{runs} runs; load average {os.getloadavg()[0]:.1f}")
    console = Path(sys.executable).with_name("fowt-tune")
    exe = [str(console)] if console.exists() else [sys.executable, "-m", "fowt_tune"]
    cpu = []
    # the floor no figure command goes below: numpy and the matplotlib classes the figures
    # use, imported as the commands import them
    floor = median_process([sys.executable, "-c", "from fowt_tune.outputs.plots import "
                            "require_matplotlib as r; r(docstrings=False)"], runs, cpu)
    print(f"floor, importing numpy and matplotlib's Figure and Agg canvas as the commands do: "
          f"median {floor:.3f} s (CPU {cpu[-1]:.3f} s) of {runs} runs")
    base = ["schedule", str(CASE), "-o", "{tmp}", "--force", "-q"]
    plain = median_process(exe + base, runs, cpu)
    print(f"fowt-tune schedule: median {plain:.3f} s (CPU {cpu[-1]:.3f} s) of {runs} runs; "
          f"load average {os.getloadavg()[0]:.1f}")
    with_plots = median_process(exe + base + ["--plots"], runs, cpu)
    print(f"fowt-tune schedule --plots: median {with_plots:.3f} s (CPU {cpu[-1]:.3f} s) "
          f"(figures add {with_plots - plain:.3f} s); load average "
          f"{os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(exe + ["schedule", str(CASE), "-o", tmp, "--force", "-q"], check=True,
                       capture_output=True, cwd=ROOT)
        t = median_process(exe + ["plot", tmp, "--case", str(CASE), "--force"], runs, cpu)
        print(f"fowt-tune plot OUTDIR --case CASE: median {t:.3f} s (CPU {cpu[-1]:.3f} s) of "
              f"{runs} runs; load average {os.getloadavg()[0]:.1f}")
        t = median_process(exe + ["plot", tmp, "--force"], runs, cpu)
        print(f"fowt-tune plot OUTDIR (case from the DISCON.IN header): median {t:.3f} s "
              f"(CPU {cpu[-1]:.3f} s)")


def linearizations(runs):
    """Print the medians [s] of the example tuned from ROSCO 2.10.6's 240 IEA-15 ``.lin``
    files (the ``rosco`` wheel's examples): reading them, and ``fowt-tune schedule`` as a
    process on a case that names them."""
    import importlib.util

    from fowt_tune.inputs.lin_sensitivities import operating_points_from_lin

    spec = importlib.util.find_spec("rosco")
    folder = None if spec is None else (Path(spec.origin).resolve().parents[1] / "Examples"
                                        / "Test_Cases" / "IEA-15-240-RWT"
                                        / "IEA-15-240-RWT-UMaineSemi" / "linearizations")
    if folder is None or not folder.is_dir():
        print("rosco not installed (or without its examples): no .lin benchmark")
        return
    files = sorted(folder.glob("*.lin"))
    t = best_of(lambda: operating_points_from_lin(files), max(1, runs // 3))
    print(f"read {len(files)} .lin files: best {t:.2f} s ({t / len(files) * 1e3:.1f} ms per "
          f"file); load average {os.getloadavg()[0]:.1f}")
    text = CASE.read_text()
    text = text.replace("sensitivities: openfast_linearization_sensitivities.csv",
                        f'openfast_lin: "{folder}/*.lin"')
    text = text.replace("performance_file: Cp_Ct_Cq.IEA15MW.txt",
                        f'performance_file: "{CASE.parent / "Cp_Ct_Cq.IEA15MW.txt"}"')
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "case_lin.yaml"
        case.write_text(text)
        console = Path(sys.executable).with_name("fowt-tune")
        exe = [str(console)] if console.exists() else [sys.executable, "-m", "fowt_tune"]
        cpu = []
        t = median_process(exe + ["schedule", str(case), "-o", "{tmp}", "--force", "-q"],
                           runs, cpu)
        print(f"fowt-tune schedule from the {len(files)} .lin files: median {t:.2f} s (CPU "
              f"{cpu[-1]:.2f} s) of {runs} runs; load average {os.getloadavg()[0]:.1f}")


def toolbox_comparison(runs, cli):
    """Print ROSCO's toolbox as a process on the same case beside ``cli`` [s]."""
    script = ("import sys; sys.argv = ['x']; "
              "from benchmarks.bench_batch import rosco_toolbox_per_variant as f; f(1)")
    try:
        toolbox = median_process([sys.executable, "-c", script], max(1, runs // 3))
    except subprocess.CalledProcessError:
        print("rosco not installed: no toolbox comparison")
        return
    print(f"ROSCO toolbox as a process on the same case: median {toolbox:.3f} s; "
          f"ratio {toolbox / cli:.1f}x")


def median_process(cmd, runs, cpu=None):
    """Median wall time [s] of ``runs`` runs of ``cmd`` ("{tmp}" -> a fresh folder).

    ``cpu``, a list, receives the median user + system CPU time [s] of the child, which a busy
    machine inflates less than the wall time.
    """
    times, cpu_times = [], []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            args = [a.replace("{tmp}", tmp) for a in cmd]
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run(args, check=True, capture_output=True, cwd=ROOT)
            times.append(time.perf_counter() - start)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu_times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    if cpu is not None:
        cpu.append(statistics.median(cpu_times))
    return statistics.median(times)


if __name__ == "__main__":
    main()
