"""The OpenFAST engine without running OpenFAST: run folders written with openfast-io (read
back with openfast-io's own reader), TurbSim inputs, the DISCON.IN copy, and .outb parsing
checked against OpenFAST's own text output of the same run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import openfast_io  # noqa: F401,E402  (a test dependency: missing is a failure)
import rosco  # noqa: F401,E402  (a test dependency: missing is a failure)

from fowt_tune.readers.discon import read_discon  # noqa: E402
from fowt_tune.rosco.runner import library_path  # noqa: E402
from fowt_tune.inputs.errors import InputError  # noqa: E402
from fowt_tune.simulate.environment import parse_waves, parse_wind  # noqa: E402
from fowt_tune.simulate.openfast import find_openfast  # noqa: E402
from fowt_tune.simulate.openfast_deck import (InitialState, parse_openfast_wind,  # noqa: E402
                                              prepare_run, rosco_example_model)
from fowt_tune.readers.openfast_output import read_outb  # noqa: E402
from tests.conftest import read_deck_back  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"
ROOT = Path(__file__).resolve().parents[2]
TUNING = ROOT / "schedules" / "iea15_coupled_0.25" / "DISCON.IN"




@pytest.fixture(scope="module")
def steady_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("run") / "steady"
    initial = InitialState(rotor_speed=0.79168, pitch=math.radians(10.0),
                           phi=math.radians(3.5))
    run = prepare_run(rosco_example_model(), folder, TUNING, wind=parse_wind("14"),
                      waves=parse_waves("jonswap:2.5,9.5,2.2,seed=7"), duration=60.0,
                      dt=0.02, dt_out=0.1, initial=initial, minimal_outputs=True)
    return run, read_deck_back(run.fst)


def test_written_model_has_the_run_settings(steady_run):
    run, vt = steady_run
    fst = vt["Fst"]
    assert (fst["TMax"], fst["DT"], fst["OutFileFmt"], float(fst["DT_Out"])) == (
        60.0, 0.02, 2, 0.1)
    ifw = vt["InflowWind"]
    assert (ifw["WindType"], ifw["HWindSpeed"]) == (1, 14.0)
    ss = vt["SeaState"]
    assert (ss["WaveMod"], ss["WaveHs"], ss["WaveTp"], ss["WaveSeed1"]) == (2, 2.5, 9.5, 7)
    assert float(ss["WavePkShp"]) == 2.2
    assert ss["WaveTMax"] >= 60.0
    sd = vt["ServoDyn"]
    assert Path(sd["DLL_FileName"]) == library_path().resolve()
    assert Path(sd["DLL_InFile"]) == run.discon
    ed = vt["ElastoDyn"]
    assert [ed[f"BlPitch{k}"] for k in (1, 2, 3)] == pytest.approx([10.0] * 3)
    assert ed["RotSpeed"] == pytest.approx(0.79168 * 30 / math.pi)    # 7.56 rpm
    assert ed["PtfmPitch"] == pytest.approx(3.5)
    for module, name in [("ElastoDyn", "PtfmPitch"), ("ElastoDyn", "TwrBsMyt"),
                         ("ElastoDyn", "RotThrust"), ("ServoDyn", "GenPwr")]:
        assert vt["outlist"][module][name] is True
    assert vt["outlist"]["ElastoDyn"]["Azimuth"] is False           # minimal outputs


def test_untouched_model_files_still_resolve(steady_run):
    run, vt = steady_run
    original = read_deck_back(rosco_example_model())
    # AeroDyn (copied), its airfoils (../IEA-15-240-RWT via the sibling link) and HydroDyn's
    # potential-flow data (HydroData symlink) read back identical to the installed model
    assert vt["AeroDyn"]["NumAFfiles"] == original["AeroDyn"]["NumAFfiles"] == 50
    assert vt["AeroDynBlade"]["BlChord"] == original["AeroDynBlade"]["BlChord"]
    assert vt["HydroDyn"]["PtfmRefzt"] == original["HydroDyn"]["PtfmRefzt"]
    potfile = Path(run.model_dir) / vt["HydroDyn"]["PotFile"][0].strip('"')
    assert potfile.with_suffix(".1").is_file()
    assert (run.model_dir / "HydroData").is_symlink()


def test_discon_copy_changes_only_perf_file_name(steady_run):
    run, _ = steady_run
    src = TUNING.read_text().splitlines()
    dst = run.discon.read_text().splitlines()
    changed = [i for i, (a, b) in enumerate(zip(src, dst)) if a != b]
    # committed files already name the Cp copy beside them: at most that one line changes
    assert len(src) == len(dst) and len(changed) <= 1
    copy = read_discon(run.discon)
    assert all(copy.parameters["PerfFileName"].line == i + 1 for i in changed)
    perf = run.discon.parent / copy["PerfFileName"]
    original = TUNING.parent / read_discon(TUNING)["PerfFileName"]
    assert perf.read_bytes() == original.read_bytes()


def test_turbulent_wind_points_inflowwind_at_the_field(tmp_path):
    bts = tmp_path / "field.bts"
    bts.write_bytes(b"\0" * 16)                # only its path is written, not read
    run = prepare_run(rosco_example_model(), tmp_path / "run", TUNING,
                      wind=parse_openfast_wind(f"file:{bts}"), duration=30.0)
    vt = read_deck_back(run.fst)
    assert vt["InflowWind"]["WindType"] == 3
    assert Path(vt["InflowWind"]["FileName_BTS"]) == bts.resolve()
    assert vt["SeaState"]["WaveMod"] == 0      # still water by default


def test_turbsim_input(tmp_path):
    from openfast_io.turbsim_util import TurbsimReader

    from fowt_tune.simulate.turbsim import TurbulentWind, write_turbsim_input

    wind = TurbulentWind(mean=13.0, category="B", seed=42, hub_height=150.0,
                         rotor_radius=120.97, duration=200.0)
    bts = write_turbsim_input(wind, tmp_path / "w.inp")
    assert bts == tmp_path / "w.bts"
    back = TurbsimReader()
    back.read_input_file(str(tmp_path / "w.inp"))
    assert int(back.RandSeed1) == 42
    assert float(back.URef) == 13.0 and float(back.HubHt) == float(back.RefHt) == 150.0
    assert back.TurbModel.strip('"') == "IECKAI" and back.IECturbc.strip('"') == "B"
    assert back.IEC_WindType.strip('"') == "NTM"
    # the grid covers the rotor diameter with a 10 % margin
    assert float(back.GridWidth) == float(back.GridHeight) == pytest.approx(2 * 1.1 * 120.97,
                                                                              abs=0.05)
    assert int(back.NumGrid_Y) == int(back.NumGrid_Z) == 15
    assert float(back.UsableTime) == 200.0
    # a grid that must reach 10 m (below a tower base at 15 m: AeroDyn's tower nodes need
    # wind) is 2·(150 − 10) m high, centred on the hub
    low = TurbulentWind(mean=13.0, category="B", seed=42, hub_height=150.0,
                        rotor_radius=120.97, duration=200.0, bottom=10.0)
    write_turbsim_input(low, tmp_path / "low.inp")
    back.read_input_file(str(tmp_path / "low.inp"))
    assert float(back.GridHeight) == pytest.approx(280.0)
    assert float(back.HubHt) - 0.5 * float(back.GridHeight) == pytest.approx(10.0)


def test_bad_inputs_are_user_errors(tmp_path):
    with pytest.raises(InputError, match="steps"):
        prepare_run(rosco_example_model(), tmp_path / "a", TUNING,
                    wind=parse_wind("steps:12@0,14@30"), duration=60.0)
    with pytest.raises(InputError, match="DISCON.IN not found"):
        prepare_run(rosco_example_model(), tmp_path / "b", tmp_path / "none.IN",
                    wind=parse_wind("14"), duration=60.0)


def test_missing_openfast_names_the_option(monkeypatch, tmp_path):
    monkeypatch.delenv("FOWT_TUNE_OPENFAST", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(InputError, match=r"--openfast PATH or set \$FOWT_TUNE_OPENFAST"):
        find_openfast()
    monkeypatch.setenv("FOWT_TUNE_OPENFAST", str(tmp_path / "nothing"))
    with pytest.raises(InputError, match=r"\$FOWT_TUNE_OPENFAST = .*nothing"):
        find_openfast()


def test_cli_without_openfast(monkeypatch, tmp_path):
    from click.testing import CliRunner

    from fowt_tune.cli.main import main

    monkeypatch.delenv("FOWT_TUNE_OPENFAST", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    res = CliRunner().invoke(main, ["simulate", str(ROOT / "examples/iea15_volturnus/case.yaml"),
                                    "--engine", "openfast", "--discon", str(TUNING),
                                    "--wind", "14", "-o", str(tmp_path / "x.csv")])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: OpenFAST not found")
    assert "--openfast" in lines[0] and "$FOWT_TUNE_OPENFAST" in lines[0]
    assert not list(tmp_path.iterdir())


def test_outb_matches_openfast_text_output():
    """The committed run wrote both formats: the binary read through openfast-io equals
    OpenFAST's own text table (ES10.3E2, 4 significant digits), converted to SI."""
    data = read_outb(DATA / "openfast_iea15_umainesemi_4s.outb")
    import gzip

    with gzip.open(DATA / "openfast_iea15_umainesemi_4s.out.gz", "rt") as f:
        text = f.read().splitlines()
    head = next(i for i, ln in enumerate(text) if ln.split()[:1] == ["Time"])
    names, units = text[head].split(), text[head + 1].split()
    table = np.loadtxt(text[head + 2:])
    col = {n: table[:, i] for i, n in enumerate(names)}
    assert units[names.index("PtfmPitch")] == "(deg)"
    assert units[names.index("TwrBsMyt")] == "(kN-m)"
    assert units[names.index("GenPwr")] == "(kW)"
    assert units[names.index("RotSpeed")] == "(rpm)"
    np.testing.assert_allclose(data["time"], col["Time"], atol=1e-9)
    assert data["time"].iloc[-1] == pytest.approx(4.0)
    for si, name, scale in [("phi", "PtfmPitch", math.pi / 180), ("pitch", "BldPitch1",
                             math.pi / 180), ("rotor_speed", "RotSpeed", math.pi / 30),
                            ("power", "GenPwr", 1e3), ("tower_base_moment", "TwrBsMyt", 1e3),
                            ("thrust", "RotThrust", 1e3)]:
        np.testing.assert_allclose(data[si], col[name] * scale, rtol=6e-4,
                                   atol=1e-6 * np.abs(col[name] * scale).max())
    # the run started from the initial conditions written to ElastoDyn
    assert math.degrees(data["phi"].iloc[0]) == pytest.approx(col["PtfmPitch"][0], abs=5e-3)


