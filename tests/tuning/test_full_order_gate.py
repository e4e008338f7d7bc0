"""The full-order closed loop in the gate (issue 31 item 4): where the case names a plant
model, `check --case` and `schedule` add ROSCO's loop closed around it (the predictor of
`fowt-tune predict`, no second controller model) as *_full_order columns, and its findings:
`unstable_full_order` and `overspeed` (the expected maximum rotor speed over 600 s above
control.overspeed_limit × rated, default 1.2)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.inputs.case import load_case
from fowt_tune.readers.discon import read_discon
from fowt_tune.tuning.full_order import FULL_ORDER_COLUMNS
from tests.conftest import EXAMPLE_CASE, ROOT, ROSCO_SHIPPED_DISCON

RATED = 0.79168          # rad/s, examples/iea15_volturnus/case.yaml
SLOWED = ROOT / "schedules" / "iea15_coupled_0.25" / "DISCON.IN"   # the PI at 0.05 rad/s


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def check_json(discon, *extra):
    res = run("check", discon, "--case", EXAMPLE_CASE, "--format", "json", *extra)
    assert res.exit_code in (0, 1), res.output
    return res.exit_code, json.loads(res.output)


def _codes(doc):
    return {f["code"]: f for f in doc["findings"]}


@pytest.fixture(scope="module")
def predicted():
    """`fowt-tune predict`'s table of ROSCO's file and the slowed PI, with the PSDs."""
    from fowt_tune.tuning.predict import case_predictions

    case = load_case(EXAMPLE_CASE)
    return case_predictions(case, [read_discon(ROSCO_SHIPPED_DISCON), read_discon(SLOWED)],
                            names=["rosco", "slowed"], keep_psd=True)


def test_check_case_columns_are_the_predictors(predicted):
    """One analysis: check --case's full-order columns are `predict`'s numbers at the same
    wind speeds (the same function, called by the gate), and the expected maximum agrees
    with Davenport's formula evaluated here on the predicted rotor-speed PSD:
    Ω_op + (a + 0.5772/a)·σ, a = sqrt(2·ln(ν0·600 s)), ν0 = sqrt(m2/m0) in Hz."""
    _, doc = check_json(ROSCO_SHIPPED_DISCON)
    rows = pd.DataFrame(doc["closed_loop"])
    assert set(FULL_ORDER_COLUMNS) <= set(rows.columns)
    v = rows.wind_speed.to_numpy(float)
    j = [int(np.flatnonzero(predicted.wind_speed == x)[0]) for x in v]
    np.testing.assert_allclose(rows.rotor_speed_max_full_order,
                               predicted.values["rotor_speed_max"][0, j], rtol=1e-9)
    np.testing.assert_allclose(rows.zeta_plt_full_order,
                               predicted.modes["platform_pitch"][1][0, j], rtol=1e-9)
    np.testing.assert_allclose(rows.nu_rot_full_order, predicted.modes["rotor"][0][0, j],
                               rtol=1e-9)
    assert rows.stable_full_order.tolist() == predicted.stable[0, j].tolist()
    psd = predicted.psd["rotor_speed"]["wind"][0] + predicted.psd["rotor_speed"]["sea"][0]
    w = predicted.psd["w"]
    m0 = np.trapezoid(psd, w, axis=-1)
    m2 = np.trapezoid(psd * (w / (2 * math.pi)) ** 2, w, axis=-1)
    a = np.sqrt(2 * np.log(np.sqrt(m2 / m0) * 600.0))
    expected = predicted.rotor_speed + (a + 0.5772156649 / a) * np.sqrt(m0)
    np.testing.assert_allclose(rows.rotor_speed_max_full_order, expected[j], rtol=1e-6)
    # the 2-DOF columns stay beside them, unchanged
    assert {"zeta_plt_coupled", "stable", "zeta_plt_ideal"} <= set(rows.columns)


@pytest.mark.parametrize("discon", [ROSCO_SHIPPED_DISCON, SLOWED], ids=["rosco", "slowed"])
def test_overspeed_is_where_the_predicted_maximum_exceeds_the_limit(discon):
    """The `overspeed` error names exactly the points whose expected maximum (the file's own
    full-order column) exceeds 1.2 × rated; at a limit above the largest it is gone (exit 0
    for ROSCO's file, whose other findings are warnings)."""
    code, doc = check_json(discon)
    rows = pd.DataFrame(doc["closed_loop"])
    over = rows.wind_speed[rows.stable_full_order
                           & (rows.rotor_speed_max_full_order > 1.2 * RATED)].tolist()
    found = _codes(doc).get("overspeed")
    if over:
        assert found is not None and found["severity"] == "error" and code == 1
        assert found["wind_speeds"] == over
    else:
        assert found is None
    top = rows.rotor_speed_max_full_order.max() / RATED
    code, doc = check_json(discon, "--overspeed-limit", round(top + 0.01, 2))
    assert "overspeed" not in _codes(doc)
    if discon == ROSCO_SHIPPED_DISCON:
        assert code == 0


def test_the_slowed_pi_overspeeds_and_rosco_s_file_is_near_the_limit():
    """What the prediction gives (the numbers reported on BOARD.md): the PI slowed to
    0.05 rad/s (iea15_coupled_0.25) is predicted far above 120 % of rated above 12 m/s;
    ROSCO's shipped file within a few percent of it at the top wind speeds."""
    _, slowed = check_json(SLOWED)
    _, rosco = check_json(ROSCO_SHIPPED_DISCON)
    s = pd.DataFrame(slowed["closed_loop"]).set_index("wind_speed")
    r = pd.DataFrame(rosco["closed_loop"]).set_index("wind_speed")
    assert (s.rotor_speed_max_full_order.loc[12:] > 1.3 * RATED).all()
    assert "overspeed" in _codes(slowed)
    assert (r.rotor_speed_max_full_order < 1.25 * RATED).all()
    assert (r.rotor_speed_max_full_order.loc[14:] > 1.1 * RATED).all()


def test_schedule_csv_carries_the_full_order_columns(tmp_path):
    """schedule.csv: the full-order columns after the 2-DOF ones (units line from
    FULL_ORDER_COLUMNS), NaN below rated, equal to check --case's on the written file."""
    out = tmp_path / "out"
    res = run("schedule", EXAMPLE_CASE, "-o", out, "-q", "--overspeed-limit", 1.5)
    assert res.exit_code == 0, res.output
    frame = pd.read_csv(out / "schedule.csv", comment="#")
    names = list(frame.columns)
    assert names[-len(FULL_ORDER_COLUMNS):] == list(FULL_ORDER_COLUMNS)
    assert names.index("stable_ideal") < names.index("stable_full_order")
    below = ~frame.above_rated.astype(bool)
    assert frame.loc[below, "rotor_speed_max_full_order"].isna().all()
    assert not frame.loc[below, "stable_full_order"].astype(bool).any()
    _, doc = check_json(out / "DISCON.IN", "--overspeed-limit", 1.5)
    rows = pd.DataFrame(doc["closed_loop"])
    above = frame[~below]
    np.testing.assert_allclose(above.rotor_speed_max_full_order,
                               rows.rotor_speed_max_full_order, rtol=1e-9)
    units = (out / "schedule.csv").read_text().splitlines()[0].removeprefix("# units: ")
    assert units.split(",")[-1] == "rad/s"


def test_a_case_without_plant_model_has_no_full_order_analysis(tmp_path):
    """The 2-DOF gate stands alone where the case names no plant model."""
    case = tmp_path / "case.yaml"
    case.write_text("\n".join(
        line for line in EXAMPLE_CASE.read_text().splitlines()
        if not line.startswith("plant_model:")).replace(
        "sensitivities: ", f"sensitivities: {EXAMPLE_CASE.parent}/").replace(
        "performance_file: ", f"performance_file: {EXAMPLE_CASE.parent}/") + "\n")
    res = run("check", ROSCO_SHIPPED_DISCON, "--case", case, "--format", "json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert not set(FULL_ORDER_COLUMNS) & set(doc["closed_loop"][0])
    assert not {"overspeed", "unstable_full_order"} & set(_codes(doc))


def test_overspeed_limit_is_checked_and_needs_a_case():
    res = run("check", ROSCO_SHIPPED_DISCON, "--case", EXAMPLE_CASE, "--overspeed-limit",
              0.9)
    assert res.exit_code == 2 and "overspeed_limit" in res.output and "0.9" in res.output
    res = run("check", ROSCO_SHIPPED_DISCON, "--overspeed-limit", 1.3)
    assert res.exit_code == 2 and "--overspeed-limit needs --case" in res.output
    res = run("schedule", EXAMPLE_CASE, "-o", "unused", "--overspeed-limit", 0.5)
    assert res.exit_code == 2 and "--overspeed-limit 0.5" in res.output


def test_rosco_s_overspeed_agrees_with_its_openfast_flights():
    """ROSCO's shipped file fails `overspeed` at 23-24 m/s, the prediction's trend past what
    OpenFAST flew: in the committed campaign (openfast/results.csv, OpenFAST rows, 22 m/s,
    seeds 1-3) its maximum rotor speed averages 120 % of rated within 0.5 %, and the
    predicted maximum at 22 m/s is within 1 % of that mean."""
    flights = pd.read_csv(ROOT / "examples" / "iea15_volturnus" / "openfast" / "results.csv",
                          comment="#")
    flown = flights[(flights.engine == "openfast") & (flights.kind == "turbulent")
                    & (flights.tuning == "rosco") & (flights.wind_speed == 22.0)]
    assert len(flown) == 3
    flown_max = flown.rotor_speed_max_rpm.mean() * math.pi / 30.0
    assert abs(flown_max / (1.2 * RATED) - 1.0) < 0.005
    _, doc = check_json(ROSCO_SHIPPED_DISCON)
    rows = pd.DataFrame(doc["closed_loop"]).set_index("wind_speed")
    assert abs(rows.rotor_speed_max_full_order.loc[22.0] / flown_max - 1.0) < 0.01
    assert _codes(doc)["overspeed"]["wind_speeds"] == [23.0, 24.0]


def test_the_slowed_pi_overspeeds_in_openfast():
    """The file the gate fails with `overspeed` overspeeds in OpenFAST: flown at 18 m/s
    (openfast/overspeed.csv, benchmarks/bench_openfast_overspeed.py, the committed file's
    sha256) its maximum rotor speed over 60-300 s exceeds 1.2 × rated, and the gate's
    `overspeed` error names 18 m/s."""
    from fowt_tune.provenance import file_sha256

    flown = pd.read_csv(ROOT / "examples" / "iea15_volturnus" / "openfast" / "overspeed.csv")
    assert len(flown) == 1 and flown.status[0] == "ok"
    assert flown.discon_sha256[0] == file_sha256(SLOWED)
    assert flown.wind_speed[0] == 18.0
    assert flown.rotor_speed_max_rpm[0] * math.pi / 30.0 > 1.2 * RATED
    _, doc = check_json(SLOWED)
    assert 18.0 in _codes(doc)["overspeed"]["wind_speeds"]
