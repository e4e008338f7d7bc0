"""One command-line grammar (docs/cli.md): every command is walked and checked, and every old
spelling still works (hidden from --help) and gives the same result as the new one."""

from __future__ import annotations

import json

import click
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.cli.common import GrammarOption
from fowt_tune.cli.main import main
from tests.conftest import EXAMPLE_DIR

CASE = EXAMPLE_DIR / "case_paper_zeta.yaml"
CP_SURFACE = EXAMPLE_DIR / "Cp_Ct_Cq.IEA15MW.txt"
#: Folder options that are not the command's output folder (name kept on purpose).
WORKING_FOLDERS = {("simulate", "--rundir"), ("optimize", "--rundir")}
#: The old spellings: command -> old option names (hidden aliases for one release).
OLD_SPELLINGS = {"init": {"-o"}, "sensitivities": {"-o"},
                 "simulate": {"-o", "--phi0", "--stats"},
                 "step": {"-o", "--amplitude", "--plot"}}


def _commands():
    ctx = click.Context(main)
    return {name: main.get_command(ctx, name) for name in main.list_commands(ctx)}


def _visible(param):
    """The names --help shows for an option."""
    aliases = set(param.aliases) if isinstance(param, GrammarOption) else set()
    return [o for o in (*param.opts, *param.secondary_opts) if o not in aliases]


def _long(names):
    return [n for n in names if n.startswith("--")]


def test_the_walk_finds_every_command():
    assert set(_commands()) == {"batch", "check", "init", "linearize", "optimize", "plant",
                                "plot", "predict", "regenerate", "schedule", "sensitivities",
                                "simulate", "step",
                                "upgrade-model"}


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_command_follows_the_grammar(name):
    command = _commands()[name]
    options = [p for p in command.params if isinstance(p, click.Option) and not p.hidden]
    by_name = {n: p for p in options for n in _visible(p)}
    # -q/--quiet and --format (text and json at least) everywhere
    assert by_name.get("-q") is by_name.get("--quiet") is not None, name
    fmt = by_name["--format"]
    assert {"text", "json"} <= set(fmt.type.choices), name
    writes = False
    for p in options:
        names = _visible(p)
        if isinstance(p.type, click.Path) and not p.type.file_okay:
            if (name, _long(names)[0]) not in WORKING_FOLDERS:
                assert names == ["-o", "--outdir"], (name, names)
                writes = True
        if isinstance(p.type, click.Path) and not p.type.dir_okay and p.type.writable:
            assert _long(names)[0] == "--output" or _long(names)[0].startswith("--output-"), \
                (name, names)
            writes = True
        if "--output" in names or any(n.startswith("--output-") for n in names):
            assert isinstance(p.type, click.Path) and p.type.writable and not p.type.dir_okay
        if "-o" in names:
            assert names == ["-o", "--outdir"], (name, names)
        if "[deg]" in (p.help or ""):
            assert all(n.endswith("-deg") for n in _long(names)), (name, names)
        assert "--plot" not in names, name  # drawing is --plots everywhere
    if name == "plot":
        writes = True  # its argument is the folder it draws into
    if name == "regenerate":
        writes = True
    if writes:
        assert "--force" in by_name, name


@pytest.mark.parametrize("name", sorted(OLD_SPELLINGS))
def test_old_spellings_are_hidden_but_accepted(name):
    command = _commands()[name]
    help_text = CliRunner().invoke(main, [name, "--help"]).output
    accepted = {o for p in command.params for o in (*p.opts, *p.secondary_opts)}
    for old in OLD_SPELLINGS[name]:
        assert old in accepted, (name, old)
        shown = [line for line in help_text.splitlines() if line.strip().startswith("-")]
        assert not any(old in line.replace(",", " ").split() for line in shown), (name, old)