def _fake_openfast(tmp_path, body):
    exe = tmp_path / "fake_openfast"
    exe.write_text("#!/bin/sh\n" + body)
    exe.chmod(0o755)
    return exe


def test_failed_run_quotes_the_log_and_keeps_the_folder(steady_run, tmp_path):
    from fowt_tune.simulate.openfast import OpenFastError, run_openfast

    run, _ = steady_run
    exe = _fake_openfast(tmp_path, 'for i in $(seq 1 40); do echo "line $i"; done\n'
                                   'echo "FAST_Solution: Aborting OpenFAST."\nexit 1\n')
    with pytest.raises(OpenFastError) as info:
        run_openfast(exe, run)
    err = info.value
    assert "exit code 1" in str(err) and str(run.root) in str(err)
    tail = err.log.splitlines()
    assert len(tail) == 20 and tail[-1] == "FAST_Solution: Aborting OpenFAST."
    assert tail[0] == "line 22"
    assert run.root.is_dir() and run.fst.is_file()


def test_abort_message_with_exit_code_zero_is_a_failure(steady_run, tmp_path):
    from fowt_tune.simulate.openfast import OpenFastError, run_openfast

    run, _ = steady_run
    exe = _fake_openfast(tmp_path, 'echo "Aborting OpenFAST."\nexit 0\n')
    with pytest.raises(OpenFastError, match="exit code 0"):
        run_openfast(exe, run)


