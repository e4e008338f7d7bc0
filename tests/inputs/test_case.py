"""Bad and unusual case files at library level (load_case), and control schedules per
operating point.

Every bad input must raise :class:`fowt_tune.inputs.errors.InputError` whose message names the
file, the field (YAML) or line/column (CSV), and the offending value.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from fowt_tune.inputs.case import load_case
from fowt_tune.tuning.schedule import tune

from tests.inputs.case_files import (  # noqa: F401
    BASE_CASE, COMMENTS, DELETE, HEADER, HEADER_LINE, ROWS, assert_names, base_yaml_text,
    first_data_line, mutate, raises_input_error, table_text,
    write_case, write_case_text, write_table)


# --------------------------------------------------------------------------------------
# Case file (YAML)
# --------------------------------------------------------------------------------------


def test_base_case_is_valid(tmp_path):
    """The builders produce a valid case, so every failure below is due to its one change."""
    case = load_case(write_case(tmp_path))
    result = tune(case)
    assert len(result.frame) == len(ROWS)


def test_missing_required_field(tmp_path):
    path = write_case(tmp_path, mutate(platform={"pitch_stiffness": DELETE}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, "platform.pitch_stiffness", "missing")
    assert err.field == "platform.pitch_stiffness"


def test_missing_section(tmp_path):
    data = copy.deepcopy(BASE_CASE)
    del data["platform"]
    path = write_case(tmp_path, data)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "platform")


def test_typo_in_field_name_is_an_error(tmp_path):
    data = copy.deepcopy(BASE_CASE)
    data["turbine"]["rotor_inertai"] = data["turbine"].pop("rotor_inertia")
    path = write_case(tmp_path, data)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "turbine.rotor_inertai", "unknown key")


def test_unknown_top_level_key(tmp_path):
    data = copy.deepcopy(BASE_CASE)
    data["controls"] = {"zeta_plt": 0.1}
    path = write_case(tmp_path, data)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "'controls'", "unknown key")


def test_unknown_key_in_control(tmp_path):
    path = write_case(tmp_path, mutate(control={"zeta_plat": 0.1}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, "control.zeta_plat", "unknown key")


@pytest.mark.parametrize("section, key, value, shown", [
    ("platform", "pitch_stiffness", "abc", "'abc'"),
    ("turbine", "hub_height", True, "True"),  # YAML bool is not a number
    ("turbine", "hub_height", [150.0, 150.0], "[150.0, 150.0]"),  # list for a scalar
    ("turbine", "rotor_inertia", {"value": 1.0}, "{'value': 1.0}"),
    ("control", "nu_rot", [[0.2, 0.2]], "[0.2, 0.2]"),  # nested list in a schedule
    ("control", "zeta_plt", "high", "'high'"),
])
def test_wrong_type(tmp_path, section, key, value, shown):
    path = write_case(tmp_path, mutate(**{section: {key: value}}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, f"{section}.{key}", shown)


def test_quoted_number_is_a_string(tmp_path):
    yaml_text = base_yaml_text().replace("pitch_stiffness: 2751000000.0",
                                         'pitch_stiffness: "2.751e9"')
    path = write_case_text(tmp_path, yaml_text)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "platform.pitch_stiffness", "'2.751e9'")


def test_section_of_wrong_type(tmp_path):
    data = copy.deepcopy(BASE_CASE)
    data["platform"] = [1, 2]
    path = write_case(tmp_path, data)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "'platform'", "mapping")


@pytest.mark.parametrize("text, shown", [(".nan", "nan"), (".NaN", "nan"), (".inf", "inf"),
                                         ("-.inf", "-inf"), (".Inf", "inf")])
def test_nan_and_inf_in_yaml(tmp_path, text, shown):
    yaml_text = base_yaml_text().replace("pitch_stiffness: 2751000000.0",
                                         f"pitch_stiffness: {text}")
    assert f"pitch_stiffness: {text}" in yaml_text
    path = write_case_text(tmp_path, yaml_text)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "platform.pitch_stiffness", shown, "finite")


def test_nan_in_a_schedule_list(tmp_path):
    yaml_text = base_yaml_text().replace("nu_rot: 0.2", "nu_rot: [0.2, .nan, 0.2, 0.2]")
    path = write_case_text(tmp_path, yaml_text)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "control.nu_rot[1]", "nan")


@pytest.mark.parametrize("section, key, value", [
    ("turbine", "rotor_inertia", 0.0),
    ("turbine", "rotor_inertia", -3.1e8),
    ("platform", "pitch_inertia", 0.0),
    ("platform", "pitch_inertia", -5.6e10),
    ("platform", "pitch_stiffness", 0.0),
    ("platform", "pitch_stiffness", -2.7e9),
    ("turbine", "gearbox_ratio", 0.0),
    ("turbine", "hub_height", -150.0),
    ("control", "nu_rot", 0.0),
])
def test_non_positive_values(tmp_path, section, key, value):
    path = write_case(tmp_path, mutate(**{section: {key: value}}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, f"{section}.{key}", repr(value), "> 0")


def test_negative_damping(tmp_path):
    path = write_case(tmp_path, mutate(platform={"pitch_damping": -3.0e4}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, "platform.pitch_damping", "-30000.0", ">= 0")


def test_zero_damping_is_allowed(tmp_path):
    assert load_case(write_case(tmp_path)).platform.pitch_damping == 0.0


@pytest.mark.parametrize("value", [1.5, -0.1])
def test_m_tau_g_out_of_range(tmp_path, value):
    path = write_case(tmp_path, mutate(control={"m_tau_g": value}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, "control.m_tau_g", repr(value))


def test_m_tau_g_bounds_are_inclusive(tmp_path):
    for value in (0.0, 1.0):
        path = write_case(tmp_path, mutate(control={"m_tau_g": value}))
        assert load_case(path).control.m_tau_g == value


def test_m_tau_g_override_out_of_range(tmp_path):
    """Overrides (command-line options) are validated like the file's own values."""
    path = write_case(tmp_path)
    err = raises_input_error(load_case, path, {"control.m_tau_g": 1.01})
    assert_names(err, path, "control.m_tau_g", "1.01")


