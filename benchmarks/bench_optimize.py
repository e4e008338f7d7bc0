"""Speed of ``fowt-tune optimize`` on the IEA-15 example (issue 32: <= 2 minutes on 2 cores).

Runs the example command of docs/optimize.md (``--population 32 --generations 20``, the
example's ``optimize/full_order/`` search, by default; ``--model full-order``, the case's
plant model, or ``2-dof`` with the campaign's rigid tower and WAMIT waves) ``--repeat``
times and prints each wall time and CPU time (the command and its Dask workers, from
``getrusage(RUSAGE_CHILDREN)``), the medians, the machine's load average and the OpenFAST
flights the same search would need (designs x above-rated wind speeds x 3 seeds x 700 s, at
the campaign's 15 min per flight)::

    nice -n 10 python benchmarks/bench_optimize.py [--repeat 3] [--workers 2] [--model 2-dof]
        [--population 32] [--generations 20] [--against TREE] [--record]

``--against TREE`` runs the same command on another checkout's ``fowt_tune`` (e.g. a
``git archive`` of an older commit, with the commit in a ``COMMIT`` file), interleaved with
this one's, run by run. ``--record``
appends every run to :data:`RECORD` (``benchmarks/results/optimize_speed.csv``) with its
provenance (this checkout's commit and package versions, the other tree's commit) and
regenerates the table of docs/optimize.md from it (tests/optimize/test_speed_record.py
checks it). Run on demand (not in CI); others' load distorts the timings, so the load
average is recorded beside them.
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
#: Every recorded run.
RECORD = ROOT / "benchmarks" / "results" / "optimize_speed.csv"
DOC = ROOT / "docs" / "optimize.md"
TABLE_BEGIN = ("<!-- bench_optimize: begin (generated from benchmarks/results/optimize_speed.csv "
               "by benchmarks/bench_optimize.py --record) -->")
TABLE_END = "<!-- bench_optimize: end -->"
#: The example's chosen search (its folder: the command's output) and README blocks.
CHOSEN = EXAMPLE / "optimize" / "bandwidth"
README = EXAMPLE / "optimize" / "README.md"
#: The flown wind speeds the README's constraint-cost table shows. [m/s]
FLOWN = (12, 14, 18, 22)
BLOCKS = {
    "attribution": ("<!-- bench_optimize attribution: begin (generated from "
                    "bandwidth/attribution.csv by benchmarks/bench_optimize.py --readme) -->",
                    "<!-- bench_optimize attribution: end -->"),
    "relaxed": ("<!-- bench_optimize relaxed: begin (generated from bandwidth/relaxed.csv by "
                "benchmarks/bench_optimize.py --readme) -->",
                "<!-- bench_optimize relaxed: end -->"),
}


def command(outdir, workers, model="full-order", population=32, generations=20):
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


def run_once(tree, outdir, args):
    """One run of the example command on ``tree``'s fowt_tune: a record row (no provenance).

    Parameters
    ----------
    tree : Path
        The checkout whose ``fowt_tune`` runs (first on PYTHONPATH).
    outdir : Path
    args : argparse.Namespace

    Returns
    -------
    dict or None
        ``wall_s``, ``cpu_s`` (the command and its children), ``search_s`` (the command's own
        figure), ``designs``, ``load_before``/``load_after`` (1-min load average); None when
        the command failed (its stderr printed).
    """
    import json
    import resource

    env = dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(command(outdir, args.workers, args.model, args.population,
                                  args.generations), capture_output=True, text=True,
                          cwd=tree, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):
        print(proc.stderr)
        return None
    data = json.loads(proc.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "search_s": data.get("seconds"),
            "designs": data.get("evaluations"), "load_before": round(load, 2),
            "load_after": round(os.getloadavg()[0], 2)}


def tree_commit(tree):
    """The commit of a checkout, or of a ``git archive`` with the commit in its COMMIT file."""
    from fowt_tune.provenance import git_commit

    code = git_commit(tree)
    if code == "unknown" and (Path(tree) / "COMMIT").is_file():
        code = (Path(tree) / "COMMIT").read_text().strip()
    return code


def record(rows):
    """Append rows to :data:`RECORD` and regenerate docs/optimize.md's table from it."""
    import pandas as pd

    RECORD.parent.mkdir(parents=True, exist_ok=True)
    old = pd.read_csv(RECORD) if RECORD.exists() else None
    table = pd.DataFrame(rows) if old is None else pd.concat([old, pd.DataFrame(rows)],
                                                             ignore_index=True)
    table.to_csv(RECORD, index=False)
    text = DOC.read_text()
    begin, end = text.index(TABLE_BEGIN), text.index(TABLE_END)
    DOC.write_text(text[:begin] + doc_table(table) + text[end:])