def test_non_finite_outputs_are_a_failure(steady_run):
    import pandas as pd

    from fowt_tune.simulate.openfast import OpenFastError, check_outputs

    run, _ = steady_run
    t = np.arange(0.0, 60.01, 0.1)
    data = pd.DataFrame({"time": t, "phi": np.where(t > 30.0, np.nan, 0.05)})
    with pytest.raises(OpenFastError, match=r"non-finite values in phi from t = 30.100 s"):
        check_outputs(data, run)
    with pytest.raises(OpenFastError, match="stopped at t = 30.000 s"):
        check_outputs(data[t <= 30.0 + 1e-9].fillna(0.0), run)
    check_outputs(data.fillna(0.0), run)        # complete and finite: no error


def test_turbsim_field_has_the_iec_turbulence(tmp_path):
    """Needs TurbSim ($FOWT_TUNE_TURBSIM or PATH). IEC 61400-1 ed. 3 NTM, category B:
    sigma_u = 0.14·(0.75·U + 5.6) = 2.254 m/s at U = 14 m/s; the hub-point series of a
    600 s field has that standard deviation within 15 % and the mean U within 3 %."""
    from fowt_tune.simulate.openfast import make_turbulent_field
    from fowt_tune.simulate.turbsim import find_turbsim

    if find_turbsim(required=False) is None:
        pytest.skip("TurbSim not found")
    from openfast_io.turbsim_file import TurbSimFile

    wind = parse_wind("kaimal:14,B,seed=5")
    bts = make_turbulent_field(rosco_example_model(), wind, 600.0, tmp_path, grid_points=5)
    ts = TurbSimFile(str(bts))
    iy, iz = len(ts["y"]) // 2, int(np.argmin(np.abs(ts["z"] - 150.0)))
    u = ts["u"][0, :, iy, iz]
    assert ts["z"][iz] == pytest.approx(150.0, abs=1.0)
    assert u.mean() == pytest.approx(14.0, rel=0.03)
    assert u.std() == pytest.approx(0.14 * (0.75 * 14.0 + 5.6), rel=0.15)
    # the same request reuses the field instead of running TurbSim again
    assert make_turbulent_field(rosco_example_model(), wind, 600.0, tmp_path,
                                grid_points=5) == bts


