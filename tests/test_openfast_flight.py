"""A CI-sized OpenFAST flight (needs an OpenFAST executable: $FOWT_TUNE_OPENFAST or PATH).

`fowt-tune simulate --engine openfast` flies a committed tuning for 60 s in steady 14 m/s
wind in ROSCO 2.10.6's IEA-15 UMaineSemi model. Checked against OpenFAST's own outputs and
the case's rigid-platform statics:

- above rated the speed loop holds the rotor at rated: mean RotSpeed within 1 % of the
  tuning's PC_RefSpd (0.79168 rad/s);
- the mean platform tilt balances the mean thrust moment: phi = h_t·F_a/K_t within 10 %, with
  F_a OpenFAST's mean RotThrust and h_t, K_t from examples/iea15_volturnus/case.yaml.

Means are taken over the last platform period 2π/ν_plt, ν_plt = sqrt(K_t/J_t), so the
start-up oscillation of the platform averages out.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

pytest.importorskip("openfast_io")
pytest.importorskip("rosco")

from fowt_tune.simulate.openfast import find_openfast  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
TUNING = ROOT / "schedules" / "iea15_coupled_0.25" / "DISCON.IN"


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    if find_openfast(required=False) is None:
        pytest.skip("OpenFAST not found")
    import pandas as pd
    from click.testing import CliRunner

    from fowt_tune.cli import main

    out = tmp_path_factory.mktemp("flight")
    res = CliRunner().invoke(main, [
        "simulate", str(CASE), "--engine", "openfast", "--discon", str(TUNING), "--wind", "14",
        "-T", "60", "--dt-out", "0.1", "--skip", "20", "-o", str(out / "series.csv"),
        "--stats", str(out / "stats.csv")])
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "series.csv"), pd.read_csv(out / "stats.csv"), res.output


def _last_period(data):
    import yaml

    case = yaml.safe_load(CASE.read_text())
    k_t = case["platform"]["pitch_stiffness"]
    period = 2 * math.pi / math.sqrt(k_t / case["platform"]["pitch_inertia"])
    return data[data.time >= data.time.iloc[-1] - period], case


def test_rotor_speed_is_rated(flight):
    from fowt_tune.discon.reader import read_discon

    data, _, _ = flight
    assert data.time.iloc[-1] == pytest.approx(60.0)
    last, _ = _last_period(data)
    rated = float(read_discon(TUNING)["PC_RefSpd"])          # direct drive: rotor = gen speed
    assert last.rotor_speed.mean() == pytest.approx(rated, rel=0.01)
    # the SI channel is OpenFAST's RotSpeed in rpm
    assert last.RotSpeed.mean() * math.pi / 30 == pytest.approx(last.rotor_speed.mean())


def test_platform_tilt_balances_the_thrust_moment(flight):
    data, _, _ = flight
    last, case = _last_period(data)
    thrust = last.RotThrust.mean() * 1e3                      # kN -> N
    h_t = case["turbine"]["hub_height"]
    k_t = case["platform"]["pitch_stiffness"]
    assert thrust > 1e6                                       # above rated: 1-2 MN
    assert last.phi.mean() == pytest.approx(h_t * thrust / k_t, rel=0.10)


def test_statistics_table_is_the_2dof_table(flight):
    data, stats, output = flight
    assert "platform pitch [deg]" in output and "tower-base DEL [MN.m]" in output
    row = stats[(stats.iloc[:, 0] == "rotor speed [rpm]") & (stats.iloc[:, 1] == "mean")]
    after = data[data.time >= 20.0]
    assert float(row.iloc[0, 2]) == pytest.approx(after.RotSpeed.mean(), rel=1e-6)