def _invoke(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result


# --------------------------------------------------------------------------- step aliases

STEP = ("step", CASE, "--wind", "16", "--duration", "40", "--dt", "0.1", "-q")


def test_step_amplitude_alias_gives_the_same_series(tmp_path):
    new = _invoke(*STEP, "--amplitude-deg", "2", "--output", tmp_path / "new.csv")
    old = _invoke(*STEP, "--amplitude", "2", "--output", tmp_path / "old.csv")
    one = _invoke(*STEP, "--amplitude-deg", "1", "--output", tmp_path / "one.csv")
    assert new.exit_code == old.exit_code == one.exit_code == 0, new.output + old.output
    a, b = pd.read_csv(tmp_path / "new.csv"), pd.read_csv(tmp_path / "old.csv")
    pd.testing.assert_frame_equal(a, b)
    # the model is linear: 2 deg is twice the 1 deg response (so the value was not ignored)
    c = pd.read_csv(tmp_path / "one.csv")
    assert (a["phi"] - 2 * c["phi"]).abs().max() <= 1e-9 * c["phi"].abs().max()
    assert c["phi"].abs().max() > 0


def test_step_dash_o_alias_writes_the_same_file(tmp_path):
    new = _invoke(*STEP, "--output", tmp_path / "new.csv")
    old = _invoke(*STEP, "-o", tmp_path / "old.csv")
    assert new.exit_code == old.exit_code == 0, new.output + old.output
    assert (tmp_path / "new.csv").read_bytes() == (tmp_path / "old.csv").read_bytes()
    assert new.stdout.replace("new.csv", "X") == old.stdout.replace("old.csv", "X")


def test_step_plot_alias_draws_what_plots_draws(tmp_path):
    new = _invoke(*STEP, "--output", tmp_path / "r.csv", "--plots")
    old = _invoke(*STEP, "--plot", tmp_path / "old.png")
    assert new.exit_code == old.exit_code == 0, new.output + old.output
    assert (tmp_path / "r.png").read_bytes() == (tmp_path / "old.png").read_bytes()
    bad = _invoke(*STEP, "--plots")
    assert bad.exit_code == 2 and bad.stderr.startswith("error: ") and "--output" in bad.stderr


def test_step_json_is_one_document_and_quiet_is_quiet(tmp_path):
    res = _invoke(*STEP, "--format", "json", "--output", tmp_path / "r.csv")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["command"] == "step" and data["ok"] and data["exit_code"] == 0
    assert data["written"] == [str(tmp_path / "r.csv")] and data["wind_speed"] == 16.0
    assert data["stable"] in (True, False) and data["claims"]
    assert res.stderr == ""  # -q: the text lines are not printed at all
    loud = _invoke(*STEP[:-1], "--format", "json")
    assert json.loads(loud.stdout)["command"] == "step" and "paper-style verdict" in loud.stderr


# --------------------------------------------------------------------------- simulate aliases

SIM = ("simulate", CASE, "--discon", EXAMPLE_DIR.parents[1] / "schedules" / "iea15_rosco" /
       "DISCON.IN", "--wind", "16", "-T", "4", "-q")


@pytest.fixture(scope="module")
def sim_reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sim")
    res = _invoke(*SIM, "--phi0-deg", "2", "--output", folder / "ref.csv", "--output-stats",
                  folder / "ref_stats.csv")
    assert res.exit_code == 0, res.output
    return folder


@pytest.mark.parametrize("old", ["-o", "--phi0", "--stats"])
def test_simulate_old_spelling_gives_the_same_result(sim_reference, tmp_path, old):
    spelled = {"output": "-o" if old == "-o" else "--output",
               "phi0": "--phi0" if old == "--phi0" else "--phi0-deg",
               "stats": "--stats" if old == "--stats" else "--output-stats"}
    res = _invoke(*SIM, spelled["phi0"], "2", spelled["output"], tmp_path / "ref.csv",
                  spelled["stats"], tmp_path / "ref_stats.csv")
    assert res.exit_code == 0, res.output
    for name in ("ref.csv", "ref_stats.csv"):
        assert (tmp_path / name).read_bytes() == (sim_reference / name).read_bytes(), name


def test_simulate_phi0_deg_is_not_ignored(sim_reference, tmp_path):
    res = _invoke(*SIM, "--output", tmp_path / "ref.csv")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "ref.csv").read_bytes() != (sim_reference / "ref.csv").read_bytes()


# --------------------------------------------------------------------------- sensitivities


def test_sensitivities_dash_o_alias_writes_the_same_table(tmp_path):
    args = ("sensitivities", CASE, "--cp-surface", CP_SURFACE, "--wind-speeds", "12,16")
    new = _invoke(*args, "--output", tmp_path / "new.csv")
    old = _invoke(*args, "-o", tmp_path / "old.csv")
    assert new.exit_code == old.exit_code == 0, new.output + old.output

    def rows(path):  # the comment lines hold a time stamp
        return [line for line in path.read_text().splitlines() if not line.startswith("#")]

    assert rows(tmp_path / "new.csv") == rows(tmp_path / "old.csv")
    assert len(rows(tmp_path / "new.csv")) == 3


def test_sensitivities_json(tmp_path):
    res = _invoke("sensitivities", CASE, "--cp-surface", CP_SURFACE, "--wind-speeds", "12,16",
                  "--output", tmp_path / "t.csv", "--format", "json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["n_points"] == 2 and data["written"] == [str(tmp_path / "t.csv")]


# --------------------------------------------------------------------------- regenerate --force


def test_regenerate_refuses_to_overwrite_a_changed_file_without_force(tmp_path):
    listing = tmp_path / "schedules.yaml"
    listing.write_text(f"schedules:\n  one:\n    case: {CASE.as_posix()}\n")
    first = _invoke("regenerate", listing, "-q")
    assert first.exit_code == 0, first.output  # nothing existed: no overwrite, no --force
    csv = tmp_path / "one" / "schedule.csv"
    fresh = csv.read_bytes()
    assert _invoke("regenerate", listing, "--check").exit_code == 0
    csv.write_bytes(fresh.replace(b"wind_speed", b"WIND_SPEED"))
    changed = csv.read_bytes()
    refused = _invoke("regenerate", listing)
    assert refused.exit_code == 2 and refused.stderr.startswith("error: ")
    assert "--force" in refused.stderr and "schedule.csv" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    assert csv.read_bytes() == changed  # nothing written
    assert _invoke("regenerate", listing, "--check").exit_code == 1
    forced = _invoke("regenerate", listing, "--force", "--format", "json", "-q")
    assert forced.exit_code == 0, forced.output
    assert json.loads(forced.stdout)["written"] == [str(csv)]
    assert csv.read_bytes() == fresh
    assert _invoke("regenerate", listing, "--check").exit_code == 0


# --------------------------------------------------------------------------- check -q

SCHEDULES = EXAMPLE_DIR.parents[1] / "schedules"


def test_check_quiet_prints_only_failing_files():
    passing, failing = SCHEDULES / "iea15_quickstart" / "DISCON.IN", \
        SCHEDULES / "iea15_rosco" / "DISCON.IN"
    loud = _invoke("check", passing, failing)
    quiet = _invoke("check", passing, failing, "-q")
    assert loud.exit_code == quiet.exit_code == 1  # iea15_rosco declares unstable points
    assert str(passing) in loud.stdout and str(passing) not in quiet.stdout
    assert str(failing) in quiet.stdout and "FAIL" in quiet.stdout
    alone = _invoke("check", passing, "-q")
    assert alone.exit_code == 0 and alone.stdout == ""
