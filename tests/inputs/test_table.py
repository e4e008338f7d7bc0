"""Bad and unusual sensitivity tables (read_sensitivity_table): each error names the file,
line and column; units and column order as documented."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from fowt_tune.inputs.case import load_case
from fowt_tune.inputs.table import DERIVATIVES, read_sensitivity_table
from fowt_tune.tuning.schedule import tune

from tests.inputs.case_files import (  # noqa: F401
    BASE_CASE, COMMENTS, DELETE, HEADER, HEADER_LINE, ROWS, assert_names, base_yaml_text,
    first_data_line, mutate, raises_input_error, table_text,
    write_case, write_case_text, write_table)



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
