"""The README's measured-speed table of the 2-DOF engine is generated from
benchmarks/results/simulate.csv, and every row of that csv records its provenance (no timing
is measured here: speed targets live in benchmarks/)."""

from __future__ import annotations

import csv

from benchmarks import bench_simulate as bench


def test_the_readme_table_is_the_one_the_results_give():
    text = bench.README.read_text()
    begin, end = text.index(bench.TABLE_BEGIN), text.index(bench.TABLE_END)
    assert text[begin:end] == bench.readme_table()


def test_every_result_row_names_its_commit_discon_and_tools():
    with open(bench.RESULTS, newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert {r["figure"] for r in rows} >= set(bench.TARGETS)
    assert {r["tree"] for r in rows} >= {"this", "2098f21"}
    for row in rows:
        assert set(row) == set(bench.COLUMNS)
        for column in ("date", "commit", "discon_sha256", "numpy_version", "rosco_version",
                       "value", "wall_s", "cpu_s", "load_1min"):
            assert row[column], (column, row)
        assert len(row["discon_sha256"]) == 64
