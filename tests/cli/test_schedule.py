"""`fowt-tune schedule` end to end: the real console script (subprocess) and click's
CliRunner, on the bundled IEA-15/VolturnUS-S example and on bad inputs (issue 2)."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from fowt_tune.cli.main import main

from tests.conftest import EXAMPLE_DIR, EXAMPLE_TABLE

# These tests exercise the CLI on the paper's zeta-formula tuning (the failing demonstration:
# unstable near rated in ROSCO's loop); examples/iea15_volturnus/case.yaml is the coupled design
# (tests/tuning/test_real_loop.py).
EXAMPLE_CASE = EXAMPLE_DIR / "case_paper_zeta.yaml"

#: Columns issue 2 requires in schedule.csv.
REQUIRED_COLUMNS = [
    "wind_speed", "pitch", "k_P", "k_I", "k_tau_g", "k_beta", "PC_GS_KP", "PC_GS_KI", "Fl_Kp",
    "zeta0_plt", "zeta_plt_decoupled", "zeta_plt_coupled", "nu_plt_coupled",
    "zeta_rot_coupled", "stable", "phi_nmpz", "phi_nmpz_zero", "omega_nmpz",
    "omega_nmpz_zero", "m_tau_g_min", "k_beta_stable_min", "k_beta_stable_max",
]
OUTPUTS = {"DISCON.IN", "schedule.csv", "report.md", "Cp_Ct_Cq.IEA15MW.txt"}


def _console_script() -> str:
    exe = shutil.which("fowt-tune") or str(Path(sys.executable).parent / "fowt-tune")
    assert Path(exe).exists(), "console script fowt-tune is not installed"
    return exe


def run_cli(*args, cwd=None):
    """The installed console script, as a user runs it."""
    return subprocess.run([_console_script(), *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=60)


#: Issue 13: schedule exits 1 when the tuning it writes fails the gate. The example's
#: tuning as committed today is unstable near rated on the ideal-loop model (and its damping
#: below the target); these tests are about the files and options, not the verdict
#: (tests/test_one_verdict.py), so they accept those errors on purpose.
ALLOW = ("--allow", "unstable", "--allow", "damping_below_target", "--allow", "sign")


def invoke(*args):
    """The same command in-process (click 8.2+: stdout and stderr are separate)."""
    return CliRunner().invoke(main, [str(a) for a in args])


def example_yaml():
    with open(EXAMPLE_CASE, encoding="utf-8") as handle:
        return yaml.safe_load(handle)


def example_table():
    return pd.read_csv(EXAMPLE_TABLE, comment="#")


def copy_example(dest: Path) -> Path:
    """The example case and table in a scratch folder (to be broken by a test)."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(EXAMPLE_CASE, dest / "case.yaml")
    shutil.copy(EXAMPLE_TABLE, dest / EXAMPLE_TABLE.name)
    cp_file = EXAMPLE_CASE.parent / "Cp_Ct_Cq.IEA15MW.txt"
    shutil.copy(cp_file, dest / cp_file.name)
    return dest / "case.yaml"


def assert_clean_outdir(outdir: Path):
    """Exactly the two outputs, no temporary files left behind."""
    names = {p.name for p in outdir.iterdir()}
    assert names == OUTPUTS, names


def assert_one_line_error(stderr: str, *parts):
    assert "Traceback" not in stderr, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    assert lines[0].startswith("error: "), stderr
    for part in parts:
        assert part in lines[0], f"{part!r} not in {lines[0]!r}"


