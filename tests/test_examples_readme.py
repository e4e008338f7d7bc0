"""examples/README.md shows failing demonstrations with their exit codes: run each command
as documented (from the repository root) and compare the exit code and the failing codes."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from click.testing import CliRunner

from fowt_tune.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
DEMO = re.compile(r"<!-- demo: exit (\d)((?: [\w-]+)*) -->\n```bash\n(.*?)```", re.S)


def demos():
    return DEMO.findall((ROOT / "examples" / "README.md").read_text())


def test_the_readme_has_demonstrations():
    assert len(demos()) >= 5


def test_demonstrations_exit_as_documented(tmp_path, monkeypatch):
    import json

    monkeypatch.chdir(tmp_path)
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    for code, failing, command in demos():
        args = shlex.split(command.replace("\\\n", " "))
        assert args[0] == "fowt-tune"
        res = CliRunner().invoke(main, args[1:])
        assert res.exit_code == int(code), (command, res.output)
        found = CliRunner().invoke(main, args[1:] + ["--format", "json"])
        data = json.loads(found.stdout)
        items = data["findings"]
        blocking = {f["code"] for f in items if f["severity"] == "error" and not f["allowed"]}
        assert blocking == set(failing.split()), (command, blocking)


#: The README's sample outputs: ``<!-- sample: COMMAND -->`` and the text block under it.
SAMPLE = re.compile(r"<!-- sample: (.*?) -->\n```text\n(.*?)```", re.S)


def _run_from_root(tmp_path, monkeypatch, command):
    """A README command as a user runs it from the repository root (into a fresh out/)."""
    monkeypatch.chdir(tmp_path)
    if not (tmp_path / "examples").exists():
        (tmp_path / "examples").symlink_to(ROOT / "examples")
    args = shlex.split(command)
    assert args[0] == "fowt-tune"
    return CliRunner().invoke(main, args[1:])


def test_the_readme_sample_is_what_the_quick_start_prints(tmp_path, monkeypatch):
    """The sample under the quick start is the command's output, stdout and stderr as a
    terminal shows them, character for character; the command is the quick start's."""
    readme = (ROOT / "README.md").read_text()
    samples = SAMPLE.findall(readme)
    assert len(samples) == 1
    command, text = samples[0]
    quick = readme.split("## Quick start", 1)[1].split("```", 2)[1]
    assert command in quick.splitlines()[1]  # the first quick-start command, after `pip install . &&`
    res = _run_from_root(tmp_path, monkeypatch, command)
    assert res.exit_code == 0, res.output
    assert res.output == text


def test_the_quick_start_first_screen_fits_and_ends_with_the_verdict_and_next_step(
        tmp_path, monkeypatch):
    """At most 15 lines; one line per finding, with its code and its wind speeds in m/s; no
    note about lines fowt-tune wrote; the verdict, then the next step naming the report,
    `plot` and `check`."""
    readme = (ROOT / "README.md").read_text()
    command = SAMPLE.findall(readme)[0][0]
    res = _run_from_root(tmp_path, monkeypatch, command)
    lines = res.output.splitlines()
    assert 3 <= len(lines) <= 15, res.output
    import json

    data = json.loads(_run_from_root(tmp_path, monkeypatch, command + " --format json").stdout)
    findings = data["findings"]
    shown = [ln for ln in lines if ln.split(":", 1)[0] in ("error", "warning", "note")]
    assert len(shown) == len(findings) > 0  # one line per finding
    for f in findings:
        line = next(ln for ln in shown if f"[{f['code']}]" in ln)
        assert "m/s" in line and "entries" not in line, line
    assert not any(f["code"] == "retired" for f in findings)
    assert lines[-2].startswith("pass: ")
    out = tmp_path / "out" / "iea15"
    assert lines[-1] == (f"next: read out/iea15/report.md; figures: fowt-tune plot out/iea15; "
                         f"in CI: fowt-tune check out/iea15/DISCON.IN")
    assert (out / "report.md").is_file() and (out / "DISCON.IN").is_file()
