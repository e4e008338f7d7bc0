"""``fowt-tune optimize`` from the command line: files, exit codes, quiet."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest


ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"


def _run(*args):
    return subprocess.run([sys.executable, "-m", "fowt_tune", "optimize", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt")
    proc = _run(EXAMPLE / "case.yaml", "-o", out, "--baseline",
                EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN", "--population", 24,
                "--generations", 10, "--seed", 3, "--workers", 1, "--model", "2-dof")
    return out, proc


def test_writes_the_files_and_the_file_passes_check(run):
    import pandas as pd

    out, proc = run
    assert proc.returncode == 0, proc.stderr
    for name in ("DISCON.IN", "pareto.csv", "attribution.csv", "relaxed.csv", "pareto.png",
                 "report.md", "Cp_Ct_Cq.IEA15MW.txt"):
        assert (out / name).is_file(), name
    table = pd.read_csv(out / "pareto.csv", comment="#")
    assert {"front", "baseline", "recommended", "chosen"} <= set(table["label"])
    chosen = table[table["label"] == "chosen"].iloc[0]
    baseline = table[table["label"] == "baseline"].iloc[0]
    assert chosen["lifetime_tower_del_m4"] <= baseline["lifetime_tower_del_m4"]
    assert chosen["ms_max"] <= max(2.0, baseline["ms_max"])      # Ms <= max(2, baseline's)
    check = subprocess.run([sys.executable, "-m", "fowt_tune", "check", str(out / "DISCON.IN"),
                            "--case", str(EXAMPLE / "case.yaml")], capture_output=True,
                           text=True, cwd=ROOT)
    assert check.returncode == 0, check.stdout + check.stderr
    report = (out / "report.md").read_text()
    for section in ("## Search", "## What moved", "## Attribution",
                    "## What the constraints cost", "## Gate"):
        assert section in report
    relaxed = pd.read_csv(out / "relaxed.csv", comment="#")
    none = relaxed[relaxed.relaxed == "none"].iloc[0]
    np.testing.assert_allclose(none.objective_change, chosen["lifetime_tower_del_m4"]
                               / baseline["lifetime_tower_del_m4"] - 1.0, rtol=1e-9)
    steps = pd.read_csv(out / "attribution.csv", comment="#")
    np.testing.assert_allclose(steps[steps.step == "chosen"].lifetime_tower_del_m4,
                               chosen["lifetime_tower_del_m4"], rtol=1e-9)
    np.testing.assert_allclose(steps[steps.step == "baseline"].lifetime_tower_del_m4,
                               baseline["lifetime_tower_del_m4"], rtol=1e-9)


def test_existing_files_need_force(run):
    out, _ = run
    proc = _run(EXAMPLE / "case.yaml", "-o", out, "--baseline",
                EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN", "--generations", 1)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error:") and "--force" in proc.stderr


def test_a_bad_sea_is_an_input_error(tmp_path):
    proc = _run(EXAMPLE / "case.yaml", "-o", tmp_path / "x", "--baseline",
                EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN", "--sea", "12:1.8")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "--sea" in proc.stderr
    assert not (tmp_path / "x").exists()


def test_no_progress_when_stderr_is_not_a_terminal(run):
    _, proc = run
    assert "generation" not in proc.stderr


def test_a_missing_optimize_extra_is_one_error_line(tmp_path):
    code = ("import sys; sys.modules['pymoo'] = None; sys.argv[0] = 'fowt-tune'; "
            "from fowt_tune.cli.main import main; main()")
    proc = subprocess.run([sys.executable, "-c", code, "optimize", str(EXAMPLE / "case.yaml"),
                           "-o", str(tmp_path / "x"), "--baseline",
                           str(EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and 'pip install "fowt-tune[optimize]"' in lines[0]
    assert not (tmp_path / "x").exists()
