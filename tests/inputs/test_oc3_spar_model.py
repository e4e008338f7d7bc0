"""The NREL 5 MW on the OC3-Hywind spar, assembled by examples/nrel5mw_oc3spar/build_model.py
from FAST v8's certification-test data and ROSCO's NREL-5MW model, read back by fowt-tune:
the platform-pitch frequency against the published one (Jonkman 2010, NREL/TP-500-47535:
0.0343 Hz in FAST's free decay), which pitching about the water line misses by a factor 1.8."""

from __future__ import annotations

import importlib.util
import math

import pytest

import openfast_io  # noqa: F401  (a test dependency)

from fowt_tune.inputs.openfast_model import read_openfast_model
from tests.conftest import ROOT

BUILDER = ROOT / "examples" / "nrel5mw_oc3spar" / "build_model.py"


@pytest.fixture(scope="module")
def oc3(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("build_oc3", BUILDER)
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    fst = builder.build(tmp_path_factory.mktemp("oc3"))
    return read_openfast_model(fst)


def test_oc3_pitch_frequency_is_the_published_one(oc3):
    published = 2.0 * math.pi * 0.0343  # rad/s
    assert oc3.pitch_frequency == pytest.approx(published, rel=0.02)
    about_water_line = math.sqrt(oc3.details["stiffness_about_reference"].value
                                 / oc3.details["pitch_inertia_about_reference"].value)
    assert about_water_line < 0.6 * published
    # the spar rotates about a point near its centre of mass, 70 m below the water line
    assert -75.0 < oc3.details["pitch_rotation_point"].value < -60.0
    assert oc3.turbine["hub_height"].value == pytest.approx(
        90.0 - oc3.details["pitch_rotation_point"].value, abs=0.01)


def test_oc3_structure_is_the_published_one(oc3):
    # Jonkman 2010: platform 7,466,330 kg + tower 249,718 kg + RNA 350,000 kg; hydrostatic
    # restoring in pitch -4.999e9 N m/rad (the buoyancy below the water line)
    assert oc3.details["structure_mass"].value == pytest.approx(7466330 + 249718 + 350000,
                                                                 rel=0.01)
    assert oc3.details["hydrostatic_stiffness"].value == pytest.approx(-4.999e9, rel=0.002)
    # viscous drag of the 120 m column (Cd 0.6) about the rotation point
    assert oc3.platform["pitch_quadratic_damping"].value > 1e10


def test_the_example_case_holds_the_derived_numbers(oc3):
    from fowt_tune.inputs.case import load_case

    case = load_case(ROOT / "examples" / "nrel5mw_oc3spar" / "case.yaml")
    for name in ("pitch_inertia", "pitch_stiffness", "pitch_damping",
                 "pitch_quadratic_damping"):
        assert getattr(case.platform, name) == pytest.approx(oc3.platform[name].value,
                                                             rel=2e-5), name
    assert case.turbine.hub_height == pytest.approx(oc3.turbine["hub_height"].value, abs=1e-3)
    assert case.turbine.gearbox_ratio == oc3.turbine["gearbox_ratio"].value
