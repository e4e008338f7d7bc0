"""The speed record of ``fowt-tune optimize`` (issue 32): docs/optimize.md's table is
benchmarks/results/optimize_speed.csv's, and every run names the code it timed and the
checkout and versions that recorded it."""

from __future__ import annotations

import pandas as pd

from benchmarks import bench_optimize as bench


def test_docs_table_is_the_record():
    table = pd.read_csv(bench.RECORD)
    text = bench.DOC.read_text()
    begin, end = text.index(bench.TABLE_BEGIN), text.index(bench.TABLE_END)
    assert text[begin:end] == bench.doc_table(table), "regenerate: bench_optimize.py --record"


def test_every_run_has_its_provenance():
    table = pd.read_csv(bench.RECORD)
    for col in ("commit", "code_commit", "numpy_version", "scipy_version", "wall_s", "cpu_s",
                "designs", "load_before", "load_after"):
        assert col in table.columns, col
    assert (table.code_commit.str.len() >= 40).all()
    assert (table.commit.str.len() >= 40).all()
    assert (table.cpu_s > 0).all() and (table.wall_s > 0).all()


def test_example_readme_tables_are_the_searchs_csvs():
    """The example README's attribution and constraint-cost tables are bandwidth/'s
    attribution.csv and relaxed.csv (regenerate: bench_optimize.py --readme), and the
    csvs name the commit and the files they came from."""
    text = bench.README.read_text()
    for key, block in bench.readme_blocks().items():
        begin, end = bench.BLOCKS[key]
        assert text[text.index(begin):text.index(end)] == block, key
    for name in ("attribution.csv", "relaxed.csv"):
        head = (bench.CHOSEN / name).read_text().splitlines()[:3]
        assert head[0].startswith("# commit ") and "baseline " in head[1], name
