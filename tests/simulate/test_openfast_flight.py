"""A CI-sized OpenFAST flight (needs an OpenFAST executable: $FOWT_TUNE_OPENFAST or PATH).

`fowt-tune simulate --engine openfast` flies the committed ROSCO-strategy tuning
(schedules/iea15_rosco) for 60 s in steady 14 m/s
wind in ROSCO 2.10.6's IEA-15 UMaineSemi model, starting from OpenFAST's own 14 m/s
operating point (ROSCO's shipped linearizations lin_09.*.lin: surge 15.3 m, pitch 2.49 deg;
from rest the surge transient takes more than 100 s to settle). Checked against OpenFAST's
own outputs:

- above rated the speed loop holds the rotor at rated: mean RotSpeed within 1 % of the
  tuning's PC_RefSpd (0.79168 rad/s);
- the mean platform tilt is OpenFAST's steady tilt at 14 m/s (the linearization operating
  point) within 10 %;
- the statistics table printed is the 2-DOF engine's, computed from these series.

Means are taken over the last platform period 2π/ν_plt, ν_plt = sqrt(K_t/J_t) (case.yaml).
(Measured: rotor speed -0.25 % of rated, tilt 1.01 x the operating point. The slower
schedules/iea15_coupled_0.25 is still +1.5 % over rated after 60 s.)

The rigid-platform statics phi = h_t·F_a/K_t with case.yaml's K_t and F_a = mean RotThrust do
NOT hold to 10 % in OpenFAST: measured tilt/(h_t·F_a/K_t) = 0.46 (0.48 for the coupled
tuning). Likely causes, not verified: the mooring couples surge (15 m offset) and pitch, and
RotThrust also carries the rotor weight along the 6 deg tilted shaft. The ratio is measured
(test_tilt_against_rigid_statics_is_measured, bounds 0.3-1.0), not asserted to 10 %.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import openfast_io  # noqa: F401,E402  (a test dependency: missing is a failure)
import rosco  # noqa: F401,E402  (a test dependency: missing is a failure)

from fowt_tune.simulate.openfast import find_openfast  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
TUNING = ROOT / "schedules" / "iea15_rosco" / "DISCON.IN"


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    if find_openfast(required=False) is None:
        pytest.skip("OpenFAST not found")
    import pandas as pd
    from click.testing import CliRunner

    from fowt_tune.cli.main import main

    out = tmp_path_factory.mktemp("flight")
    res = CliRunner().invoke(main, [
        "simulate", str(CASE), "--engine", "openfast", "--discon", str(TUNING), "--wind", "14",
        "-T", "60", "--dt-out", "0.1", "--skip", "20", "-o", str(out / "series.csv"),
        *[a for p in _lin_files() for a in ("--init-lin", str(p))],
        "--stats", str(out / "stats.csv")])
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "series.csv"), pd.read_csv(out / "stats.csv"), res.output


def _lin_files():
    from fowt_tune.simulate.openfast_deck import rosco_example_model

    return sorted((rosco_example_model().parent / "linearizations").glob("lin_09.*.lin"))


def _last_period(data):
    import yaml

    case = yaml.safe_load(CASE.read_text())
    k_t = case["platform"]["pitch_stiffness"]
    period = 2 * math.pi / math.sqrt(k_t / case["platform"]["pitch_inertia"])
    return data[data.time >= data.time.iloc[-1] - period], case


def test_rotor_speed_is_rated(flight):
    from fowt_tune.readers.discon import read_discon

    data, _, _ = flight
    assert data.time.iloc[-1] == pytest.approx(60.0)
    last, _ = _last_period(data)
    rated = float(read_discon(TUNING)["PC_RefSpd"])          # direct drive: rotor = gen speed
    assert last.rotor_speed.mean() == pytest.approx(rated, rel=0.01)
    # the SI channel is OpenFAST's RotSpeed in rpm
    assert last.RotSpeed.mean() * math.pi / 30 == pytest.approx(last.rotor_speed.mean())


def test_platform_tilt_is_openfast_steady_tilt(flight):
    from fowt_tune.readers.openfast_lin import read_lin_file

    data, _, _ = flight
    last, _ = _last_period(data)
    lin = read_lin_file(_lin_files()[0])
    assert lin.wind_speed == pytest.approx(14.0)
    i = next(k for k, d in enumerate(lin.x.description) if "Platform pitch tilt" in d)
    assert last.phi.mean() == pytest.approx(float(lin.x.op[i]), rel=0.10)


def test_tilt_against_rigid_statics_is_measured(flight, record_property):
    data, _, _ = flight
    last, case = _last_period(data)
    thrust = last.RotThrust.mean() * 1e3                      # kN -> N
    h_t = case["turbine"]["hub_height"]
    k_t = case["platform"]["pitch_stiffness"]
    assert 1e6 < thrust < 2.5e6                               # above rated, 14 m/s
    ratio = last.phi.mean() / (h_t * thrust / k_t)
    record_property("tilt_over_rigid_statics", ratio)
    print(f"mean tilt / (h_t*F_a/K_t) = {ratio:.3f}")
    assert 0.3 < ratio < 1.0        # measured 0.46: OpenFAST tilts less than the 1-DOF statics


def test_statistics_table_is_the_2dof_table(flight):
    data, stats, output = flight
    assert "platform pitch [deg]" in output and "tower-base DEL [MN.m]" in output
    row = stats[(stats.iloc[:, 0] == "rotor speed [rpm]") & (stats.iloc[:, 1] == "mean")]
    after = data[data.time >= 20.0]
    assert float(row.iloc[0, 2]) == pytest.approx(after.RotSpeed.mean(), rel=1e-6)
