""".ci/run and the tests agree on the skips it allows and on the README it reads."""

from __future__ import annotations

import re
import subprocess

from tests.conftest import CHROMIUM_NOT_FOUND, ROOT

CI = (ROOT / ".ci" / "run").read_text()


def _skip_filter(chromium_present: bool) -> str:
    """Run .ci/run's own skip-reason logic (the lines between its markers) with or without a
    Chromium on PATH, and return the allowed-skip pattern it builds."""
    block = CI[CI.index("chromium_bin=\"$(find_chromium"):CI.index("\nwork=")]
    script = ("find_chromium() { %s; }\n{\n%s\n} >/dev/null 2>&1\nprintf '%%s' \"$allowed_skips\"\n"
              % ("echo /usr/bin/chromium" if chromium_present else "return 1", block))
    return subprocess.run(["bash", "-c", script], capture_output=True, text=True,
                          check=True).stdout


def test_the_browser_skip_is_allowed_only_without_chromium():
    without, with_ = _skip_filter(False), _skip_filter(True)
    assert re.search(without, f"SKIPPED [1] tests/x.py:1: {CHROMIUM_NOT_FOUND}")
    assert not re.search(with_, f"SKIPPED [1] tests/x.py:1: {CHROMIUM_NOT_FOUND}")
    for allowed in (without, with_):
        assert re.search(allowed, "SKIPPED [1] tests/y.py:2: OpenFAST not found")
        assert not re.search(allowed, "SKIPPED [1] tests/y.py:2: rosco not installed")
    # and with Chromium present a browser skip fails the run by name
    assert "but a browser test skipped" in CI


def test_ci_upgrades_to_the_newest_dependencies_before_the_tests():
    upgrade = CI.index('pip install -q --upgrade --upgrade-strategy eager ".[test]"')
    assert CI.index('bash -c "${quick[0]}"') < upgrade < CI.index('bash -c "${quick[1]}"')
    assert upgrade < CI.index("fowt-tune regenerate schedules/schedules.yaml --check")


def test_the_readme_quick_start_has_the_two_commands_ci_reads():
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## Quick start", 1)[1].split("```", 2)[1]
    commands = [line for line in block.splitlines()[1:] if line.strip()]
    assert len(commands) == 2
    assert commands[1].endswith("python -m pytest")