def test_cli_flies_several_tunings_with_a_stand_in_openfast(tmp_path):
    """The command's plumbing without OpenFAST: a stand-in executable 'writes' the committed
    4 s output; the table's rotor-speed mean equals OpenFAST's own text output's mean."""
    import gzip

    import pandas as pd
    from click.testing import CliRunner

    from fowt_tune.cli.main import main

    exe = _fake_openfast(tmp_path, f'cp "{DATA / "openfast_iea15_umainesemi_4s.outb"}" '
                                   '"${1%.fst}.outb"\necho "OpenFAST terminated normally."\n')
    shipped = rosco_example_model().parent / "IEA-15-240-RWT-UMaineSemi_DISCON.IN"
    res = CliRunner().invoke(main, [
        "simulate", str(ROOT / "examples/iea15_volturnus/case.yaml"), "--engine", "openfast",
        "--openfast", str(exe), "--discon", str(shipped), "--discon", str(TUNING), "--wind", "14",
        "-T", "4", "--dt-out", "0.1", "-o", str(tmp_path / "s.csv"),
        "--stats", str(tmp_path / "stats.csv"), "--jobs", "2"])
    assert res.exit_code == 0, res.output
    assert "platform pitch [deg]" in res.output
    with gzip.open(DATA / "openfast_iea15_umainesemi_4s.out.gz", "rt") as f:
        text = f.read().splitlines()
    head = next(i for i, ln in enumerate(text) if ln.split()[:1] == ["Time"])
    rpm = np.loadtxt(text[head + 2:])[:, text[head].split().index("RotSpeed")]
    stats = pd.read_csv(tmp_path / "stats.csv", index_col=[0, 1])
    labels = ["IEA-15-240-RWT-UMaineSemi_DISCON", "iea15_coupled_0.25"]
    assert list(stats.columns[:2]) == labels
    for label in labels:
        assert stats.loc[("rotor speed [rpm]", "mean"), label] == pytest.approx(rpm.mean(),
                                                                                rel=1e-3)
        series = pd.read_csv(tmp_path / f"s_{label}.csv")
        assert list(series.columns[:4]) == ["time", "phi", "rotor_speed", "pitch"]
        # each tuning flew in its own folder, with its own DISCON.IN copy
        disc = tmp_path / "s_runs" / label / "IEA-15-240-RWT-UMaineSemi" / "DISCON.IN"
        assert read_discon(disc)["PC_RefSpd"] > 0
    a = (tmp_path / "s_runs" / labels[1] / "IEA-15-240-RWT-UMaineSemi" / "DISCON.IN")
    assert a.read_text().splitlines()[:5] == TUNING.read_text().splitlines()[:5]


