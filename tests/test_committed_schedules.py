"""The committed tuning files: up to date, clean for `check`, and loaded by ROSCO itself.

Also a batch-written file, so every kind of DISCON.IN the project writes meets ROSCO.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from fowt_tune.inputs.study import load_study
from fowt_tune.outputs.batch import run_batch
from fowt_tune.rosco.check import check_discon
from fowt_tune.outputs.regenerate import load_list, render_entry, stale_differences

from tests.conftest import EXAMPLE_CASE, ROOT

LIST = ROOT / "schedules" / "schedules.yaml"
COMMITTED = sorted((ROOT / "schedules").glob("*/DISCON.IN"))


def test_committed_files_are_what_the_code_writes():
    """A snapshot test: the committed files are up to date as `regenerate --check` decides
    (numbers within 1e-9 relative, text exactly, header versions and dates ignored;
    tests/outputs/test_compare.py tests that compare). It proves the files current, not
    right: the other tests here and the physics tests do that."""
    for entry in load_list(LIST):
        assert [str(d) for d in stale_differences(render_entry(entry))] == [], entry.name


@pytest.mark.parametrize("path", COMMITTED, ids=[p.parent.name for p in COMMITTED])
def test_committed_file_passes_check(path):
    errors = [f for f in check_discon(path) if f.severity == "error"]
    assert errors == []


def _assert_rosco_loads(path):
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.runner import run_rosco

    angles = read_discon(path).get("PC_GS_angles")
    run = run_rosco(path, steps=120, wind_speed=16.0, pitch=float(sorted(angles)[len(angles) // 2]))
    assert not run.crashed, run.output[-2000:]
    assert run.avi_fail == 0 and run.warnings == [], (run.messages, run.warnings)
    assert np.all(np.isfinite(run.pitch))


@pytest.mark.parametrize("path", COMMITTED, ids=[p.parent.name for p in COMMITTED])
def test_committed_file_loads_in_rosco_from_any_folder_it_is_copied_to(path, tmp_path):
    """Each committed DISCON.IN names the Cp file written beside it, so the pair works
    wherever a user copies it (ROSCO resolves PerfFileName from the DISCON.IN's folder)."""
    from fowt_tune.readers.discon import read_discon

    perf = read_discon(path)["PerfFileName"]
    assert "/" not in perf and (path.parent / perf).is_file()
    _assert_rosco_loads(path)
    elsewhere = tmp_path / "an" / "openfast" / "model"
    elsewhere.mkdir(parents=True)
    shutil.copy(path, elsewhere / "DISCON.IN")
    shutil.copy(path.parent / perf, elsewhere / perf)
    _assert_rosco_loads(elsewhere / "DISCON.IN")


def test_batch_written_file_loads_in_rosco(tmp_path):
    example = tmp_path / "example"
    shutil.copytree(EXAMPLE_CASE.parent, example, ignore=shutil.ignore_patterns("simulation"))
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump({"case": "example/case.yaml",
                                     "vary": {"control.m_tau_g": [0.5],
                                              "control.k_beta_strategy": ["coupled"],
                                              "control.nu_rot": [0.05]}}))
    run_batch(load_study(study), tmp_path / "out")
    written = list(Path(tmp_path / "out").glob("*/DISCON.IN"))
    assert len(written) == 1
    _assert_rosco_loads(written[0])
