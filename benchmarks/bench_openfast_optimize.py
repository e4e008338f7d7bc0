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
the ROSCO flights' (TurbSim is deterministic per seed and input).

``--collect`` writes, from the finished flights only:

- ``examples/iea15_volturnus/optimize/flights.csv``: one row per flight of either file, its
  statistics (the campaign's :func:`bench_openfast_campaign.metrics`, and the tower-base DEL
  with m = 4 from the flight's ``.outb`` where its run folder is kept) and its provenance
  (commit, DISCON.IN sha256, OpenFAST/TurbSim builds, package versions, recorded by the
  worker when it flew). ROSCO's file: its flights under ``--rosco-rundir``, else the
  committed campaign's rows (``examples/iea15_volturnus/openfast/results.csv``, the same
  winds, seas and code path; ``source`` names that file and its sha256);
- ``examples/iea15_volturnus/optimize/comparison.csv``: per wind speed, the seeds flown by
  both files, the mean of each statistic for both and the change in %;

and rewrites the generated table of ``examples/iea15_volturnus/optimize/README.md`` from
``comparison.csv`` (:func:`readme_table`; tests/optimize/test_confirmation.py checks it)::

    python benchmarks/bench_openfast_optimize.py --collect --rundir RUNS/optimize \
        --rosco-rundir RUNS/plant
"""

from __future__ import annotations

import argparse
import math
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
            out.append((campaign.turbulent_task(setup, label, discon, v, s,
                                                rundir / "flights" / key, str(wind_folder),
                                                plant.SKIP), key,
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
    parser.add_argument("--full-order-rundir", type=Path,
                        help="run folder of the full_order file's flights (label full_order)")
    parser.add_argument("--bandwidth-rundir", type=Path,
                        help="run folder of the bandwidth file's flights (label bandwidth)")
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
        for label, folder in (("full_order", args.full_order_rundir),
                              ("bandwidth", args.bandwidth_rundir)):
            if folder is None:
                continue
            fdir = folder.resolve()
            more = flights(fdir, fdir / "wind", label=label, discon=TUNED[label])
            extra, _ = campaign._collect([dict(engine="openfast", **r) for _, _, r in more],
                                         [k for _, k, _ in more], fdir / "results")
            rows = rows + extra
        return collect(base_rows + campaign_rows() + rows)
    from fowt_tune.parallel import map_tasks

    def report(r):
        print(f"openfast {r.key}: {'ok' if r.ok else 'FAILED ' + str(r.error)[:300]}"
              f"{' (resumed)' if getattr(r, 'resumed', False) else ''}", flush=True)

    map_tasks(campaign.openfast_task, tasks, workers=1, processes=False, progress=report,
              result_dir=rundir / "results", keys=keys)
    return 0


#: The statistics compared, with their labels: (column, label, unit).
COMPARED = (("twr_del_m4_MNm", "tower-base DEL, m = 4", "MN·m"),
            ("twr_del_MNm", "tower-base DEL, m = 3", "MN·m"),
            ("ptfm_pitch_std_deg", "platform-pitch std", "deg"),
            ("rotor_speed_max_rpm", "max rotor speed", "rpm"),
            ("rotor_speed_std_rpm", "rotor-speed std", "rpm"),
            ("power_mean_MW", "mean power", "MW"),
            ("pitch_travel_deg_per_h", "pitch travel", "deg/h"))
FLIGHTS_CSV = OUT / "flights.csv"
COMPARISON_CSV = OUT / "comparison.csv"
README = OUT / "README.md"
CAMPAIGN_RESULTS = EXAMPLE / "openfast" / "results.csv"
TABLE_BEGIN = ("<!-- bench_openfast_optimize: begin (generated from comparison.csv by "
               "benchmarks/bench_openfast_optimize.py --collect) -->")
TABLE_END = "<!-- bench_openfast_optimize: end -->"


def del_m4(folder):
    """The tower-base DEL (m = 4, 1 Hz over the window) of a kept flight folder [MN·m], or
    NaN without its ``.outb``."""
    from fowt_tune.readers.openfast_output import read_outb
    from fowt_tune.simulate.stats import damage_equivalent_load

    found = sorted(Path(folder).glob("*/*.outb")) if folder else []
    if not found:
        return math.nan
    data = read_outb(found[0])
    d = data[data.time >= plant.SKIP]
    t = d.time.to_numpy()
    return float(damage_equivalent_load(d.tower_base_moment.to_numpy(), t[-1] - t[0], m=4.0)
                 / 1e6)


def campaign_rows():
    """ROSCO's turbulent rows of the committed campaign, with their source."""
    import pandas as pd

    from fowt_tune.provenance import file_sha256

    table = pd.read_csv(CAMPAIGN_RESULTS)
    rows = table[(table.engine == "openfast") & (table.kind == "turbulent")
                 & (table.tuning == "rosco")].to_dict("records")
    source = (f"{CAMPAIGN_RESULTS.relative_to(ROOT)} sha256 {file_sha256(CAMPAIGN_RESULTS)}")
    for r in rows:
        r.update(source=source, discon_sha256=file_sha256(campaign.TUNINGS["rosco"]),
                 twr_del_m4_MNm=math.nan)
    return rows