def test_cli_sweep_runs_on_a_cluster_and_resumes(tmp_path):
    """simulate --engine openfast --sweep with stand-in TurbSim and OpenFAST executables:
    one TurbSim field per (speed, seed), one flight per tuning, a summary row each; a rerun
    with the same --rundir resumes (no flight runs again) and gives the same table."""
    import pandas as pd
    from click.testing import CliRunner

    from fowt_tune.cli.main import main

    calls = tmp_path / "calls.txt"
    exe = _fake_openfast(tmp_path, f'echo run >> "{calls}"\n'
                                   f'cp "{DATA / "openfast_iea15_umainesemi_4s.outb"}" '
                                   '"${1%.fst}.outb"\n')
    turbsim = tmp_path / "fake_turbsim"
    turbsim.write_text(f'#!/bin/sh\necho field >> "{calls}"\necho bts > "${{1%.inp}}.bts"\n')
    turbsim.chmod(0o755)
    shipped = rosco_example_model().parent / "IEA-15-240-RWT-UMaineSemi_DISCON.IN"
    args = ["simulate", str(ROOT / "examples/iea15_volturnus/case.yaml"), "--engine",
            "openfast", "--openfast", str(exe), "--turbsim", str(turbsim), "--discon",
            str(shipped), "--compare", str(TUNING), "--sweep", "--wind-speeds", "13,15",
            "--seeds", "1", "-T", "4", "--dt-out", "0.1", "--jobs", "2",
            "--rundir", str(tmp_path / "runs"), "-o", str(tmp_path / "sweep.csv")]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    assert sorted(calls.read_text().split()) == ["field"] * 2 + ["run"] * 4
    table = pd.read_csv(tmp_path / "sweep.csv")
    assert len(table) == 4 and set(table.status) == {"ok"}
    assert sorted(set(table.wind_speed)) == [13.0, 15.0]
    out = read_outb(DATA / "openfast_iea15_umainesemi_4s.outb")
    kept = out[out.time >= 0.8]          # the default window leaves out a fifth of 4 s
    assert table.rotor_speed_mean.to_numpy() == pytest.approx([kept.rotor_speed.mean()] * 4)
    assert set(table.window_start) == {kept.time.iloc[0]}
    fields = sorted(p.name for p in (tmp_path / "runs" / "wind").glob("*.inp"))
    assert fields == ["kaimal_13_B_seed1_T4_n15_h280.inp", "kaimal_15_B_seed1_T4_n15_h280.inp"]
    again = CliRunner().invoke(main, args + ["--force"])
    assert again.exit_code == 0, again.output
    assert sorted(calls.read_text().split()) == ["field"] * 2 + ["run"] * 4
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "sweep.csv"), table)


