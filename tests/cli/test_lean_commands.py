"""`schedule` and `plot` on the example import neither pandas nor scipy (issues 15, 17):
schedule.csv is read with the csv module, the Cp surface with the project's own spline; the
.lin reader only for a case made of .lin files. `step` writes its CSV without pandas."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import EXAMPLE_CASE, ROOT

RUN = r'''
import sys
from fowt_tune.cli.main import main
try:
    main(sys.argv[1:], standalone_mode=False)
finally:
    print("HEAVY:" + ",".join(sorted(m for m in sys.modules
                                     if m.split(".")[0] in ("pandas", "scipy")
                                     or m == "fowt_tune.readers.openfast_lin")))
'''


def heavy_modules(*args):
    out = subprocess.run([sys.executable, "-c", RUN, *map(str, args)], capture_output=True,
                         text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1].removeprefix("HEAVY:")


def test_schedule_and_plot_do_not_import_pandas_or_scipy(tmp_path):
    out = tmp_path / "out"
    assert heavy_modules("schedule", EXAMPLE_CASE, "-o", out, "-q") == ""
    assert (out / "schedule.csv").is_file()
    assert heavy_modules("plot", out, "--case", EXAMPLE_CASE, "-q") == ""
    assert (out / "root_locus.png").is_file()


LIN = sorted((EXAMPLE_CASE.parent / "linearizations").glob("*.lin"))


def _lin_case(tmp_path):
    """The example case with its sensitivities from the shipped .lin files."""
    assert LIN
    case = tmp_path / "case_lin.yaml"
    case.write_text("\n".join(
        f"openfast_lin: [{EXAMPLE_CASE.parent / 'linearizations'}/*.lin]"
        if line.startswith("sensitivities:") else
        f"performance_file: {EXAMPLE_CASE.parent / 'Cp_Ct_Cq.IEA15MW.txt'}"
        if line.startswith("performance_file:") else
        f"plant_model: {EXAMPLE_CASE.parent / 'plant_model.npz'}"
        if line.startswith("plant_model:") else line
        for line in EXAMPLE_CASE.read_text().splitlines()) + "\n")
    return case


def _log_reads(monkeypatch, log):
    """Make every read_lin_file append "pid path" to ``log`` (a file: forked children's
    reads count too); return a function giving the (pid, path) pairs logged."""
    import os

    from fowt_tune.readers import openfast_lin

    real = openfast_lin.read_lin_file

    def logged(path):
        with open(log, "a") as handle:
            handle.write(f"{os.getpid()} {path}\n")
        return real(path)

    monkeypatch.setattr(openfast_lin, "read_lin_file", logged)
    return lambda: [line.split(" ", 1) for line in log.read_text().splitlines()]


@pytest.mark.parametrize("plots", [[], ["--plots"]])
def test_schedule_reads_each_linearization_once(tmp_path, monkeypatch, plots):
    """The file's gate and ROSCO's reference tuning reuse the tuning's operating points:
    `schedule` of an openfast_lin case reads each .lin file once, not once per analysis
    (with --plots too)."""
    from click.testing import CliRunner

    from fowt_tune.cli.main import main

    case = _lin_case(tmp_path)
    reads = _log_reads(monkeypatch, tmp_path / "reads.txt")
    r = CliRunner().invoke(main, ["schedule", str(case), "-o", str(tmp_path / "out"), "-q",
                                  *plots])
    assert r.exit_code == 0, r.output
    assert sorted(path for _, path in reads()) == sorted(map(str, LIN))


def test_check_of_several_files_reads_the_case_linearizations_once(tmp_path, monkeypatch):
    """`check A B --case` builds the case's inputs once for every file."""
    import shutil

    from click.testing import CliRunner

    from fowt_tune.cli.main import main

    case = _lin_case(tmp_path)
    r = CliRunner().invoke(main, ["schedule", str(case), "-o", str(tmp_path / "a"), "-q"])
    assert r.exit_code == 0, r.output
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    reads = _log_reads(monkeypatch, tmp_path / "reads.txt")
    r = CliRunner().invoke(main, ["check", str(tmp_path / "a" / "DISCON.IN"),
                                  str(tmp_path / "b" / "DISCON.IN"), "--case", str(case), "-q"])
    assert r.exit_code == 0, r.output
    assert sorted(path for _, path in reads()) == sorted(map(str, LIN))


def test_step_writes_its_csv_without_pandas(tmp_path):
    csv = tmp_path / "step.csv"
    heavy = heavy_modules("step", EXAMPLE_CASE, "--wind", "16", "--duration", "50",
                          "--output", csv, "-q").split(",")
    assert not [m for m in heavy if m.startswith("pandas")]
    assert csv.read_text().startswith("t,beta_ol,theta,omega,phi,phidot\n0.0,")
