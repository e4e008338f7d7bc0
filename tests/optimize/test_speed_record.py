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
