"""schedule.csv and summary.csv: full precision in the shortest text, a `# units:` line that
pandas skips, and the column tables of docs/outputs.md generated from the same unit tables."""

from __future__ import annotations

import io
import sys

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.inputs.errors import InputError
from fowt_tune.outputs.tables import (TABLE_RTOL, csv_number, describe_tables,
                                      read_csv_columns, read_units, render_csv,
                                      render_summary_csv, short_unit)
from fowt_tune.tuning.schedule import SCHEDULE_COLUMNS
from tests.conftest import EXAMPLE_DIR, ROOT

CASE = EXAMPLE_DIR / "case_paper_zeta.yaml"
ALLOW = ("--allow", "unstable", "--allow", "damping_below_target", "--allow", "sign")


def test_float_noise_is_dropped_and_nothing_else():
    assert csv_number(7.125120000000001) == "7.12512"
    assert csv_number(0.1 + 0.2) == "0.3"
    assert csv_number(float("nan")) == ""
    assert csv_number(float("-inf")) == "-inf"
    assert csv_number(np.int64(3)) == "3" and csv_number(np.bool_(True)) == "True"
    rng = np.random.default_rng(17)
    values = rng.standard_normal(5000) * 10.0 ** rng.integers(-12, 12, 5000)
    for x in values:
        text = csv_number(x)
        # within a few units in the last place, and never longer than Python's repr
        assert abs(float(text) - x) <= TABLE_RTOL * abs(x), (x, text)
        assert len(text) <= len(repr(float(x))), (x, text)
    # a value that needs all 17 significant digits keeps them
    x = 0.1234567890123456
    assert float(csv_number(x)) == x


