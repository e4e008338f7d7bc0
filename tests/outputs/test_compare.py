"""regenerate --check's comparison: numbers within 1e-9 relative, text exactly, versions and
dates in headers ignored, and the first difference named by parameter and wind speed."""

from __future__ import annotations

import json
import math
import re

import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.outputs.compare import RTOL, first_difference, numbers_equal
from tests.conftest import EXAMPLE_DIR, ROOT

QUICKSTART = ROOT / "schedules" / "iea15_quickstart"
FILES = ("DISCON.IN", "schedule.csv", "report.md")
NUMBER = re.compile(r"(?<![\w.])([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)(?![\w.])")


def _perturbed(text, relative):
    """Every float in the text (a number with a '.' or an exponent) times (1 + relative),
    printed in full; integers (counts, modes, flags) kept."""
    def scale(match):
        token = match.group(1)
        if "." not in token and "e" not in token.lower():
            return token
        return repr(float(token) * (1.0 + relative))
    return NUMBER.sub(scale, text)


def _read(name):
    return (QUICKSTART / name).read_text(encoding="utf-8")


@pytest.mark.parametrize("name", FILES)
def test_round_off_of_every_number_passes(name):
    text = _read(name)
    perturbed = _perturbed(text, 1e-12)
    assert perturbed != text
    assert first_difference(QUICKSTART / name, text, perturbed) is None


@pytest.mark.parametrize("name", FILES)
def test_a_change_above_the_tolerance_fails(name):
    text = _read(name)
    diff = first_difference(QUICKSTART / name, text, _perturbed(text, 1e-7))
    assert diff is not None and diff.more > 0


def test_the_tolerance_is_the_documented_one():
    assert RTOL == 1e-9
    for a, b in [(1.0, 1.0 + 0.9e-9), (33.60341727185276, 33.6034172718514), (0.0, 1e-13)]:
        assert numbers_equal(a, b) and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    for a, b in [(1.0, 1.0 + 1.1e-9), (1.4823, 1.0986), (14.0, 15.0)]:
        assert not numbers_equal(a, b)


def test_a_scheduled_gain_is_named_with_its_wind_speed():
    text = _read("DISCON.IN")
    lines = text.split("\n")
    i = next(k for k, line in enumerate(lines) if "! PC_GS_KP " in line)
    values, rest = lines[i].split("!", 1)
    tokens = values.split()
    tokens[2] = repr(float(tokens[2]) * (1 + 1e-6))
    lines[i] = "   ".join(tokens) + " !" + rest
    diff = first_difference(QUICKSTART / "DISCON.IN", text, "\n".join(lines))
    table = pd.read_csv(QUICKSTART / "schedule.csv", comment="#")
    third_above_rated = table.wind_speed[table.above_rated].iloc[2]
    assert diff.line == i + 1 and diff.more == 0
    assert diff.where == f"PC_GS_KP at {third_above_rated:g} m/s (entry 3 of 14)"
    assert float(diff.fresh) == pytest.approx(float(diff.committed) * (1 + 1e-6), rel=1e-12)


def test_a_floating_feedback_filter_change_is_named_by_its_parameter():
    text = _read("DISCON.IN")
    changed = re.sub(r"^0\.1821   1 ", "0.1822   0.5", text, flags=re.M)
    assert changed != text
    diff = first_difference(QUICKSTART / "DISCON.IN", text, changed)
    assert diff.where == "F_FlCornerFreq (entry 1 of 2)"
    assert (diff.committed, diff.fresh) == ("0.1821", "0.1822")
    assert "F_FlCornerFreq" in str(diff) and f":{diff.line}:" in str(diff)


def test_fl_kp_entries_are_named_by_fl_u():
    text = _read("DISCON.IN")
    lines = text.split("\n")
    i = next(k for k, line in enumerate(lines) if "! Fl_Kp " in line)
    values, rest = lines[i].split("!", 1)
    tokens = values.split()
    tokens[-1] = "-1.5"
    lines[i] = "   ".join(tokens) + " !" + rest
    fl_u = next(line for line in lines if "! Fl_U " in line).split("!")[0].split()
    diff = first_difference(QUICKSTART / "DISCON.IN", text, "\n".join(lines))
    assert diff.where == f"Fl_Kp at {fl_u[-1]} m/s (entry {len(fl_u)} of {len(fl_u)})"


def test_versions_and_dates_in_headers_are_ignored_text_elsewhere_is_not():
    text = _read("DISCON.IN")
    assert "fowt-tune 0.1.0 for ROSCO version 2.10.6" in text
    other = text.replace("fowt-tune 0.1.0 for ROSCO version 2.10.6",
                         "fowt-tune 0.2.1.dev3+g1a2b3c for ROSCO version 2.10.7")
    assert first_difference(QUICKSTART / "DISCON.IN", text, other) is None
    dated = text.replace("(ROSCO toolbox layout)", "(ROSCO toolbox layout) on 2026-01-02")
    redated = text.replace("(ROSCO toolbox layout)",
                           "(ROSCO toolbox layout) on 2027-11-30T12:00:01Z")
    assert first_difference(QUICKSTART / "DISCON.IN", dated, redated) is None
    report = _read("report.md")
    assert first_difference(QUICKSTART / "report.md", report,
                            report.replace("fowt-tune 0.1.0;", "fowt-tune 1.0.0;")) is None
    # text below the header counts exactly, and so does a header's wording
    body = text.replace("! PC_GS_KP          - Gain-schedule", "! PC_GS_KP          - gain-schedule")
    diff = first_difference(QUICKSTART / "DISCON.IN", text, body)
    assert diff is not None and diff.where == "PC_GS_KP"
    head = text.replace("(ROSCO toolbox layout)", "(ROSCO layout)")
    assert first_difference(QUICKSTART / "DISCON.IN", text, head).where == "header"


