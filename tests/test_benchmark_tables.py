"""The README's batch speed table is generated from benchmarks/results/batch.csv, whose rows
carry their provenance (commit, versions, load), and each figure's value is the one its CPU
time gives (issue 29 item 4: the README states the measured numbers)."""

from __future__ import annotations

import csv

import pytest

from benchmarks import bench_batch as bench


@pytest.fixture(scope="module")
def rows():
    with open(bench.RESULTS, newline="") as handle:
        return list(csv.DictReader(handle))


def test_readme_batch_table_is_the_csv():
    text = bench.README.read_text()
    begin, end = text.index(bench.TABLE_BEGIN), text.index(bench.TABLE_END)
    assert text[begin:end] == bench.readme_table(), "regenerate: bench_batch.py --record"


def test_rows_have_provenance_and_consistent_values(rows):
    assert rows
    for row in rows:
        assert set(bench.COLUMNS) <= set(row)
        assert row["figure"] in bench.TARGETS
        assert row["commit"] and row["numpy_version"]
        assert float(row["load_1min"]) >= 0 and int(row["cpus"]) >= 1
        if row["figure"] != "ideal":  # CPU seconds scaled linearly to the target's variants
            scale = bench.TARGETS[row["figure"]][3] / int(row["variants"])
            assert float(row["value"]) == pytest.approx(float(row["cpu_s"]) * scale,
                                                        rel=1e-3)
