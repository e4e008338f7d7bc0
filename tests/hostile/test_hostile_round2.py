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
from tests.conftest import EXAMPLE_DIR, rosco_examples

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

    from fowt_tune.inputs import errors

    for name in ("read_text", "read_bytes"):
        monkeypatch.setattr(Path, name, interrupt)
    monkeypatch.setattr(pandas, "read_csv", interrupt)
    monkeypatch.setattr(errors, "read_user_bytes", interrupt)   # the bounded reader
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


# --------------------------------------------------------------------------- 5. init
def _rosco_example(tmp_path):
    """A copy of ROSCO 2.10's UMaineSemi example (the yaml, its OpenFAST model and the Cp
    file beside it), without its linearizations."""
    root = rosco_examples("Test_Cases", "IEA-15-240-RWT")
    shutil.copytree(root / "IEA-15-240-RWT", tmp_path / "IEA-15-240-RWT")
    shutil.copytree(root / "IEA-15-240-RWT-UMaineSemi", tmp_path / "semi",
                    ignore=shutil.ignore_patterns("linearizations"))
    return tmp_path / "semi"


@pytest.fixture(scope="module")
def rosco_example(tmp_path_factory):
    return _rosco_example(tmp_path_factory.mktemp("rosco"))


YAML_NAME = "IEA-15-240-RWT-UMaineSemi_ROSCO.yaml"


def _init_variant(folder, tmp_path, old, new, *, elastodyn=None):
    """The example with one substitution in its yaml (or its ElastoDyn file); init's argv."""
    import re

    work = tmp_path / "w"
    shutil.copytree(folder, work / "semi")
    shutil.copytree(folder.parent / "IEA-15-240-RWT", work / "IEA-15-240-RWT")
    target = work / "semi" / (elastodyn or YAML_NAME)
    text = target.read_text()
    changed = re.sub(old, new, text, count=1, flags=re.M)
    assert changed != text, old
    target.write_text(changed)
    return work, ["init", work / "semi" / YAML_NAME, "--output", work / "case.yaml", "--no-lin"]


@pytest.mark.parametrize("old, new, parts", [
    (r"rated_rotor_speed:\s+\S+", "rated_rotor_speed: .nan", ["turbine_params.rated_rotor_speed",
                                                               "finite"]),
    (r"rotor_inertia:\s+\S+", "rotor_inertia: -310619488.", ["turbine_params.rotor_inertia",
                                                              "> 0"]),
    (r"v_min:\s+\S+", "v_min: .nan", ["turbine_params.v_min", "finite"]),
    (r"v_max:\s+\S+", "v_max: .inf", ["turbine_params.v_max", "finite"]),
    (r"FAST_InputFile: \S+", 'FAST_InputFile: "a\\\\0b.fst"', ["path_params.FAST_InputFile",
                                                             "NUL"]),
    (r"omega_pc:\s+\S+", "omega_pc: [" + ", ".join(["0.2"] * 20000) + "]",
     ["controller_params.omega_pc", "10000"]),
    (r"rated_rotor_speed:\s+\S+", "rated_rotor_speed: 7.56", ["rated_rotor_speed", "rpm"]),
], ids=["rated_nan", "inertia_negative", "v_min_nan", "v_max_inf", "nul_in_fst",
        "omega_pc_20000", "rpm"])
def test_init_refuses_what_the_case_would_refuse_and_writes_nothing(rosco_example, tmp_path,
                                                                    old, new, parts):
    work, argv = _init_variant(rosco_example, tmp_path, old, new)
    good = work / "case.yaml"
    good.write_text("a good case\n")
    res = run(*argv, "--force")  # --force must not replace a good case with a bad one
    one_error_line(res, YAML_NAME, *parts)
    assert good.read_text() == "a good case\n"
    assert _hidden(work) == []


def test_init_names_the_elastodyn_line_of_a_word_for_a_number(rosco_example, tmp_path):
    ed = "IEA-15-240-RWT-UMaineSemi_ElastoDyn.dat"
    work, argv = _init_variant(rosco_example, tmp_path, r"^(\s*)1(\s+GBRatio)", r"\1abc\2",
                               elastodyn=ed)
    line = next(i for i, t in enumerate((work / "semi" / ed).read_text().splitlines(), 1)
                if "GBRatio" in t.split())
    one_error_line(run(*argv), ed, f"line {line}", "GBRatio", "abc")
    assert not (work / "case.yaml").exists()