def test_a_killed_turbsim_leaves_no_field_that_a_later_run_reuses(tmp_path):
    """TurbSim runs on a private stem; the field gets its reusable name only when complete
    (a kill mid-write once left a 0-byte .bts that the next flights read and failed on)."""
    from fowt_tune.simulate.executables import OpenFastError
    from fowt_tune.simulate.openfast import make_turbulent_field

    model = rosco_example_model()
    wind = parse_wind("kaimal:13,B,seed=4")
    folder = tmp_path / "wind"
    folder.mkdir()
    dies = tmp_path / "dies"
    dies.write_text('#!/bin/sh\nprintf half > "${1%.inp}.bts"\nexit 1\n')
    dies.chmod(0o755)
    with pytest.raises(OpenFastError):
        make_turbulent_field(model, wind, 4.0, folder, turbsim=dies)
    assert not (folder / "kaimal_13_B_seed4_T4_n15_h280.bts").exists()
    assert [p.read_text() for p in folder.glob("*.part*.bts")] == ["half"]  # kept, private
    works = tmp_path / "works"
    works.write_text('#!/bin/sh\nprintf field > "${1%.inp}.bts"\necho ok\n')
    works.chmod(0o755)
    bts = make_turbulent_field(model, wind, 4.0, folder, turbsim=works)
    assert bts.name == "kaimal_13_B_seed4_T4_n15_h280.bts" and bts.read_text() == "field"
    assert bts.with_suffix(".inp").is_file() and bts.with_suffix(".log").is_file()
    bts.write_text("")  # an empty field from an older crash is made again, not reused
    assert make_turbulent_field(model, wind, 4.0, folder, turbsim=works).read_text() == "field"
    bts.write_text("kept")  # a complete one is reused
    assert make_turbulent_field(model, wind, 4.0, folder, turbsim=dies).read_text() == "kept"


def test_extra_channels_are_switched_on_and_unknown_ones_refused(tmp_path):
    run = prepare_run(rosco_example_model(), tmp_path / "run", TUNING, wind=parse_wind("14"),
                      duration=10.0, minimal_outputs=True,
                      channels=[("ElastoDyn", "NcIMURAys"), ("SeaState", "Wave1Elev")])
    vt = read_deck_back(run.fst)
    assert vt["outlist"]["ElastoDyn"]["NcIMURAys"] is True
    assert vt["outlist"]["SeaState"]["Wave1Elev"] is True
    assert vt["outlist"]["ElastoDyn"]["Azimuth"] is False
    with pytest.raises(InputError, match="no output channel 'NoSuchChannel'"):
        prepare_run(rosco_example_model(), tmp_path / "a", TUNING, wind=parse_wind("14"),
                    duration=10.0, channels=[("ElastoDyn", "NoSuchChannel")])
    with pytest.raises(InputError, match="AeroDyn"):       # a file the run does not rewrite
        prepare_run(rosco_example_model(), tmp_path / "b", TUNING, wind=parse_wind("14"),
                    duration=10.0, channels=[("AeroDyn", "RtVAvgxh")])


def test_initial_deflections_come_from_the_linearization_and_reach_elastodyn(tmp_path):
    from fowt_tune.simulate.openfast_deck import initial_state_from_lin

    files = sorted((rosco_example_model().parent / "linearizations").glob("lin_11.*.lin"))
    plain = initial_state_from_lin(files)
    bent = initial_state_from_lin(files, deflections=True)
    assert plain.tower_fa is None and plain.oop_defl is None
    # the azimuth mean of the outputs' operating points, as ROSCO's own reader sees them
    from rosco.toolbox.linear.getMats import get_Mats

    mat, _ = get_Mats([str(f) for f in files], verbose=False)
    y_op = dict(zip(mat["DescOutput"], np.mean(np.asarray(mat["y_op"], float), axis=1)))
    assert bent.tower_fa == pytest.approx(y_op["ED TTDspFA, (m)"])
    assert bent.oop_defl == pytest.approx(y_op["ED OoPDefl1, (m)"])
    assert bent.ip_defl == pytest.approx(y_op["ED IPDefl1, (m)"])
    assert (bent.rotor_speed, bent.phi) == (plain.rotor_speed, plain.phi)
    run = prepare_run(rosco_example_model(), tmp_path / "run", TUNING, wind=parse_wind("16"),
                      duration=10.0, initial=bent)
    ed = read_deck_back(run.fst)["ElastoDyn"]
    assert float(ed["TTDspFA"]) == pytest.approx(bent.tower_fa)
    assert float(ed["OoPDefl"]) == pytest.approx(bent.oop_defl)
    assert float(ed["IPDefl"]) == pytest.approx(bent.ip_defl)