def test_units_line_first_and_pandas_skips_it(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(render_csv({"a": np.array([1.5, np.nan]), "label, with comma":
                                np.array(["x", "y"], object)},
                               {"a": "N.m.s/rad (HSS)"}))
    lines = path.read_text().splitlines()
    assert lines[0] == "# units: N.m.s/rad,-"
    frame = pd.read_csv(path, comment="#")
    assert list(frame.columns) == ["a", "label, with comma"]
    assert frame["a"].iloc[0] == 1.5 and np.isnan(frame["a"].iloc[1])
    assert read_units(path) == {"a": "N.m.s/rad", "label, with comma": "-"}


@pytest.fixture(scope="module")
def schedule_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("sched") / "out"
    res = CliRunner().invoke(main, ["schedule", str(CASE), "-o", str(out), "-q", *ALLOW])
    assert res.exit_code == 0, res.output
    return out


def test_numpy_reader_reads_what_pandas_reads(schedule_out):
    """The pandas-free reader of the figures gives pandas' values, flags as bools."""
    path = schedule_out / "schedule.csv"
    frame = pd.read_csv(path, comment="#")
    columns = read_csv_columns(path)
    assert list(columns) == list(frame.columns)
    for name in frame.columns:
        if frame[name].dtype == bool:
            assert columns[name].dtype == bool, name
            np.testing.assert_array_equal(columns[name], frame[name].to_numpy(), err_msg=name)
        else:
            np.testing.assert_array_equal(columns[name], frame[name].to_numpy(float),
                                          err_msg=name)
    # a text cell keeps its column as text; an empty cell is NaN
    text = read_csv_columns("a,b\nx,1\ny,\n")
    assert text["a"].tolist() == ["x", "y"] and np.isnan(text["b"][1])


@pytest.mark.parametrize("body, message, line, column", [
    ("a,flag\n1,True\n2,maybe\n", "'maybe' is not True or False", 3, 2),
    ("a,flag\n1,True,3\n", "3 cells, expected 2", 2, None),
    ("# only a comment\n", "no header line", None, None),
])
def test_numpy_reader_names_the_bad_cell(tmp_path, body, message, line, column):
    path = tmp_path / "schedule.csv"
    path.write_text(body)
    with pytest.raises(InputError) as info:
        read_csv_columns(path, flags=("flag",))
    assert message in str(info.value) and str(path) in str(info.value)
    assert info.value.line == line and info.value.column == column


def test_schedule_csv_has_every_unit_and_full_precision(schedule_out):
    from fowt_tune.inputs.case import load_case
    from fowt_tune.tuning.schedule import tune

    path = schedule_out / "schedule.csv"
    units = read_units(path)
    frame = pd.read_csv(path, comment="#")
    assert list(units) == list(frame.columns)
    for name in frame.columns:
        assert units[name] == short_unit(SCHEDULE_COLUMNS[name]), name
    assert units["wind_speed"] == "m/s" and units["k_tau_g"] == "N.m.s/rad"
    # full precision: every number within TABLE_RTOL of an in-process tuning of the case
    fresh = tune(load_case(CASE)).frame
    for name in frame.columns:
        if fresh[name].dtype.kind == "f":
            np.testing.assert_allclose(frame[name], fresh[name], rtol=TABLE_RTOL, atol=0,
                                       equal_nan=True, err_msg=name)
    # the same numbers as the written DISCON.IN's gains (ROSCO signs: PC_GS_KP = -k_P)
    np.testing.assert_allclose(frame["PC_GS_KP"], -frame["k_P"], rtol=0, atol=0)
    # shortest text: no cell is longer than Python's repr of the tuned value
    body = [line.split(",") for line in path.read_text().splitlines()[2:]]
    for j, name in enumerate(frame.columns):
        if fresh[name].dtype.kind == "f":
            for row, value in zip(body, fresh[name]):
                if value == value:
                    assert len(row[j]) <= len(repr(float(value))), (name, row[j])


def test_summary_units_of_varied_fields():
    table = pd.DataFrame({"id": ["v1"], "case": ["c"], "status": ["ok"], "error": [""],
                          "control.zeta_plt": [0.25], "platform.pitch_stiffness": [1e9],
                          "zeta_plt_coupled_min_wind_speed": [14.0]})
    text = render_summary_csv(table)
    units = dict(zip(text.splitlines()[1].split(","),
                     text.splitlines()[0][len("# units: "):].split(",")))
    assert units["control.zeta_plt"] == "-"
    assert units["platform.pitch_stiffness"] == "N.m/rad"
    assert units["zeta_plt_coupled_min_wind_speed"] == "m/s"


def test_outputs_doc_is_generated_from_the_unit_tables():
    assert (ROOT / "docs" / "outputs.md").read_text().endswith(describe_tables() + "\n")


def test_schedule_parquet_has_the_csv_numbers_and_units(tmp_path):
    import pyarrow.parquet as pq
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["schedule", str(CASE), "-o", str(out), "-q", *ALLOW,
                                    "--format", "parquet"])
    assert res.exit_code == 0, res.output
    table = pd.read_parquet(out / "schedule.parquet")
    frame = pd.read_csv(out / "schedule.csv", comment="#")
    assert list(table.columns) == list(frame.columns)
    for name in frame.columns:
        if frame[name].dtype.kind == "f":
            np.testing.assert_allclose(table[name], frame[name], rtol=TABLE_RTOL, atol=0,
                                       equal_nan=True)
        else:
            assert list(table[name]) == list(frame[name]), name
    schema = pq.read_schema(out / "schedule.parquet")
    assert schema.field("k_P").metadata[b"unit"] == b"s"
    assert schema.field("k_tau_g").metadata[b"description"] == b"N.m.s/rad (HSS)"


def test_parquet_without_pyarrow_is_one_error_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["schedule", str(CASE), "-o", str(out), "-q", *ALLOW,
                                    "--format", "parquet"])
    assert res.exit_code == 2
    assert res.stderr.startswith("error: ") and "fowt-tune[parquet]" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_exact_csv_is_what_pandas_writes():
    # time series (step --output) keep every double exactly, as pandas' to_csv wrote them
    rng = np.random.default_rng(7)
    x = rng.standard_normal(2001) * 10.0 ** rng.integers(-30, 30, 2001)
    x[:6] = [np.nan, np.inf, -np.inf, 0.0, -0.0, 7.125120000000001]
    columns = {"t": np.arange(2001) * 0.05, "x": x, "ints": np.arange(2001),
               "flag": rng.random(2001) > 0.5}
    text = render_csv(columns, exact=True)
    assert text == pd.DataFrame(columns).to_csv(index=False, lineterminator="\n")
    back = pd.read_csv(io.StringIO(text))
    np.testing.assert_array_equal(back["x"].to_numpy(), x)  # not an ulp lost
    assert "7.125120000000001" in text
    # tables people read round the float noise instead
    assert render_csv({"x": [7.125120000000001]}) == "x\n7.12512\n"