def test_init_with_a_system_file_as_model_prints_none_of_it(rosco_example, tmp_path):
    secret = tmp_path / "secret.fst"
    secret.write_text("root:x:0:0:the secret line:/root:/bin/bash\n" * 3)
    work, argv = _init_variant(rosco_example, tmp_path, r"FAST_InputFile: \S+",
                               f"FAST_InputFile: '{secret}'")
    line = one_error_line(run(*argv), "secret.fst")
    assert "the secret line" not in line and "root:x" not in line


# --------------------------------------------------------------------------- 6. exit 3s
def test_an_output_folder_in_a_symlink_loop_is_one_error_line(tmp_path):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    for out in (tmp_path / "loop", tmp_path / "loop" / "sub"):
        one_error_line(run("schedule", CASE, "-o", out), "loop", "symlink loop")


def _table_case(tmp_path, column, value):
    import re

    text = (EXAMPLE_DIR / "openfast_linearization_sensitivities.csv").read_text()
    lines = text.splitlines()
    header = next(i for i, t in enumerate(lines) if t and not t.startswith("#"))
    names = [c.split("[")[0].strip() for c in lines[header].split(",")]
    j = names.index(column)
    for i in range(header + 1, len(lines)):
        if lines[i] and not lines[i].startswith("#") and re.match(r"^[\d.]", lines[i]):
            cells = lines[i].split(",")
            cells[j] = value
            lines[i] = ",".join(cells)
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    case = CASE.read_text().replace("openfast_linearization_sensitivities.csv",
                                    str(tmp_path / "t.csv"))
    for name in ("Cp_Ct_Cq.IEA15MW.txt",):
        case = case.replace(f"performance_file: {name}",
                            f"performance_file: {EXAMPLE_DIR / name}")
    (tmp_path / "case.yaml").write_text(case)
    return tmp_path / "case.yaml"


@pytest.mark.parametrize("column, value", [("dTa_dbeta", "-1e308"), ("dTa_dV", "1e308"),
                                           ("dFa_dbeta", "-1e300")])
def test_overflowing_derivatives_are_refused_by_the_table(tmp_path, column, value):
    case = _table_case(tmp_path, column, value)
    one_error_line(run("schedule", case, "-o", tmp_path / "o"), "t.csv", column,
                   "plausible")
    assert not (tmp_path / "o").exists()


def test_simulate_does_not_replace_a_partial_series_without_force(tmp_path):
    (tmp_path / "ts.partial.csv").write_text("someone's partial run\n")
    res = run("simulate", CASE, "--discon", SHIPPED, "--wind", "16", "-T", "5",
              "-o", tmp_path / "ts.csv")
    one_error_line(res, "ts.partial.csv", "--force")
    assert (tmp_path / "ts.partial.csv").read_text() == "someone's partial run\n"


# --------------------------------------------------------------------------- 7. our header
def test_a_case_at_a_3400_character_path_gives_a_file_check_accepts(tmp_path):
    deep = tmp_path
    for k in range(17):
        deep = deep / (f"{k:02d}" + "d" * 198)
    deep.mkdir(parents=True)
    for name in ("case.yaml", "openfast_linearization_sensitivities.csv",
                 "Cp_Ct_Cq.IEA15MW.txt", "plant_model.npz"):
        shutil.copy(EXAMPLE_DIR / name, deep / name)
    assert len(str(deep / "case.yaml")) > 3400
    out = tmp_path / "o"
    res = run("schedule", deep / "case.yaml", "-o", out, "-q")
    assert res.exit_code == 0, res.output
    text = (out / "DISCON.IN").read_text()
    assert max(len(line) for line in text.splitlines()) <= 2048
    check = run("check", out / "DISCON.IN")
    assert check.exit_code == 0 and "line_too_long" not in check.output, check.output
    # the case path is read back whole (plot finds its case by it)
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.header import unwrap_comments

    named = [t for t in unwrap_comments(read_discon(out / "DISCON.IN").lines)
             if "- case file:" in t]
    assert len(named) == 1 and named[0].endswith("case.yaml")
    assert (out / named[0].split("case file:", 1)[1].strip()).resolve() == \
        (deep / "case.yaml").resolve()


