"""Progress on long work (issue 33 item 4): one helper, fowt_tune.cli.progress, draws a bar
and per-flight lines on stderr when it is a terminal, and nothing with -q or when stderr is
not a terminal (a pipe, a CI log)."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from click.testing import CliRunner

from fowt_tune.cli import progress as progress_module
from fowt_tune.cli.progress import Progress, flight_line, progress_for
from fowt_tune.parallel import TaskResult
from tests.conftest import rosco_examples

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self):
        return True


@pytest.fixture
def terminal(monkeypatch):
    """stderr counts as a terminal, for fowt-tune and for click's bar."""
    import click._termui_impl

    monkeypatch.setattr(progress_module, "stderr_is_terminal", lambda: True)
    monkeypatch.setattr(click._termui_impl, "isatty", lambda stream: True)


def test_a_disabled_progress_prints_nothing():
    stream = io.StringIO()
    shown = Progress(False, stream)
    shown.stage("reading")
    with shown.bar(10, "files") as advance:
        for _ in range(10):
            advance()
        shown.line("a flight: done")
    assert list(shown.items(range(3), 3, "variants")) == [0, 1, 2]
    assert stream.getvalue() == ""


def test_an_enabled_bar_counts_to_its_total_and_lines_go_above_it():
    stream = Terminal()
    shown = Progress(True, stream)
    with shown.bar(4, "4 files") as advance:
        advance(3)
        shown.line("one: done")
        advance()
    text = stream.getvalue()
    assert "4 files" in text and "4/4" in text and "100%" in text
    assert "one: done\n" in text
    assert text.index("one: done") < text.rindex("4/4")


def test_progress_for_follows_quiet_and_the_terminal(monkeypatch):
    monkeypatch.setattr(progress_module, "stderr_is_terminal", lambda: False)
    assert not progress_for(False).enabled
    monkeypatch.setattr(progress_module, "stderr_is_terminal", lambda: True)
    assert progress_for(False).enabled and not progress_for(True).enabled


def test_a_flight_line_names_its_simulated_time():
    import pandas as pd

    data = pd.DataFrame({"time": [0.0, 350.0, 700.0]})
    done = TaskResult(0, "iea15_rosco_V14_s2", True, {"data": data, "wall_time": 1400.0})
    assert flight_line(done, "OpenFAST") == (
        "OpenFAST iea15_rosco_V14_s2: done, 700 s simulated in 1400 s (0.50x real time)")
    row = TaskResult(1, "ref_V12_s1", True, {"window_end": 600.0, "wall_time": 300.0})
    assert flight_line(row) == "ref_V12_s1: done, 600 s simulated in 300 s (2.00x real time)"
    failed = TaskResult(2, "x", False, None, "RuntimeError: OpenFAST ended\nmore")
    assert flight_line(failed) == "x: failed: RuntimeError: OpenFAST ended"
    resumed = TaskResult(3, "y", True, {"window_end": 600.0}, resumed=True)
    assert "resumed" in flight_line(resumed)
    campaign = TaskResult(4, "turb_rosco_V14_s1_T700", True, {"wall_time": 875.0})
    assert flight_line(campaign, "openfast", simulated=700.0).endswith(
        "done, 700 s simulated in 875 s (0.80x real time)")


def _lin_files():
    folder = rosco_examples("Test_Cases", "IEA-15-240-RWT", "IEA-15-240-RWT-UMaineSemi",
                            "linearizations")
    files = sorted(folder.glob("*.lin"))
    assert len(files) == 240, "the rosco test dependency lacks its Examples/ linearizations"
    return files


def test_lin_files_report_every_file_once():
    from fowt_tune.readers.openfast_lin import map_lin_files

    files = [f for f in _lin_files() if f.name.startswith(("lin_03.", "lin_14."))]
    calls = []
    names = map_lin_files(lambda lin: lin.path.name, files, progress=calls.append)
    assert names == [f.name for f in files]
    assert sum(calls) == len(files) and all(n > 0 for n in calls)
    assert len(calls) > 1                        # it moves while the files are read


def test_sensitivities_shows_a_bar_over_its_lin_files_on_a_terminal_only(tmp_path, terminal):
    from fowt_tune.cli.sensitivities import sensitivities

    pattern = str(_lin_files()[0].parent / "lin_1[89].*.lin")     # 24 files
    args = [str(CASE), "--openfast-lin", pattern, "-o", str(tmp_path / "t.csv")]
    shown = CliRunner().invoke(sensitivities, args)
    assert shown.exit_code == 0, shown.output
    assert "24 .lin files" in shown.stderr and "24/24" in shown.stderr
    quiet = CliRunner().invoke(sensitivities, args + ["--force", "-q"])
    assert quiet.exit_code == 0 and ".lin files" not in quiet.stderr


def test_nothing_is_shown_when_stderr_is_not_a_terminal(tmp_path):
    from fowt_tune.cli.sensitivities import sensitivities

    pattern = str(_lin_files()[0].parent / "lin_19.*.lin")
    res = CliRunner().invoke(sensitivities, [str(CASE), "--openfast-lin", pattern, "-o",
                                             str(tmp_path / "t.csv")])
    assert res.exit_code == 0, res.output
    assert ".lin files" not in res.stderr and "%" not in res.stderr


def test_batch_counts_its_variants_on_a_terminal(tmp_path, terminal):
    import yaml

    from fowt_tune.cli.batch import batch

    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump({"case": str(CASE), "vary": {
        "control.zeta_plt": {"start": 0.1, "stop": 0.2, "num": 3}}}))
    res = CliRunner().invoke(batch, [str(study), "-o", str(tmp_path / "out"), "--allow",
                                     "damping_below_target"])
    assert "variants" in res.stderr and "3/3" in res.stderr, res.output
    quiet = CliRunner().invoke(batch, [str(study), "-o", str(tmp_path / "q"), "-q",
                                       "--allow", "damping_below_target"])
    assert "3/3" not in quiet.stderr


def test_init_says_what_it_reads_and_counts_the_lin_files(tmp_path, terminal):
    from fowt_tune.cli.init import init

    tuning = rosco_examples("Tune_Cases", "IEA15MW.yaml")
    lin = str(_lin_files()[0].parent / "lin_0[01].*.lin")               # 24 files, 2 runs
    args = [str(tuning), "--output", str(tmp_path / "case.yaml"), "--lin", lin]
    shown = CliRunner().invoke(init, args)
    assert shown.exit_code == 0, shown.output
    assert "the OpenFAST model it names ..." in shown.stderr
    assert "24 .lin files" in shown.stderr and "24/24" in shown.stderr
    quiet = CliRunner().invoke(init, args + ["--force", "-q"])
    assert quiet.exit_code == 0 and "OpenFAST model" not in quiet.stderr


def test_optimize_reports_its_generations_on_the_one_bar():
    from fowt_tune.cli.optimize import _generations

    stream = Terminal()
    shown = Progress(True, stream)
    with shown.bar(2, "optimize: 2 generations") as advance:
        report = _generations(advance)
        report(1, 2, 48, float("nan"))
        report(2, 2, 96, 1.5)
    text = stream.getvalue()
    assert "optimize: 2 generations" in text and "2/2" in text
    assert "48 designs, none feasible yet" in text and "96 designs, best 1.5" in text
