"""The console script (``fowt_tune.cli.entry:run``, also ``python -m fowt_tune``) ends the
process as soon as the command returns: same exit codes and output as click's ``main``."""

from __future__ import annotations

import subprocess
import sys

from click.testing import CliRunner

from fowt_tune.cli.main import main
from tests.conftest import EXAMPLE_CASE, ROOT


def entry_point(*args, code=None):
    """Run ``python -m fowt_tune ARGS`` (or ``code`` under ``python -c``) in a subprocess."""
    command = ["-c", code] if code is not None else ["-m", "fowt_tune", *map(str, args)]
    return subprocess.run([sys.executable, *command], capture_output=True, text=True, cwd=ROOT)


def test_exit_codes_and_output_are_those_of_the_command(tmp_path):
    """Each command twice, through the entry point and through click's runner, each into its
    own output folder: the same exit code and stdout (0 written, 2 exists already, 2 a
    missing case, 0 --version and --help, 2 an unknown command), no traceback."""
    commands = (["schedule", EXAMPLE_CASE, "-o", "OUT", "-q"],
                ["schedule", EXAMPLE_CASE, "-o", "OUT", "-q"],
                ["schedule", tmp_path / "missing.yaml", "-o", "OUT"],
                ["--version"], ["schedule", "--help"], ["no-such-command"])
    codes = []
    for args in commands:
        proc = entry_point(*[tmp_path / "a" if a == "OUT" else a for a in args])
        clicked = CliRunner().invoke(main, [str(tmp_path / "b" if a == "OUT" else a)
                                            for a in args], prog_name="python -m fowt_tune")
        assert proc.returncode == clicked.exit_code, (args, proc.stderr)
        if "--help" in args:  # wrapped to the terminal's width: the first lines
            assert proc.stdout.splitlines()[:3] == clicked.stdout.splitlines()[:3]
        else:
            assert proc.stdout == clicked.stdout.replace(str(tmp_path / "b"), str(tmp_path / "a"))
        assert "Traceback" not in proc.stderr
        codes.append(proc.returncode)
    assert codes == [0, 2, 2, 0, 0, 2]
    assert (tmp_path / "a" / "DISCON.IN").is_file() and (tmp_path / "a" / "report.md").is_file()


def test_stdout_reaches_a_file_and_a_string_exit_is_printed():
    proc = entry_point(code="import sys\n"
                            "from fowt_tune.cli import main as m\n"
                            "def fake():\n"
                            "    print('buffered line', end='')\n"
                            "    sys.exit('stopped: a message')\n"
                            "m.main = fake\n"
                            "m.run()\n"
                            "print('never here')")
    assert proc.returncode == 1
    assert proc.stdout == "buffered line"
    assert proc.stderr.strip() == "stopped: a message"
