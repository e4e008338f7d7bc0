"""``fowt-tune optimize --confirm openfast``: the chosen file and the baseline flown in the
same winds and seas on the sweep's Dask path, with stand-in OpenFAST and TurbSim executables
(the stand-in copies a real 4-s OpenFAST output of the IEA-15 UMaineSemi model, so the
statistics are that run's, read back by the same code as a real flight's)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
DATA = ROOT / "tests" / "data"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
CHOSEN = EXAMPLE / "optimize" / "full_order" / "DISCON.IN"


def _executable(path, body):
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(0o755)
    return path


def _value(path, name):
    for line in Path(path).read_text().splitlines():
        words = line.split()
        if len(words) > 1 and words[1] == name:
            return float(words[0])
    raise AssertionError(f"{name} not in {path}")


def test_both_files_fly_the_same_winds_and_seas(tmp_path):
    import pandas as pd

    from fowt_tune.cli.optimize import confirm_openfast
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.readers.openfast_output import read_outb
    from fowt_tune.tuning.predict import environment

    calls = tmp_path / "calls.txt"
    openfast = _executable(tmp_path / "openfast", f'echo "run $1" >> "{calls}"\n'
                           f'cp "{DATA / "openfast_iea15_umainesemi_4s.outb"}" '
                           '"${1%.fst}.outb"\n')
    turbsim = _executable(tmp_path / "turbsim",
                          f'echo "field $1" >> "{calls}"\necho bts > "${{1%.inp}}.bts"\n')
    case_file = EXAMPLE / "case.yaml"
    case = load_case(case_file)
    tunings = {"baseline": ROSCO_FILE, "optimized": CHOSEN}
    out = tmp_path / "confirm.csv"
    confirm_openfast(case, case_file, tunings, [14.0], 1, turbulence="B", duration=4.0,
                     skip=0.8, openfast=openfast, turbsim=turbsim, model_fst=None,
                     rundir=tmp_path / "runs", output=out, scheduler=None, workers=2,
                     quiet=True)
    lines = calls.read_text().split("\n")
    assert sorted(ln.split()[0] for ln in lines if ln) == ["field"] + ["run"] * 2
    table = pd.read_csv(out)
    assert len(table) == 2 and set(table.status) == {"ok"}
    assert sorted(set(table.tuning)) == ["baseline", "optimized"]
    kept = read_outb(DATA / "openfast_iea15_umainesemi_4s.outb")
    kept = kept[kept.time >= 0.8]
    assert table.rotor_speed_mean.to_numpy() == pytest.approx([kept.rotor_speed.mean()] * 2)
    env = environment(case, [14.0])
    for v, hs, tp in zip((14,), env.wave_height, env.wave_period):
        seas = []
        for label, path in tunings.items():
            folder = tmp_path / "runs" / f"{label}_V{v}_s1"
            disc = next(folder.rglob("DISCON.IN"))
            assert read_discon(disc)["Fl_Kp"] == read_discon(path)["Fl_Kp"], label
            sea_file = next(p for p in folder.rglob("*.dat") if "WaveHs" in p.read_text())
            seas.append(tuple(_value(sea_file, n) for n in ("WaveHs", "WaveTp", "WaveSeed(1)")))
            inflow = next(p for p in folder.rglob("*.dat") if "FileName_BTS" in p.read_text())
            assert f"kaimal_{v}_B_seed1" in inflow.read_text()
        assert seas[0] == seas[1] == (pytest.approx(hs), pytest.approx(tp), 1.0)


def test_confirm_without_openfast_fails_before_the_search(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "fowt_tune", "optimize", str(EXAMPLE / "case.yaml"), "-o",
         str(tmp_path / "out"), "--baseline", str(ROSCO_FILE), "--confirm", "openfast",
         "--openfast", str(tmp_path / "nowhere" / "openfast")],
        capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("error:") and "openfast" in proc.stderr.lower()
    assert not (tmp_path / "out" / "DISCON.IN").exists()