# --------------------------------------------------------------------------------------
# The bundled example
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def example_run(tmp_path_factory):
    outdir = tmp_path_factory.mktemp("example") / "out"  # does not exist yet
    proc = run_cli("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW)
    return proc, outdir


def test_example_runs(example_run):
    proc, outdir = example_run
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert_clean_outdir(outdir)


def test_example_schedule_csv(example_run):
    proc, outdir = example_run
    frame = pd.read_csv(outdir / "schedule.csv", comment="#")
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    assert not missing, missing
    table = example_table()
    assert len(frame) == len(table)
    np.testing.assert_array_equal(frame["wind_speed"], table["wind_speed"])
    np.testing.assert_allclose(frame["pitch"], table["pitch"], rtol=1e-15)
    # ROSCO-side columns (method.md §7): PC_GS_KP = -k_P, PC_GS_KI = -k_I, Fl_Kp = -k_beta
    np.testing.assert_array_equal(frame["PC_GS_KP"], -frame["k_P"])
    np.testing.assert_array_equal(frame["PC_GS_KI"], -frame["k_I"])
    np.testing.assert_array_equal(frame["Fl_Kp"], -frame["k_beta"])
    assert frame["stable"].dtype == bool


def test_example_report_has_the_warnings(example_run):
    proc, outdir = example_run
    report = (outdir / "report.md").read_text(encoding="utf-8")
    assert report.strip()
    warnings = [line[len("warning: "):] for line in proc.stderr.splitlines()
                if line.startswith("warning: ")]
    assert warnings, "the example is expected to produce warnings (see issue 2)"
    for line in warnings:  # "[code] message" on the screen, "`code`: message" in the report
        code, message = line[1:].split("] ", 1)
        assert f"`{code}`: {message}" in report, line
    # the physics the issue calls out for nu_rot = 0.2 rad/s: unstable near rated
    assert "UNSTABLE" in report
    assert "wrote" in proc.stdout


def test_example_files_are_readable_like_any_other_file(example_run):
    """Outputs follow the umask like a normal write (0644 with umask 022). An old bug:
    tempfile.mkstemp made the staged file 0600 and os.replace kept it; the staged file is
    now created 0666 less the umask (fowt_tune.outputs.files.create_beside)."""
    proc, outdir = example_run
    umask = os.umask(0)
    os.umask(umask)
    for name in OUTPUTS:
        mode = (outdir / name).stat().st_mode & 0o777
        assert mode == 0o666 & ~umask, f"{name}: {oct(mode)}"


def test_strict_fails_on_warnings(tmp_path):
    outdir = tmp_path / "out"
    proc = run_cli("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, "--strict")
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "--strict" in proc.stderr
    # the outputs are still written (for inspection), and cleanly
    assert_clean_outdir(outdir)


def test_quiet_keeps_stderr_empty(tmp_path):
    result = invoke("schedule", EXAMPLE_CASE, "-o", tmp_path / "out", *ALLOW, "-q")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""


# --------------------------------------------------------------------------------------
# Bad input: exit 2, one line 'error: ...', no traceback, nothing written
# --------------------------------------------------------------------------------------


def _edit_yaml(case: Path, old: str, new: str):
    text = case.read_text(encoding="utf-8")
    assert old in text, old
    case.write_text(text.replace(old, new, 1), encoding="utf-8")


def _edit_table(case: Path, edit):
    table = case.parent / EXAMPLE_TABLE.name
    lines = table.read_text(encoding="utf-8").splitlines()
    edit(lines)
    table.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return table


def _data_line(lines, wind_speed: str) -> int:
    """0-based index of the table line starting with this wind speed."""
    return next(i for i, line in enumerate(lines) if line.startswith(wind_speed + ","))


def bad_missing_field(case):
    _edit_yaml(case, "  pitch_stiffness: 2.751e9", "  # pitch_stiffness removed")
    return case, ["platform.pitch_stiffness"]


def bad_unknown_key(case):
    _edit_yaml(case, "  rotor_inertia:", "  rotor_inertai:")
    return case, ["turbine.rotor_inertai", "unknown key"]


def bad_table_cell(case):
    found = {}

    def edit(lines):
        i = _data_line(lines, "13.000")
        cells = lines[i].split(",")
        cells[4] = "4.48O917e+06"  # letter O for a zero
        lines[i] = ",".join(cells)
        found["line"] = i + 1

    table = _edit_table(case, edit)
    return table, [f"line {found['line']}", "dTa_dV", "'4.48O917e+06'"]


def bad_missing_table(case):
    table = case.parent / EXAMPLE_TABLE.name
    table.unlink()
    return table, ["not found"]


def bad_non_increasing(case):
    found = {}

    def edit(lines):
        i, j = _data_line(lines, "13.000"), _data_line(lines, "14.000")
        lines[i], lines[j] = lines[j], lines[i]
        found["line"] = j + 1

    table = _edit_table(case, edit)
    return table, [f"line {found['line']}", "wind_speed", "13"]


def bad_yaml_syntax(case):
    _edit_yaml(case, "  hub_height: 150.0", "  hub_height: [150.0")
    lines = case.read_text(encoding="utf-8").splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("  hub_height"))
    # PyYAML notices the unclosed '[' on the next line
    return case, [f"line {i + 2}", "invalid YAML"]


def bad_strategy_value_without_k_beta(case):
    _edit_yaml(case, "k_beta_strategy: zeta", "k_beta_strategy: value")
    return case, ["control.k_beta"]


def bad_nan_in_yaml(case):
    _edit_yaml(case, "pitch_damping: 0.0", "pitch_damping: .nan")
    return case, ["platform.pitch_damping", "nan"]


SUBPROCESS_CASES = [bad_missing_field, bad_unknown_key, bad_table_cell, bad_missing_table,
                    bad_non_increasing]
RUNNER_CASES = SUBPROCESS_CASES + [bad_yaml_syntax, bad_strategy_value_without_k_beta,
                                   bad_nan_in_yaml]


@pytest.mark.parametrize("breaker", SUBPROCESS_CASES, ids=lambda f: f.__name__)
def test_bad_input_console_script(tmp_path, breaker):
    case = copy_example(tmp_path / "case")
    culprit, parts = breaker(case)
    outdir = tmp_path / "out"
    proc = run_cli("schedule", case, "-o", outdir)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert_one_line_error(proc.stderr, str(culprit), *parts)
    assert not outdir.exists()


@pytest.mark.parametrize("breaker", RUNNER_CASES, ids=lambda f: f.__name__)
def test_bad_input_cli_runner(tmp_path, breaker):
    case = copy_example(tmp_path / "case")
    culprit, parts = breaker(case)
    outdir = tmp_path / "out"
    outdir.mkdir()  # an existing, empty OUTDIR stays empty
    result = invoke("schedule", case, "-o", outdir)
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit), result.exception
    assert_one_line_error(result.stderr, str(culprit), *parts)
    assert list(outdir.iterdir()) == []


