"""The one catalogue of findings: docs in step, every code used is catalogued, the JSON
reports validate against docs/findings-schema.json, GitHub annotations point at the
offending DISCON.IN line, and the pre-commit hook works in a scratch repository."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import yaml
from click.testing import CliRunner

from fowt_tune import findings as F
from fowt_tune.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "docs" / "findings-schema.json").read_text())
EXAMPLE = ROOT / "examples" / "iea15_volturnus"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_docs_findings_md_is_generated_from_the_catalogue():
    assert (ROOT / "docs" / "findings.md").read_text() == F.catalogue_markdown() + "\n", \
        "run: python -m fowt_tune.findings > docs/findings.md"


def test_every_code_in_the_source_is_catalogued():
    """Codes are written as the first string argument of Diagnostic/Finding/finding/_f."""
    pattern = re.compile(r"\b(?:Diagnostic|Finding|finding|_f)\(\s*\"([A-Za-z][\w-]*)\"")
    used = set()
    for path in (ROOT / "fowt_tune").rglob("*.py"):
        used |= set(pattern.findall(path.read_text()))
    schedule = (ROOT / "fowt_tune" / "tuning" / "schedule.py").read_text()
    used |= set(re.findall(r"\badd\(\s*\"(\w+)\"", schedule))        # diagnose's rules
    used |= set(re.findall(r"\(\"(sign_\w+)\", points\.", schedule))    # sign_diagnostics
    check = (ROOT / "fowt_tune" / "rosco" / "check.py").read_text()
    used |= set(re.findall(r"\(\"\w+\", \"(\w+)\", \"", check))      # declared verdicts
    used |= {"string_split", "value_words", "missing", "missing_optional"}  # chosen by value
    assert used - set(F.CATALOGUE) == set()
    assert set(F.CATALOGUE) - used == set(), "catalogued codes nothing produces"
    for code, entry in F.CATALOGUE.items():
        assert entry.severity in F.SEVERITIES and entry.meaning and entry.remedy, code


def test_finding_refuses_codes_and_severities_outside_the_catalogue():
    with pytest.raises(ValueError):
        F.Finding("no-such-code", "", "x")
    with pytest.raises(ValueError):
        F.Finding("unstable", "warning", "x")  # unstable is an error, everywhere
    f = F.finding("unstable", "x", wind_speeds=[11])
    assert f.severity == "error" and f.wind_speeds == (11.0,)


def test_gate_semantics():
    err, warn, note = (F.finding("sign", "s"), F.finding("phi_nmpz", "p"),
                       F.finding("retired", "r"))
    assert F.failed([err]) and not F.failed([warn, note])
    assert F.failed([warn], strict=True) and not F.failed([note], strict=True)
    assert not F.failed([err, warn], strict=True, allow=["sign", "phi_nmpz"])
    assert F.counts([err, warn, warn]) == {"error": 1, "warning": 2, "note": 0}


def test_codes_are_snake_case_and_the_old_hyphenated_ones_are_allow_aliases(tmp_path):
    """Issue 33 item 5: one spelling (snake_case); ``--allow`` still takes the old one."""
    assert all(re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", code) for code in F.CATALOGUE)
    assert F.CODE_ALIASES and all(F.CODE_ALIASES[old] in F.CATALOGUE and "-" in old and
                                  old.replace("-", "_") == new
                                  for old, new in F.CODE_ALIASES.items())
    bad = F.finding("bad_value", "x")
    assert F.failed([bad]) and not F.failed([bad], allow=["bad-value"])
    assert F.unknown_codes(["bad-value", "bad_value", "bad-valu"]) == ["bad-valu"]
    discon = tmp_path / "DISCON.IN"
    shipped = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
    discon.write_text(shipped.read_text() + "1   NoSuchParam   - not a ROSCO parameter\n")
    shutil.copy(EXAMPLE / "Cp_Ct_Cq.IEA15MW.txt", tmp_path)
    args = ("check", discon, "--strict", "--allow", "k_P_sign_change", "--format", "json")
    assert run(*args).exit_code == 1
    for spelling in ("unknown-name", "unknown_name"):
        res = run(*args, "--allow", spelling)
        assert res.exit_code == 0, res.output
        data = json.loads(res.stdout)
        assert [f["allowed"] for f in data["findings"] if f["code"] == "unknown_name"] == [True]


@pytest.fixture(scope="module")
def unstable_tuning(tmp_path_factory):
    """A schedule written by `fowt-tune schedule` whose file fails the gate."""
    out = tmp_path_factory.mktemp("tuning") / "out"
    res = run("schedule", EXAMPLE / "case.yaml", "-o", out, "--zeta-plt", "0.10",
              "--nu-rot", "0.01", "--format", "json")
    assert res.exit_code == 1, res.output   # every PC_GS_KP positive: a sign error
    jsonschema.validate(json.loads(res.stdout), SCHEMA)
    return out


def test_json_reports_validate_against_the_schema(unstable_tuning, tmp_path):
    discon = unstable_tuning / "DISCON.IN"
    reports = [run("check", discon, "--format", "json"),
               run("check", discon, "--case", EXAMPLE / "case.yaml", "--format", "json"),
               run("check", discon, EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN",
                   "--format", "json", "--allow", "sign")]
    for res in reports:
        data = json.loads(res.stdout)
        jsonschema.validate(data, SCHEMA)
        assert data["schema_version"] == F.SCHEMA_VERSION
        assert res.exit_code == (0 if data["ok"] else 1)
    assert "reports" in json.loads(reports[2].stdout)
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump({"case": str(EXAMPLE / "case.yaml"), "mode": "grid",
                                     "vary": {"control.nu_rot": [0.01, 0.05]}}))
    res = run("batch", study, "-o", tmp_path / "b", "-q", "--format", "json")
    data = json.loads(res.stdout)
    jsonschema.validate(data, SCHEMA)
    assert res.exit_code == 1 and not data["ok"] and len(data["variants"]) == 2
    # a report that breaks the schema is caught (the test can fail)
    data["variants"][0]["findings"] = [{"code": "sign"}]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, SCHEMA)


def test_github_annotations_point_at_the_parameter_line(unstable_tuning):
    discon = unstable_tuning / "DISCON.IN"
    res = run("check", discon, "--format", "github")
    assert res.exit_code == 1
    lines = res.output.splitlines()
    sign = next(ln for ln in lines if ",title=sign::" in ln)
    m = re.match(r"::error file=(.+),line=(\d+),title=sign::(.+)", sign)
    assert m and Path(m.group(1)) == discon
    text = discon.read_text().splitlines()
    assert "! PC_GS_KP" in text[int(m.group(2)) - 1]      # the line of the gains themselves
    assert all(re.match(r"::(error|warning|notice) file=", ln) for ln in lines)
    allowed = run("check", discon, "--format", "github", "--allow", "sign")
    assert allowed.exit_code == 0 and "::notice" in allowed.output.split("title=sign")[0]


def test_unknown_allow_code_is_bad_input(unstable_tuning):
    res = run("check", unstable_tuning / "DISCON.IN", "--allow", "nope")
    assert res.exit_code == 2 and "nope" in res.output and "Traceback" not in res.output


def test_require_pass_writes_nothing(tmp_path):
    out = tmp_path / "out"
    res = run("schedule", EXAMPLE / "case.yaml", "-o", out, "--nu-rot", "0.01",
              "--require-pass")
    assert res.exit_code == 1 and not out.exists()
    assert "failing codes:" in res.stderr and "sign" in res.stderr.split("failing codes:")[1]
    res = run("schedule", EXAMPLE / "case.yaml", "-o", out, "--nu-rot", "0.01",
              "--require-pass", "--allow", "sign", "--allow", "damping_below_target",
              "--allow", "overspeed")
    assert res.exit_code == 0 and (out / "DISCON.IN").exists()


def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True, text=True)


@pytest.fixture
def scratch_repo(tmp_path, unstable_tuning):
    if shutil.which("git") is None:
        pytest.fail("git is not installed")
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    _git(repo, "config", "user.email", "t@example.com")
    _git(repo, "config", "user.name", "t")
    shutil.copy(EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN", repo / "good.IN")
    shutil.copy(EXAMPLE / "Cp_Ct_Cq.IEA15MW.txt", repo / "Cp_Ct_Cq.IEA15MW.txt")
    (repo / "notes.txt").write_text("not a DISCON file\n")
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "init")
    return repo


def test_changed_checks_only_changed_files(scratch_repo, unstable_tuning):
    import os

    bad = (unstable_tuning / "DISCON.IN").read_text()
    cwd = os.getcwd()
    try:
        os.chdir(scratch_repo)
        res = run("check", "--changed", "--format", "json")
        assert res.exit_code == 0 and json.loads(res.stdout)["reports"] == []
        Path("tuned.IN").write_text(bad)
        res = run("check", "--changed", "--format", "json")
        data = json.loads(res.stdout)
        assert res.exit_code == 1, res.output
        assert [r["file"] for r in data["reports"]] == ["tuned.IN"]
    finally:
        os.chdir(cwd)


def test_pre_commit_hook_in_a_scratch_repository(scratch_repo, unstable_tuning):
    """The real pre-commit tool runs the hook of .pre-commit-hooks.yaml: the definition is
    copied into a local hook (language: system, so that the test does not build a fresh
    virtualenv with numpy and scipy; the installed fowt-tune is the entry)."""
    pre_commit = shutil.which("pre-commit") or str(Path(sys.executable).parent / "pre-commit")
    if not Path(pre_commit).exists():
        pytest.fail("pre-commit is not installed (the 'test' extra)")
    hook = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())[0]
    assert hook["id"] == "fowt-tune-check" and hook["entry"] == "fowt-tune check"
    assert hook["language"] == "python"
    exe = shutil.which("fowt-tune") or str(Path(sys.executable).parent / "fowt-tune")
    local = {**hook, "language": "system", "entry": f"{exe} check"}
    (scratch_repo / ".pre-commit-config.yaml").write_text(yaml.safe_dump(
        {"repos": [{"repo": "local", "hooks": [local]}]}))
    env = {**__import__("os").environ, "PRE_COMMIT_HOME": str(scratch_repo.parent / "pc")}

    def pre_commit_run():
        return subprocess.run([pre_commit, "run", "--all-files"], cwd=scratch_repo, env=env,
                              capture_output=True, text=True)

    _git(scratch_repo, "add", ".pre-commit-config.yaml")
    done = pre_commit_run()
    assert done.returncode == 0, done.stdout + done.stderr   # ROSCO's file: no error
    shutil.copy(unstable_tuning / "DISCON.IN", scratch_repo / "DISCON.IN")
    text = (scratch_repo / "DISCON.IN").read_text()
    (scratch_repo / "DISCON.IN").write_text(re.sub(r'"[^"]*Cp_Ct_Cq.IEA15MW.txt"',
                                                   '"Cp_Ct_Cq.IEA15MW.txt"', text))
    _git(scratch_repo, "add", "DISCON.IN")
    done = pre_commit_run()
    assert done.returncode == 1, done.stdout + done.stderr
    assert "[sign]" in done.stdout and "notes.txt" not in done.stdout