def test_unknown_strategy(tmp_path):
    path = write_case(tmp_path, mutate(control={"k_beta_strategy": "zeta_fixed"}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, "control.k_beta_strategy", "'zeta_fixed'", "coupled")


def test_strategy_value_without_k_beta(tmp_path):
    path = write_case(tmp_path, mutate(control={"k_beta_strategy": "value"}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, "control.k_beta", "'value'")


def test_strategy_value_with_k_beta(tmp_path):
    path = write_case(tmp_path, mutate(control={"k_beta_strategy": "value", "k_beta": 1.25}))
    frame = tune(load_case(path)).frame
    np.testing.assert_array_equal(frame["k_beta"], 1.25)


def test_the_default_strategy_is_recommended(tmp_path):
    """Without control.k_beta_strategy a case is designed with 'recommended' (the strategy
    that designs Fl_Kp and its filter for ROSCO's loop), not the paper's formula: its k_beta
    is not the zeta formula's (method.md §4, computed here by hand)."""
    from fowt_tune.inputs.case import SCHEMA, Control

    assert SCHEMA["control"]["k_beta_strategy"].default == "recommended"
    assert Control().k_beta_strategy == "recommended"
    case = load_case(write_case(tmp_path, mutate(control={"k_beta_strategy": DELETE})))
    assert case.control.k_beta_strategy == "recommended"
    f = tune(case).frame
    J_t, K_t, D_t, h = 5.634e10, 2.751e9, 0.0, 150.0
    dFa_dV = np.array([float(r[7]) for r in ROWS])
    dFa_dbeta = np.array([float(r[8]) for r in ROWS])
    formula = (D_t + h**2 * dFa_dV - 2 * np.sqrt(K_t * J_t) * 0.25) / (h * dFa_dbeta)
    assert not np.allclose(f["k_beta"], formula, rtol=1e-3)
    paper = tune(load_case(write_case(tmp_path, mutate(control={"k_beta_strategy": "zeta"}))))
    np.testing.assert_allclose(paper.frame["k_beta"], formula, rtol=1e-9)


def test_rosco_toolbox_section_is_validated(tmp_path):
    """rosco_toolbox: ROSCO's controller_params keys (and the toolbox's turbine extras) pass
    into Case.rosco_options; an unknown key or a value of the wrong kind is one error naming
    the dotted field."""
    data = mutate()
    data["rosco_toolbox"] = {"PS_Mode": 3, "ps_percent": 0.8, "F_LPFType": 2,
                             "bld_edgewise_freq": 4.0324, "filter_params": {"f_we_cornerfreq": 0.2}}
    case = load_case(write_case(tmp_path, data))
    assert case.rosco_options == data["rosco_toolbox"]
    assert load_case(write_case(tmp_path, mutate())).rosco_options is None
    data["rosco_toolbox"] = {"PS_mode": 3}
    path = write_case(tmp_path, data)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "rosco_toolbox.PS_mode", "unknown key")
    data["rosco_toolbox"] = {"ps_percent": float("nan")}
    path = write_case(tmp_path, data)
    assert_names(raises_input_error(load_case, path), path, "rosco_toolbox.ps_percent",
                 "finite")
    data["rosco_toolbox"] = [1, 2]
    path = write_case(tmp_path, data)
    assert_names(raises_input_error(load_case, path), path, "rosco_toolbox")


def test_override_on_a_section_that_is_not_a_mapping(tmp_path):
    """BUG (case.py, load_case, the overrides loop `data[section] = dict(data[section] or
    {})`): with `control: 5` and a command-line override the loader raises TypeError (a
    traceback in the CLI) instead of the InputError it gives without the override."""
    yaml_text = base_yaml_text()
    start = yaml_text.index("control:")
    path = write_case_text(tmp_path, yaml_text[:start] + "control: 5\n")
    err = raises_input_error(load_case, path)  # without override: fine
    assert_names(err, path, "'control'")
    err = raises_input_error(load_case, path, {"control.zeta_plt": 0.1})
    assert_names(err, path, "'control'")


def test_invalid_yaml_reports_the_line(tmp_path):
    lines = base_yaml_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("  hub_height"))
    lines[i] = "  hub_height: [150.0, 3"  # unclosed flow sequence
    path = write_case_text(tmp_path, "\n".join(lines) + "\n")
    err = raises_input_error(load_case, path)
    assert_names(err, path, "invalid YAML")
    # PyYAML notices the problem at the next line (the ':' of rated_rotor_speed).
    assert err.line in (i + 1, i + 2)
    assert f"line {err.line}" in str(err)