def collect(rows):
    """Write flights.csv, comparison.csv and the README table (module docstring).

    Parameters
    ----------
    rows : list of dict
        Flight rows (``status`` ok where flown) of both tunings, ROSCO's first from its run
        folder, then the campaign's.

    Returns
    -------
    int
        0.
    """
    import pandas as pd

    done = [dict(r) for r in rows if r.get("status") == "ok"]
    for r in done:
        r.setdefault("source", "flown by bench_openfast_optimize / bench_openfast_plant")
        if "twr_del_m4_MNm" not in r or r.get("folder"):
            r["twr_del_m4_MNm"] = del_m4(r.get("folder"))
    seen, flights = set(), []
    for r in done:                            # a flight of ROSCO's file over the campaign's
        key = (r["tuning"], float(r["wind_speed"]), int(r["seed"]))
        if key not in seen:
            seen.add(key)
            flights.append(r)
    table = pd.DataFrame(flights).drop(columns=["folder", "error"], errors="ignore")
    table = table.sort_values(["tuning", "wind_speed", "seed"], kind="stable")
    OUT.mkdir(parents=True, exist_ok=True)
    table.to_csv(FLIGHTS_CSV, index=False, float_format="%.9g")
    compare(table).to_csv(COMPARISON_CSV, index=False, float_format="%.9g")
    text = README.read_text()
    begin, end = text.index(TABLE_BEGIN), text.index(TABLE_END)
    README.write_text(text[:begin] + readme_table(read_comparison()) + text[end:])
    print(f"wrote {FLIGHTS_CSV} ({len(table)} flights), {COMPARISON_CSV}, {README}")
    return 0


def read_comparison(path=COMPARISON_CSV):
    """comparison.csv as written (the seeds as text)."""
    import pandas as pd

    return pd.read_csv(path, dtype={"seeds": str, "tuning": str})


#: The tunings compared with ROSCO's file: label -> the DISCON.IN flown.
TUNED = {"optimized": OPTIMISED, "full_order": OUT / "full_order" / "DISCON.IN",
         "bandwidth": OUT / "bandwidth" / "DISCON.IN"}


def compare(table):
    """Per tuned file and wind speed, the seeds flown by it and ROSCO's file: means and
    change (module docstring).

    Parameters
    ----------
    table : pandas.DataFrame
        flights.csv.

    Returns
    -------
    pandas.DataFrame
        ``tuning``, ``wind_speed``, ``seeds``, then per statistic of :data:`COMPARED`
        ``<col>_rosco``, ``<col>_tuned`` and ``<col>_change_pct`` (NaN where a file lacks
        it).
    """
    import pandas as pd

    out = []
    for label in TUNED:
        for v in sorted(set(table.wind_speed)):
            a = table[(table.wind_speed == v) & (table.tuning == "rosco")]
            b = table[(table.wind_speed == v) & (table.tuning == label)]
            seeds = sorted(set(a.seed) & set(b.seed))
            if not seeds:
                continue
            a, b = a[a.seed.isin(seeds)], b[b.seed.isin(seeds)]
            row = {"tuning": label, "wind_speed": v,
                   "seeds": " ".join(str(int(x)) for x in seeds)}
            for col, _, _ in COMPARED:
                x, y = (float(f[col].mean()) if col in f and f[col].notna().all()
                        else math.nan for f in (a, b))
                row.update({f"{col}_rosco": x, f"{col}_tuned": y,
                            f"{col}_change_pct": 100.0 * (y / x - 1.0)})
            out.append(row)
    return pd.DataFrame(out)


def readme_table(comparison):
    """The README's generated block: per tuned file, wind speed and statistic, both files and
    the change.

    Parameters
    ----------
    comparison : pandas.DataFrame
        comparison.csv.

    Returns
    -------
    str
        From :data:`TABLE_BEGIN` to just before :data:`TABLE_END`.
    """
    lines = [TABLE_BEGIN, "", "| file | wind [m/s] | seeds | statistic | ROSCO's file | "
             "this file | change |", "|---|---|---|---|---|---|---|"]
    for _, r in comparison.iterrows():
        for col, label, unit in COMPARED:
            x, y, c = (r[f"{col}_rosco"], r[f"{col}_tuned"], r[f"{col}_change_pct"])
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            lines.append(f"| `{r['tuning']}` | {r['wind_speed']:g} | {r['seeds']} | {label} "
                         f"[{unit}] | {x:.4g} | {y:.4g} | {c:+.1f} % |")
    return "\n".join(lines) + "\n\n"


if __name__ == "__main__":
    sys.exit(main())
