"""Speed of the core analysis (run on demand: ``python benchmarks/bench_schedule.py``).

Measures `tune` on the bundled IEA-15 example for each k_beta strategy and the batched
analysis over many design variants (operating points × variants in one numpy call).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from fowt_tune.inputs.case import load_case
from fowt_tune.core.laws import k_beta_zeta, speed_pi_gains
from fowt_tune.core.model import Gains, closed_loop
from fowt_tune.core.modes import modal_analysis
from fowt_tune.tuning.schedule import tune

CASE = Path(__file__).resolve().parents[1] / "examples" / "iea15_volturnus" / "case.yaml"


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


if __name__ == "__main__":
    main()