def test_yaml_tab_indentation_reports_the_line(tmp_path):
    lines = base_yaml_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("  pitch_damping"))
    lines[i] = "\tpitch_damping: 0.0"
    path = write_case_text(tmp_path, "\n".join(lines) + "\n")
    err = raises_input_error(load_case, path)
    assert err.line == i + 1
    assert_names(err, path, f"line {i + 1}")


def test_missing_case_file(tmp_path):
    path = tmp_path / "nope.yaml"
    err = raises_input_error(load_case, path)
    assert_names(err, path, "not found")


def test_empty_case_file(tmp_path):
    path = write_case_text(tmp_path, "# nothing\n")
    err = raises_input_error(load_case, path)
    assert_names(err, path, "empty")


def test_no_sensitivity_source(tmp_path):
    data = copy.deepcopy(BASE_CASE)
    del data["sensitivities"]
    path = write_case(tmp_path, data)
    err = raises_input_error(load_case, path)
    assert_names(err, path, "sensitivities")


# --------------------------------------------------------------------------------------
# Case file: accepted forms
# --------------------------------------------------------------------------------------


def test_exponent_floats_without_a_dot_are_numbers(tmp_path):
    """PyYAML (YAML 1.1) reads 3.12e8 without a dot as a string; the loader must not."""
    text = base_yaml_text()
    for old, new in (("rotor_inertia: 312456000.0", "rotor_inertia: 3e8"),
                     ("pitch_inertia: 56340000000.0", "pitch_inertia: 5634e7"),
                     ("pitch_stiffness: 2751000000.0", "pitch_stiffness: 2751E+6"),
                     ("rated_power: 15000000.0", "rated_power: 15e6"),
                     ("nu_rot: 0.2", "nu_rot: 2e-1")):
        assert old in text, old
        text = text.replace(old, new)
    case = load_case(write_case_text(tmp_path, text))
    assert case.turbine.rotor_inertia == 3e8
    assert case.platform.pitch_inertia == 5634e7
    assert case.platform.pitch_stiffness == 2751e6
    assert case.turbine.rated_power == 15e6
    assert case.control.nu_rot == 0.2
    assert all(isinstance(v, float) for v in (case.turbine.rotor_inertia,
                                              case.platform.pitch_stiffness))


