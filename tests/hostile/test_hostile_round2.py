"""Issue 34's hostile inputs (round 2), one test per item: the CI gate cannot be bypassed,
YAML cannot exhaust memory, annotations cannot be forged, interrupted commands leave nothing
half-written, `init` validates what it derives, and every user mistake is one `error:` line
with exit 2."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from tests.conftest import EXAMPLE_DIR

SHIPPED = EXAMPLE_DIR / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
CP_FILE = EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt"


def run(*args, **kwargs):
    return CliRunner().invoke(main, [str(a) for a in args], **kwargs)


def one_error_line(result, *parts):
    """Exit 2, exactly one ``error:`` line naming every part, no traceback."""
    err = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert len(err) == 1 and err[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.output
    for part in parts:
        assert part in err[0], (part, err[0])
    return err[0]


def _duplicated(text):
    """ROSCO's shipped file with PC_ControlMode written twice (a `duplicate` error)."""
    line = next(ln for ln in text.splitlines() if "! PC_ControlMode" in ln)
    return text.replace(line, line + "\n" + line, 1)


# --------------------------------------------------------------------------- 1. --changed
def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True)


@pytest.fixture
def repo(tmp_path):
    if shutil.which("git") is None:
        pytest.fail("git is not installed")
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    _git(repo, "config", "user.email", "t@example.com")
    _git(repo, "config", "user.name", "t")
    shutil.copy(CP_FILE, repo / CP_FILE.name)
    (repo / "notes.txt").write_text("x\n")
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "init")
    return repo


@pytest.mark.parametrize("name", ["été/DISCON.IN", "DISCON_é.IN", "new\nline.IN",
                                  "a \"quoted\" name.IN"])
def test_changed_finds_names_git_would_quote(repo, name):
    bad = _duplicated(SHIPPED.read_text())
    path = repo / name
    path.parent.mkdir(exist_ok=True)
    path.write_text(bad.replace("Cp_Ct_Cq.IEA15MW.txt", os.path.relpath(
        repo / CP_FILE.name, path.parent)))
    cwd = os.getcwd()
    try:
        os.chdir(repo)
        untracked = run("check", "--changed", "--format", "json")
        _git(repo, "add", "-A")
        _git(repo, "commit", "-qm", "add")
        path.write_text(path.read_text() + "\n")  # changed against HEAD, tracked
        tracked = run("check", "--changed", "--format", "json")
    finally:
        os.chdir(cwd)
    import json

    for res in (untracked, tracked):
        assert res.exit_code == 1, res.output
        reports = json.loads(res.stdout)["reports"]
        assert [r["file"] for r in reports] == [name]
        assert "duplicate" in {f["code"] for f in reports[0]["findings"]}


def test_changed_refuses_an_option_as_revision(repo, tmp_path):
    """git would take ``--output=FILE`` as its own option and write FILE."""
    from fowt_tune.cli.check import changed_files
    from fowt_tune.inputs.errors import InputError

    cwd = os.getcwd()
    try:
        os.chdir(repo)
        with pytest.raises(InputError, match="git revision"):
            changed_files("--output=" + str(tmp_path / "written"))
    finally:
        os.chdir(cwd)
    assert not (tmp_path / "written").exists()


