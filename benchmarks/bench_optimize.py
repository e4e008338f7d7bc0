"""Speed of ``fowt-tune optimize`` on the IEA-15 example (issue 32: <= 2 minutes on 2 cores).

Runs the example command of docs/optimize.md (default search: population 48, 40 generations;
``--model full-order``, the case's plant model, or ``2-dof`` with the campaign's rigid tower
and WAMIT waves) ``--repeat`` times and prints each wall time, the median, the machine's load
average and the OpenFAST flights the same search would need (designs x above-rated wind
speeds x 3 seeds x 700 s, at the campaign's 15 min per flight)::

    nice -n 10 python benchmarks/bench_optimize.py [--repeat 3] [--workers 2] [--model 2-dof]
        [--population 48] [--generations 40]

Run on demand (not in CI); others' load distorts the timings, so the load average is printed
beside them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
#: The example's seas (WEIS 2.0's defaults, the campaign's SEA) [m/s:m:s].
SEA = ("4:1.10:8.52,6:1.18:8.31,8:1.32:8.01,10:1.54:7.65,12:1.84:7.44,14:2.19:7.46,"
       "16:2.60:7.64,18:3.06:8.05,20:3.62:8.52,22:4.03:8.99,24:4.52:9.45")
#: The campaign's rigid tower and RNA (bench_openfast_campaign.TOWER).
TOWER = ("--tower-base-height", "15", "--rna-mass", "1.017e6", "--tower-mass", "1.263e6",
         "--tower-cm-height", "71")
TARGET = 120.0
TARGET_TEXT = "<= 120 s"


def command(outdir, workers, model="full-order", population=48, generations=40):
    """The example command (docs/optimize.md) into ``outdir``.

    Parameters
    ----------
    outdir : Path
    workers : int
    model : str
        ``full-order`` or ``2-dof``.
    population, generations : int

    Returns
    -------
    list of str
    """
    two_dof = (["--wamit", str(EXAMPLE / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3"),
                "--sea", SEA, *TOWER] if model == "2-dof" else [])
    return [sys.executable, "-m", "fowt_tune", "optimize", str(EXAMPLE / "case.yaml"), "-o",
            str(outdir), "--baseline", str(EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"),
            "--model", model, *two_dof, "--population", str(population), "--generations",
            str(generations), "--workers", str(workers), "--force", "--format", "json"]


def main(argv=None):
    import json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--model", choices=("full-order", "2-dof"), default="full-order")
    parser.add_argument("--population", type=int, default=48)
    parser.add_argument("--generations", type=int, default=40)
    args = parser.parse_args(argv)
    times, evaluations = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            load = os.getloadavg()[0]
            start = time.perf_counter()
            proc = subprocess.run(command(Path(tmp) / f"run{i}", args.workers, args.model,
                                          args.population, args.generations),
                                  capture_output=True, text=True, cwd=ROOT)
            wall = time.perf_counter() - start
            if proc.returncode not in (0, 1):
                print(proc.stderr)
                return 2
            data = json.loads(proc.stdout)
            evaluations = data.get("evaluations")
            times.append(wall)
            print(f"run {i + 1}: {wall:.1f} s wall ({data.get('seconds')} s search), "
                  f"{evaluations} designs, load average {load:.1f}", flush=True)
    median = statistics.median(times)
    flights = (evaluations or 0) * 14 * 3
    print(f"median {median:.1f} s (target {TARGET_TEXT}: {'met' if median <= TARGET else 'MISSED'})")
    print(f"the same search in OpenFAST: {evaluations} designs x 14 wind speeds x 3 seeds = "
          f"{flights:,} flights of 700 s, ~{flights * 0.25:,.0f} core-hours at 15 min each")
    return 0


if __name__ == "__main__":
    sys.exit(main())
