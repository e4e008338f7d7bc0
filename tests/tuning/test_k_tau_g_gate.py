"""The gate judges a file with a torque compensation k_tau_g by the loop ROSCO 2.10 runs
(issue 28): ROSCO never reads FT_TauG, so a file that meets its target or floor only with it
fails (``k_tau_g_needed``), and one that meets them without it passes with a warning."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.inputs.case import DEFAULT_ZETA_PLT_FLOOR, load_case
from fowt_tune.readers.discon import read_discon
from fowt_tune.tuning.inputs import analysis_inputs
from tests.tuning.test_real_loop import _rosco_closed_loop

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"


def _json(*args):
    res = CliRunner().invoke(main, [str(a) for a in args] + ["--format", "json"])
    return res.exit_code, json.loads(res.stdout)


def _finding(report, code):
    found = [f for f in report["findings"] if f["code"] == code]
    return found[0] if found else None


def _platform_damping(system, nu_plt):
    """Damping ratio of the closed-loop mode nearest the platform frequency. [-]"""
    lam = np.linalg.eigvals(system.A)
    lam = lam[lam.imag > 0]
    mode = lam[np.argmin(np.abs(np.abs(lam) - nu_plt))]
    return -mode.real / abs(mode)


@pytest.fixture(scope="module")
def rosco_strategy_with_torque(tmp_path_factory):
    """ROSCO's one-line floating gain with m_tau_g = 0.5: the paper's loop with k_tau_g
    reaches the default floor at high wind, ROSCO's loop does not."""
    out = tmp_path_factory.mktemp("k_tau_g")
    code, report = _json("schedule", CASE, "-o", out, "--strategy", "rosco",
                         "--m-tau-g", "0.5")
    return out, code, report


def test_a_file_that_needs_k_tau_g_fails_where_rosco_loop_misses_the_floor(
        rosco_strategy_with_torque):
    out, code, report = rosco_strategy_with_torque
    assert code == 1
    needed = _finding(report, "k_tau_g_needed")
    assert needed is not None and needed["severity"] == "error"
    assert "control.m_tau_g: 0" in needed["message"]
    # ROSCO's loop and the same loop with the file's FT_TauG feedback: schedule.csv's
    # columns, checked against the loops rebuilt with python-control from the written
    # DISCON.IN (no fowt_tune loop code)
    disc = read_discon(out / "DISCON.IN")
    case = load_case(CASE)
    inputs = analysis_inputs(case)
    points, above = inputs.points[0], inputs.above[0]
    assert above.sum() == 14
    table = pd.read_csv(out / "schedule.csv", comment="#").set_index("wind_speed")
    k_tau_g = np.interp(points.wind_speed, disc["FT_TauG_U"], disc["FT_TauG_Kp"])
    rosco = dict(zip(table.index[table.above_rated], table.zeta_plt_coupled[table.above_rated]))
    with_it = dict(zip(table.index[table.above_rated],
                       table.zeta_plt_with_k_tau_g[table.above_rated]))
    # python-control at the ends and on both sides of where the finding starts (14 m/s)
    for w in (11.0, 13.0, 14.0, 24.0):
        i = int(np.argmin(np.abs(points.wind_speed - w)))
        assert above[i]
        nu = table.nu_plt_coupled[w]
        assert _platform_damping(_rosco_closed_loop(disc, case, points, w), nu) == \
            pytest.approx(rosco[w], abs=1e-6), w
        assert _platform_damping(_rosco_closed_loop(disc, case, points, w,
                                                    k_tau_g=k_tau_g[i]), nu) == \
            pytest.approx(with_it[w], abs=1e-6), w
    floor = DEFAULT_ZETA_PLT_FLOOR
    expected = [w for w in rosco if rosco[w] < floor <= with_it[w]]
    assert expected and len(expected) < len(rosco)       # the finding names a real subset
    assert needed["wind_speeds"] == pytest.approx(expected)
    # the damping ROSCO will deliver there, as the message states it (3 significant digits)
    low, high = min(rosco[w] for w in expected), max(rosco[w] for w in expected)
    stated = re.search(r"deliver zeta_plt_coupled (\S+) to (\S+) there", needed["message"])
    assert float(stated.group(1)) == pytest.approx(low, rel=2e-3)
    assert float(stated.group(2)) == pytest.approx(high, rel=2e-3)
    # the points where the file misses the floor either way keep the warning of what is lost
    lost = _finding(report, "k_tau_g_damping_lost")
    assert set(lost["wind_speeds"]) == set(rosco) - set(expected)


def test_check_case_agrees_with_schedule(rosco_strategy_with_torque):
    out, _, report = rosco_strategy_with_torque
    code, checked = _json("check", out / "DISCON.IN", "--case", CASE)
    assert code == 1
    ours, theirs = _finding(report, "k_tau_g_needed"), _finding(checked, "k_tau_g_needed")
    assert theirs["message"] == ours["message"]
    assert theirs["wind_speeds"] == ours["wind_speeds"]


def test_a_torque_compensation_rosco_does_not_run_fails_even_where_the_target_is_met(
        tmp_path):
    """The recommended design is made on ROSCO's loop: with m_tau_g = 0.5 ROSCO runs the
    m_tau_g = 0 file (only FT_TauG differs) and it meets the declared target, but the case
    asked for a torque compensation that does not run: exit 1 (error k_tau_g_damping_lost,
    not k_tau_g_needed); accepted knowingly with --allow (exit 0); m_tau_g = 0 passes."""
    with_torque, without = tmp_path / "a", tmp_path / "b"
    code, report = _json("schedule", CASE, "-o", with_torque, "--m-tau-g", "0.5")
    assert code == 1
    assert _finding(report, "k_tau_g_needed") is None
    assert _finding(report, "k_tau_g_damping_lost")["severity"] == "error"
    code, report = _json("schedule", CASE, "-o", tmp_path / "allowed", "--m-tau-g", "0.5",
                         "--allow", "k_tau_g_damping_lost")
    assert code == 0
    assert _json("schedule", CASE, "-o", without)[0] == 0

    def rosco_lines(path):
        return [line for line in path.read_text().splitlines()
                if line and not line.startswith("!") and "FT_TauG" not in line]

    assert rosco_lines(with_torque / "DISCON.IN") == rosco_lines(without / "DISCON.IN")