@pytest.mark.parametrize("option, value, field", [
    ("--m-tau-g", "1.5", "control.m_tau_g"),
    ("--m-tau-g", "-0.5", "control.m_tau_g"),
    ("--zeta-plt", "nan", "control.zeta_plt"),
    ("--nu-rot", "0", "control.nu_rot"),
])
def test_bad_option_values(tmp_path, option, value, field):
    """A bad option value is blamed on the option (issue 33 item 5), not on the case file's
    field it sets."""
    outdir = tmp_path / "out"
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, option, value)
    assert result.exit_code == 2, result.output
    assert_one_line_error(result.stderr, option, value)
    assert str(EXAMPLE_CASE) not in result.stderr and field not in result.stderr
    assert not outdir.exists()


def test_strategy_value_needs_k_beta_option(tmp_path):
    outdir = tmp_path / "out"
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, "--strategy", "value")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "control.k_beta")
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, "--strategy", "value",
                    "--k-beta", "1.5")
    assert result.exit_code == 0, result.output
    np.testing.assert_array_equal(pd.read_csv(outdir / "schedule.csv", comment="#")["k_beta"], 1.5)


def test_override_on_a_non_mapping_section_gives_a_clean_error(tmp_path):
    """BUG (case.py load_case, overrides loop): `control: 5` plus `--zeta-plt` raises
    TypeError -> traceback, instead of exit 2 naming field 'control'."""
    case = copy_example(tmp_path / "case")
    text = case.read_text(encoding="utf-8")
    case.write_text(text[:text.index("control:")] + "control: 5\n", encoding="utf-8")
    outdir = tmp_path / "out"
    proc = run_cli("schedule", case, "-o", outdir, "--zeta-plt", "0.1")
    assert proc.returncode == 2, proc.stderr
    assert_one_line_error(proc.stderr, str(case), "'control'")
    assert not outdir.exists()