def test_integers_are_numbers(tmp_path):
    path = write_case(tmp_path, mutate(turbine={"hub_height": 150, "gearbox_ratio": 1}))
    case = load_case(path)
    assert case.turbine.hub_height == 150.0 and isinstance(case.turbine.hub_height, float)


def test_nu_rot_per_wind_speed_list(tmp_path):
    nu = [0.05, 0.1, 0.15, 0.2]
    path = write_case(tmp_path, mutate(control={"nu_rot": nu}))
    result = tune(load_case(path))
    pts = result.points
    J_r = BASE_CASE["turbine"]["rotor_inertia"]
    b = pts.dTa_dbeta / J_r  # N_g = 1, per rotor speed
    a_r = pts.dTa_dOmega / J_r
    np.testing.assert_allclose(result.frame["k_I"], -np.square(nu) / b, rtol=1e-12)
    np.testing.assert_allclose(result.frame["k_P"], -(a_r + 2.0 * 1.0 * np.array(nu)) / b,
                               rtol=1e-12)


@pytest.mark.parametrize("nu", [[0.1, 0.2, 0.2], [0.1] * 5])
def test_nu_rot_list_of_wrong_length(tmp_path, nu):
    path = write_case(tmp_path, mutate(control={"nu_rot": nu}))
    case = load_case(path)
    err = raises_input_error(tune, case)
    assert_names(err, path, "control.nu_rot", f"{len(nu)} values", f"{len(ROWS)}")


def test_schedule_mapping_interpolates(tmp_path):
    sched = {"wind_speed": [10.0, 20.0], "value": [0.1, 0.3]}
    path = write_case(tmp_path, mutate(control={"zeta_plt": sched}))
    result = tune(load_case(path))
    ws = np.array([float(r[0]) for r in ROWS])
    expected = 0.1 + (ws - 10.0) / 10.0 * 0.2
    np.testing.assert_allclose(result.frame["zeta_plt_target"], expected, rtol=1e-12)
    # the k_beta formula used the interpolated targets
    np.testing.assert_allclose(result.frame["zeta_plt_decoupled"], expected, rtol=1e-9)


def test_schedule_mapping_at_the_end_points_is_not_extrapolation(tmp_path):
    sched = {"wind_speed": [12.0, 15.0], "value": [0.2, 0.3]}
    path = write_case(tmp_path, mutate(control={"zeta_plt": sched}))
    result = tune(load_case(path))
    assert result.frame["zeta_plt_target"].iloc[0] == pytest.approx(0.2)
    assert result.frame["zeta_plt_target"].iloc[-1] == pytest.approx(0.3)


def test_schedule_mapping_is_held_at_its_ends_as_rosco_does(tmp_path):
    """A schedule that does not cover every operating point keeps its end values outside
    its wind speeds (ROSCO's toolbox interpolates omega_pc/zeta_pc over U_pc with
    np.interp, which holds the ends; ROSCO holds its gain schedules the same way)."""
    sched = {"wind_speed": [13.0, 14.0], "value": [0.1, 0.3]}
    path = write_case(tmp_path, mutate(control={"zeta_plt": sched}))
    frame = tune(load_case(path)).frame
    ws, target = frame["wind_speed"].to_numpy(), frame["zeta_plt_target"].to_numpy()
    assert ws.min() < 13.0 and ws.max() > 14.0
    assert np.all(target[ws <= 13.0] == pytest.approx(0.1))
    assert np.all(target[ws >= 14.0] == pytest.approx(0.3))
    inside = (ws > 13.0) & (ws < 14.0)
    assert np.allclose(target[inside], 0.1 + 0.2 * (ws[inside] - 13.0))


