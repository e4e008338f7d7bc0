"""The other turbines' examples (examples/iea22_semi, examples/nrel5mw_oc3spar) on a fresh
clone: the shipped ROSCO tuning YAMLs are accepted by ROSCO's own toolbox, the example cases
pass the gate, `check --case` on the IEA-22 repository's own DISCON.IN gives its platform
damping per wind speed, and the spar's fast-PI tuning is found unstable."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from tests.conftest import ROOT

IEA22 = ROOT / "examples" / "iea22_semi"
OC3 = ROOT / "examples" / "nrel5mw_oc3spar"


@pytest.mark.parametrize("tuning_yaml", [IEA22 / "IEA-22-280-RWT-Semi_ROSCO.yaml",
                                         OC3 / "NREL5MW_OC3Spar_ROSCO.yaml"],
                         ids=["iea22", "oc3"])
def test_rosco_toolbox_accepts_the_tuning_yaml(tuning_yaml):
    from rosco.toolbox.inputs.validation import load_rosco_yaml

    inputs = load_rosco_yaml(str(tuning_yaml))
    assert {"path_params", "turbine_params", "controller_params"} <= set(inputs)
    assert (tuning_yaml.parent / inputs["path_params"]["rotor_performance_filename"]).is_file()


@pytest.mark.parametrize("case", [IEA22 / "case.yaml", OC3 / "case.yaml"], ids=["iea22", "oc3"])
def test_the_example_case_passes_the_gate(case, tmp_path):
    result = CliRunner().invoke(main, ["schedule", str(case), "-o", str(tmp_path / "s"),
                                       "--format", "json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["ok"] and report["n_errors"] == 0


def test_check_case_gives_the_shipped_iea22_file_its_damping_per_wind_speed():
    from fowt_tune.readers.discon import read_discon

    shipped = IEA22 / "IEA-22-280-RWT-Semi_DISCON.IN"
    result = CliRunner().invoke(main, ["check", str(shipped), "--case", str(IEA22 / "case.yaml"),
                                       "--format", "json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["closed_loop"]
    assert [r["wind_speed"] for r in rows] == list(range(12, 26))
    # the file's one Fl_Kp (ROSCO's sign) is what the analysis flies, at every point
    fl_kp = float(np.atleast_1d(read_discon(shipped)["Fl_Kp"])[0])
    assert fl_kp == pytest.approx(-7.1874)
    assert all(r["Fl_Kp"] == pytest.approx(fl_kp) for r in rows)
    zeta = np.array([r["zeta_plt_coupled"] for r in rows])
    assert all(r["stable"] for r in rows) and np.all(zeta > 0.0)
    # damped most where the PI is slowest (12-19 m/s), least at 20-25 m/s where the yaml's
    # omega_pc rises to 0.40 rad/s, within a factor 2 of the platform frequency
    assert zeta[8:].max() < zeta[:8].min()


def test_the_spar_fast_pi_without_floating_feedback_is_found_unstable(tmp_path):
    """ROSCO's NREL5MW.yaml PI (0.6 rad/s) and Fl_Mode 0 on the spar: the gate fails it with
    'unstable' (the toolbox's own DISCON.IN and our file of the same law alike)."""
    for args in (["check", str(OC3 / "ROSCO_toolbox_DISCON.IN"), "--case", str(OC3 / "case.yaml")],
                 ["schedule", str(OC3 / "case.yaml"), "-o", str(tmp_path / "f"), "--nu-rot",
                  "0.6", "--strategy", "none"]):
        result = CliRunner().invoke(main, [*args, "--format", "json"])
        assert result.exit_code == 1, result.output
        codes = {f["code"] for f in json.loads(result.stdout)["findings"]
                 if f["severity"] == "error"}
        assert "unstable" in codes