# --------------------------------------------------------------------------------------
# Existing outputs and --force
# --------------------------------------------------------------------------------------


def test_existing_outputs_are_kept_without_force(tmp_path):
    outdir = tmp_path / "out"
    first = run_cli("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW)
    assert first.returncode == 0, first.stderr
    before = {n: ((outdir / n).read_bytes(), (outdir / n).stat().st_mtime_ns)
              for n in OUTPUTS}
    # a different tuning, so that an overwrite would change the content
    again = run_cli("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, "--zeta-plt", "0.1")
    assert again.returncode == 2, again.stderr
    assert_one_line_error(again.stderr, "--force")
    assert "exists" in again.stderr
    after = {n: ((outdir / n).read_bytes(), (outdir / n).stat().st_mtime_ns)
             for n in OUTPUTS}
    assert after == before
    assert_clean_outdir(outdir)

    forced = run_cli("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, "--zeta-plt", "0.1", "--force")
    assert forced.returncode == 0, forced.stderr
    assert (outdir / "schedule.csv").read_bytes() != before["schedule.csv"][0]
    frame = pd.read_csv(outdir / "schedule.csv", comment="#")
    np.testing.assert_allclose(frame["zeta_plt_target"], 0.1)
    assert_clean_outdir(outdir)


def test_one_existing_output_blocks_both(tmp_path):
    """All outputs are checked before anything is written: with only schedule.csv present,
    report.md is not created either."""
    outdir = tmp_path / "out"
    outdir.mkdir()
    (outdir / "schedule.csv").write_text("SENTINEL\n")
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW)
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "schedule.csv", "--force")
    assert (outdir / "schedule.csv").read_text() == "SENTINEL\n"
    assert {p.name for p in outdir.iterdir()} == {"schedule.csv"}
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, "--force")
    assert result.exit_code == 0, result.output
    assert (outdir / "schedule.csv").read_text().splitlines()[1].startswith("wind_speed,")
    assert_clean_outdir(outdir)


def test_output_path_that_is_a_folder(tmp_path):
    outdir = tmp_path / "out"
    (outdir / "report.md").mkdir(parents=True)
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, "--force")
    assert result.exit_code == 2
    assert_one_line_error(result.stderr, "report.md")
    assert {p.name for p in outdir.iterdir()} == {"report.md"}


# --------------------------------------------------------------------------------------
# Command-line overrides change the corresponding columns
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def default_frame(tmp_path_factory):
    outdir = tmp_path_factory.mktemp("default") / "out"
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW)
    assert result.exit_code == 0, result.output
    return pd.read_csv(outdir / "schedule.csv", comment="#")


def _k_beta_formula(zeta_plt):
    """k_beta = (D_t + h_t²·dFa_dV − 2·sqrt(K_t·J_t)·zeta_plt)/(h_t·dFa_dbeta), from the
    example's YAML and CSV numbers."""
    case, table = example_yaml(), example_table()
    h_t = float(case["turbine"]["hub_height"])
    D_t = float(case["platform"]["pitch_damping"])
    K_t = float(case["platform"]["pitch_stiffness"])
    J_t = float(case["platform"]["pitch_inertia"])
    return ((D_t + h_t**2 * table["dFa_dV"].to_numpy()
             - 2.0 * math.sqrt(K_t * J_t) * zeta_plt)
            / (h_t * table["dFa_dbeta"].to_numpy()))


