"""OpenFAST .lin source: ROSCO 2.10.6's IEA-15 UMaineSemi linearizations vs the reference
numbers extracted independently (examples/iea15_volturnus/...csv), and bad input."""

import csv
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.inputs.errors import InputError
from fowt_tune.inputs.lin_sensitivities import operating_points_from_lin
from fowt_tune.readers.openfast_lin import read_lin_file
from tests.conftest import rosco_examples

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "examples" / "iea15_volturnus" / "openfast_linearization_sensitivities.csv"
CASE_FILE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
LIN_SUBDIR = Path("Test_Cases/IEA-15-240-RWT/IEA-15-240-RWT-UMaineSemi/linearizations")
DERIVATIVES = ("dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega", "dFa_dV", "dFa_dbeta")


@pytest.fixture(scope="module")
def lin_files():
    folder = rosco_examples(*LIN_SUBDIR.parts)
    files = sorted(folder.glob("*.lin"))
    assert len(files) == 240  # 20 wind speeds x 12 azimuths
    return files


@pytest.fixture(scope="module")
def one_file(lin_files):
    return lin_files[0]  # lin_00.1.lin, 5 m/s


def _reference():
    with open(REFERENCE, newline="") as handle:
        rows = [r for r in csv.reader(handle) if r and not r[0].startswith("#")]
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, j] for j, name in enumerate(header)}


def test_matches_independent_reference_to_0p1_percent(lin_files):
    points = operating_points_from_lin(lin_files)  # speed: bench_schedule.py --lin
    ref = _reference()
    assert len(points) == 20
    np.testing.assert_allclose(points.wind_speed, ref["wind_speed"], rtol=0, atol=1e-9)
    for name in DERIVATIVES:
        np.testing.assert_allclose(getattr(points, name), ref[name], rtol=1e-3, err_msg=name)
    # rotor speed: ours is the azimuth average of the headers, the reference shows one
    # azimuth, 4 decimals; pitch: the reference is printed with 6 decimals (2e-6 rad for
    # the 2.4e-6 rad of the files at 7-9 m/s), hence the absolute tolerance.
    np.testing.assert_allclose(points.rotor_speed, ref["rotor_speed"], rtol=1e-3)
    np.testing.assert_allclose(points.pitch, ref["pitch"], rtol=1e-3, atol=1e-6)
    # physics sanity at the above-rated points (docs/method.md §1)
    above = points.wind_speed >= 14  # dFa/dOmega changes sign between 13 and 14 m/s
    assert np.all(points.dTa_dbeta[above] < 0) and np.all(points.dFa_dbeta[above] < 0)
    assert np.all(points.dTa_dOmega < 0) and np.all(points.dTa_dV > 0)
    assert np.all(points.dFa_dOmega[above] < 0) and points.dFa_dOmega[0] > 0
    assert "240 files" in points.source


def test_read_one_file(one_file):
    lin = read_lin_file(one_file)
    assert lin.A.shape == (106, 106) and lin.B.shape == (106, 10)
    assert lin.C.shape == (108, 106) and lin.D.shape == (108, 10)
    assert lin.wind_speed == 5.0 and lin.rotor_speed == pytest.approx(0.3516)
    assert lin.azimuth == pytest.approx(0.0019)
    assert len(lin.x.description) == 106 and len(lin.y.description) == 108
    assert lin.y.description[97] == "AD RtAeroFxh, (N)"
    assert lin.u.description[0].startswith("IfW Extended input: horizontal wind speed")
    # the generator DOF rate is the rotor (LSS) speed: its operating point is the
    # header's rotor speed (ElastoDyn: RotPwr = (QD(GeAz) + QD(DrTr)) * LSShftMxa)
    k = next(i for i, d in enumerate(lin.x.description)
             if "First time derivative of Variable speed generator DOF" in d)
    assert lin.x.op[k] == pytest.approx(lin.rotor_speed, rel=1e-3)
    # A's kinematic rows: d(position)/dt = velocity
    assert lin.A[0, 5] == 1.0


def test_single_file_and_azimuth_average(lin_files):
    ws5 = [f for f in lin_files if f.name.startswith("lin_00.")]
    one = operating_points_from_lin([ws5[0]])
    avg = operating_points_from_lin(ws5)
    ref = _reference()
    assert len(one) == len(avg) == 1
    np.testing.assert_allclose(avg.dTa_dbeta, ref["dTa_dbeta"][:1], rtol=1e-3)
    assert not np.isclose(one.dTa_dbeta[0], avg.dTa_dbeta[0], rtol=1e-4)


# --------------------------------------------------------------------------- bad input


def _copy(tmp_path, source, edit, name="run.1.lin"):
    text = Path(source).read_text()
    path = tmp_path / name
    path.write_text(edit(text))
    return path


def test_other_format_version_is_refused(tmp_path, one_file):
    # FAST v8-style table without the "Derivative Order" column
    path = _copy(tmp_path, one_file,
                 lambda t: t.replace("Rotating Frame? Derivative Order Description",
                                     "Rotating Frame? Description"))
    with pytest.raises(InputError) as err:
        read_lin_file(path)
    assert "format version" in err.value.message and err.value.line == 20
    assert err.value.path == path
    # not a linearization at all
    other = tmp_path / "x.lin"
    other.write_text("# some table\n1 2 3\n")
    with pytest.raises(InputError, match="not an OpenFAST linearization file"):
        read_lin_file(other)


