"""Cost of the batch screens: the paper's loop (``--screen ideal``) against the loop ROSCO
runs (``--screen real``), analysis only, no stable intervals (as batch summaries).

Run: ``python benchmarks/bench_batch_screen.py [variants]``; prints seconds and the
extrapolation to issue 5's 100,000 variants x 20 points.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(variants=2000):
    from fowt_tune.inputs.case import load_case
    from fowt_tune.tuning.inputs import analysis_inputs
    from fowt_tune.tuning.rosco_parameters import loop_parameters, loop_settings
    from fowt_tune.tuning.schedule import analyse

    case = load_case(ROOT / "examples" / "iea15_volturnus" / "case.yaml",
                     {"control.k_beta_strategy": "zeta"})
    inp = analysis_inputs(case, [{"control.zeta_plt": z}
                                 for z in np.linspace(0.05, 0.5, variants)])
    settings = loop_settings(loop_parameters(case, inp.plant.take(0).nu_plt, inp.above[0]))
    for label, extra in (("ideal", {}), ("real", {"settings": settings})):
        t = time.perf_counter()
        analyse(inp.plant, **inp.controls, intervals=False, **extra)
        dt = time.perf_counter() - t
        print(f"{label:5s} {variants} variants x {inp.shape[1]} points: {dt:.3f} s "
              f"-> {dt / variants * 1e5:.1f} s per 100,000 variants")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
