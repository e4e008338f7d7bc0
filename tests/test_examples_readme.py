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