# --------------------------------------------------------------------------- 8. meaningless
@pytest.mark.parametrize("name, value", [("DT_Out", "-1"), ("PC_GS_KP", "-1e300"),
                                         ("Fl_Kp", "nan")])
def test_check_refuses_meaningless_values(tmp_path, name, value):
    lines = SHIPPED.read_text().splitlines()
    i = next(k for k, t in enumerate(lines) if re.search(rf"!\s*{name}\b", t))
    values, rest = lines[i].split("!", 1)
    words = values.split()
    words[0] = value
    lines[i] = "   ".join(words) + "   !" + rest
    path = tmp_path / "DISCON.IN"
    path.write_text("\n".join(lines).replace("Cp_Ct_Cq.IEA15MW.txt", str(CP_FILE)) + "\n")
    import json

    res = run("check", path, "--format", "json")
    assert res.exit_code == 1, res.output
    found = [f for f in json.loads(res.stdout)["findings"] if f["name"] == name]
    # ROSCO's reader takes 'nan' for no number (bad-value); the others are numbers out of
    # their range
    assert found and found[0]["code"] in ("out_of_range", "bad_value")
    assert found[0]["severity"] == "error" and found[0]["line"] == i + 1


def test_sensitivities_refuses_a_surface_schedule_refuses(tmp_path):
    text = CP_FILE.read_text().split("\n")
    out, section = [], None
    for line in text:
        if line.startswith("#"):
            section = ("cp" if "Power coefficient" in line else "ct" if "Thrust" in line
                       else "cq" if "Torque" in line else None)
        elif section == "cp" and line.strip():
            line = "   ".join(str(-abs(float(x))) for x in line.split())
        out.append(line)
    (tmp_path / "neg.txt").write_text("\n".join(out))
    case = (EXAMPLE_DIR / "case_cp_surface.yaml").read_text().replace(
        "cp_surface: Cp_Ct_Cq.IEA15MW.txt", f"cp_surface: {tmp_path / 'neg.txt'}")
    (tmp_path / "case.yaml").write_text(case)
    for argv in (["sensitivities", tmp_path / "case.yaml", "--output", tmp_path / "t.csv"],
                 ["schedule", tmp_path / "case.yaml", "-o", tmp_path / "o"]):
        one_error_line(run(*argv), "neg.txt", "no positive Cp")
    assert not (tmp_path / "t.csv").exists() and not (tmp_path / "o").exists()


def test_a_lin_matrix_larger_than_its_header_is_refused():
    from fowt_tune.inputs.errors import InputError
    from fowt_tune.readers.openfast_lin import read_lin_file
    from tests.conftest import EXAMPLE_DIR as EX

    lin = sorted((EX / "linearizations").rglob("*.lin"))[0]
    lines = lin.read_text().split("\n")
    k = next(i for i, t in enumerate(lines) if re.match(r"^\s*A:\s*\d+\s*x\s*\d+", t))
    n = int(re.findall(r"\d+", lines[k])[0])
    lines[k] = lines[k].replace(f"{n} x {n}", f"{n} x {n - 1}")
    bad = Path(os.environ.get("TMPDIR", "/tmp")) / f"fowt_tune_bad_{os.getpid()}.lin"
    try:
        bad.write_text("\n".join(lines))
        with pytest.raises(InputError) as info:
            read_lin_file(bad)
    finally:
        bad.unlink()
    assert info.value.line == k + 1 and f"{n} x {n - 1}" in info.value.message


