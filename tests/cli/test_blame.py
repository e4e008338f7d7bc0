"""Errors that blame the right thing (issue 33 item 5): an option's bad value names the
option, and a DISCON.IN written for an older ROSCO is one finding naming its version and
ROSCO's own converter, not one finding per line of its older layout."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from tests.conftest import EXAMPLE_CASE, rosco_examples


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.mark.parametrize("flag, value", [("--zeta-plt", "25"), ("--nu-rot", "-1"),
                                         ("--m-tau-g", "2"), ("--zeta-rot", "1e9")])
def test_a_bad_option_value_names_the_option(tmp_path, flag, value):
    res = run("schedule", EXAMPLE_CASE, "-o", tmp_path / "o", flag, value)
    err = res.stderr.strip().splitlines()
    assert res.exit_code == 2 and len(err) == 1 and err[0].startswith(f"error: {flag}")
    assert "case.yaml" not in err[0] and "field" not in err[0]
    assert not (tmp_path / "o").exists()


def test_an_option_that_needs_another_says_which(tmp_path):
    res = run("schedule", EXAMPLE_CASE, "-o", tmp_path / "o", "--strategy", "value")
    assert res.exit_code == 2 and "--k-beta" in res.stderr


def _old_discon():
    return rosco_examples("example_inputs", "DISCON_v2.2.0.IN")


@pytest.mark.parametrize("version", [None, "2.4.1"])
def test_a_discon_for_an_older_rosco_is_one_finding(tmp_path, version):
    """ROSCO's own v2.2.0 example input: with or without a version in its header, one
    rosco_version error naming the converter, instead of ~100 missing/unknown findings."""
    text = _old_discon().read_text()
    if version is not None:
        lines = text.split("\n")
        lines[1] = f"!    - File written using ROSCO version {version} controller tuning logic"
        text = "\n".join(lines)
    path = tmp_path / "DISCON.IN"
    path.write_text(text)
    data = json.loads(run("check", path, "--format", "json").stdout)
    codes = [f["code"] for f in data["findings"]]
    assert codes.count("rosco_version") == 1
    assert not {"missing", "missing_optional", "unknown_name", "retired"} & set(codes)
    old = next(f for f in data["findings"] if f["code"] == "rosco_version")
    assert "update_discon_version" in old["message"]
    if version is not None:
        assert f"ROSCO {version}" in old["message"] and old["line"] == 2
    # what ROSCO 2.10 needs: every parameter the file lacks is counted
    from fowt_tune.readers.discon import ROSCO_PARAMETERS, read_discon

    disc = read_discon(path)
    written = {e.name.upper() for e in disc.entries}
    # the parameters ROSCO 2.10 reads from this file (a zero-length array is not read) and
    # that have no line in it
    lacking = [n for n in ROSCO_PARAMETERS if n in disc.parameters and n.upper() not in written]
    assert f"needs {len(lacking)} parameters" in old["message"]


def test_a_current_file_is_not_taken_for_an_older_one():
    from fowt_tune.rosco.check import check_discon
    from tests.conftest import ROSCO_SHIPPED_DISCON

    assert "rosco_version" not in {f.code for f in check_discon(ROSCO_SHIPPED_DISCON)}
