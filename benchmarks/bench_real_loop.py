"""ROSCO's filtered loop against ROSCO's compiled controller, and the cost of its analysis
(run on demand: ``python benchmarks/bench_real_loop.py [--quick]``).

1. Free decays (steady wind, still water, 0.02° initial platform pitch, 300 s) of ROSCO's shipped
   IEA-15/VolturnUS-S DISCON.IN and every committed ``schedules/*/DISCON.IN`` at 12, 14, 18
   and 22 m/s, flown by libdiscon in the 2-DOF model; the platform damping fitted to phi(t)
   against the linear model of :mod:`fowt_tune.core.rosco_loop` (target: within 0.01) and the
   paper's idealised loop with the same gains.
2. Cost of the real-loop analysis (modes and the exact stable k_beta interval) per
   (V = 1000, n = 20) batch.

Measured (2026-12-16, 2 shared cores at load ~6): every |zeta_sim − zeta_lin| <= 0.0008 over
the 28 decays (shipped file 12/14/18/22 m/s: lin +0.0141/+0.1539/+0.2393/+0.1461, sim
+0.0139/+0.1535/+0.2385/+0.1463; idealised loop −0.054/−0.003/+0.034/+0.058). Cost: 13
states, build 0.2 s, modes 6.3 s, stable interval 8.8 s per 20 000 points (~1500 s per
100 000 variants x 20 points).
"""

from __future__ import annotations

import math
import re
import sys
import tempfile
import time
from dataclasses import fields
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "tests" / "data" / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
CP_CASE = ROOT / "examples" / "iea15_volturnus" / "case_cp_surface.yaml"
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
WINDS = (12.0, 14.0, 18.0, 22.0)
#: Initial platform-pitch offset. Small: the decay of ROSCO's shipped file at 18 m/s is
#: amplitude dependent (fitted zeta 0.236 / 0.223 / 0.178 from 0.05° / 0.2° / 1°; linear
#: model 0.239); growing cases are fitted up to 10x this (0.2°). [deg]
OFFSET_DEG = 0.02


def shipped_copy(folder: Path) -> Path:
    """The shipped file with PerfFileName pointing at the example's Cp file."""
    perf = (ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt").resolve()
    dst = folder / "DISCON.IN"
    dst.write_text(re.sub(r'^"[^"]*"(\s+! PerfFileName)', f'"{perf}"\\1', SHIPPED.read_text(),
                          flags=re.MULTILINE))
    return dst


def free_decay_table(duration):
    from fowt_tune.inputs.case import load_case
    from fowt_tune.simulate.decay import free_decay
    from fowt_tune.simulate.model import FowtModel

    model = FowtModel.from_case(load_case(CP_CASE))
    tmp = Path(tempfile.mkdtemp(prefix="bench_real_loop_"))
    files = {"rosco_2.10_shipped": shipped_copy(tmp)}
    files.update({p.parent.name: p for p in sorted((ROOT / "schedules").glob("*/DISCON.IN"))})
    print(f"{'tuning':28s} {'V':>5s} {'zeta_ideal':>10s} {'zeta_lin':>9s} {'zeta_sim':>9s} "
          f"{'diff':>7s} {'nu_lin':>7s} {'nu_sim':>7s} {'window':>7s}")
    worst = 0.0
    for name, path in files.items():
        for v in WINDS:
            r = free_decay(model, path, v, duration=duration, phi_offset=math.radians(OFFSET_DEG))
            diff = r["zeta_sim"] - r["zeta_lin"]
            worst = max(worst, abs(diff))
            print(f"{name:28s} {v:5.1f} {r['zeta_ideal']:+10.4f} {r['zeta_lin']:+9.4f} "
                  f"{r['zeta_sim']:+9.4f} {diff:+7.4f} {r['nu_lin']:7.4f} {r['nu_sim']:7.4f} "
                  f"{r.get('fit_window', float('nan')):6.0f}s", flush=True)
    print(f"largest |zeta_sim - zeta_lin| = {worst:.4f} (target <= 0.01)")


def analysis_cost(V=1000, n=20):
    from fowt_tune.inputs.case import load_case
    from fowt_tune.core.rosco_loop import (
        LoopSettings,
        build_loop,
        gains_from_discon,
        loop_modes,
    )
    from fowt_tune.core.rosco_stability import stable_k_beta_interval
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.core.plant import Plant, plant_from_inputs
    from fowt_tune.tuning.inputs import above_rated_rows, load_operating_points

    case = load_case(CASE)
    pts = load_operating_points(case)
    ab = above_rated_rows(pts, case.turbine)
    plant = plant_from_inputs(pts, case.turbine, case.platform).take(ab)
    disc = read_discon(SHIPPED)
    k_P, k_I, k_beta = gains_from_discon(disc, pts.pitch[ab], pts.wind_speed[ab])
    idx = np.resize(np.arange(len(k_P)), n)
    rng = np.random.default_rng(0)
    big = Plant(**{f.name: np.broadcast_to(getattr(plant, f.name)[idx], (V, n))
                   * rng.uniform(0.9, 1.1, (V, n)) for f in fields(plant)})
    settings = LoopSettings.from_discon(disc)
    t0 = time.perf_counter()
    loop = build_loop(big, k_P[idx], k_I[idx], k_beta[idx], settings=settings)
    t1 = time.perf_counter()
    loop_modes(loop.A)
    t2 = time.perf_counter()
    stable_k_beta_interval(loop, k_beta[idx])
    t3 = time.perf_counter()
    m = loop.A.shape[-1]
    print(f"real loop ({m} states), V={V} x n={n}: build {t1 - t0:.2f} s, modes "
          f"{t2 - t1:.2f} s, stable k_beta interval {t3 - t2:.2f} s; per 100,000 variants: "
          f"{(t3 - t0) * 100000 / V:.0f} s (issue 5 target 10 s for the idealised loop)")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    analysis_cost(V=200 if quick else 1000)
    free_decay_table(150.0 if quick else 300.0)