def test_a_lin_value_error_names_the_lin_file(tmp_path):
    """A derivative out of range (the table's limits) names the .lin run it came from."""
    from fowt_tune.inputs.errors import InputError
    from fowt_tune.inputs.table import OperatingPoints

    columns = {"wind_speed": [12.0, 14.0], "pitch": [0.1, 0.17], "rotor_speed": [0.79, 0.79],
               "dTa_dOmega": [-1e7, -3e7], "dTa_dV": [4e6, 1e300], "dTa_dbeta": [-1e8, -1.6e8],
               "dFa_dOmega": [1e6, -2e5], "dFa_dV": [2e5, 2e5], "dFa_dbeta": [-1e7, -1.1e7]}
    with pytest.raises(InputError) as info:
        OperatingPoints.from_columns(columns, row_paths=[tmp_path / "a.1.lin",
                                                         tmp_path / "b.1.lin"])
    assert info.value.path == tmp_path / "b.1.lin" and info.value.column == "dTa_dV"


# --------------------------------------------------------------------------- 9. minor
@pytest.mark.parametrize("argv, parts", [
    (["schedule", EXAMPLE_DIR], ["CASE_FILE", "directory", "schedule --help"]),
    (["check", SHIPPED, "--no-such-option"], ["--no-such-option", "check --help"]),
    (["no-such-command"], ["no-such-command"]),
    (["simulate", CASE, "--discon", SHIPPED, "--wind", "16", "--dt-out", "-1", "-o", "TS"],
     ["--dt-out"]),
])
def test_usage_mistakes_are_one_error_line(tmp_path, argv, parts):
    line = one_error_line(run(*[tmp_path / "ts.csv" if a == "TS" else a for a in argv]), *parts)
    if "--dt-out" in parts:
        assert "--dt " not in line and "--dt:" not in line


def test_a_full_disk_names_the_file(tmp_path, monkeypatch):
    import errno

    import fowt_tune.outputs.files as files_module

    real_fdopen = os.fdopen

    class Full:
        def __init__(self, fd, *args, **kwargs):
            self.handle = real_fdopen(fd, *args, **kwargs)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def write(self, data):
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files_module.os, "fdopen", Full)
    line = one_error_line(run("schedule", CASE, "-o", tmp_path / "o"), "No space left")
    assert str(tmp_path / "o") in line
    assert not (tmp_path / "o").exists() or _names(tmp_path / "o") == []


@pytest.mark.parametrize("argv", [["check", "MISSING"], ["check", SHIPPED, "--case", "MISSING"],
                                  ["schedule", "MISSING", "-o", "OUT"],
                                  ["regenerate", "MISSING", "--check"]])
def test_json_gives_one_document_on_a_fatal_input_error(tmp_path, argv):
    import json

    import jsonschema

    args = [str(tmp_path / a) if a in ("MISSING", "OUT") else a for a in argv]
    res = run(*args, "--format", "json")
    one_error_line(res, "MISSING")
    data = json.loads(res.stdout)
    assert data["ok"] is False and data["exit_code"] == 2 and "MISSING" in data["error"]
    if argv[0] in ("check", "schedule"):
        schema = json.loads((EXAMPLE_DIR.parents[1] / "docs" / "findings-schema.json")
                            .read_text())
        jsonschema.validate(data, schema)


def test_two_base_cases_with_one_name_are_named_as_such(tmp_path):
    for k in (1, 2):
        shutil.copy(CASE, tmp_path / f"case{k}.yaml")
    for name in ("openfast_linearization_sensitivities.csv", "Cp_Ct_Cq.IEA15MW.txt"):
        shutil.copy(EXAMPLE_DIR / name, tmp_path / name)
    (tmp_path / "study.yaml").write_text("cases: [case1.yaml, case2.yaml]\n"
                                         "vary: {control.zeta_plt: [0.2]}\n")
    line = one_error_line(run("batch", tmp_path / "study.yaml", "-o", tmp_path / "o"),
                          "case1.yaml", "case2.yaml", "name")
    assert "repeated entries" not in line


# --------------------------------------------------------------------------- audit, round 3
@pytest.mark.parametrize("content", ["", "root:x:0:0:root:/root:/bin/bash\nbin x 1 1\n",
                                     "a0: &a0 [x, x]\nb: *a0\n"])
