"""Speed of the core analysis (run on demand: ``python benchmarks/bench_schedule.py [N]``).

Measures `tune` on the bundled IEA-15 example for each k_beta strategy, the batched
analysis over many design variants (operating points × variants in one numpy call), and
``fowt-tune schedule`` end to end as a process (median of N runs, target <= 0.40 s) beside
ROSCO's toolbox (``tune_controller`` + ``write_DISCON``) as a process on the same case. The
machine's load average is printed with the timings: they mean little on a busy machine.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fowt_tune.inputs.case import load_case
from fowt_tune.core.laws import k_beta_zeta, speed_pi_gains
from fowt_tune.core.model import Gains, closed_loop
from fowt_tune.core.modes import modal_analysis
from fowt_tune.tuning.schedule import tune

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"


def best_of(func, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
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
        A = closed_loop(plant, Gains(k_P=k_P, k_I=k_I, k_beta=k_beta, k_tau_g=0.0))
        return modal_analysis(A)

    t = best_of(batched, 3)
    print(f"modal analysis of {variants} variants x 20 points: {t * 1e3:.0f} ms "
          f"({t / (variants * 20) * 1e6:.2f} us per closed loop)")

    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    cli = median_process([sys.executable, "-m", "fowt_tune", "schedule", str(CASE), "-o",
                          "{tmp}", "--force", "-q"], runs)
    print(f"fowt-tune schedule (process, end to end): median {cli:.3f} s of {runs} runs "
          f"(target <= 0.40 s); load average {os.getloadavg()[0]:.1f}")
    script = ("import sys; sys.argv = ['x']; "
              "from benchmarks.bench_batch import rosco_toolbox_per_variant as f; f(1)")
    try:
        toolbox = median_process([sys.executable, "-c", script], max(1, runs // 3))
    except subprocess.CalledProcessError:
        print("rosco not installed: no toolbox comparison")
        return
    print(f"ROSCO toolbox as a process on the same case: median {toolbox:.3f} s; "
          f"ratio {toolbox / cli:.1f}x")


def median_process(cmd, runs):
    """Median wall time [s] of ``runs`` runs of ``cmd`` ("{tmp}" -> a fresh folder)."""
    times = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            args = [a.replace("{tmp}", tmp) for a in cmd]
            start = time.perf_counter()
            subprocess.run(args, check=True, capture_output=True, cwd=ROOT)
            times.append(time.perf_counter() - start)
    return statistics.median(times)


if __name__ == "__main__":
    main()
