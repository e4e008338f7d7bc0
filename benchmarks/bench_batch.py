"""Batch speed against the issue-5 targets, and against ROSCO's own toolbox.

Run on demand: ``python benchmarks/bench_batch.py [--quick]``. Prints

* 1,000 variants × 20 operating points, full analysis + DISCON.IN + schedule.csv (target ≤ 5 s);
* 100,000 variants, ``--analysis-only`` (target ≤ 10 s) and its peak memory;
* ROSCO's toolbox (``tune_controller`` + ``write_DISCON``) per variant on the same machine, and
  the per-variant throughput ratio (target ≥ 100×);
* ``fowt-tune schedule`` end to end as a process vs ROSCO's toolbox as a process on the same
  case.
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


def main():
    quick = "--quick" in sys.argv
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
        shutil.rmtree(Path(tmp) / "out")

        big = (10, 10, 10) if quick else (100, 100, 10)
        s = study(tmp, {"control.zeta_plt": {"start": 0.05, "stop": 0.5, "num": big[0]},
                        "control.nu_rot": {"start": 0.01, "stop": 0.2, "num": big[1]},
                        "control.m_tau_g": {"start": 0.0, "stop": 0.9, "num": big[2]}})
        cmd = [sys.executable, "-m", "fowt_tune", "batch", str(s), "-o",
               str(Path(tmp) / "big"), "-q", "--analysis-only"]
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        t_big = time.perf_counter() - start
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        print(f"batch --analysis-only, {big[0] * big[1] * big[2]} variants: {t_big:.2f} s "
              f"(target 100,000 in <= 10 s), peak memory {peak:.0f} MB")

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
