"""Plausibility of derived quantities (issue 28 item 5): each field in range, the turbine they
describe together impossible. Refused with one line naming the field at fault; a platform
outside the band of semi-submersibles and spars gets a warning naming tension-leg platforms.
The limits scale with the turbine: a 5-MW spar and a 22-MW semi pass, unit slips of either
fail."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.inputs.case import load_case
from fowt_tune.inputs.limits import (INERTIA_CONSTANT, INERTIA_FACTOR, PLATFORM_FREQUENCY_BAND,
                                     REFERENCE_TIP_SPEED)
from fowt_tune.inputs.plausibility import platform_frequency_warning

from tests.inputs.case_files import DELETE, mutate, raises_input_error, write_case

RPM = math.pi / 30

#: Published reference turbines (their reports' values; nothing here is fowt-tune's):
#: NREL 5-MW on the OC3-Hywind spar (Jonkman et al. 2009, NREL/TP-500-38060; Jonkman 2010,
#: NREL/TP-500-47535: pitch 0.034 Hz) and IEA 22-MW (rated 7.06 rpm, R = 142 m,
#: rotor inertia about 5e8 kg·m² from its blades) on a semi with a 30-s pitch period.
NREL_5MW_OC3 = {
    "turbine": {"name": "NREL-5MW", "rotor_inertia": 4.04e7, "gearbox_ratio": 97.0,
                "hub_height": 90.0, "rated_rotor_speed": 12.1 * RPM, "rated_power": 5e6,
                "rotor_radius": 63.0, "generator_efficiency": 0.944, "rated_wind_speed": 11.4},
    "platform": {"name": "OC3-Hywind", "pitch_inertia": 2.0e10, "pitch_damping": 0.0,
                 "pitch_stiffness": 2.0e10 * (2 * math.pi * 0.034) ** 2},
}
IEA_22MW_SEMI = {
    "turbine": {"name": "IEA-22", "rotor_inertia": 5.0e8, "gearbox_ratio": 1.0,
                "hub_height": 170.0, "rated_rotor_speed": 7.06 * RPM, "rated_power": 22e6,
                "rotor_radius": 142.0, "rated_wind_speed": DELETE},
    "platform": {"name": "semi", "pitch_inertia": 1.2e11, "pitch_damping": 0.0,
                 "pitch_stiffness": 1.2e11 * (2 * math.pi / 30) ** 2},
}


def _refused(tmp_path, **sections):
    return raises_input_error(load_case, write_case(tmp_path, mutate(**sections)))


@pytest.mark.parametrize("turbine", [NREL_5MW_OC3, IEA_22MW_SEMI], ids=["5MW-spar", "22MW-semi"])
def test_other_reference_turbines_pass(tmp_path, turbine):
    case = load_case(write_case(tmp_path, mutate(**turbine)))
    assert platform_frequency_warning(case.platform) is None


@pytest.mark.parametrize("turbine", [NREL_5MW_OC3, IEA_22MW_SEMI], ids=["5MW-spar", "22MW-semi"])
def test_the_limits_scale_with_the_turbine(tmp_path, turbine):
    """The same unit slips are caught on each turbine, by its own size."""
    t, p = turbine["turbine"], turbine["platform"]
    slips = [({"turbine": {**t, "rated_rotor_speed": t["rated_rotor_speed"] / RPM}},
              "turbine.rated_rotor_speed", "rpm"),
             ({"turbine": {**t, "rotor_inertia": t["rotor_inertia"] / 1e3}},
              "turbine.rotor_inertia", "t·m²"),
             ({"platform": {**p, "pitch_inertia": p["pitch_inertia"] / 1e3}},
              "platform.pitch_inertia", "t·m²"),
             ({"platform": {**p, "pitch_stiffness": p["pitch_stiffness"] / 1e3}},
              "platform.pitch_stiffness", "kN·m/rad")]
    for i, (change, field, slip) in enumerate(slips):
        folder = tmp_path / str(i)
        folder.mkdir()
        error = _refused(folder, **{**turbine, **change})
        assert error.field == field and slip in error.message, error.message


def test_pitch_inertia_in_tonnes_is_refused_naming_the_field(tmp_path):
    error = _refused(tmp_path, platform={"pitch_inertia": 5.634e7})
    nu = math.sqrt(2.751e9 / 5.634e7)
    assert error.field == "platform.pitch_inertia"
    assert f"nu_plt = sqrt(pitch_stiffness / pitch_inertia) = {nu:.3g} rad/s" in error.message
    assert "outside 0.05-5 rad/s" in error.message and "t·m²" in error.message
    # fixed by the factor named, nu_plt is back at the platform's 0.221 rad/s
    assert f"nu_plt = {math.sqrt(2.751e9 / 5.634e10):.3g} rad/s" in error.message


def test_a_slow_platform_blames_the_stiffness(tmp_path):
    error = _refused(tmp_path, platform={"pitch_stiffness": 2.751e6})
    assert error.field == "platform.pitch_stiffness" and "kN·m/rad" in error.message


def test_rpm_for_rad_s_is_named_as_rpm(tmp_path):
    error = _refused(tmp_path, turbine={"rated_rotor_speed": 7.56})
    tsr = 7.56 * 120.97 / 10.74
    assert error.field == "turbine.rated_rotor_speed"
    assert "looks like rpm" in error.message and f"{tsr:.3g}" in error.message
    assert f"{7.56 * RPM:.5g} rad/s" in error.message
    assert "surface" not in error.message  # not the Cp surface's TSR range


def test_rpm_without_a_rotor_radius_is_named_by_the_inertia_check(tmp_path):
    error = _refused(tmp_path, turbine={"rated_rotor_speed": 7.56, "rotor_radius": DELETE})
    assert error.field == "turbine.rated_rotor_speed" and "looks like rpm" in error.message


@pytest.mark.parametrize("tsr", [2.5, 16.0])
def test_a_rated_tip_speed_ratio_outside_3_to_15_is_refused(tmp_path, tsr):
    # the radius stays, so the inertia check (v_tip / R) is unchanged
    error = _refused(tmp_path, turbine={"rated_rotor_speed": tsr * 10.74 / 120.97})
    assert error.field == "turbine.rated_rotor_speed"
    assert f"Omega R / V = {tsr:.3g}" in error.message and "outside 3-15" in error.message


def test_a_diameter_for_a_radius_is_named(tmp_path):
    error = _refused(tmp_path, turbine={"rotor_radius": 2 * 120.97})
    assert error.field == "turbine.rotor_radius" and "diameter" in error.message


def test_rotor_inertia_against_radius_and_power(tmp_path):
    # the factor is the stated one: 2 H P (R / v_tip)^2 times 1/10 .. 10
    expected = 2 * INERTIA_CONSTANT * 15e6 * (120.97 / REFERENCE_TIP_SPEED) ** 2
    for k, scale in enumerate((0.99 / INERTIA_FACTOR, 1.01 * INERTIA_FACTOR)):
        folder = tmp_path / str(k)
        folder.mkdir()
        error = _refused(folder, turbine={"rotor_inertia": expected * scale})
        assert error.field == "turbine.rotor_inertia" and f"{scale:.3g} times" in error.message
    for k, scale in enumerate((1.01 / INERTIA_FACTOR, 0.99 * INERTIA_FACTOR)):
        folder = tmp_path / f"ok{k}"
        folder.mkdir()
        load_case(write_case(folder, mutate(turbine={"rotor_inertia": expected * scale})))


def test_study_variants_are_checked_too(tmp_path):
    from fowt_tune.inputs.case import with_overrides

    case = load_case(write_case(tmp_path))
    error = raises_input_error(with_overrides, case, {"platform.pitch_inertia": 5.634e7},
                               "study.yaml")
    assert error.field == "platform.pitch_inertia"


def test_the_band_warning_names_tension_leg_platforms():
    from fowt_tune.inputs.case import Platform

    lo, hi = PLATFORM_FREQUENCY_BAND
    for nu in (0.07, 1.5):
        text = platform_frequency_warning(Platform("p", 1e10, 0.0, 1e10 * nu ** 2))
        assert "tension-leg" in text and f"nu_plt = {nu:.3g} rad/s" in text
    for nu in (lo, 0.25, hi):
        assert platform_frequency_warning(Platform("p", 1e10, 0.0, 1e10 * nu ** 2)) is None


def test_a_tlp_is_a_warning_in_schedule_and_check_case(tmp_path):
    from tests.conftest import EXAMPLE_CASE

    import yaml

    data = yaml.safe_load(EXAMPLE_CASE.read_text())
    data["platform"]["pitch_stiffness"] = float(data["platform"]["pitch_inertia"]) * 1.5 ** 2
    for key in ("sensitivities", "performance_file", "plant_model"):
        if data.get(key):
            data[key] = str(EXAMPLE_CASE.parent / data[key])
    case = tmp_path / "tlp.yaml"
    case.write_text(yaml.safe_dump(data))
    runner = CliRunner()
    out = runner.invoke(main, ["schedule", str(case), "-o", str(tmp_path / "o"), "--format",
                               "json"])
    assert out.exit_code in (0, 1), out.output
    codes = {f["code"]: f for f in json.loads(out.stdout)["findings"]}
    assert codes["unusual_platform_frequency"]["severity"] == "warning"
    assert "tension-leg" in codes["unusual_platform_frequency"]["message"]
    check = runner.invoke(main, ["check", str(tmp_path / "o" / "DISCON.IN"), "--case", str(case),
                                 "--format", "json"])
    assert "unusual_platform_frequency" in {f["code"] for f in json.loads(check.stdout)["findings"]}


def test_the_cli_refusal_is_one_error_line_and_writes_nothing(tmp_path):
    case = write_case(tmp_path, mutate(platform={"pitch_inertia": 5.634e7}))
    out = CliRunner().invoke(main, ["schedule", str(case), "-o", str(tmp_path / "o")])
    assert out.exit_code == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "pitch_inertia" in lines[0]
    assert not (tmp_path / "o").exists()
