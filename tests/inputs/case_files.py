"""Builders of small case files and sensitivity tables for the input tests: a valid case
(IEA-15 / VolturnUS-S numbers, examples/iea15_volturnus) and a 4-row SI sensitivity table
taken from the bundled OpenFAST table (12–15 m/s)."""

from __future__ import annotations

import copy

import pytest
import yaml

from fowt_tune.inputs.errors import InputError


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