def test_missing_descriptions_are_named(tmp_path, one_file):
    cases = [
        ("AD RtAeroFxh, (N)", "AD RtAeroXXX, (N)", "RtAeroFxh"),
        ("AD RtAeroMxh, (N-m)", "AD RtAeroXXX, (N-m)", "RtAeroMxh"),
        ("IfW Extended input: horizontal wind speed", "IfW Extended input: something",
         "horizontal wind speed"),
        ("ED Extended input: collective blade-pitch command", "ED Extended input: other",
         "collective blade-pitch command"),
        ("ED First time derivative of Variable speed generator DOF",
         "ED First time derivative of Other DOF", "variable speed generator dof"),
    ]
    for old, new, named in cases:
        path = _copy(tmp_path, one_file, lambda t: t.replace(old, new))
        with pytest.raises(InputError) as err:
            operating_points_from_lin([path])
        assert named in err.value.message and err.value.path == path, err.value.message


def test_kilo_units_are_converted(tmp_path, one_file):
    def to_kn(text):
        lines = text.split("\n")
        row = next(i for i, line in enumerate(lines) if "AD RtAeroFxh, (N)" in line)
        lines[row] = lines[row].replace("(N)", "(kN)")
        start = next(i for i, line in enumerate(lines) if line.startswith("C:"))
        d_start = next(i for i, line in enumerate(lines) if line.startswith("D:"))
        for block in (start, d_start):
            k = block + 1 + 97  # output 98 = RtAeroFxh
            lines[k] = "  ".join(f"{float(x) / 1000:.6E}" for x in lines[k].split())
        return "\n".join(lines)

    base = operating_points_from_lin([one_file])
    scaled = operating_points_from_lin([_copy(tmp_path, one_file, to_kn)])
    for name in ("dFa_dOmega", "dFa_dV", "dFa_dbeta"):
        np.testing.assert_allclose(getattr(scaled, name), getattr(base, name), rtol=1e-6)


def _drop_a_value_of_d(text):
    """The .lin text with the last value of the third row of matrix D removed."""
    lines = text.split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("D:")) + 3
    lines[k] = " ".join(lines[k].split()[:-1])
    return "\n".join(lines)


def test_malformed_matrix_and_missing_file(tmp_path, one_file):
    path = _copy(tmp_path, one_file, _drop_a_value_of_d)
    lines = path.read_text().split("\n")
    expected = next(i for i, line in enumerate(lines) if line.startswith("D:")) + 4
    with pytest.raises(InputError) as err:
        read_lin_file(path)
    assert err.value.line == expected and "matrix D" in err.value.message
    path = _copy(tmp_path, one_file, lambda t: t.replace("4.200E+05", "*********", 1))
    with pytest.raises(InputError, match="not a number"):
        read_lin_file(path)
    with pytest.raises(InputError, match="not found"):
        read_lin_file(tmp_path / "missing.lin")
    with pytest.raises(InputError, match="no OpenFAST linearization files"):
        operating_points_from_lin([])


def test_runs_must_be_consistent(tmp_path, one_file):
    a = _copy(tmp_path, one_file, lambda t: t, name="a.1.lin")
    b = _copy(tmp_path, one_file, lambda t: t, name="b.1.lin")
    with pytest.raises(InputError, match="two runs at the same wind speed 5 m/s"):
        operating_points_from_lin([a, b])
    c = _copy(tmp_path, one_file,
              lambda t: t.replace("Wind Speed:                          5.0000",
                                  "Wind Speed:                          6.0000"),
              name="a.2.lin")
    with pytest.raises(InputError, match="disagree on the wind speed"):
        operating_points_from_lin([a, c])


def test_cli_from_lin_glob(tmp_path, lin_files):
    from click.testing import CliRunner

    from fowt_tune.cli.sensitivities import sensitivities
    from fowt_tune.inputs.table import read_sensitivity_table

    out = tmp_path / "lin_table.csv"
    pattern = str(lin_files[0].parent / "lin_1*.lin")  # 10..19 -> 15..24 m/s
    result = CliRunner().invoke(sensitivities, [str(CASE_FILE), "--openfast-lin", pattern,
                                                "-o", str(out)])
    assert result.exit_code == 0, result.output
    table = read_sensitivity_table(out)
    ref = _reference()
    np.testing.assert_allclose(table.wind_speed, ref["wind_speed"][10:])
    np.testing.assert_allclose(table.dTa_dbeta, ref["dTa_dbeta"][10:], rtol=1e-3)
    assert "# source: OpenFAST linearization: 120 files" in out.read_text()
    bad = CliRunner().invoke(sensitivities, [str(CASE_FILE), "--openfast-lin", pattern,
                                             "--wind-speeds", "3:25:1", "-o",
                                             str(tmp_path / "x.csv")])
    assert bad.exit_code == 2 and bad.output.startswith("error: --wind-speeds")


def test_cli_accepts_a_shell_expanded_glob(tmp_path, lin_files):
    from click.testing import CliRunner

    from fowt_tune.cli.sensitivities import sensitivities

    out = tmp_path / "t.csv"
    files = [str(f) for f in lin_files if f.name.startswith(("lin_18.", "lin_19."))]
    result = CliRunner().invoke(sensitivities, [str(CASE_FILE), "-o", str(out),
                                                "--openfast-lin", *files])
    assert result.exit_code == 0, result.output
    assert "24 files, 2 operating points" in out.read_text()
    stray = CliRunner().invoke(sensitivities, [str(CASE_FILE), files[0], "-o", str(out),
                                               "--force"])
    assert stray.exit_code == 2 and "go after --openfast-lin" in stray.output


def _arrays(points):
    return {name: np.asarray(getattr(points, name))
            for name in ("wind_speed", "rotor_speed", "pitch", *DERIVATIVES)}
