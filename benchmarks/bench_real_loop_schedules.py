"""Committed tunings: the schedule's zeta_plt_coupled (ROSCO's filtered loop, analysed by
``fowt-tune schedule``) against a free decay flown by ROSCO's libdiscon in the 2-DOF model.

Run: ``python benchmarks/bench_real_loop_schedules.py [duration_s]`` (all committed tunings,
12, 14, 18, 22 m/s). The test suite checks a few combinations (tests/tuning/test_real_loop.py).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
WINDS = (12.0, 14.0, 18.0, 22.0)


def schedule_vs_decay(name, wind, duration=100.0, offset_deg=0.1):
    """(schedule zeta_plt_coupled, simulated zeta, linear zeta of the simulation model)."""
    import yaml

    from fowt_tune.inputs.case import load_case
    from fowt_tune.simulate.decay import free_decay
    from fowt_tune.simulate.model import FowtModel

    entries = yaml.safe_load((ROOT / "schedules" / "schedules.yaml").read_text())["schedules"]
    case_path = (ROOT / "schedules" / entries[name]["case"]).resolve()
    frame = pd.read_csv(ROOT / "schedules" / name / "schedule.csv", comment="#")
    row = frame[frame.wind_speed == wind].iloc[0]
    model = FowtModel.from_case(load_case(case_path), actuator_bandwidth=math.inf)
    r = free_decay(model, ROOT / "schedules" / name / "DISCON.IN", wind, duration=duration,
                   phi_offset=math.radians(offset_deg), delay=False)
    return float(row.zeta_plt_coupled), r


def main(duration=100.0):
    import yaml

    names = list(yaml.safe_load((ROOT / "schedules" / "schedules.yaml").read_text())
                 ["schedules"])
    for name in names:
        for wind in WINDS:
            t = time.perf_counter()
            z_sched, r = schedule_vs_decay(name, wind, duration)
            if not r["ok"]:
                print(f"{name:28s} {wind:5.1f} m/s  simulation failed: {r['error']}")
                continue
            print(f"{name:28s} {wind:5.1f} m/s  schedule {z_sched:+.4f}  sim "
                  f"{r['zeta_sim']:+.4f}  lin(sim model) {r['zeta_lin']:+.4f}  "
                  f"|d| {abs(z_sched - r['zeta_sim']):.4f}  ({time.perf_counter() - t:.1f} s)")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 100.0)
