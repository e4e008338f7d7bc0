"""control.below_rated_k_beta (issue 14 item 3): the written Fl_Kp below rated follows the
policy."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.inputs.errors import InputError
from fowt_tune.readers.discon import read_discon
from fowt_tune.tuning.below_rated import apply_below_rated_policy
from tests.conftest import EXAMPLE_DIR

U = np.array([8.0, 9.0, 10.0, 11.0, 12.0])
KB = np.array([40.0, 30.0, 20.0, 10.0, 12.0])
ABOVE = np.array([False, False, False, True, True])


def test_policies_by_hand():
    """hold: 10 s (the 11 m/s value) below rated; taper to 0 at 9 m/s: 10·(u−9)/(11−9) =
    [0, 0, 5]; zero; formula unchanged. Above rated always unchanged."""
    np.testing.assert_array_equal(apply_below_rated_policy(U, KB, ABOVE, "hold"),
                                  [10, 10, 10, 10, 12])
    np.testing.assert_allclose(apply_below_rated_policy(U, KB, ABOVE, "taper", 9.0),
                               [0, 0, 5, 10, 12])
    np.testing.assert_array_equal(apply_below_rated_policy(U, KB, ABOVE, "zero"),
                                  [0, 0, 0, 10, 12])
    np.testing.assert_array_equal(apply_below_rated_policy(U, KB, ABOVE, "formula"), KB)


def test_taper_needs_a_zero_speed_below_rated():
    with pytest.raises(InputError, match="below_rated_k_beta_zero_at"):
        apply_below_rated_policy(U, KB, ABOVE, "taper", 11.0)


def _schedule(tmp_path, control):
    case_dir = tmp_path / "case"
    case_dir.mkdir()
    shutil.copy(EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt", case_dir)
    data = yaml.safe_load((EXAMPLE_DIR / "case_cp_surface.yaml").read_text())
    data["control"].update(control)
    (case_dir / "case.yaml").write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["schedule", str(case_dir / "case.yaml"), "-o", str(out),
                                       "--allow", "unstable", "--allow", "damping_below_target"])
    assert result.exit_code == 0, result.output
    p = read_discon(out / "DISCON.IN").parameters
    lines = [ln for ln in (out / "schedule.csv").read_text(encoding="utf-8").splitlines(True)
             if not ln.startswith("#")]  # (the first line: # units)
    frame = np.genfromtxt(lines, delimiter=",", names=True, dtype=None, encoding="utf-8")
    return np.asarray(p["Fl_U"].value), np.asarray(p["Fl_Kp"].value), frame


@pytest.mark.parametrize("policy", ["hold", "taper", "zero", "formula"])
def test_written_fl_kp_below_rated_follows_the_policy(tmp_path, policy):
    control = {"below_rated_k_beta": policy}
    if policy == "taper":
        control["below_rated_k_beta_zero_at"] = 6.0
    u, kp, frame = _schedule(tmp_path, control)
    above = np.asarray([str(a).lower() in ("true", "1") for a in frame["above_rated"]])
    u_csv, kb_csv = np.asarray(frame["wind_speed"], float), np.asarray(frame["k_beta"], float)
    u_ar = u_csv[above].min()
    k_rated = -kb_csv[above][np.argmin(u_csv[above])]  # ROSCO sign: Fl_Kp = -k_beta
    below = u < u_ar
    assert below.sum() >= 3
    np.testing.assert_allclose(kp[~below], -kb_csv[above][np.argsort(u_csv[above])],
                               rtol=1e-9)
    expected = {"hold": np.full(below.sum(), k_rated),
                "taper": k_rated * np.clip((u[below] - 6.0) / (u_ar - 6.0), 0, 1),
                "zero": np.zeros(below.sum()),
                "formula": -kb_csv[~above][np.argsort(u_csv[~above])]}[policy]
    np.testing.assert_allclose(kp[below], expected, rtol=1e-9, atol=1e-12)
    if policy == "formula":  # the formula really differs from hold below rated
        assert np.max(np.abs(kp[below] - k_rated)) > 0.1 * abs(k_rated)


def test_default_is_hold_and_taper_needs_its_speed(tmp_path):
    from fowt_tune.inputs.case import SCHEMA

    assert SCHEMA["control"]["below_rated_k_beta"].default == "hold"
    case_dir = tmp_path / "c"
    case_dir.mkdir()
    shutil.copy(EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt", case_dir)
    data = yaml.safe_load((EXAMPLE_DIR / "case_cp_surface.yaml").read_text())
    data["control"]["below_rated_k_beta"] = "taper"
    (case_dir / "case.yaml").write_text(yaml.safe_dump(data))
    result = CliRunner().invoke(main, ["schedule", str(case_dir / "case.yaml"), "-o",
                                       str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "below_rated_k_beta_zero_at" in result.output
    assert not (tmp_path / "o").exists()
