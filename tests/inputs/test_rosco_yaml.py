"""ROSCO tuning YAML + OpenFAST model (read with openfast-io): ROSCO 2.10.6's IEA-15 UMaineSemi
example against OpenFAST's own linearization of that model, ROSCO's own DISCON.IN and
toolbox schema, and the published numbers of docs/method.md §8."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

import openfast_io  # noqa: F401,E402  (a test dependency: missing is a failure)
import moorpy  # noqa: F401,E402  (a test dependency: missing is a failure)

from fowt_tune.inputs.case import SCHEMA, load_case  # noqa: E402
from fowt_tune.cli.main import main  # noqa: E402
from fowt_tune.inputs.errors import InputError  # noqa: E402
from fowt_tune.inputs import rosco_yaml  # noqa: E402
from fowt_tune.inputs.openfast_model import (linearization_check,  # noqa: E402
                                             read_openfast_model)

from tests.conftest import IEA15, ROOT, rosco_examples  # noqa: E402

MODEL = Path("Test_Cases/IEA-15-240-RWT/IEA-15-240-RWT-UMaineSemi")


def _rosco_root():
    return rosco_examples(*MODEL.parts)


@pytest.fixture(scope="module")
def folder():
    return _rosco_root()


@pytest.fixture(scope="module")
def tuning_yaml(folder):
    return folder / "IEA-15-240-RWT-UMaineSemi_ROSCO.yaml"


@pytest.fixture(scope="module")
def model(folder):
    return read_openfast_model(folder / "IEA-15-240-RWT-UMaineSemi.fst")


@pytest.fixture(scope="module")
def rosco_case(tuning_yaml):
    return rosco_yaml.read_rosco_tuning(tuning_yaml)


def test_platform_matches_openfast_linearization(model, folder):
    files = sorted((folder / "linearizations").glob("*.lin"))
    check = linearization_check(model, files)
    assert check.files == 20 and check.wind_speed.tolist() == list(range(5, 25))
    # OpenFAST's platform-pitch mode (eigenvalue of the full A: structure, radiation
    # states, mooring, aerodynamics) vs sqrt(K_t/J_t) of the derived parameters
    assert 0.21 < check.median_frequency < 0.24
    assert abs(check.derived_frequency / check.median_frequency - 1) < 0.05
    assert np.all(abs(check.derived_frequency / check.frequency - 1) < 0.13)
    # above 16 m/s the aerodynamic coupling is weakest: within 2.5 % (the derived mode is
    # the rigid surge-pitch one; OpenFAST's flexible tower lowers its frequency a little)
    high = check.wind_speed >= 16
    assert np.all(abs(check.derived_frequency / check.frequency[high] - 1) < 0.025)


def test_platform_matches_published_numbers(model):
    # docs/method.md §8 (independent derivation): J_t = 4.387e10 + 1.2466e10 (zero-frequency
    # added mass), K_t = 2.194e9 + 2.98e8 + 2.59e8, nu_plt = 0.221 rad/s
    p, d = model.platform, model.details
    assert p["pitch_inertia"].value == pytest.approx(IEA15["J_t"], rel=0.05)
    assert p["pitch_stiffness"].value == pytest.approx(IEA15["K_t"], rel=0.05)
    assert model.pitch_frequency == pytest.approx(0.221, rel=0.05)
    assert d["structure_pitch_inertia"].value == pytest.approx(4.387e10, rel=0.01)
    assert d["added_mass_zero_frequency"].value == pytest.approx(1.2466e10, rel=1e-3)
    assert d["hydrostatic_stiffness"].value == pytest.approx(2.194e9, rel=1e-3)
    assert d["gravity_stiffness"].value == pytest.approx(2.98e8, rel=0.05)
    assert d["mooring_stiffness"].value == pytest.approx(2.59e8, rel=0.01)
    # the zero- and infinite-frequency limits bracket nothing wrongly: A(0) > A(inf) here
    assert d["added_mass_zero_frequency"].value > d["added_mass_infinite_frequency"].value
    # radiation damping is negligible (method.md: ~3e4 N m s/rad about the water line):
    # in the surge-pitch mode a ten-thousandth of critical
    critical = 2.0 * np.sqrt(p["pitch_stiffness"].value * p["pitch_inertia"].value)
    assert 0.0 < p["pitch_damping"].value < 1e-4 * critical


def test_turbine_matches_rosco_discon(model, rosco_case, folder):
    from fowt_tune.readers.discon import read_discon

    theirs = read_discon(folder / "IEA-15-240-RWT-UMaineSemi_DISCON.IN")  # ROSCO's own file
    t = rosco_case.data["turbine"]
    assert t["rotor_inertia"] == pytest.approx(theirs["WE_Jtot"], rel=1e-9)
    assert t["gearbox_ratio"] == theirs["WE_GearboxRatio"]
    assert t["rotor_radius"] == pytest.approx(theirs["WE_BladeRadius"], rel=1e-9)
    assert t["air_density"] == pytest.approx(theirs["WE_RhoAir"], rel=1e-9)
    assert t["rated_power"] == theirs["VS_RtPwr"]
    rated_torque = t["rated_power"] / (t["generator_efficiency"] * t["rated_rotor_speed"]
                                       * t["gearbox_ratio"])
    assert rated_torque == pytest.approx(theirs["VS_RtTq"], rel=1e-5)
    # the IEA-15 hub height, 150 m above the water line, measured from the point the
    # platform-pitch mode rotates about (a few metres below it)
    below = -model.details["pitch_rotation_point"].value
    assert 2.0 < below < 10.0
    assert t["hub_height"] == pytest.approx(150.0 + below, abs=1e-3)
    # ElastoDyn's blades + hub by integration (method.md §8: ~3.50e8; ROSCO's yaml quotes
    # an older ElastoDyn .sum value, 3.106e8)
    assert model.details["rotor_inertia_blades_hub"].value == pytest.approx(3.50e8, rel=0.01)


def test_mapping_table_covers_rosco_schema_and_our_fields():
    import rosco.toolbox.inputs as toolbox_inputs

    schema_file = Path(toolbox_inputs.__file__).parent / "toolbox_schema.yaml"
    schema = yaml.safe_load(schema_file.read_text())["properties"]
    known = {r.key for r in rosco_yaml.MAPPING}
    for section in ("path_params", "turbine_params", "controller_params"):
        for key in schema[section]["properties"]:
            dotted = f"{section}.{key}"
            assert dotted in known or (section == "controller_params"
                                       and key in rosco_yaml.ROSCO_ONLY), dotted
    fields = {f"{s}.{k}" for s in SCHEMA for k in SCHEMA[s]}
    fields |= {f"cp_surface_options.{k}" for k in ("wind_speeds", "tsr_operational",
                                                    "min_rotor_speed")}
    for rule in rosco_yaml.MAPPING:
        if rule.target and not rule.target.startswith("("):
            for target in rule.target.split(", "):
                assert target in fields or target in ("cp_surface", "performance_file"), rule
    doc = (ROOT / "docs" / "rosco-yaml.md").read_text()
    assert rosco_yaml.describe_mapping() in doc


def test_unused_keys_become_notes(tmp_path, tuning_yaml, rosco_case):
    notes = " | ".join(rosco_case.notes)
    assert "ptfm_freq = 0.213" in notes
    # used now: mapped, or passed to ROSCO's toolbox rules (fowt_tune.tuning.rosco_defaults)
    for key in ("omega_pc", "zeta_pc", "rated_power", "Fl_Mode", "PS_Mode", "ps_percent",
                "twr_freq", "F_LPFType", "vs_minspd", "zeta_vs", "omega_vs"):
        assert f"{key} =" not in notes, key
    assert rosco_case.data["rosco_options"]["twr_freq"] == 3.355
    data = yaml.safe_load(tuning_yaml.read_text())
    data["controller_params"]["made_up_key"] = 1
    data["extra_section"] = {}
    data["path_params"]["FAST_directory"] = str(tuning_yaml.parent)
    data["path_params"]["rotor_performance_filename"] = str(
        (tuning_yaml.parent / data["path_params"]["rotor_performance_filename"]).resolve())
    other = tmp_path / "other_ROSCO.yaml"
    other.write_text(yaml.safe_dump(data))
    notes = rosco_yaml.read_rosco_tuning(other).notes
    assert any("made_up_key = 1: not known to fowt-tune" in n for n in notes)
    assert any("'extra_section' is not a ROSCO tuning section" in n for n in notes)


def test_control_mapping(rosco_case):
    c = rosco_case.data["control"]
    assert c == {"nu_rot": 0.2, "zeta_rot": 1.0}  # omega_pc, zeta_pc; Fl_Mode 2 -> default
    # vs_minspd = 0.5236 rad/s: TSR 0.5236·120.97/v exceeds the Cp table's 14.5 below
    # 4.37 m/s, so the whole-m/s operating points start at 5 m/s
    assert rosco_case.data["cp_surface_options"] == {
        "tsr_operational": 9.0, "min_rotor_speed": 0.523598775,
        "wind_speeds": [float(v) for v in range(5, 26)]}


def test_kp_float_and_schedules(tmp_path, tuning_yaml):
    from fowt_tune.core.convention import to_rosco

    data = yaml.safe_load(tuning_yaml.read_text())
    data["path_params"]["FAST_directory"] = str(tuning_yaml.parent)
    data["path_params"]["rotor_performance_filename"] = str(
        (tuning_yaml.parent / data["path_params"]["rotor_performance_filename"]).resolve())
    cp = data["controller_params"]
    cp.update(U_pc=[12, 18, 24], omega_pc=[0.2, 0.25, 0.3], zeta_pc=[1.0, 0.9, 0.8],
              Kp_float=[-9.0, -8.0], U_Fl=[12, 20])
    path = tmp_path / "t_ROSCO.yaml"
    path.write_text(yaml.safe_dump(data))
    control = rosco_yaml.read_rosco_tuning(path).data["control"]
    assert control["nu_rot"] == {"wind_speed": [12.0, 18.0, 24.0], "value": [0.2, 0.25, 0.3]}
    assert control["k_beta_strategy"] == "value"
    k_beta = control["k_beta"]["value"]
    assert [float(to_rosco(0, 0, k)[2]) for k in k_beta] == [-9.0, -8.0]  # round trip
    cp.update(Fl_Mode=0)
    path.write_text(yaml.safe_dump(data))
    assert rosco_yaml.read_rosco_tuning(path).data["control"]["k_beta_strategy"] == "none"


def test_case_values_override_the_model(tmp_path, tuning_yaml):
    case_file = tmp_path / "case.yaml"
    case_file.write_text(f"rosco_tuning: {tuning_yaml}\nplatform:\n  pitch_stiffness: 3.0e9\n"
                         "control:\n  zeta_plt: 0.1\n")
    case = load_case(case_file)
    assert case.platform.pitch_stiffness == 3.0e9 and case.control.zeta_plt == 0.1
    assert case.platform.pitch_inertia == pytest.approx(IEA15["J_t"], rel=0.05)
    assert case.turbine.rotor_inertia == pytest.approx(IEA15["J_r"], rel=1e-6)
    assert case.source_kind == "cp_surface" and case.source.name == "Cp_Ct_Cq.IEA15MW.txt"
    assert case.notes and all(isinstance(n, str) for n in case.notes)


def test_schedule_on_rosco_yaml_loads_in_rosco(tmp_path, tuning_yaml):
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.runner import run_rosco

    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["schedule", str(tuning_yaml), "-o", str(out),
                                         "--allow", "unstable", "--allow", "damping_below_target"])
    assert result.exit_code == 0, result.output
    assert "note: IEA-15-240-RWT-UMaineSemi_ROSCO.yaml: controller_params.ptfm_freq" in \
        result.stderr
    disc = read_discon(out / "DISCON.IN")
    assert disc["WE_Jtot"] == pytest.approx(3.12456e8, rel=1e-6)
    angles = sorted(disc["PC_GS_angles"])
    run = run_rosco(out / "DISCON.IN", steps=120, wind_speed=16.0,
                    pitch=float(angles[len(angles) // 2]))
    assert not run.crashed, run.output[-2000:]
    assert run.avi_fail == 0 and run.warnings == [], (run.messages, run.warnings)
    assert np.all(np.isfinite(run.pitch))
    check = CliRunner().invoke(main, ["check", str(out / "DISCON.IN"), "--case",
                                      str(tuning_yaml), "--format", "json"])
    assert check.exit_code in (0, 1), check.output
    import json

    rows = json.loads(check.stdout)["closed_loop"]
    assert rows and len(rows) == len(disc["PC_GS_angles"])


def test_an_unstable_point_no_k_beta_fixes_is_named_with_the_settings_that_do(tuning_yaml):
    """ROSCO's yaml with the paper's strategy (zeta, the paper's PI law) is unstable on the
    loop of its file from 11 m/s to 17-18 m/s for every k_beta: an independent scan of
    k_beta over ±2000 s finds no stable loop there. The finding says so and names the two
    settings; with both, every point but the first above rated is stable."""
    from fowt_tune.core.rosco_loop import build_loop, loop_modes
    from fowt_tune.tuning.inputs import analysis_inputs
    from fowt_tune.tuning.rosco_parameters import loop_settings
    from fowt_tune.tuning.schedule import tune

    res = tune(load_case(tuning_yaml, {"control.k_beta_strategy": "zeta"}))
    f = res.frame
    unstable = next(d for d in res.diagnostics if d.code == "unstable")
    above = f.above_rated.to_numpy()
    hopeless = np.isnan(f.k_beta_stable_min.to_numpy()) & above
    assert hopeless.sum() >= 7 and (hopeless == (~f.stable.to_numpy() & above)).all()
    hopeless_speeds = f.wind_speed.to_numpy()[hopeless]
    # every operating point from 11 m/s to the last hopeless one: printed as one range
    assert hopeless_speeds[0] == 11 and np.all(np.diff(hopeless_speeds) == 1)
    speeds = f"11\u2013{hopeless_speeds[-1]:g}"
    assert (f"at {speeds} m/s no k_beta is stable with these PI gains and filters "
            "(k_beta_strategy: recommended designs the floating-feedback filter for this "
            "loop; control.speed_pi: filtered places") in unstable.message
    rows = np.flatnonzero(hopeless)
    plant = analysis_inputs(res.case).plant.take(0).take(rows)
    loop = build_loop(plant, f.k_P.to_numpy()[rows], f.k_I.to_numpy()[rows], 0.0,
                      settings=loop_settings(res.discon))
    ks = np.linspace(-2000.0, 2000.0, 4001)
    modes = loop_modes(loop.A[:, None] + ks[:, None, None] * (loop.b_k[:, None, :, None]
                                                              * loop.c_k))
    assert not modes.stable.any()
    fixed = tune(load_case(tuning_yaml, {"control.k_beta_strategy": "recommended",
                                         "control.speed_pi": "filtered"}))
    # with both settings every point from 12 m/s is stable; 11 m/s, 0.26 m/s above ROSCO's
    # rated 10.74 m/s, is not: the platform pitches about its rotation point 5.5 m below
    # the water line (the longer lever arm of the thrust, as OpenFAST's linearized mode
    # shape has it) and no k_beta stabilises it there
    errors = [d for d in fixed.diagnostics if d.severity == "error"]
    assert {d.code for d in errors} <= {"unstable", "damping_below_target"}
    assert all(d.wind_speeds == (11.0,) for d in errors)
    assert fixed.frame.stable.to_numpy()[fixed.frame.wind_speed.to_numpy() >= 12].all()


def test_init_writes_a_complete_case(tmp_path, tuning_yaml):
    out = tmp_path / "case.yaml"
    result = CliRunner().invoke(main, ["init", str(tuning_yaml), "-o", str(out)])
    assert result.exit_code == 0, result.output
    text = out.read_text()
    for section in ("turbine", "platform", "control"):
        for key in SCHEMA[section]:
            assert f"  {key}:" in text or f"  # {key}:" in text, (section, key)
    assert "platform-pitch mode" in text and "vs the median" in text
    assert "# note: IEA-15-240-RWT-UMaineSemi_ROSCO.yaml: controller_params.ptfm_freq" in text
    case = load_case(out)
    derived = load_case(tuning_yaml)
    for name in ("pitch_inertia", "pitch_stiffness", "pitch_damping"):
        assert getattr(case.platform, name) == getattr(derived.platform, name)
    assert case.turbine == derived.turbine and case.control == derived.control
    again = CliRunner().invoke(main, ["init", str(tuning_yaml), "-o", str(out)])
    assert again.exit_code == 2 and again.stderr.startswith("error: ") and \
        "--force" in again.stderr


def test_init_old_dash_o_writes_what_output_writes(tmp_path, tuning_yaml):
    """``-o FILE`` (old spelling, hidden) and ``--output FILE`` give the same case file; with
    --format json the file is listed."""
    import json

    new = CliRunner().invoke(main, ["init", str(tuning_yaml), "--output",
                                    str(tmp_path / "new.yaml"), "--no-lin", "--format", "json"])
    old = CliRunner().invoke(main, ["init", str(tuning_yaml), "-o", str(tmp_path / "old.yaml"),
                                    "--no-lin"])
    assert new.exit_code == old.exit_code == 0, new.output + old.output
    assert (tmp_path / "new.yaml").read_text() == (tmp_path / "old.yaml").read_text()
    assert json.loads(new.stdout)["written"] == [str(tmp_path / "new.yaml")]


def test_bad_model_is_one_error_line(tmp_path, tuning_yaml):
    data = yaml.safe_load(tuning_yaml.read_text())
    data["path_params"]["FAST_directory"] = str(tmp_path)
    bad = tmp_path / "bad_ROSCO.yaml"
    bad.write_text(yaml.safe_dump(data))
    result = CliRunner().invoke(main, ["init", str(bad), "-o", str(tmp_path / "c.yaml")])
    assert result.exit_code == 2 and result.stderr.startswith("error: ")
    assert "IEA-15-240-RWT-UMaineSemi.fst" in result.stderr and "not found" in result.stderr
    assert not (tmp_path / "c.yaml").exists()
    with pytest.raises(InputError, match="no 'path_params'"):
        rosco_yaml.read_rosco_tuning(_write(tmp_path / "x.yaml", "turbine_params: {}\n"))


def test_missing_openfast_io_names_the_extra(tmp_path, monkeypatch, folder):
    import sys

    from fowt_tune.inputs import openfast_model
    from fowt_tune.readers import openfast_model as model_reader

    monkeypatch.setitem(sys.modules, "openfast_io.FAST_reader", None)
    monkeypatch.setattr(model_reader, "_READER", None)  # not imported yet
    with pytest.raises(InputError) as err:
        openfast_model.read_openfast_model(folder / "IEA-15-240-RWT-UMaineSemi.fst")
    assert 'pip install "fowt-tune[openfast]"' in str(err.value)
    assert "openfast-io" in str(err.value)


def test_platform_pitch_mode_closed_form(one_lin):
    from dataclasses import replace

    from fowt_tune.inputs.openfast_model import platform_pitch_mode

    # a 1-DOF oscillator written into a real file's structure: phi'' = -K/J phi - D/J phi'
    J, K, D = 5.6e10, 2.75e9, 3.0e9
    x = replace(one_lin.x, description=["ED Platform pitch tilt rotation DOF, rad",
                                        "ED First time derivative of Platform pitch tilt "
                                        "rotation DOF, rad/s"],
                op=np.zeros(2), rotating=np.zeros(2, bool), derivative_order=np.ones(2, int))
    A = np.array([[0.0, 1.0], [-K / J, -D / J]])
    nu, zeta = platform_pitch_mode(replace(one_lin, x=x, A=A))
    assert nu == pytest.approx(math.sqrt(K / J), rel=1e-12)
    assert zeta == pytest.approx(D / (2 * math.sqrt(K * J)), rel=1e-12)


@pytest.fixture(scope="module")
def one_lin(folder):
    from fowt_tune.readers.openfast_lin import read_lin_file

    return read_lin_file(folder / "linearizations" / "lin_00.1.lin")


def _write(path, text):
    path.write_text(text)
    return path


def test_diff_discon(tmp_path, folder):
    from fowt_tune.rosco.diff import diff_discon

    src = folder / "IEA-15-240-RWT-UMaineSemi_DISCON.IN"
    assert diff_discon(src, src) == []
    text = src.read_text().replace("312456272.00000     ! WE_Jtot", "3.2e8     ! WE_Jtot")
    other = _write(tmp_path / "DISCON.IN", text)
    diffs = diff_discon(src, other)
    assert [(d.name, d.a, d.b, d.reason) for d in diffs] == [
        ("WE_Jtot", 312456272.0, 3.2e8, "value")]


def test_lin_reader_without_openfast_io_names_the_extra(monkeypatch, folder):
    import sys

    from fowt_tune.readers.openfast_lin import read_lin_file

    monkeypatch.setitem(sys.modules, "openfast_io.FAST_linearization_reader", None)
    with pytest.raises(InputError, match=r'pip install "fowt-tune\[openfast\]"'):
        read_lin_file(folder / "linearizations" / "lin_00.1.lin")


def test_pitch_rotation_point_matches_openfast_mode_shape(model, folder):
    """The platform pitches about the point its surge-pitch mode rotates about: OpenFAST's
    own linearized platform-pitch mode (full A matrix) has surge/pitch = 5.5-6.2 m above
    16 m/s, where the rotor couples least, and the derived rotation point gives 5.55 m."""
    from fowt_tune.inputs.openfast_model import PLATFORM_PITCH_STATE
    from fowt_tune.readers.openfast_lin import read_lin_file

    derived = -model.details["pitch_rotation_point"].value
    ratios = []
    for k in range(11, 20):  # 16 ... 24 m/s
        lin = read_lin_file(folder / "linearizations" / f"lin_{k:02d}.1.lin")
        names = lin.x.description
        pitch = next(i for i, d in enumerate(names)
                     if PLATFORM_PITCH_STATE in d.lower() and "derivative" not in d.lower())
        surge = next(i for i, d in enumerate(names)
                     if "surge" in d.lower() and "derivative" not in d.lower())
        positions = [i for i, d in enumerate(names)
                     if d.startswith("ED ") and "derivative" not in d.lower()]
        values, vectors = np.linalg.eig(lin.A)
        osc = np.flatnonzero(values.imag > 1e-9)
        share = (np.abs(vectors[pitch, osc])
                 / np.linalg.norm(vectors[np.ix_(positions, osc)], axis=0))
        n = osc[int(np.argmax(share))]
        ratios.append((vectors[surge, n] / vectors[pitch, n]).real)
    ratios = np.array(ratios)
    assert np.all(ratios / derived > 0.9) and np.all(ratios / derived < 1.15), ratios


def test_discon_pass_through_is_applied_as_the_toolbox_does(tmp_path, tuning_yaml):
    """controller_params.DISCON overrides the toolbox values in DISCON.IN (ROSCO's
    DISCON_dict applies it last); fowt-tune's tuned blocks still replace what it gives
    for them, and a name ROSCO 2.10 does not read is not written."""
    from fowt_tune.readers.discon import read_discon

    data = yaml.safe_load(tuning_yaml.read_text())
    data["path_params"]["FAST_directory"] = str(tuning_yaml.parent)
    data["path_params"]["rotor_performance_filename"] = str(
        (tuning_yaml.parent / data["path_params"]["rotor_performance_filename"]).resolve())
    speeds = [3.0, 10.0, 25.0]
    data["controller_params"]["DISCON"] = {
        "PS_BldPitchMin_N": 3, "PS_WindSpeeds": speeds, "PS_BldPitchMin": [0.01, 0.02, 0.2],
        "SU_StartTime": 123.0, "Fl_Kp": [-1.0], "VS_PwrFiltF": 0.314}
    path = tmp_path / "p_ROSCO.yaml"
    path.write_text(yaml.safe_dump(data))
    notes = " ".join(rosco_yaml.read_rosco_tuning(path).notes)
    assert "controller_params.DISCON: 6 values passed through" in notes
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["schedule", str(path), "-o", str(out), "--allow",
                                       "unstable", "--allow", "damping_below_target"])
    assert result.exit_code in (0, 1), result.output
    disc = read_discon(out / "DISCON.IN")
    assert disc["PS_BldPitchMin_N"] == 3 and list(disc["PS_WindSpeeds"]) == speeds
    assert list(disc["PS_BldPitchMin"]) == [0.01, 0.02, 0.2]
    assert disc["SU_StartTime"] == 123.0
    assert list(disc["Fl_Kp"]) != [-1.0]  # fowt-tune's own floating feedback
    assert "VS_PwrFiltF" not in (out / "DISCON.IN").read_text()


def test_rosco_s_yaml_passes_with_the_defaults_and_says_why_11_m_s_is_low(tuning_yaml):
    """`schedule X_ROSCO.yaml` with the defaults (strategy recommended): no error; the one
    point below the default damping floor is 11 m/s, just above rated, and docs/rosco-yaml.md
    says why. An independent scan of k_beta (3001 values, the file's loop, the same rotor
    floors) finds the same best damping there: below 0.05 with the YAML's second-order
    1.008 rad/s speed low-pass, above 0.12 with a first-order 1.58 rad/s one. The filter of
    the high-wind points (0.1821 rad/s, damping 1; the design before the worst-point rule)
    leaves no stable k_beta at all at 11 m/s: the failure issue 33 found."""
    from fowt_tune.core.rosco_loop import build_loop, loop_modes
    from fowt_tune.tuning.inputs import analysis_inputs
    from fowt_tune.tuning.rosco_parameters import loop_settings
    from fowt_tune.tuning.schedule import speed_pi, tune

    res = tune(load_case(tuning_yaml))
    assert res.case.control.k_beta_strategy == "recommended"
    assert not [d for d in res.diagnostics if d.severity == "error"]
    low = [d for d in res.diagnostics if d.code == "damping_below_default_floor"]
    assert [d.wind_speeds for d in low] == [(11.0,)]
    f = res.frame
    # the README's sentence on this yaml: the target band, and the low point's damping
    readme = (ROOT / "README.md").read_text()
    said = re.search(r"ζ_plt 0\.25 at (\d+)–(\d+) m/s, the best reachable\s+elsewhere, and a "
                     r"warning at (\d+) m/s, just above rated \(ζ_plt (0\.\d+)\)", readme)
    assert said, "README: the UMaineSemi sentence moved"
    lo, hi, at, value = (float(x) for x in said.groups())
    above = f[f.above_rated.to_numpy()]
    hit = np.isclose(above.zeta_plt_coupled, 0.25, atol=1e-3)
    assert list(above.wind_speed[hit]) == list(np.arange(lo, hi + 1))
    assert round(float(above.zeta_plt_coupled[above.wind_speed == at].iloc[0]), 3) == value
    i = int(np.flatnonzero(f.above_rated.to_numpy())[0])
    assert f.wind_speed[i] == 11.0 and f.pitch[i] < np.radians(4)  # 3.5 deg: near rated
    plant = analysis_inputs(res.case).plant.take(0).take([i])
    settings = loop_settings(res.discon)
    ks = np.linspace(-50.0, 250.0, 3001)

    def best(s, floors=True, pi="paper", nu_rot=0.2):
        k_P, k_I = speed_pi(plant, np.array([1.0]), np.array([nu_rot]), pi, s)
        loop = build_loop(plant, np.repeat(k_P, ks.size), np.repeat(k_I, ks.size), ks,
                          settings=s)
        modes = loop_modes(loop.A)
        ok = np.max(np.linalg.eigvals(loop.A).real, axis=-1) < -1e-6
        if floors:
            ok &= (modes.zeta_rot >= 0.7) & (modes.nu_rot >= 0.08)
        return float(np.max(np.where(ok, modes.zeta_plt, -np.inf))), int(ok.sum())

    reach, _ = best(settings)
    assert settings.F_LPFType == 2 and settings.F_LPFCornerFreq == pytest.approx(4.0324 / 4)
    assert reach < 0.05
    # the design aims 0.01 below the best it finds (strategy recommended): the scan agrees
    assert f.zeta_plt_coupled[i] == pytest.approx(reach - 0.01, abs=2e-3)
    first_order, _ = best(settings.replace(F_LPFType=1, F_LPFCornerFreq=1.5834))
    assert first_order > 0.12
    _, n_stable = best(settings.replace(F_FlCornerFreq=(0.1821, 1.0)), floors=False)
    assert n_stable == 0
    # the finding's next step, for a case already on `recommended`: the speed PI placed on
    # the filtered loop, or a slower PI, lets a k_beta of the same loop reach the floor
    (message,) = [d.message for d in low]
    assert "control.speed_pi: filtered or a slower PI (nu_rot)" in message
    assert "k_beta_strategy: recommended designs" not in message
    assert best(settings, pi="filtered")[0] > 0.05 and best(settings, nu_rot=0.15)[0] > 0.05