def test_check_of_a_file_that_is_no_discon_is_one_error_line(tmp_path, content):
    path = tmp_path / "passwd"
    path.write_text(content)
    one_error_line(run("check", path), str(path), "not a DISCON.IN")
    one_error_line(run("check", path, "--case", EXAMPLE_DIR / "case.yaml"), "not a DISCON.IN")


def test_check_of_etc_passwd_is_not_a_discon():
    if not Path("/etc/passwd").is_file():
        pytest.skip("no /etc/passwd")
    one_error_line(run("check", "/etc/passwd"), "/etc/passwd", "not a DISCON.IN")


def test_an_endless_file_is_read_only_up_to_the_limit(tmp_path):
    """/dev/zero (or a FIFO) is refused after a bounded read, not read until memory ends."""
    from fowt_tune.inputs.errors import InputError, read_user_bytes, read_user_text

    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    with pytest.raises(InputError, match="more than 1000 bytes"):
        read_user_bytes("/dev/zero", "DISCON.IN", limit=1000)
    with pytest.raises(InputError, match="more than 1000 bytes"):
        read_user_text("/dev/zero", "case file", limit=1000)
    small = tmp_path / "small.txt"
    small.write_bytes(b"a\r\nb\rc\n")
    assert read_user_text(small, "x", limit=1000) == "a\nb\nc\n"   # as Path.read_text


def test_simulate_with_an_empty_discon_prints_only_the_error(tmp_path):
    empty = tmp_path / "DISCON.IN"
    empty.write_text("")
    res = run("simulate", EXAMPLE_DIR / "case.yaml", "--discon", empty, "--wind", "16",
              "-T", "5", "-o", tmp_path / "ts.csv")
    one_error_line(res, str(empty), "not a DISCON.IN")
    assert res.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["DISCON.IN"]


@pytest.mark.parametrize("argv, parts", [
    (["--k-beta", "-1"], ["--k-beta -1", "--strategy value"]),
    (["--strategy", "rosco", "--k-beta", "3"], ["--k-beta 3", "'rosco'"]),
    (["--strategy", "none", "--zeta-plt", "0.3"], ["--zeta-plt 0.3", "'none'"])])
def test_an_option_the_strategy_ignores_is_refused(tmp_path, argv, parts):
    """`schedule case.yaml --k-beta -1` on a recommended case wrote the recommended design
    with exit 0: the option was silently unused."""
    res = run("schedule", EXAMPLE_DIR / "case.yaml", "-o", tmp_path / "out", *argv)
    one_error_line(res, *parts)
    assert not (tmp_path / "out").exists()


def test_an_absurd_wind_speed_is_one_error_line(tmp_path):
    """--wind-speeds 1e308 printed numpy's overflow warning before the error."""
    res = run("sensitivities", EXAMPLE_DIR / "case_cp_surface.yaml", "--output",
              tmp_path / "t.csv", "--wind-speeds", "1e308")
    one_error_line(res, "--wind-speeds", "1e+308 m/s", "docs/limits.md")


def test_simulate_to_an_impossible_output_prints_only_the_error(tmp_path):
    """The note about the missing tower data came before the output error."""
    res = run("simulate", EXAMPLE_DIR / "case.yaml", "--discon", SHIPPED, "--wind", "16",
              "-T", "2", "-o", "/dev/null/x/ts.csv")
    one_error_line(res, "/dev/null/x")


@pytest.mark.parametrize("key, value", [("TowerHt", "1e308"), ("NumBl", "0"),
                                        ("TipRad", "-1")])
def test_init_refuses_an_implausible_elastodyn_value(rosco_example, tmp_path, key, value):
    """TowerHt 1e308 printed three numpy overflow warnings before its error; NumBl 0 wrote a
    case with exit 0."""
    ed = "IEA-15-240-RWT-UMaineSemi_ElastoDyn.dat"
    work, argv = _init_variant(rosco_example, tmp_path, rf"^(\s*)\S+(\s+{re.escape(key)}\s)",
                               rf"\g<1>{value}\2", elastodyn=ed)
    line = next(i for i, t in enumerate((work / "semi" / ed).read_text().splitlines(), 1)
                if key in t.split())
    one_error_line(run(*argv), ed, f"line {line}", key, "expected")
    assert not (work / "case.yaml").exists()
