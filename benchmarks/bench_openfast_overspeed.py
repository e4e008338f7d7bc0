"""OpenFAST evidence for the gate's ``overspeed`` error (issue 31), with provenance.

Flies the committed file whose speed PI is slowed to 0.05 rad/s,
``schedules/iea15_coupled_0.25/DISCON.IN`` (the gate fails it with ``overspeed``), at
18 m/s, seed 1, for 300 s with statistics over 60-300 s, in the campaign's turbulent wind
and sea (the same code path as ``bench_openfast_plant.py``'s flights)::

    FOWT_TUNE_OPENFAST=/path/to/openfast FOWT_TUNE_TURBSIM=/path/to/turbsim \\
        nice -n 10 python benchmarks/bench_openfast_overspeed.py [--rundir DIR]

About 6 min of one core; CI does not run it. Resumable: the flight keeps its result file
under ``--rundir`` (default ``examples/iea15_volturnus/openfast/runs/slow_pi``, ignored by
git). ``--collect`` writes ``examples/iea15_volturnus/openfast/overspeed.csv`` from the
finished flight: its statistics (:func:`bench_openfast_campaign.metrics`) and provenance
(commit, DISCON.IN sha256, OpenFAST/TurbSim builds, package versions, recorded by the worker
when it flew). tests/tuning/test_full_order_gate.py checks the gate against it.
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
SLOWED = ROOT / "schedules" / "iea15_coupled_0.25" / "DISCON.IN"
OVERSPEED_CSV = EXAMPLE / "openfast" / "overspeed.csv"
WIND_SPEED, SEED, DURATION, SKIP = 18.0, 1, 300.0, 60.0
LABEL = "slow_pi"


def flight(rundir, discon=SLOWED):
    """The flight: (task, key, row) as ``bench_openfast_plant.flights``.

    Parameters
    ----------
    rundir : Path
        Run folder (flights, TurbSim fields and results under it).
    discon : Path
        The DISCON.IN flown.

    Returns
    -------
    tuple
    """
    rundir = Path(rundir)
    setup = plant._setup(WIND_SPEED, duration=DURATION)
    hs, tp = campaign.SEA[WIND_SPEED]
    key = f"turb_{LABEL}_V{WIND_SPEED:g}_s{SEED}_T{DURATION:g}"
    task = campaign.turbulent_task(setup, LABEL, discon, WIND_SPEED, SEED,
                                   rundir / "flights" / key, str(rundir / "wind"), SKIP)
    row = dict(engine="openfast", kind="turbulent", tuning=LABEL, wind_speed=WIND_SPEED,
               seed=SEED, release_deg=0.0, Hs=hs, Tp=tp, duration=DURATION, skip=SKIP)
    return task, key, row


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rundir", type=Path,
                        default=EXAMPLE / "openfast" / "runs" / LABEL)
    parser.add_argument("--collect", action="store_true",
                        help="write openfast/overspeed.csv from the finished flight")
    args = parser.parse_args(argv)
    rundir = args.rundir.resolve()
    task, key, row = flight(rundir)
    if args.collect:
        import pandas as pd

        rows, _ = campaign._collect([row], [key], rundir / "results")
        done = [r for r in rows if r["status"] == "ok"]
        if not done:
            print(f"error: no finished flight {key} under {rundir / 'results'}")
            return 2
        table = pd.DataFrame(done).drop(columns=["folder", "error"], errors="ignore")
        table.to_csv(OVERSPEED_CSV, index=False, float_format="%.9g")
        print(f"wrote {OVERSPEED_CSV}")
        return 0
    from fowt_tune.parallel import map_tasks

    def report(r):
        print(f"openfast {r.key}: {'ok' if r.ok else 'FAILED ' + str(r.error)[:300]}",
              flush=True)

    map_tasks(campaign.openfast_task, [task], workers=1, processes=False, progress=report,
              result_dir=rundir / "results", keys=[key])
    return 0


if __name__ == "__main__":
    sys.exit(main())
