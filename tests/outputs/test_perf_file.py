"""DISCON.IN names its rotor performance (Cp/Ct/Cq) file so that ROSCO finds it: by default a
copy beside DISCON.IN, so the pair works from any folder it is copied to (ROSCO resolves a
relative PerfFileName against the DISCON.IN's folder)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.readers.discon import read_discon
from fowt_tune.rosco.runner import run_rosco
from tests.conftest import EXAMPLE_CASE, EXAMPLE_DIR, ROSCO_SHIPPED_DISCON

CP = EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt"


def _schedule(outdir, *extra):
    return CliRunner().invoke(main, ["schedule", str(EXAMPLE_CASE), "-o", str(outdir), "-q",
                                     *map(str, extra)])


def _loads(discon: Path):
    disc = read_discon(discon)
    angles = sorted(disc["PC_GS_angles"])
    run = run_rosco(discon, steps=60, wind_speed=16.0, pitch=float(angles[len(angles) // 2]))
    assert not run.crashed, run.output[-2000:]
    assert run.avi_fail == 0, run.messages


def test_default_copies_the_cp_file_beside_discon_and_the_pair_loads_anywhere(tmp_path):
    res = _schedule(tmp_path / "out")
    assert res.exit_code in (0, 1), res.output
    disc = read_discon(tmp_path / "out" / "DISCON.IN")
    assert disc["PerfFileName"] == CP.name
    assert (tmp_path / "out" / CP.name).read_text() == CP.read_text()
    moved = tmp_path / "somewhere" / "else"
    moved.mkdir(parents=True)
    for name in ("DISCON.IN", CP.name):
        shutil.copy(tmp_path / "out" / name, moved / name)
    _loads(moved / "DISCON.IN")


def test_keep_names_the_case_file_relative_to_discon(tmp_path):
    res = _schedule(tmp_path / "out", "--perf-file", "keep")
    assert res.exit_code in (0, 1), res.output
    name = read_discon(tmp_path / "out" / "DISCON.IN")["PerfFileName"]
    assert not Path(name).is_absolute()
    assert (tmp_path / "out" / name).resolve() == CP.resolve()
    assert not (tmp_path / "out" / CP.name).exists()


def test_absolute_names_the_file_by_its_absolute_path(tmp_path):
    res = _schedule(tmp_path / "out", "--perf-file", "absolute")
    assert res.exit_code in (0, 1), res.output
    name = read_discon(tmp_path / "out" / "DISCON.IN")["PerfFileName"]
    assert Path(name).is_absolute() and Path(name).resolve() == CP.resolve()


def test_template_keeps_its_lines_and_gets_the_copy(tmp_path):
    res = _schedule(tmp_path / "out", "--template", ROSCO_SHIPPED_DISCON)
    assert res.exit_code in (0, 1), res.output
    assert read_discon(tmp_path / "out" / "DISCON.IN")["PerfFileName"] == CP.name
    _loads(tmp_path / "out" / "DISCON.IN")


def test_template_kept_name_that_points_at_nothing_is_an_error_and_nothing_is_written(tmp_path):
    res = _schedule(tmp_path / "out", "--template", ROSCO_SHIPPED_DISCON, "--perf-file", "keep")
    assert res.exit_code == 2
    assert "PerfFileName" in res.output and "does not exist" in res.output
    assert not (tmp_path / "out").exists() or list((tmp_path / "out").iterdir()) == []


@pytest.mark.parametrize("mode", ["copy", "keep", "absolute"])
def test_a_missing_performance_file_is_an_error(tmp_path, mode):
    case = tmp_path / "case.yaml"
    text = EXAMPLE_CASE.read_text().replace("performance_file: Cp_Ct_Cq.IEA15MW.txt",
                                            "performance_file: missing_Cp.txt")
    case.write_text(text.replace("sensitivities: openfast_linearization_sensitivities.csv",
                                 f"sensitivities: {EXAMPLE_DIR / 'openfast_linearization_sensitivities.csv'}"))
    res = CliRunner().invoke(main, ["schedule", str(case), "-o", str(tmp_path / "out"), "-q",
                                    "--perf-file", mode])
    assert res.exit_code == 2, res.output
    assert "missing_Cp.txt" in res.output
    assert not (tmp_path / "out").exists() or list((tmp_path / "out").iterdir()) == []
