"""Issue 12's hostile inputs, kept as regression fixtures: each goes through the CLI and must
give exit code 2, exactly one ``error:`` line (no traceback) and leave every file as it was.
"""

import hashlib
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from tests.conftest import EXAMPLE_DIR

#: The example with one scalar damping target (its own is per wind speed), for substitutions.
CASE = re.sub(r"  zeta_plt:[^\n]*\n(    [^\n]*\n|                                  #[^\n]*\n)*",
              "  zeta_plt: 0.25\n", (EXAMPLE_DIR / "case.yaml").read_text())
CP_CASE = (EXAMPLE_DIR / "case_cp_surface.yaml").read_text()
TABLE = (EXAMPLE_DIR / "openfast_linearization_sensitivities.csv").read_text()


def _replace(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


def _case(root, old=None, new=None, name="case.yaml", text=None):
    text = CASE if text is None else text
    if old is not None:
        text = _replace(text, old, new)
    (root / name).write_text(text)
    return root / name


def _study(root, vary, extra=""):
    lines = ["case: case.yaml", "vary:"] + [f"  {k}: {v}" for k, v in vary.items()]
    (root / "study.yaml").write_text("\n".join(lines) + "\n" + extra)
    return root / "study.yaml"


def _table_with(root, line_no, column, value):
    lines = TABLE.splitlines()
    rows = [i for i, line in enumerate(lines) if line and not line.startswith("#")]
    header = lines[rows[0]].split(",")
    j = next(k for k, h in enumerate(header) if h.split("[")[0].strip() == column)
    cells = lines[rows[line_no]].split(",")
    cells[j] = value
    lines[rows[line_no]] = ",".join(cells)
    (root / "openfast_linearization_sensitivities.csv").write_text("\n".join(lines) + "\n")


def _schedule(root):
    return ["schedule", str(root / "case.yaml"), "-o", str(root / "out")]


def _simulate(root, *extra, wind="16"):
    return ["simulate", str(root / "case.yaml"), "--discon",
            str(root / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"), "--wind", wind,
            "-o", str(root / "ts.csv"), *extra]


def _dup_key(root):
    _case(root, "  hub_height: 150.0 ", "  hub_height: 150.0\n  hub_height: 15.0\n ")
    return _schedule(root)


def _dup_section(root):
    _case(root, text=CASE + "platform:\n  name: x\n  pitch_inertia: 1e10\n"
          "  pitch_damping: 0\n  pitch_stiffness: 1e9\n")
    return _schedule(root)


def _bad_manifest(root, text, name="manifest.json"):
    _case(root)
    study = _study(root, {"control.zeta_plt": "[0.2, 0.3]"})
    (root / "out").mkdir()
    (root / "out" / name).write_text(text)
    return ["batch", str(study), "-o", str(root / "out"), "-q"]


def _foreign_summary(root, analysis_only):
    _case(root)
    study = _study(root, {"control.zeta_plt": "[0.2, 0.3]"})
    (root / "out").mkdir()
    (root / "out" / "summary.csv").write_text("someone else's results\n")
    return ["batch", str(study), "-o", str(root / "out"), "-q",
            *(["--analysis-only"] if analysis_only else [])]


def _other_study_folder(root):
    _case(root)
    study = _study(root, {"control.zeta_plt": "[0.2, 0.3]"})
    (root / "out").mkdir()
    (root / "out" / "summary.csv").write_text("id\n")
    (root / "out" / "manifest.json").write_text(
        '{"tool": "fowt-tune", "study": "elsewhere/other.yaml", "variants": {}}\n')
    return ["batch", str(study), "-o", str(root / "out"), "-q", "--analysis-only"]


HOSTILE = {
    # numeric overflow and meaningless physics in the case
    "rotor_inertia_1e308": lambda r: (_case(r, "3.12456e8", "1e308"), _schedule(r))[1],
    "gearbox_1e200": lambda r: (_case(r, "gearbox_ratio: 1.0", "gearbox_ratio: 1e200"),
                                _schedule(r))[1],
    "gearbox_1e-9": lambda r: (_case(r, "gearbox_ratio: 1.0", "gearbox_ratio: 1.0e-9"),
                               _schedule(r))[1],
    "inertia_400_digits": lambda r: (_case(r, "3.12456e8", "9" * 400), _schedule(r))[1],
    "zeta_plt_-5": lambda r: (_case(r, "zeta_plt: 0.25", "zeta_plt: -5.0"), _schedule(r))[1],
    "zeta_plt_1e6": lambda r: (_case(r, "zeta_plt: 0.25", "zeta_plt: 1.0e6"), _schedule(r))[1],
    "duplicate_key": _dup_key,
    "duplicate_section": _dup_section,
    "newline_in_turbine_name": lambda r: (_case(r, "name: IEA-15-240-RWT",
                                                'name: "IEA\\n1 ! PC_ControlMode"'),
                                          _schedule(r))[1],
    "nul_in_path": lambda r: (_case(r, "sensitivities: openfast_linearization_sensitivities.csv",
                                    'sensitivities: "a\\0b.csv"'), _schedule(r))[1],
    # the sensitivity table
    "cell_200k": lambda r: (_case(r), _table_with(r, 2, "pitch", "1" * 200_000),
                            _schedule(r))[2],
    "negative_rotor_speed": lambda r: (_case(r), _table_with(r, 3, "rotor_speed", "-0.5"),
                                       _schedule(r))[2],
    "binary_template": lambda r: (_case(r), (r / "t.IN").write_bytes(b"\x00\xff\xfe" * 100),
                                  _schedule(r) + ["--template", str(r / "t.IN")])[2],
    # studies
    "study_nan_range": lambda r: (_case(r), ["batch", str(_study(
        r, {"control.zeta_plt": "{start: .nan, stop: 1, step: 0.1}"})), "-o", str(r / "out")])[1],
    "study_nan_in_list": lambda r: (_case(r), ["batch", str(_study(
        r, {"control.zeta_plt": "[0.2, .nan]"})), "-o", str(r / "out")])[1],
    "study_inf_num": lambda r: (_case(r), ["batch", str(_study(
        r, {"control.zeta_plt": "{start: 0, stop: .inf, num: 3}"})), "-o", str(r / "out")])[1],
    "study_string_range": lambda r: (_case(r), ["batch", str(_study(
        r, {"control.zeta_plt": "{start: a, stop: 1, step: 0.1}"})), "-o", str(r / "out")])[1],
    "study_1e7_grid": lambda r: (_case(r), ["batch", str(_study(r, {
        "control.zeta_plt": "{start: 0.1, stop: 0.5, num: 100}",
        "control.nu_rot": "{start: 0.1, stop: 0.5, num: 100}",
        "control.zeta_rot": "{start: 0.5, stop: 1.5, num: 100}",
        "control.m_tau_g": "{start: 0, stop: 1, num: 10}"})), "-o", str(r / "out")])[1],
    "study_tiny_step": lambda r: (_case(r), ["batch", str(_study(
        r, {"control.zeta_plt": "0.1:0.5:1e-9"})), "-o", str(r / "out")])[1],
    "batch_missing_performance_file": lambda r: (_case(
        r, "performance_file: Cp_Ct_Cq.IEA15MW.txt", "performance_file: missing.txt"),
        ["batch", str(_study(r, {"control.zeta_plt": "[0.2]"})), "-o", str(r / "out")])[1],
    "damaged_manifest": lambda r: _bad_manifest(r, "{not json"),
    "manifest_wrong_shape": lambda r: _bad_manifest(r, '{"variants": [1, 2]}'),
    "foreign_summary": lambda r: _foreign_summary(r, False),
    "foreign_summary_analysis_only": lambda r: _foreign_summary(r, True),
    "other_study_folder": _other_study_folder,
    # sensitivities from a Cp surface
    "sensitivities_huge_range": lambda r: ["sensitivities", str(_case(r, text=CP_CASE)),
                                           "-o", str(r / "s.csv"), "--wind-speeds",
                                           "3:1e9:1e-3"],
    "sweep_tiny_step": lambda r: (_case(r), _simulate(r, "--sweep", "--wind-speeds",
                                                      "4:24:1e-9"))[1],
    # simulate options
    "seed_-1": lambda r: (_case(r), _simulate(r, wind="kaimal:16,B,seed=-1"))[1],
    "gamma_abc": lambda r: (_case(r), _simulate(r, "--waves", "jonswap:2,10,gamma=abc"))[1],
    "dt_1e-9": lambda r: (_case(r), _simulate(r, "--dt", "1e-9"))[1],
    "T_1e12": lambda r: (_case(r), _simulate(r, "-T", "1e12"))[1],
    "skip_beyond_T": lambda r: (_case(r), _simulate(r, "--skip", "1000", "-T", "10"))[1],
    "actuator_bandwidth_-5": lambda r: (_case(r), _simulate(r, "--actuator-bandwidth",
                                                            "-5"))[1],
    "rna_mass_-1e6": lambda r: (_case(r), _simulate(r, "--rna-mass", "-1e6"))[1],
    "check_wind_speed_nan": lambda r: ["check", str(r / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"),
                                       "--wind-speed", "nan"],
}


def _snapshot(root: Path) -> dict:
    return {p.relative_to(root).as_posix(): (hashlib.sha256(p.read_bytes()).hexdigest()
                                             if p.is_file() else "dir")
            for p in sorted(root.rglob("*"))}


@pytest.fixture
def example(tmp_path):
    root = tmp_path / "ex"
    shutil.copytree(EXAMPLE_DIR, root, ignore=shutil.ignore_patterns("linearizations",
                                                                     "HydroData"))
    return root


@pytest.mark.parametrize("name", list(HOSTILE))
def test_hostile_input_gives_one_error_line_exit_2_and_changes_nothing(example, name):
    argv = HOSTILE[name](example)
    before = _snapshot(example)
    result = CliRunner().invoke(main, argv)
    err = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert len([line for line in err if line.startswith("error:")]) == 1, result.stderr
    assert "Traceback" not in result.output
    assert _snapshot(example) == before


def test_case_name_cannot_escape_the_batch_folder(example):
    absolute = str(example.parent / "ABSOLUTE")  # an absolute name outside -o
    for i, name in enumerate(["../../ESCAPED", absolute, "..", "a/../../b"]):
        _case(example, "name: iea15_volturnus", f'name: "{name}"')
        study = _study(example, {"control.zeta_plt": "[0.12]"})  # reachable: passes the gate
        out = example / f"out{i}"
        result = CliRunner().invoke(main, ["batch", str(study), "-o", str(out), "-q",
                                           "--no-schedules"])
        assert result.exit_code == 0, result.output
        folders = [p for p in out.iterdir() if p.is_dir()]
        assert len(folders) == 1 and (folders[0] / "DISCON.IN").is_file()
        assert folders[0].resolve().parent == out.resolve()
    assert not any(example.parent.parent.glob("ESCAPED*"))
    assert not any(example.parent.glob("ESCAPED*"))
    assert not any(example.parent.glob("ABSOLUTE*"))


def test_newline_in_platform_name_of_a_header_stays_a_comment():
    from fowt_tune.rosco.writer import _one_line

    assert "\n" not in _one_line("x\n1 ! PC_ControlMode")
    assert _one_line("x\n1").startswith("x\\n1")


def test_second_batch_into_a_locked_folder_refuses(example):
    from fowt_tune.outputs.batch import folder_lock
    from fowt_tune.inputs.errors import InputError

    out = example / "out"
    with folder_lock(out):
        with pytest.raises(InputError, match="another fowt-tune batch"):
            with folder_lock(out):
                pass
    assert list(out.iterdir()) == []


def test_full_disk_writes_nothing(example, monkeypatch):
    import errno
    import os

    _case(example)
    out = example / "out"
    out.mkdir()
    (out / "schedule.csv").write_text("old\n")
    before = _snapshot(example)
    real = os.fdopen
    calls = []

    def fdopen(fd, *args, **kwargs):
        calls.append(fd)
        if len(calls) == 2:  # the second file of the set
            os.close(fd)
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd, *args, **kwargs)

    monkeypatch.setattr(os, "fdopen", fdopen)
    result = CliRunner().invoke(main, _schedule(example) + ["--force"])
    assert result.exit_code == 2, result.output
    assert result.stderr.strip().startswith("error:") and "No space" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert _snapshot(example) == before


def test_read_only_folder_gives_one_error_line(example, monkeypatch):
    import errno
    import os

    from fowt_tune.outputs import files

    _case(example)
    out = example / "out"
    out.mkdir()
    if os.geteuid() != 0:
        out.chmod(0o555)
    else:  # root ignores folder permissions: fail the way a read-only folder does
        def create_beside(*args, **kwargs):
            raise PermissionError(errno.EACCES, "Permission denied", str(out))

        monkeypatch.setattr(files, "create_beside", create_beside)
    try:
        result = CliRunner().invoke(main, _schedule(example))
    finally:
        out.chmod(0o755)
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("error:") and len(result.stderr.strip().splitlines()) == 1
    assert "Permission denied" in result.stderr
    assert list(out.iterdir()) == []


def test_an_unexpected_exception_is_reported_as_a_bug(monkeypatch, example):
    import fowt_tune.inputs.case as case_module

    def broken(*args, **kwargs):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(case_module, "load_case", broken)
    result = CliRunner().invoke(main, _schedule(example))
    assert result.exit_code == 3
    assert "Traceback" in result.stderr and "this is a bug in fowt-tune" in result.stderr


def test_unusual_zeta_plt_is_a_named_warning(example):
    from fowt_tune.inputs.case import load_case

    case = load_case(_case(example, "zeta_plt: 0.25", "zeta_plt: 1.5"))
    assert any("unusual_zeta_plt" in note for note in case.notes)


@pytest.mark.parametrize("name, text, code", [
    ("VS_ControlMode", "99", "mode_value"),
    ("WE_GearboxRatio", "0.0", "out_of_range"),
    ("PC_RefSpd", "1e999", "out_of_range"),
    ("VS_GenEff", "150.0", "out_of_range"),
    ("PC_MaxPit", "-0.1", "pitch_limits"),
])
def test_check_applies_rosco_constraints(example, name, text, code):
    import re

    from fowt_tune.rosco.check import check_discon

    path = example / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
    original = path.read_text()
    assert not [f for f in check_discon(path) if f.code == code]  # the real file passes
    new, n = re.subn(rf"^\S+(\s+! {name}\b)", rf"{text}\1", original, count=1, flags=re.M)
    assert n == 1
    path.write_text(new)
    found = [f for f in check_discon(path) if f.code == code]
    assert found and all(f.severity == "error" for f in found)
    assert any(f.name == name for f in found) or code == "pitch_limits"
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 1


def test_limits_doc_is_generated_from_the_table():
    from fowt_tune.inputs.limits import describe_limits
    from tests.conftest import ROOT

    assert (ROOT / "docs" / "limits.md").read_text().endswith(describe_limits() + "\n")


def test_concurrent_batch_from_another_process_refuses(example):
    import subprocess
    import sys
    import time

    _case(example)
    study = _study(example, {"control.zeta_plt": "[0.2, 0.3]"})
    out = example / "out"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from pathlib import Path; "
         "from fowt_tune.outputs.batch import folder_lock\n"
         "with folder_lock(Path(sys.argv[1])):\n print('locked', flush=True); time.sleep(30)",
         str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        start = time.monotonic()
        result = CliRunner().invoke(main, ["batch", str(study), "-o", str(out), "-q"])
        assert result.exit_code == 2, result.output
        assert result.stderr.count("error:") == 1 and "another fowt-tune batch" in result.stderr
        assert not (out / "summary.csv").exists() and not (out / "manifest.json").exists()
        assert time.monotonic() - start < 20
    finally:
        holder.kill()
        holder.wait()


def test_full_disk_in_a_batch_gives_one_error_line_and_no_bookkeeping(example, monkeypatch):
    import errno
    import os

    _case(example)
    study = _study(example, {"control.zeta_plt": "[0.2, 0.3]"})
    before = _snapshot(example)
    real = os.fdopen

    def fdopen(fd, *args, **kwargs):
        if "w" in (args[0] if args else kwargs.get("mode", "r")):
            os.close(fd)
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd, *args, **kwargs)

    monkeypatch.setattr(os, "fdopen", fdopen)
    result = CliRunner().invoke(main, ["batch", str(study), "-o", str(example / "out"), "-q"])
    assert result.exit_code == 2, result.output
    assert result.stderr.count("error:") == 1 and "No space" in result.stderr
    assert "Traceback" not in result.output
    out = example / "out"
    assert not (out / "summary.csv").exists() and not (out / "manifest.json").exists()
    assert not list(out.rglob("*.tmp")) if out.exists() else True
    assert not list(out.rglob("*")) if out.exists() else True
    assert _snapshot(example).keys() - before.keys() <= {"out"}