@pytest.mark.parametrize("sched, field", [
    ({"wind_speed": [10.0, 20.0], "value": [0.1]}, "control.zeta_plt"),
    ({"wind_speed": [20.0, 10.0], "value": [0.1, 0.2]}, "control.zeta_plt.wind_speed"),
    ({"wind_speed": [10.0, 20.0]}, "control.zeta_plt.value"),
    ({"wind_speed": [10.0, 20.0], "value": [0.1, 0.2], "kind": "linear"},
     "control.zeta_plt.kind"),
])
def test_bad_schedule_mapping(tmp_path, sched, field):
    path = write_case(tmp_path, mutate(control={"zeta_plt": sched}))
    err = raises_input_error(load_case, path)
    assert_names(err, path, field)


# --------------------------------------------------------------------------------------
# Sensitivity table: bad input
# --------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------
# Sensitivity table: units
# --------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------
# N_g: the same LSS drivetrain described with a gearbox
# --------------------------------------------------------------------------------------
#
# Equivalence used. A direct-drive case (N_g = 1) and a geared case (N_g = 97) describe the
# SAME physical drivetrain when
#   * turbine.rotor_inertia J_r is the LSS inertia (rotor + hub + generator cast to the LSS)
#     in both files -> the same number, not scaled (J_HSS = J_r/N_g² would be the HSS view);
#   * the sensitivity table is the same file: its speed derivatives are per ROTOR speed in
#     both (dTa/dOmega_rot, dFa/dOmega_rot), so the aero data do not change with N_g.
# The controller then acts on the generator speed Omega_g = N_g·Omega_r and commands HSS
# torque (LSS torque = N_g·tau_g). For the same physical pitch action and LSS torque:
#   k_P(N_g) = k_P(1)/N_g,  k_I(N_g) = k_I(1)/N_g          (pitch per generator speed),
#   k_tau_g(N_g) = k_tau_g(1)/N_g                            (HSS torque per pitch rate),
#   k_beta(N_g) = k_beta(1)                                  (pitch per platform rate),
# and the closed-loop matrix is similar to the N_g = 1 one (the states theta, omega are
# scaled by N_g), so its eigenvalues — and all modal dampings/frequencies, the stability
# interval in k_beta, the NMPZ zeros and m_tau_g_min — are identical.


# --------------------------------------------------------------------------------------
# cp_surface_options: in the schema like every other input
# --------------------------------------------------------------------------------------


def with_options(options):
    data = mutate()
    data["cp_surface_options"] = options
    return data


def test_cp_surface_options_typo_is_an_error(tmp_path):
    path = write_case(tmp_path, with_options({"tsr_operatonal": 9}))
    error = raises_input_error(load_case, path)
    assert "tsr_operatonal" in error.message and "tsr_operational" in error.message
    assert error.field == "cp_surface_options.tsr_operatonal"


@pytest.mark.parametrize("options, field", [
    ({"tsr_operational": -1.0}, "cp_surface_options.tsr_operational"),
    ({"min_rotor_speed": "fast"}, "cp_surface_options.min_rotor_speed"),
    ({"wind_speeds": "3:25:0.7"}, "cp_surface_options.wind_speeds"),
    ({"wind_speeds": [5, 4]}, "cp_surface_options.wind_speeds"),
])
def test_bad_cp_surface_options_name_the_field(tmp_path, options, field):
    error = raises_input_error(load_case, write_case(tmp_path, with_options(options)))
    assert error.field == field and str(tmp_path) in str(error)


def test_valid_cp_surface_options_are_kept_as_given(tmp_path):
    options = {"wind_speeds": "5:25:2", "tsr_operational": 9.0}
    case = load_case(write_case(tmp_path, with_options(options)))
    assert case.cp_surface_options == options


def test_case_file_reference_is_generated_from_the_schema():
    from fowt_tune.inputs.case import describe_schema
    from tests.conftest import ROOT

    text = (ROOT / "docs" / "case-file.md").read_text()
    assert text.endswith(describe_schema() + "\n")
