"""Speed of the time-domain simulation with ROSCO in the loop (run on demand:
``python benchmarks/bench_simulate.py``).

1. One 600 s simulation at dt = 0.01 s (60 000 ROSCO calls), turbulent wind and JONSWAP
   waves, of the committed ``schedules/iea15_coupled_0.25`` tuning: wall time and ratio to real
   time (target: <= 10 s, >= 60x).
2. 12 wind speeds x 2 tunings x 1 seed of 600 s, run as parallel child processes on all
   cores (target: <= 2 minutes).
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from fowt_tune.inputs.case import load_case
from fowt_tune.simulate import environment as env
from fowt_tune.simulate.model import FowtModel
from fowt_tune.simulate.run import simulate

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
WAMIT = ROOT / "examples" / "iea15_volturnus" / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3"
STABLE = ROOT / "schedules" / "iea15_coupled_0.25" / "DISCON.IN"
TUNINGS = [ROOT / "schedules" / "iea15_reference" / "DISCON.IN",
           ROOT / "schedules" / "iea15_zeta_0.25" / "DISCON.IN"]


def main():
    model = FowtModel.from_case(load_case(CASE))
    excitation = env.read_wamit_excitation(WAMIT)
    waves = env.parse_waves("jonswap:1.5,11,2,seed=1")
    duration, dt = 600.0, 0.01

    start = time.perf_counter()
    run = simulate(model, STABLE, env.parse_wind("kaimal:14,B,seed=1"), waves,
                   duration=duration, dt=dt, excitation=excitation)
    total = time.perf_counter() - start
    print(f"single 600 s run, dt = {dt} s ({len(run.data)} steps, ok={run.ok}): "
          f"child {run.wall_time:.2f} s, total {total:.2f} s including set-up, "
          f"{duration / total:.0f}x real time")

    speeds = [4.0, 6.0, 8.0, 10.0, 11.0, 12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 24.0]
    jobs = [(v, t) for v in speeds for t in TUNINGS]
    workers = os.cpu_count() or 1

    def one(job):
        v, tuning = job
        return simulate(model, tuning, env.parse_wind(f"kaimal:{v:g},B,seed=1"), waves,
                        duration=duration, dt=dt, excitation=excitation)

    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(one, jobs))
    total = time.perf_counter() - start
    ok = sum(r.ok for r in results)
    for (v, tuning), r in zip(jobs, results):
        if not r.ok:
            print(f"  {tuning.parent.name} at {v:g} m/s stopped: {r.error}")
    print(f"sweep 12 wind speeds x 2 tunings x 1 seed of 600 s on {workers} cores: "
          f"{total:.1f} s wall ({ok}/{len(results)} complete, "
          f"{len(results) * duration / total:.0f}x real time overall)")


if __name__ == "__main__":
    main()
