"""OpenFAST confirmation of ``fowt-tune optimize`` (issue 32 item 4, the proof), with provenance.

Flies the optimised file ``examples/iea15_volturnus/optimize/DISCON.IN`` in the flights of
``bench_openfast_plant.py``'s ``rosco`` part (the same winds, seas, seeds and code path:
12/14/18/22 m/s x seeds 1-3, 700 s, statistics over 100-700 s, the campaign's seas), and
compares it with ROSCO's shipped file flown there::

    FOWT_TUNE_OPENFAST=/path/to/openfast FOWT_TUNE_TURBSIM=/path/to/turbsim \\
        nice -n 10 python benchmarks/bench_openfast_optimize.py [--rundir DIR] [--rosco-rundir DIR]

Slow (hours of one core); CI does not run it. One OpenFAST process, resumable: every flight
keeps its result file under ``--rundir`` (default
``examples/iea15_volturnus/openfast/runs/optimize``, ignored by git). Seed 1 of every wind
speed is flown first. The TurbSim fields are made in ``--rundir`` with the same seeds as
the ROSCO flights' (TurbSim is deterministic per seed and input). ``--collect`` writes
``examples/iea15_volturnus/optimize/flights.csv`` (this file's flights and ROSCO's rows read
from ``--rosco-rundir``'s results, each with its provenance) and the comparison
``examples/iea15_volturnus/optimize/comparison.csv`` (per wind speed, seeds flown by both).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import bench_openfast_campaign as campaign  # noqa: E402
from benchmarks import bench_openfast_plant as plant  # noqa: E402

EXAMPLE = ROOT / "examples" / "iea15_volturnus"
OUT = EXAMPLE / "optimize"
OPTIMISED = OUT / "DISCON.IN"
SPEEDS = (12.0, 14.0, 18.0, 22.0)


def flights(rundir, wind_folder, label="optimized", discon=OPTIMISED):
    """The confirmation flights, seed 1 of every wind speed first: (task, key, row) as
    ``bench_openfast_plant.flights``.

    Parameters
    ----------
    rundir : Path
    wind_folder : Path
        TurbSim fields (shared with the ROSCO flights).
    label : str
    discon : Path

    Returns
    -------
    list of tuple
    """
    out = []
    for s in plant.SEEDS:
        for v in SPEEDS:
            setup = plant._setup(v, duration=plant.TURB_DURATION)
            hs, tp = campaign.SEA[v]
            key = f"turb_{label}_V{v:g}_s{s}_T{plant.TURB_DURATION:g}"
            out.append((("turb", setup, label, str(discon),
                         f"kaimal:{v:g},{campaign.TURBULENCE},seed={s}",
                         campaign.waves_text(v, s), str(rundir / "flights" / key),
                         str(wind_folder), plant.SKIP), key,
                        dict(kind="turbulent", tuning=label, wind_speed=v, seed=s,
                             release_deg=0.0, Hs=hs, Tp=tp, duration=plant.TURB_DURATION,
                             skip=plant.SKIP)))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rundir", type=Path,
                        default=EXAMPLE / "openfast" / "runs" / "optimize")
    parser.add_argument("--rosco-rundir", type=Path,
                        default=EXAMPLE / "openfast" / "runs" / "plant",
                        help="bench_openfast_plant's run folder (ROSCO's flights, the winds)")
    parser.add_argument("--collect", action="store_true",
                        help="write flights.csv and comparison.csv from finished flights")
    args = parser.parse_args(argv)
    rundir, rosco_dir = args.rundir.resolve(), args.rosco_rundir.resolve()
    order = flights(rundir, rundir / "wind")
    tasks = [t for t, _, _ in order]
    keys = [k for _, k, _ in order]
    rows = [dict(engine="openfast", **r) for _, _, r in order]
    if args.collect:
        rows, _ = campaign._collect(rows, keys, rundir / "results")
        base = [f for f in plant.flights("rosco", rosco_dir)]
        base_rows, _ = campaign._collect([dict(engine="openfast", **r) for _, _, r in base],
                                         [k for _, k, _ in base], rosco_dir / "results")
        return collect(rows + base_rows)
    from fowt_tune.parallel import map_tasks

    def report(r):
        print(f"openfast {r.key}: {'ok' if r.ok else 'FAILED ' + str(r.error)[:300]}"
              f"{' (resumed)' if getattr(r, 'resumed', False) else ''}", flush=True)

    map_tasks(campaign.openfast_task, tasks, workers=1, processes=False, progress=report,
              result_dir=rundir / "results", keys=keys)
    return 0


def collect(rows):
    """Write flights.csv and comparison.csv (module docstring) from result rows.

    Parameters
    ----------
    rows : list of dict
        Flight rows (``status`` ok where flown) of both tunings.

    Returns
    -------
    int
        0.
    """
    import pandas as pd

    table = pd.DataFrame(rows)
    OUT.mkdir(parents=True, exist_ok=True)
    table.to_csv(OUT / "flights.csv", index=False, float_format="%.6g")
    done = table[table.get("status", "") == "ok"] if "status" in table else table.iloc[:0]
    print(f"wrote {OUT / 'flights.csv'} ({len(done)} of {len(table)} flights finished)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
