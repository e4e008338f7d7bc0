"""Bad and unusual inputs at library level: the case file (load_case) and the table
(read_sensitivity_table), plus the unit and N_g conventions the loaders must honour.

Every bad input must raise :class:`fowt_tune.inputs.errors.InputError` whose message names the
file, the field (YAML) or line/column (CSV), and the offending value.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml

from fowt_tune.inputs.case import load_case
from fowt_tune.inputs.errors import InputError
from fowt_tune.core.model import Gains, closed_loop
from fowt_tune.tuning.schedule import tune
from fowt_tune.inputs.table import DERIVATIVES, read_sensitivity_table

# --------------------------------------------------------------------------------------
# Builders: a small valid case (IEA-15 / VolturnUS-S numbers, examples/iea15_volturnus) and
# a 4-row SI sensitivity table taken from the bundled OpenFAST table (12–15 m/s).
# --------------------------------------------------------------------------------------

BASE_CASE = {
    "name": "probe",
    "turbine": {
        "name": "IEA-15-240-RWT", "rotor_inertia": 3.12456e8, "gearbox_ratio": 1.0,
        "hub_height": 150.0, "rated_rotor_speed": 0.79168, "rated_power": 15.0e6,
        "rotor_radius": 120.97, "generator_efficiency": 0.95756, "rated_wind_speed": 10.74,
    },
    "platform": {
        "name": "UMaine VolturnUS-S", "pitch_inertia": 5.634e10, "pitch_damping": 0.0,
        "pitch_stiffness": 2.751e9,
    },
    "sensitivities": "table.csv",
    "control": {"zeta_rot": 1.0, "nu_rot": 0.2, "zeta_plt": 0.25, "k_beta_strategy": "zeta",
                "m_tau_g": 0.0},
}

HEADER = ("wind_speed", "rotor_speed", "pitch", "dTa_dOmega", "dTa_dV", "dTa_dbeta",
          "dFa_dOmega", "dFa_dV", "dFa_dbeta")
ROWS = [
    ["12.0", "0.7919", "0.1015", "-1.810750e+07", "4.458250e+06", "-1.024667e+08",
     "1.049500e+06", "2.132833e+05", "-1.078833e+07"],
    ["13.0", "0.7917", "0.1399", "-2.412250e+07", "4.480917e+06", "-1.326083e+08",
     "3.270500e+05", "2.086667e+05", "-1.109717e+07"],
    ["14.0", "0.7918", "0.1710", "-3.169083e+07", "4.588750e+06", "-1.613667e+08",
     "-2.630750e+05", "2.063583e+05", "-1.161500e+07"],
    ["15.0", "0.7919", "0.1982", "-4.026750e+07", "4.735000e+06", "-1.859250e+08",
     "-7.795500e+05", "2.050167e+05", "-1.188083e+07"],
]
COMMENTS = ["# probe table, SI", "# second comment line"]
#: With COMMENTS, the header is on line 3 and data row i (0-based) on line 4 + i.
HEADER_LINE = 3


def first_data_line(extra_lines_before_data=0):
    return HEADER_LINE + 1 + extra_lines_before_data


def table_text(rows=None, header=HEADER, comments=COMMENTS, extra=()):
    """CSV text: comments, header, optional extra lines (units row), rows."""
    rows = ROWS if rows is None else rows
    lines = list(comments) + [",".join(header)] + list(extra) + [",".join(r) for r in rows]
    return "\n".join(lines) + "\n"


def write_table(tmp_path, text, name="table.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def write_case(tmp_path, data=None, table=None, name="case.yaml"):
    """Write a case (dict) and, unless ``table`` is False, its table; return the YAML path."""
    data = copy.deepcopy(BASE_CASE) if data is None else data
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    if table is not False:
        write_table(tmp_path, table_text() if table is None else table)
    return path


def write_case_text(tmp_path, text, name="case.yaml", table=True):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    if table:
        write_table(tmp_path, table_text())
    return path


def base_yaml_text():
    return yaml.safe_dump(BASE_CASE, sort_keys=False)


def mutate(**sections):
    """BASE_CASE with section fields replaced; a value of DELETE removes the field."""
    data = copy.deepcopy(BASE_CASE)
    for section, changes in sections.items():
        for key, value in changes.items():
            if value is DELETE:
                data[section].pop(key)
            else:
                data[section][key] = value
    return data


DELETE = object()


def raises_input_error(func, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as info:
        func(*args, **kwargs)
    return info.value


def assert_names(error: InputError, path, *parts):
    """The message names the file and every given part (field, line, value)."""
    message = str(error)
    assert str(path) in message, message
    assert error.path is not None and error.path.name == path.name
    for part in parts:
        assert part in message, f"{part!r} not in {message!r}"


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


@pytest.mark.parametrize("sched_ws, outside", [([13.0, 20.0], "12"), ([5.0, 14.5], "15")])
def test_schedule_mapping_refuses_extrapolation(tmp_path, sched_ws, outside):
    sched = {"wind_speed": sched_ws, "value": [0.1, 0.3]}
    path = write_case(tmp_path, mutate(control={"zeta_plt": sched}))
    err = raises_input_error(tune, load_case(path))
    assert_names(err, path, "control.zeta_plt", outside, "extrapolation")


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


def test_table_header_only(tmp_path):
    path = write_table(tmp_path, table_text(rows=[]))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "no operating points")


def test_table_with_only_comments(tmp_path):
    path = write_table(tmp_path, "# nothing here\n\n")
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path)


def test_table_duplicated_wind_speed(tmp_path):
    rows = copy.deepcopy(ROWS)
    rows[2][0] = "13.0"
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line() + 2}", "wind_speed", "13",
                 "duplicated")


def test_table_non_increasing_wind_speed(tmp_path):
    rows = copy.deepcopy(ROWS)
    rows[1], rows[2] = rows[2], rows[1]  # 12, 14, 13, 15
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line() + 2}", "wind_speed", "13",
                 "not increasing")


def test_table_zero_dFa_dbeta(tmp_path):
    rows = copy.deepcopy(ROWS)
    rows[3][8] = "0.0"
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line() + 3}", "dFa_dbeta", "= 0")


def test_table_missing_file(tmp_path):
    path = tmp_path / "missing.csv"
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "not found")


def test_missing_table_file_through_the_case(tmp_path):
    path = write_case(tmp_path, table=False)
    case = load_case(path)  # the case itself is valid
    err = raises_input_error(tune, case)
    assert_names(err, tmp_path / "table.csv", "not found")


def test_table_that_is_a_folder(tmp_path):
    (tmp_path / "dir.csv").mkdir()
    err = raises_input_error(read_sensitivity_table, tmp_path / "dir.csv")
    assert_names(err, tmp_path / "dir.csv", "cannot read")


def test_table_missing_column(tmp_path):
    j = HEADER.index("dFa_dV")
    header = HEADER[:j] + HEADER[j + 1:]
    rows = [r[:j] + r[j + 1:] for r in ROWS]
    path = write_table(tmp_path, table_text(rows, header=header))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "missing column 'dFa_dV'", f"line {HEADER_LINE}")


@pytest.mark.parametrize("cell", ["abc", "1.0.0", "4,458", "", "1e"])
def test_table_non_numeric_cell(tmp_path, cell):
    rows = copy.deepcopy(ROWS)
    rows[1][4] = f'"{cell}"' if "," in cell else cell
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line() + 1}", "column dTa_dV", f"'{cell}'")


@pytest.mark.parametrize("cell", ["nan", "NaN", "inf", "-inf", "Infinity"])
def test_table_nan_or_inf_cell(tmp_path, cell):
    rows = copy.deepcopy(ROWS)
    rows[2][6] = cell
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    shown = repr(float(cell))  # nan, inf, -inf
    assert_names(err, path, f"line {first_data_line() + 2}", "column dFa_dOmega", shown)


def test_table_inf_rotor_speed(tmp_path):
    """rotor_speed may be empty (unknown = NaN) but not infinite."""
    rows = copy.deepcopy(ROWS)
    rows[0][1] = ""
    rows[1][1] = "inf"
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line() + 1}", "rotor_speed", "inf")


def test_table_unknown_column(tmp_path):
    header = tuple("dFa_dVV" if h == "dFa_dV" else h for h in HEADER)
    path = write_table(tmp_path, table_text(header=header))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "unknown column 'dFa_dVV'", f"line {HEADER_LINE}",
                 f"column {HEADER.index('dFa_dV') + 1}")


def test_table_duplicated_column(tmp_path):
    header = HEADER + ("pitch",)
    rows = [r + [r[2]] for r in ROWS]
    path = write_table(tmp_path, table_text(rows, header=header))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "'pitch'", "twice")


@pytest.mark.parametrize("unit", ["kN.m", "N.m.s/rad", "kN"])
def test_table_wrong_dimension_unit_in_header(tmp_path, unit):
    header = tuple(f"dTa_dV [{unit}]" if h == "dTa_dV" else h for h in HEADER)
    path = write_table(tmp_path, table_text(header=header))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"'{unit}'", "column dTa_dV", f"line {HEADER_LINE}", "N.s")


def test_table_unknown_unit(tmp_path):
    header = tuple("dFa_dbeta [lbf/rad]" if h == "dFa_dbeta" else h for h in HEADER)
    path = write_table(tmp_path, table_text(header=header))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "'lbf'", "column dFa_dbeta")


def test_table_wrong_dimension_in_units_row_names_the_units_row(tmp_path):
    """BUG (table.py, read_sensitivity_table, `scales[name] = ... _unit_scale(name, units[j],
    path, header_line)`): a bad unit that comes from the units row is reported at the
    header's line, not at the units row's line."""
    units = ["m/s", "rad/s", "rad", "N.m.s/rad", "kN.m", "N.m/rad", "N.s/rad", "N.s/m",
             "N/rad"]
    path = write_table(tmp_path, table_text(extra=[",".join(units)]))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, "'kN.m'", "column dTa_dV")
    assert err.line == HEADER_LINE + 1, str(err)


def test_table_units_row_disagrees_with_header(tmp_path):
    header = tuple("dTa_dV [kN.s]" if h == "dTa_dV" else h for h in HEADER)
    units = ["m/s", "rad/s", "rad", "N.m.s/rad", "N.s", "N.m/rad", "N.s/rad", "N.s/m",
             "N/rad"]
    path = write_table(tmp_path, table_text(header=header, extra=[",".join(units)]))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {HEADER_LINE + 1}", "'N.s'", "'kN.s'")


@pytest.mark.parametrize("cut", [1, 3])
def test_table_row_with_too_few_cells(tmp_path, cut):
    rows = copy.deepcopy(ROWS)
    rows[2] = rows[2][:-cut]
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line() + 2}",
                 f"{len(HEADER) - cut} cells", f"{len(HEADER)}")


def test_table_row_with_too_many_cells(tmp_path):
    rows = copy.deepcopy(ROWS)
    rows[0] = rows[0] + ["1.0"]
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line()}", f"{len(HEADER) + 1} cells")


def test_table_non_positive_wind_speed(tmp_path):
    rows = copy.deepcopy(ROWS)
    rows[0][0] = "-12.0"
    path = write_table(tmp_path, table_text(rows))
    err = raises_input_error(read_sensitivity_table, path)
    assert_names(err, path, f"line {first_data_line()}", "wind_speed", "-12")


# --------------------------------------------------------------------------------------
# Sensitivity table: units
# --------------------------------------------------------------------------------------

#: kN-scale values chosen exactly representable in binary (multiples of 1/8), so that
#: value·1000 is exact and "exactly 1000×" can be asserted with ==.
KN_ROWS = [
    # wind, rotor, pitch [deg], dTa_dOmega [kN.m.s/rad], dTa_dV [kN.s], dTa_dbeta [kN.m/deg],
    # dFa_dOmega [kN.s/rad], dFa_dV [kN.s/m], dFa_dbeta [kN/rad]
    ["12.0", "0.75", "5.8", "-18107.5", "4458.25", "-1788.375", "1049.5", "213.25", "-10788.25"],
    ["13.0", "0.75", "8.0", "-24122.5", "4480.875", "-2314.5", "327.125", "208.625",
     "-11097.125"],
    ["14.0", "0.75", "9.8", "-31690.75", "4588.75", "-2816.25", "-263.0", "206.375",
     "-11615.0"],
]
KN_UNITS = ["m/s", "rad/s", "deg", "kN.m.s/rad", "kN.s", "kN.m/deg", "kN.s/rad", "kN.s/m",
            "kN/rad"]
KN_COLUMNS = {"dTa_dOmega": 3, "dTa_dV": 4, "dFa_dOmega": 6, "dFa_dV": 7, "dFa_dbeta": 8}


def _si_rows():
    """KN_ROWS converted to SI by hand: 1000× for kN, deg→rad for pitch and dTa_dbeta."""
    out = []
    for r in KN_ROWS:
        si = list(r)
        for j in KN_COLUMNS.values():
            si[j] = repr(float(r[j]) * 1000.0)
        si[2] = repr(math.radians(float(r[2])))
        si[5] = repr(float(r[5]) * 1000.0 * 180.0 / math.pi)
        out.append(si)
    return out


@pytest.mark.parametrize("style", ["units_row", "header_suffix", "both"])
def test_table_in_kN_reads_as_1000_times_SI(tmp_path, style):
    si = read_sensitivity_table(write_table(tmp_path, table_text(_si_rows()), "si.csv"))
    if style == "units_row":
        text = table_text(KN_ROWS, extra=[",".join(KN_UNITS)])
    elif style == "header_suffix":
        header = [f"{h} [{u}]" for h, u in zip(HEADER, KN_UNITS)]
        text = table_text(KN_ROWS, header=header)
    else:
        header = [f"{h} [{u}]" for h, u in zip(HEADER, KN_UNITS)]
        text = table_text(KN_ROWS, header=header, extra=[",".join(KN_UNITS)])
    kn = read_sensitivity_table(write_table(tmp_path, text, "kn.csv"))
    for name, j in KN_COLUMNS.items():
        raw = np.array([float(r[j]) for r in KN_ROWS])
        np.testing.assert_array_equal(getattr(kn, name), 1000.0 * raw, err_msg=name)
        np.testing.assert_array_equal(getattr(kn, name), getattr(si, name), err_msg=name)
    np.testing.assert_allclose(kn.pitch, np.radians([5.8, 8.0, 9.8]), rtol=1e-15, atol=0)
    np.testing.assert_allclose(kn.dTa_dbeta,
                               np.array([-1788.375, -2314.5, -2816.25]) * 1e3 * 180 / np.pi,
                               rtol=1e-14, atol=0)
    np.testing.assert_allclose(kn.dTa_dbeta, si.dTa_dbeta, rtol=1e-14, atol=0)
    np.testing.assert_array_equal(kn.wind_speed, [12.0, 13.0, 14.0])
    np.testing.assert_array_equal(kn.rotor_speed, [0.75, 0.75, 0.75])


def test_kN_table_gives_the_same_schedule_as_SI(tmp_path):
    (tmp_path / "si").mkdir()
    (tmp_path / "kn").mkdir()
    si_case = write_case(tmp_path / "si", table=table_text(_si_rows()))
    kn_case = write_case(tmp_path / "kn", table=table_text(KN_ROWS, extra=[",".join(KN_UNITS)]))
    a, b = tune(load_case(si_case)).frame, tune(load_case(kn_case)).frame
    for col in ("k_P", "k_I", "k_beta", "zeta_plt_coupled", "nu_plt_coupled"):
        np.testing.assert_allclose(b[col], a[col], rtol=1e-10, err_msg=col)


def test_rpm_rotor_speed(tmp_path):
    header = tuple("rotor_speed [rpm]" if h == "rotor_speed" else h for h in HEADER)
    rows = copy.deepcopy(ROWS)
    for r in rows:
        r[1] = "7.56"
    pts = read_sensitivity_table(write_table(tmp_path, table_text(rows, header=header)))
    np.testing.assert_allclose(pts.rotor_speed, 7.56 * 2 * np.pi / 60, rtol=1e-15)


def test_columns_in_any_order_and_a_label_column(tmp_path):
    order = [8, 0, 3, 2, 7, 1, 5, 4, 6]
    header = ["label"] + [HEADER[j] for j in order]
    rows = [[f"p{i}"] + [r[j] for j in order] for i, r in enumerate(ROWS)]
    pts = read_sensitivity_table(write_table(tmp_path, table_text(rows, header=header)))
    ref = read_sensitivity_table(write_table(tmp_path, table_text(), "ref.csv"))
    for name in DERIVATIVES + ("wind_speed", "pitch", "rotor_speed"):
        np.testing.assert_array_equal(getattr(pts, name), getattr(ref, name))
    assert pts.labels == ["p0", "p1", "p2", "p3"]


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

N_G = 97.0


def _geared_pair(tmp_path, **control):
    (tmp_path / "dd").mkdir()
    (tmp_path / "geared").mkdir()
    data = mutate(control=control)
    dd = tune(load_case(write_case(tmp_path / "dd", data)))
    data = copy.deepcopy(data)
    data["turbine"]["gearbox_ratio"] = N_G
    geared = tune(load_case(write_case(tmp_path / "geared", data)))
    return dd, geared


def _eigenvalues(result):
    f = result.frame
    gains = Gains(k_P=f["k_P"].to_numpy(), k_I=f["k_I"].to_numpy(),
                  k_beta=f["k_beta"].to_numpy(), k_tau_g=f["k_tau_g"].to_numpy())
    lam = np.linalg.eigvals(closed_loop(result.plant, gains))
    return np.sort_complex(lam)


@pytest.mark.parametrize("strategy", ["zeta", "coupled", "rosco"])
def test_gearbox_ratio_is_a_change_of_variables(tmp_path, strategy):
    dd, geared = _geared_pair(tmp_path, m_tau_g=0.5, k_beta_strategy=strategy)
    a, b = dd.frame, geared.frame
    for col in ("k_P", "k_I", "k_tau_g", "k_tau_g_unlimited", "PC_GS_KP", "PC_GS_KI"):
        np.testing.assert_allclose(b[col], a[col] / N_G, rtol=1e-10, atol=0, err_msg=col)
    for col in ("k_beta", "Fl_Kp", "zeta0_plt", "zeta_plt_decoupled", "zeta_plt_coupled",
                "nu_plt_coupled", "zeta_rot_coupled", "nu_rot_coupled", "max_real_eig",
                "phi_nmpz_zero", "omega_nmpz_zero", "m_tau_g_min", "torque_comp_fraction"):
        np.testing.assert_allclose(b[col], a[col], rtol=1e-7, atol=1e-12, err_msg=col)
    np.testing.assert_array_equal(b["stable"], a["stable"])
    np.testing.assert_array_equal(b["omega_nmpz"], a["omega_nmpz"])
    lam_dd, lam_g = _eigenvalues(dd), _eigenvalues(geared)
    np.testing.assert_allclose(lam_g, lam_dd, rtol=1e-9, atol=1e-12)


def test_gearbox_k_tau_g_formula(tmp_path):
    dd, geared = _geared_pair(tmp_path, m_tau_g=0.5)
    dTa_dV = np.array([float(r[4]) for r in ROWS])
    h_t = BASE_CASE["turbine"]["hub_height"]
    np.testing.assert_allclose(geared.frame["k_tau_g"], -0.5 * h_t / N_G * dTa_dV,
                               rtol=1e-14)
    np.testing.assert_allclose(dd.frame["k_tau_g"], -0.5 * h_t * dTa_dV, rtol=1e-14)


def test_gearbox_equivalence_is_not_vacuous(tmp_path):
    """Reading J_r as an HSS inertia (J_r/N_g²) would change the eigenvalues: the
    comparison above really depends on the convention."""
    (tmp_path / "dd").mkdir()
    (tmp_path / "wrong").mkdir()
    dd = tune(load_case(write_case(tmp_path / "dd")))
    data = copy.deepcopy(BASE_CASE)
    data["turbine"]["gearbox_ratio"] = N_G
    data["turbine"]["rotor_inertia"] = BASE_CASE["turbine"]["rotor_inertia"] / N_G**2
    wrong = tune(load_case(write_case(tmp_path / "wrong", data)))
    assert not np.allclose(_eigenvalues(wrong), _eigenvalues(dd), rtol=1e-3)