def _run_with(tmp_path, *options):
    outdir = tmp_path / "out"
    result = invoke("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, *options)
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.stderr
    assert_clean_outdir(outdir)
    return pd.read_csv(outdir / "schedule.csv", comment="#")


def test_default_k_beta_is_the_zeta_formula(default_frame):
    zeta = float(example_yaml()["control"]["zeta_plt"])
    np.testing.assert_allclose(default_frame["k_beta"], _k_beta_formula(zeta), rtol=1e-12)


def test_zeta_plt_override(tmp_path, default_frame):
    frame = _run_with(tmp_path, "--zeta-plt", "0.1")
    np.testing.assert_allclose(frame["k_beta"], _k_beta_formula(0.1), rtol=1e-12)
    np.testing.assert_allclose(frame["zeta_plt_target"], 0.1)
    np.testing.assert_allclose(frame["zeta_plt_decoupled"], 0.1, rtol=1e-9)
    assert not np.allclose(frame["k_beta"], default_frame["k_beta"])
    # the speed loop does not depend on zeta_plt
    np.testing.assert_array_equal(frame["k_P"], default_frame["k_P"])
    np.testing.assert_array_equal(frame["k_I"], default_frame["k_I"])


def test_strategy_none_override(tmp_path, default_frame):
    frame = _run_with(tmp_path, "--strategy", "none")
    np.testing.assert_array_equal(frame["k_beta"], 0.0)
    np.testing.assert_array_equal(frame["Fl_Kp"], 0.0)
    # k_beta = 0: the decoupled damping is the open-loop zeta0
    np.testing.assert_allclose(frame["zeta_plt_decoupled"], frame["zeta0_plt"], rtol=1e-12)
    np.testing.assert_array_equal(frame["k_P"], default_frame["k_P"])


def test_m_tau_g_override(tmp_path, default_frame):
    # ROSCO 2.10 does not run the torque compensation: accepted knowingly
    frame = _run_with(tmp_path, "--m-tau-g", "0.5", "--allow", "k_tau_g_damping_lost")
    case, table = example_yaml(), example_table()
    h_t = float(case["turbine"]["hub_height"])
    N_g = float(case["turbine"]["gearbox_ratio"])
    expected = -0.5 * h_t / N_g * table["dTa_dV"].to_numpy()
    np.testing.assert_allclose(frame["k_tau_g"], expected, rtol=1e-14)
    np.testing.assert_array_equal(default_frame["k_tau_g"], 0.0)
    # k_beta (zeta strategy) is unchanged, and so is the loop ROSCO runs (it has no torque
    # feedback of the platform pitch rate); the paper's loop and ROSCO's loop with the
    # paper's k_tau_g are not
    np.testing.assert_array_equal(frame["k_beta"], default_frame["k_beta"])
    np.testing.assert_array_equal(frame["zeta_plt_coupled"], default_frame["zeta_plt_coupled"])
    assert not np.allclose(frame["zeta_plt_ideal"], default_frame["zeta_plt_ideal"])
    assert not np.allclose(frame["zeta_plt_with_k_tau_g"], frame["zeta_plt_coupled"])


def test_nu_rot_override_changes_the_pi_gains(tmp_path, default_frame):
    frame = _run_with(tmp_path, "--nu-rot", "0.01")
    assert not np.allclose(frame["k_I"], default_frame["k_I"])
    # k_I = -nu_rot²/b scales with nu_rot²
    np.testing.assert_allclose(frame["k_I"], default_frame["k_I"] * (0.01 / 0.2) ** 2,
                               rtol=1e-12)


def test_relative_table_path_is_relative_to_the_case_file(tmp_path):
    """The case works from any working directory (the table path is relative to the YAML)."""
    outdir = tmp_path / "out"
    proc = run_cli("schedule", EXAMPLE_CASE, "-o", outdir, *ALLOW, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert_clean_outdir(outdir)