# --------------------------------------------------------------------------- 2. YAML bombs
def _bomb(levels=9, width=10):
    lines = ["a0: &a0 [" + ", ".join(["x"] * width) + "]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_before_it_expands(tmp_path):
    (tmp_path / "case.yaml").write_text(_bomb() + "turbine: *a8\n")
    assert len((tmp_path / "case.yaml").read_bytes()) < 5000
    one_error_line(run("schedule", tmp_path / "case.yaml", "-o", tmp_path / "o"),
                   "case.yaml", "aliases", "1000000")
    assert not (tmp_path / "o").exists()


def test_an_alias_bomb_in_a_rosco_tuning_yaml_is_refused(tmp_path):
    rosco = tmp_path / "X_ROSCO.yaml"
    rosco.write_text("path_params: {FAST_InputFile: a.fst, FAST_directory: .}\n"
                     "turbine_params: {}\n" + _bomb() +
                     "controller_params:\n  DISCON: *a8\n")
    for argv in (["init", rosco, "--output", tmp_path / "case.yaml"],
                 ["schedule", rosco, "-o", tmp_path / "o"]):
        one_error_line(run(*argv), "X_ROSCO.yaml", "aliases")
    assert not (tmp_path / "case.yaml").exists() and not (tmp_path / "o").exists()


def test_a_recursive_alias_is_refused(tmp_path):
    (tmp_path / "case.yaml").write_text("turbine: &t [1, *t]\n")
    one_error_line(run("schedule", tmp_path / "case.yaml", "-o", tmp_path / "o"),
                   "case.yaml", "contains itself")


def test_a_huge_yaml_file_is_refused_by_its_size(tmp_path):
    path = tmp_path / "case.yaml"
    with open(path, "w") as f:
        f.write("# " + "x" * 1000 + "\n")
        f.truncate(20_000_000)  # sparse: 20 MB of NULs after the comment
    one_error_line(run("schedule", path, "-o", tmp_path / "o"), "case.yaml", "10000000")


# --------------------------------------------------------------------------- 3. annotations
@pytest.mark.parametrize("name", ["a,line=1,title=x.IN", "a::error::forged.IN",
                                  "new\n::error file=x::injected.IN", "100%0A.IN"])
def test_github_annotations_escape_the_file_property(tmp_path, name):
    path = tmp_path / name
    path.write_text(_duplicated(SHIPPED.read_text()).replace(
        "Cp_Ct_Cq.IEA15MW.txt", str(CP_FILE)))
    res = run("check", path, "--format", "github")
    assert res.exit_code == 1
    lines = res.output.splitlines()
    assert lines and all(re.fullmatch(r"::(error|warning|notice) file=[^,:\n]*"
                                      r"(,line=\d+)?,title=[\w-]+::.*", ln) for ln in lines)
    # the file property decodes back to the path (GitHub's escapes: % CR LF : ,)
    encoded = re.match(r"::\w+ file=([^,]*)", lines[0]).group(1)
    decoded = (encoded.replace("%2C", ",").replace("%3A", ":").replace("%0A", "\n")
               .replace("%0D", "\r").replace("%25", "%"))
    assert Path(decoded) == path


# --------------------------------------------------------------------------- 4. interruption
CASE = EXAMPLE_DIR / "case.yaml"


def _names(folder):
    return sorted(p.name for p in Path(folder).iterdir()) if Path(folder).exists() else []


def _visible(folder):
    return [n for n in _names(folder) if not n.startswith(".")]


def _hidden(folder):
    return [n for n in _names(folder) if n.startswith(".")]


def test_interrupted_while_staging_leaves_nothing_and_a_rerun_needs_no_force(tmp_path,
                                                                            monkeypatch):
    from fowt_tune.outputs import files as files_module

    real, calls = files_module.create_beside, []

    def interrupted(path, suffix):
        calls.append(path)
        if len(calls) == 6:  # DISCON.IN, Cp file, schedule.csv, report.md, a figure or two
            raise KeyboardInterrupt
        return real(path, suffix)

    monkeypatch.setattr(files_module, "create_beside", interrupted)
    out = tmp_path / "o"
    res = run("schedule", CASE, "-o", out, "--plots")
    assert res.exit_code == 130, res.output
    assert _visible(out) == [] and _hidden(out) == []
    assert res.stderr.strip().splitlines()[-1].startswith("interrupted")
    monkeypatch.setattr(files_module, "create_beside", real)
    again = run("schedule", CASE, "-o", out, "--plots", "-q")
    assert again.exit_code == 0, again.output
    assert {"DISCON.IN", "report.md", "gain_schedules.png", "root_locus.png"} <= set(_visible(out))


def test_a_killed_run_leaves_only_hidden_staging_that_the_next_run_removes(tmp_path):
    import sys

    from fowt_tune.outputs.files import create_beside, write_outputs

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    target = tmp_path / "DISCON.IN"
    fd, staged = create_beside(target, ".tmp")
    os.close(fd)
    leftover = staged.with_name(staged.name.replace(f".{os.getpid()}", f".{dead.pid}", 1))
    staged.rename(leftover)
    assert _visible(tmp_path) == [] and _hidden(tmp_path) == [leftover.name]
    write_outputs({target: "x\n"})  # no --force needed: the leftover is not the target
    assert _visible(tmp_path) == ["DISCON.IN"] and _hidden(tmp_path) == []


def test_sigint_to_a_running_schedule_plots_exits_130_all_or_nothing(tmp_path):
    """Ctrl-C at different moments of a real run: exit 130 (or 0 if it had finished), and
    the folder holds every file or none."""
    import signal
    import sys
    import time

    def running_fowt_tune(proc):
        """Wait until the command's own code runs (numpy is loaded): before that the
        interpreter itself is still starting, which is Python's and not ours."""
        maps = Path(f"/proc/{proc.pid}/maps")
        for _ in range(600):
            if proc.poll() is not None or "_multiarray_umath" in maps.read_text():
                return
            time.sleep(0.05)

    everything = None
    for k, delay in enumerate((0.0, 0.5, 1.5, 3.0)):
        out = tmp_path / f"o{k}"
        proc = subprocess.Popen([sys.executable, "-m", "fowt_tune", "schedule", str(CASE), "-o",
                                 str(out), "--plots", "-q"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        running_fowt_tune(proc)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
        assert proc.returncode in (0, 130), err
        assert "Traceback" not in err and "Aborted" not in err
        files = _visible(out)
        if proc.returncode == 130:
            assert files == [] and _hidden(out) == [], (delay, files)
            assert err.strip().splitlines()[-1].startswith("interrupted")
        else:
            everything = files
    done = run("schedule", CASE, "-o", tmp_path / "o0", "--plots", "-q")
    assert done.exit_code in (0, 2)
    if everything is not None:
        assert _visible(tmp_path / "o0") == everything or done.exit_code == 2


@pytest.mark.parametrize("argv", [
    ["schedule", CASE, "-o", "OUT"], ["batch", "STUDY", "-o", "OUT"],
    ["regenerate", "LIST", "--check"], ["check", SHIPPED],
    ["check", SHIPPED, "--case", CASE], ["sensitivities", CASE, "--openfast-lin", "X",
                                         "--output", "OUT/t.csv"],
    ["step", CASE, "--wind", "16"], ["plot", "OUT"], ["init", "ROSCO", "--output", "OUT/c.yaml"],
    ["simulate", CASE, "--discon", SHIPPED, "--wind", "16", "-o", "OUT/ts.csv"],
], ids=lambda a: " ".join(str(x) for x in a[:1] + [x for x in a[2:] if str(x).startswith("-")]))
def test_ctrl_c_is_exit_130_in_every_command(tmp_path, monkeypatch, argv):
    """Ctrl-C while a command reads its first input file: exit 130 and one line, no
    traceback, nothing written."""
    import pandas

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    for name in ("read_text", "read_bytes"):
        monkeypatch.setattr(Path, name, interrupt)
    monkeypatch.setattr(pandas, "read_csv", interrupt)
    (tmp_path / "OUT").mkdir()
    (tmp_path / "OUT" / "schedule.csv").write_bytes(b"wind_speed\n1\n")
    (tmp_path / "STUDY").write_bytes(b"case: x\n")
    (tmp_path / "LIST").write_bytes(b"schedules: {}\n")
    (tmp_path / "ROSCO").write_bytes(b"controller_params: {}\n")
    names = ("OUT", "STUDY", "LIST", "ROSCO", "OUT/t.csv", "OUT/c.yaml", "OUT/ts.csv")
    args = [str(tmp_path / a) if a in names else a for a in argv]
    res = run(*args)
    assert res.exit_code == 130, (res.exit_code, res.output)
    assert "Traceback" not in res.output and "Aborted" not in res.output
    assert res.stderr.strip().splitlines()[-1].startswith("interrupted")
    assert sorted(p.name for p in (tmp_path / "OUT").iterdir()) == ["schedule.csv"]
