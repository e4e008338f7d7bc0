"""ROSCO 2.10's compiled controller (libdiscon.so) as the client of every file we write."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fowt_tune.cli.check import check  # noqa: E402
from fowt_tune.readers.discon import read_discon  # noqa: E402
from fowt_tune.rosco.runner import SWAP_SIZE, run_rosco  # noqa: E402
from fowt_tune.rosco.writer import patch_template  # noqa: E402
from fowt_tune.tuning.rosco_parameters import owned_parameters  # noqa: E402

from .test_writer import CP_SRC, TEMPLATE, make_result, write_discon  # noqa: E402


STEADY = dict(wind_speed=16.0, pitch=0.2228, steps=240)   # IEA-15 at 16 m/s


def assert_loads(run):
    assert not run.crashed, run.output[-2000:]
    assert run.avi_fail == 0, run.messages
    assert run.warnings == [], run.warnings
    assert run.returncode == 0
    assert len(run.pitch) == STEADY["steps"] + 1
    assert np.all(np.isfinite(run.pitch)) and np.all(np.isfinite(run.torque))


def test_swap_array_covers_extended_interface():
    assert SWAP_SIZE > 1018


@pytest.mark.parametrize("kw", [dict(zeta_plt=0.25), dict(zeta_plt=0.10),
                                dict(zeta_plt=0.25, m_tau_g=0.0), dict(k_beta=0.0),
                                dict(gearbox_ratio=50.0)])
def test_every_rendered_file_loads_in_rosco(tmp_path, kw):
    path = write_discon(tmp_path, make_result(**kw))
    run = run_rosco(path, **STEADY)
    assert_loads(run)
    assert "Running ROSCO-2.10" in run.output
    # steady state at rated speed: ROSCO holds the pitch (no drift beyond 1e-4 rad)
    assert abs(run.pitch[-1] - STEADY["pitch"]) < 1e-4


def _pitch_response(path, accel):
    base = run_rosco(path, **STEADY)
    kicked = run_rosco(path, nacelle_pitch_accel=accel, accel_start=1.0, **STEADY)
    assert_loads(base)
    assert_loads(kicked)
    return np.array(kicked.pitch) - np.array(base.pitch)


@pytest.mark.parametrize("k_beta", [2.0, -2.0])
def test_pitch_moves_the_way_k_beta_says(tmp_path, k_beta):
    """Nose-down nacelle acceleration (avrSWAP 83 > 0): k_beta > 0 feathers (pitch up)."""
    path = write_discon(tmp_path, make_result(k_beta=k_beta))
    assert read_discon(path)["Fl_Kp"][0] == -k_beta          # ROSCO side: Fl_Kp = -k_beta
    delta = _pitch_response(path, accel=0.01)
    assert np.all(delta[:30] == 0.0)                           # nothing before the kick
    assert np.sign(delta[-1]) == np.sign(k_beta)
    assert abs(delta[-1]) > 1e-3
    # magnitude: ~ k_beta * filtered rate, rate <= accel * t
    t_kick = (STEADY["steps"] - 40) * 0.025
    assert abs(delta[-1]) < abs(k_beta) * 0.01 * t_kick


def test_patched_template_loads(tmp_path):
    (tmp_path / "UMaineSemi").mkdir()
    shutil.copy(CP_SRC, tmp_path / "UMaineSemi" / "Cp_Ct_Cq.IEA15MW.txt")
    path = tmp_path / "UMaineSemi" / "DISCON.IN"
    path.write_text(patch_template(TEMPLATE.read_text(), owned_parameters(make_result())))
    assert_loads(run_rosco(path, **STEADY))
    original = path.parent / "original.IN"
    shutil.copy(TEMPLATE, original)
    assert_loads(run_rosco(original, **STEADY))


def test_missing_cp_file_crash_is_contained(tmp_path):
    path = write_discon(tmp_path)
    (tmp_path / "data" / "Cp_Ct_Cq.IEA15MW.txt").unlink()
    run = run_rosco(path, steps=5)
    assert run.crashed and run.returncode != 0 and not run.ok
    assert "Fortran runtime error" in run.output
    res = CliRunner().invoke(check, [str(path), "--rosco"])
    assert res.exit_code == 1
    assert "not found" in res.output and "ROSCO crashed its process" in res.output


def test_long_string_crash_is_contained(tmp_path):
    path = write_discon(tmp_path)
    text = path.read_text()
    old = next(ln for ln in text.split("\n") if "! PerfFileName" in ln)
    path.write_text(text.replace(old, '"' + "x" * 230 + '"   ! PerfFileName - too long'))
    run = run_rosco(path, steps=5)
    assert not run.ok
    res = CliRunner().invoke(check, [str(path), "--rosco", "--format", "json"])
    assert res.exit_code == 1 and '"string_too_long"' in res.output


def test_rosco_rejects_what_it_checks(tmp_path):
    """A decreasing PC_GS_angles is one of the few things ROSCO itself refuses."""
    path = write_discon(tmp_path)
    d = read_discon(path)
    ang = list(d["PC_GS_angles"])[::-1]
    text = path.read_text()
    old = next(ln for ln in text.split("\n") if "! PC_GS_angles" in ln)
    path.write_text(text.replace(old, "   ".join(map(repr, ang)) + "   ! PC_GS_angles - x"))
    run = run_rosco(path, steps=5)
    assert run.avi_fail is not None and run.avi_fail < 0
    assert any("PC_GS_angles must be non-decreasing" in m for m in run.messages)
    res = CliRunner().invoke(check, [str(path), "--rosco"])
    assert res.exit_code == 1 and "aviFAIL = -1" in res.output


ROOT = Path(__file__).resolve().parents[2]
TOOLBOX = ROOT / "examples" / "nrel5mw_oc3spar" / "ROSCO_toolbox_DISCON.IN"


@pytest.mark.parametrize("placeholder, code", [("0.0000", "array_placeholder"),
                                               ("3.35", "array_ignored")])
def test_notch_arrays_without_notches_are_what_rosco_reads(tmp_path, placeholder, code):
    """ROSCO's toolbox writes F_NotchFreqs/BetaNum/BetaDen with one 0 when
    F_NumNotchFilts = 0. ROSCO 2.10 does not find them (it looks for the name as the first
    word), says so, uses its default and runs: check accepts the placeholder (a note) and
    warns about real values that no notch will use, never an error."""
    shutil.copy(TOOLBOX.with_name("Cp_Ct_Cq.NREL5MW.txt"), tmp_path)
    path = tmp_path / "DISCON.IN"
    text = TOOLBOX.read_text()
    line = next(t for t in text.splitlines() if "! F_NotchFreqs" in t)
    path.write_text(text.replace(line, line.replace("0.0000", placeholder, 1)))
    run = run_rosco(path, wind_speed=16.0, pitch=0.17, steps=40)
    assert not run.crashed and run.avi_fail == 0, run.messages
    assert len(run.warnings) == 3
    for name, warning in zip(("F_NotchFreqs", "F_NotchBetaNum", "F_NotchBetaDen"),
                             run.warnings):
        assert re.fullmatch(rf"ROSCO Warning: Did not find correct size {name} in input "
                            r"file\.  Using default value of \[ +0\.0+ +\]", warning)
    res = CliRunner().invoke(check, [str(path), "--format", "json"])
    assert res.exit_code == 0, res.output
    found = {(f["code"], f["name"]): f["severity"] for f in json.loads(res.stdout)["findings"]}
    assert found[(code, "F_NotchFreqs")] == ("note" if code == "array_placeholder" else
                                              "warning")
    assert found[("array_placeholder", "F_NotchBetaNum")] == "note"
    assert not any(sev == "error" for sev in found.values())
