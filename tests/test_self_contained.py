"""The checkout stands alone: every file a test, example, benchmark or doc needs is shipped with
its provenance, and no tracked file names a place outside the checkout."""

from __future__ import annotations

import csv
import re
import shutil
import subprocess

import numpy as np
import pytest
from click.testing import CliRunner

from .conftest import EXAMPLE_DIR, EXAMPLE_TABLE, ROOT, TEST_DATA

#: A path outside the checkout: the developers' reading material beside it, or an absolute
#: path of some machine.
OUTSIDE = re.compile(r"(\.\./shared\b|\bshared/(data|seeds|docs|tools)/"
                     r"|(?<![\w.~-])/(work|root|home|Users|mnt|srv|tmp)/|[A-Z]:\\\\)")
#: .ci/run may point an optional external tool (an OpenFAST installation found beside the
#: checkout) at the tests that use one.
ALLOWED = {".ci/run"}


def _tracked_files():
    if shutil.which("git") and (ROOT / ".git").exists():
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True).stdout
        return [ROOT / name for name in out.decode().split("\0") if name]
    skip = {".git", "build", "out", ".pytest_cache", "__pycache__"}
    return [p for p in ROOT.rglob("*") if p.is_file() and not skip & set(p.parts)]


def test_the_scan_sees_what_it_is_meant_to_see():
    # built from pieces, so that this file does not match its own scan
    up, sh = "..", "shared"
    root, home = "/" + "work", "/" + "home"
    samples = (f"see {up}/{sh}/data/x.csv", f"{root}/{sh}/data/a", f"cd {home}/u/x",
               "C:" + "\\\\Users\\\\x")
    hits = [s for s in samples if OUTSIDE.search(s)]
    assert len(hits) == 4
    assert not OUTSIDE.search("examples/iea15_volturnus/HydroData/x.3 and out/sim/res.csv")


def test_no_tracked_file_names_a_place_outside_the_checkout():
    offenders = []
    files = _tracked_files()
    assert len(files) > 50
    for path in files:
        rel = path.relative_to(ROOT).as_posix()
        if rel in ALLOWED or path.is_symlink() or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data[:4096]:
            continue  # binary
        for number, line in enumerate(data.decode("utf-8", "replace").splitlines(), 1):
            if OUTSIDE.search(line):
                offenders.append(f"{rel}:{number}: {line.strip()[:100]}")
    assert offenders == []


def test_symlinks_stay_inside_the_checkout():
    for path in _tracked_files():
        if path.is_symlink():
            target = path.resolve()
            assert target.is_file() and ROOT.resolve() in target.parents, path


SHIPPED = [
    EXAMPLE_DIR / "HydroData" / "IEA-15-240-RWT-UMaineSemi.1",
    EXAMPLE_DIR / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3",
    EXAMPLE_DIR / "HydroData" / "IEA-15-240-RWT-UMaineSemi.hst",
    EXAMPLE_DIR / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN",
    EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt",
    EXAMPLE_TABLE,
    EXAMPLE_DIR / "linearizations" / "lin_09.1.lin",
    TEST_DATA / "paper_nmpz_cases.csv",
]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_data_is_present_and_has_a_notice(path):
    assert path.is_file() and path.stat().st_size > 0
    notice = next((folder / "NOTICE.md" for folder in path.parents
                   if (folder / "NOTICE.md").is_file()), None)
    assert notice is not None, f"no NOTICE.md above {path}"
    text = notice.read_text()
    assert path.name in text or path.parent.name + "/" in text
    assert "Apache" in text and "2.10.6" in text or "paper" in text


def test_the_shipped_lin_subset_gives_the_14_ms_row_of_the_table(tmp_path):
    from fowt_tune.cli.main import main

    out = tmp_path / "s.csv"
    lin = sorted((EXAMPLE_DIR / "linearizations").glob("*.lin"))
    assert len(lin) == 12  # one wind speed, 12 azimuths
    res = CliRunner().invoke(main, ["sensitivities", str(EXAMPLE_DIR / "case.yaml"),
                                    "--openfast-lin", str(EXAMPLE_DIR / "linearizations" / "*.lin"),
                                    "-o", str(out)])
    assert res.exit_code == 0, res.output
    rows = [r for r in csv.DictReader(line for line in out.open() if not line.startswith("#"))]
    ref = [r for r in csv.DictReader(line for line in EXAMPLE_TABLE.open()
                                     if not line.startswith("#"))
           if float(r["wind_speed"]) == 14.0]
    assert len(rows) == 1 and len(ref) == 1
    for name in ("pitch", "dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega", "dFa_dV",
                 "dFa_dbeta"):
        np.testing.assert_allclose(float(rows[0][name]), float(ref[0][name]), rtol=1e-5,
                                   err_msg=name)


BLOCK_ROSCO = ("import sys; sys.modules['rosco'] = None; sys.argv[0] = 'fowt-tune'; "
               "from fowt_tune.cli.main import main; main()")


@pytest.mark.parametrize("args", [
    ["check", "--rosco", "schedules/iea15_rosco/DISCON.IN"],
    ["simulate", "examples/iea15_volturnus/case.yaml", "--discon",
     "schedules/iea15_rosco/DISCON.IN", "--wind", "16", "-T", "5", "-o", "{tmp}/r.csv"],
], ids=["check--rosco", "simulate"])
def test_a_missing_rosco_extra_is_one_error_line(args, tmp_path):
    import sys

    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    res = subprocess.run([sys.executable, "-c", BLOCK_ROSCO, *args], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), res.stderr
    assert 'pip install "fowt-tune[rosco]"' in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_no_test_skips_on_a_missing_test_dependency():
    """Every test dependency is in the [test] extra: a missing one is a broken install and
    must fail, not skip (the only allowed skips are an absent OpenFAST or TurbSim, which
    are a user's own installation)."""
    needle = "importor" + "skip("  # (split so that this file does not match itself)
    offenders = [p.relative_to(ROOT).as_posix() for p in _tracked_files()
                 if p.suffix == ".py" and p.is_file() and needle in p.read_text(errors="replace")]
    assert not offenders, offenders