def test_the_header_table_row_is_named_by_wind_speed_and_column():
    text = _read("DISCON.IN")
    changed = text.replace("!      14  yes  yes  no  yes  0.578134", "!      14  yes  yes  no  yes  0.578135")
    assert changed != text
    diff = first_difference(QUICKSTART / "DISCON.IN", text, changed)
    assert diff.where == "header operating point U = 14 m/s, column k_P[s]"


def test_a_schedule_csv_cell_is_named_by_column_and_wind_speed():
    text = _read("schedule.csv")
    table = pd.read_csv(QUICKSTART / "schedule.csv", comment="#")
    lines = text.split("\n")
    row = 2 + int((table.wind_speed == 14).to_numpy().nonzero()[0][0])  # units, names, rows
    cells = lines[row].split(",")
    k = list(table.columns).index("zeta_plt_coupled")
    cells[k] = repr(float(cells[k]) + 0.01)
    lines[row] = ",".join(cells)
    diff = first_difference(QUICKSTART / "schedule.csv", text, "\n".join(lines))
    assert diff.line == row + 1 and diff.where == "zeta_plt_coupled at 14 m/s"


def test_a_report_table_cell_is_named_by_column_and_wind_speed():
    text = _read("report.md")
    line = next(t for t in text.split("\n") if t.startswith("| 12 |"))
    cells = line.split(" | ")
    cells[6] = "0.13"
    diff = first_difference(QUICKSTART / "report.md", text, text.replace(line, " | ".join(cells)))
    assert diff.where == "table column 'ζ_plt coupled' at 12 m/s"


def test_missing_and_longer_files():
    assert str(first_difference(QUICKSTART / "report.md", None, "x")).endswith("missing")
    text = _read("report.md")
    diff = first_difference(QUICKSTART / "report.md", text, text + "\nmore\n")
    assert diff is not None and diff.where in ("text", "lines")


def test_regenerate_check_names_the_parameter_and_wind_speed(tmp_path):
    listing = tmp_path / "schedules.yaml"
    listing.write_text(f"schedules:\n  one:\n    case: {(EXAMPLE_DIR / 'case.yaml').as_posix()}\n")
    runner = CliRunner()
    assert runner.invoke(main, ["regenerate", str(listing), "-q"]).exit_code == 0
    discon = tmp_path / "one" / "DISCON.IN"
    fresh = discon.read_text()
    # round-off everywhere and another fowt-tune version: still up to date
    discon.write_text(_perturbed(fresh, 3e-12).replace("fowt-tune 0.1.0", "fowt-tune 0.1.1"))
    ok = runner.invoke(main, ["regenerate", str(listing), "--check"])
    assert ok.exit_code == 0, ok.output
    # a gain that moved: exit 1, the line names the file, line, parameter and wind speed
    lines = fresh.split("\n")
    i = next(k for k, line in enumerate(lines) if "! PC_GS_KI " in line)
    values, rest = lines[i].split("!", 1)
    tokens = values.split()
    tokens[0] = repr(float(tokens[0]) * 1.001)
    lines[i] = "   ".join(tokens) + " !" + rest
    discon.write_text("\n".join(lines))
    stale = runner.invoke(main, ["regenerate", str(listing), "--check", "--format", "json"])
    assert stale.exit_code == 1
    table = pd.read_csv(tmp_path / "one" / "schedule.csv", comment="#")
    wind = table.wind_speed[table.above_rated].iloc[0]
    expected = f"{discon}:{i + 1}: PC_GS_KI at {wind:g} m/s (entry 1 of"
    assert any(line.startswith(f"out of date: {expected}") for line in stale.stderr.splitlines())
    data = json.loads(stale.stdout)
    assert data["stale"] == [str(discon)]
    assert data["differences"][0]["line"] == i + 1
    assert data["differences"][0]["where"].startswith(f"PC_GS_KI at {wind:g} m/s")


def test_a_discon_in_reports_the_parameter_before_the_header_that_sums_it_up():
    text = _read("DISCON.IN")
    changed = re.sub(r"^0\.1821   1 ", "0.2   1    ", text, flags=re.M)
    changed = changed.replace("low-pass 0.1821 rad/s", "low-pass 0.2 rad/s")
    diff = first_difference(QUICKSTART / "DISCON.IN", text, changed)
    assert diff.where == "F_FlCornerFreq (entry 1 of 2)" and diff.more == 1
    header_line = next(k for k, t in enumerate(text.split("\n")) if "low-pass 0.1821" in t)
    assert diff.line > header_line + 1
