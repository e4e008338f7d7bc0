"""The targets a DISCON.IN declares in its header are read back as the case gave them, so the
gate judges a file against its own design target."""
import numpy as np
import pytest
import yaml

from fowt_tune.rosco.header import header_schedule, parse_header_schedule, target_per_point
from fowt_tune.readers.discon import read_discon
from fowt_tune.rosco.verify import declared_target

from ..conftest import ROOT


@pytest.mark.parametrize("value", [0.25, 7.12512, [0.1, 0.2, 0.25],
                                   {"wind_speed": [11.0, 13.5, 30.0], "value": [0.12, 0.2, 0.25]}])
def test_round_trip(value):
    token = header_schedule(value)
    assert " " not in token
    assert parse_header_schedule(token) == value


def test_float_noise_is_rounded_within_the_writer_tolerance():
    assert parse_header_schedule(header_schedule(0.1 + 0.2)) == pytest.approx(0.3, rel=1e-12)


@pytest.mark.parametrize("token", ["{'wind_speed':", "abc", "1:2:3", "3:0.1,2:0.2", ""])
def test_unreadable_tokens_are_no_target(token):
    assert parse_header_schedule(token) is None


def test_per_wind_speed_target_is_linear_and_held_at_the_ends():
    target = {"wind_speed": [11.0, 15.0], "value": [0.12, 0.25]}
    got = target_per_point(target, np.array([10.0, 11.0, 13.0, 15.0, 20.0]))
    np.testing.assert_allclose(got, [0.12, 0.12, 0.185, 0.25, 0.25], rtol=0, atol=1e-15)
    assert np.isnan(target_per_point([0.1, 0.2], np.array([1.0, 2.0, 3.0]))).all()
    assert np.isnan(target_per_point(None, np.array([1.0]))).all()


def test_the_committed_quick_start_declares_the_example_case_target():
    case = yaml.safe_load((ROOT / "examples" / "iea15_volturnus" / "case.yaml").read_text())
    disc = read_discon(ROOT / "schedules" / "iea15_quickstart" / "DISCON.IN")
    target = case["control"]["zeta_plt"]
    assert isinstance(target, dict) and case["control"]["k_beta_strategy"] == "recommended"
    # 'recommended' declares the target it designed for at each above-rated wind speed:
    # the case's own there (every point of the quick start is within reach)
    declared = declared_target(disc)
    speeds = np.asarray(declared["wind_speed"])
    assert speeds[0] == 11.0 and speeds[-1] == 24.0
    np.testing.assert_allclose(declared["value"],
                               np.interp(speeds, target["wind_speed"], target["value"]),
                               atol=1e-12)