def doc_table(table):
    """docs/optimize.md's generated block: per recorded session (date) and code (commit),
    the median wall and CPU time of the runs with their load.

    Parameters
    ----------
    table : pandas.DataFrame
        :data:`RECORD`.

    Returns
    -------
    str
        From :data:`TABLE_BEGIN` to just before :data:`TABLE_END`.
    """
    lines = [TABLE_BEGIN, "", "| date (UTC) | code | search | workers | runs | designs | "
             "wall, median [s] | CPU, median [s] | CPU per design [s] | load average |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    keys = ["date", "code_commit", "model", "population", "generations", "workers"]
    for key, g in table.groupby(keys, sort=False):
        date, code, model, pop, gens, workers = key
        wall, cpu = g.wall_s.median(), g.cpu_s.median()
        designs = int(g.designs.median())
        lines.append(f"| {date} | `{code[:7]}` | {model} {pop} x {gens} | {workers} | "
                     f"{len(g)} | {designs} | {wall:.0f} | {cpu:.0f} | {cpu / designs:.3f} | "
                     f"{g.load_before.min():.1f}-{g.load_after.max():.1f} |")
    return "\n".join(lines) + "\n\n"


def readme_blocks(folder=CHOSEN):
    """The example README's generated tables from a search's output folder.

    Parameters
    ----------
    folder : Path
        ``fowt-tune optimize``'s output (attribution.csv, relaxed.csv).

    Returns
    -------
    dict of str -> str
        Per :data:`BLOCKS` key, the block from its begin marker to just before its end.
    """
    import pandas as pd

    from fowt_tune.outputs.optimize import attribution_markdown, relaxed_markdown

    attribution = pd.read_csv(folder / "attribution.csv", comment="#")
    relaxed = pd.read_csv(folder / "relaxed.csv", comment="#")
    return {"attribution": (f"{BLOCKS['attribution'][0]}\n\n"
                            f"{attribution_markdown(attribution)}\n"),
            "relaxed": f"{BLOCKS['relaxed'][0]}\n\n{relaxed_markdown(relaxed, FLOWN)}\n"}


def write_readme(folder=CHOSEN, readme=README):
    """Regenerate the README's blocks (:func:`readme_blocks`)."""
    if str(ROOT) not in sys.path:          # appended: never ahead of the fowt_tune imported
        sys.path.append(str(ROOT))
    from benchmarks.results_table import replace_block

    for key, block in readme_blocks(folder).items():
        replace_block(readme, BLOCKS[key][0], BLOCKS[key][1], block)


def main(argv=None):
    import datetime

    from fowt_tune.provenance import provenance

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--model", choices=("full-order", "2-dof"), default="full-order")
    parser.add_argument("--population", type=int, default=32)
    parser.add_argument("--generations", type=int, default=20)
    parser.add_argument("--against", type=Path, help="another checkout, run interleaved")
    parser.add_argument("--record", action="store_true",
                        help=f"append the runs to {RECORD.relative_to(ROOT)}")
    parser.add_argument("--readme", action="store_true",
                        help=f"only regenerate {README.relative_to(ROOT)}'s tables from "
                             f"{CHOSEN.relative_to(ROOT)}")
    args = parser.parse_args(argv)
    if args.readme:
        write_readme()
        print(f"regenerated {README.relative_to(ROOT)}")
        return 0
    trees = [("this", ROOT)] + ([("other", args.against.resolve())] if args.against else [])
    base = provenance(where=ROOT)
    base["commit"] = tree_commit(ROOT)
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M")
    runs = {label: [] for label, _ in trees}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            for label, tree in (trees if i % 2 == 0 else trees[::-1]):
                r = run_once(tree, Path(tmp) / f"{label}{i}", args)
                if r is None:
                    return 2
                runs[label].append(r)
                code = tree_commit(tree)
                rows.append({"date": date, "code": label, "code_commit": code,
                             "model": args.model, "population": args.population,
                             "generations": args.generations, "workers": args.workers,
                             "run": i + 1, **r, **base})
                print(f"{label} run {i + 1}: {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU "
                      f"({r['search_s']} s search), {r['designs']} designs, load average "
                      f"{r['load_before']:.1f}-{r['load_after']:.1f}", flush=True)
    for label, tree in trees:
        wall = statistics.median(r["wall_s"] for r in runs[label])
        cpu = statistics.median(r["cpu_s"] for r in runs[label])
        designs = runs[label][0]["designs"] or 0
        verdict = "met" if wall <= TARGET else "MISSED"
        print(f"{label} ({tree}): median {wall:.1f} s wall (target {TARGET_TEXT}: {verdict}), "
              f"{cpu:.1f} s CPU, {cpu / max(designs, 1):.3f} s CPU per design")
        flights = designs * 14 * 3
        print(f"the same search in OpenFAST: {designs} designs x 14 wind speeds x 3 seeds = "
              f"{flights:,} flights of 700 s, ~{flights * 0.25:,.0f} core-hours at 15 min "
              "each")
    if args.record:
        record(rows)
        print(f"recorded in {RECORD.relative_to(ROOT)} and docs/optimize.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
