"""The OpenFAST linearization run folder (fowt_tune.simulate.linearize), read back with
openfast-io, without running OpenFAST."""

from __future__ import annotations

import math

import pytest

import openfast_io  # noqa: F401  (a test dependency)

from fowt_tune.inputs.errors import InputError
from fowt_tune.simulate.linearize import (AERO_SETTINGS, LIN_CHANNELS, LinearizationSetup,
                                          initial_states, prepare_linearization, set_values)
from fowt_tune.simulate.openfast_deck import rosco_example_model
from tests.conftest import read_deck_back




@pytest.mark.parametrize("aero", list(AERO_SETTINGS))
def test_linearization_folder_has_the_trim_and_the_aero_setting(tmp_path, aero):
    model = rosco_example_model()
    lin = sorted((model.parent / "linearizations").glob("lin_11.*.lin"))
    start = initial_states(lin, [16.0])[16.0]
    run = prepare_linearization(LinearizationSetup(model=str(model), aero=aero, tmax=900.0,
                                                   azimuths=12), 16.0, tmp_path / "V16",
                                initial=start)
    vt = read_deck_back(run.fst)
    fst = vt["Fst"]
    assert [str(fst[k]) for k in ("Linearize", "CalcSteady")] == ["True", "True"]
    assert [int(fst[k]) for k in ("TrimCase", "NLinTimes", "LinInputs", "LinOutputs")] == [
        3, 12, 1, 1]
    assert float(fst["TMax"]) == 900.0 and float(fst["TStart"]) == 0.0
    assert int(vt["AeroDyn"]["DBEMT_Mod"]) == AERO_SETTINGS[aero][0]
    assert int(vt["AeroDyn"]["UA_Mod"]) == 0
    assert int(vt["HydroDyn"]["RdtnMod"]) == 2 and int(vt["HydroDyn"]["ExctnMod"]) == 0
    assert int(vt["SeaState"]["WaveMod"]) == 0
    sd = vt["ServoDyn"]
    assert (int(sd["PCMode"]), int(sd["VSContrl"])) == (0, 1)
    # OpenFAST 5 holds a PCMode-0 pitch at PitNeut: the trim starts from the initial pitch
    assert float(sd["PitNeut(1)"]) == pytest.approx(math.degrees(start.pitch))
    rpm = start.rotor_speed * 30 / math.pi
    assert float(sd["VS_RtGnSp"]) < rpm < float(sd["VS_RtGnSp"]) * 1.01
    assert float(vt["InflowWind"]["HWindSpeed"]) == 16.0
    assert float(vt["ElastoDyn"]["PtfmSurge"]) == pytest.approx(start.surge)
    for name in LIN_CHANNELS["ElastoDyn"]:
        assert vt["outlist"]["ElastoDyn"][name] is True
    assert vt["outlist"]["ElastoDyn"]["Azimuth"] is False
    assert set(n for n, on in vt["outlist"]["AeroDyn"].items() if on is True) == set(
        LIN_CHANNELS["AeroDyn"])


def test_map_in_place_of_moordyn_and_bad_settings(tmp_path):
    model = rosco_example_model()
    mapfile = model.parent / (model.stem + "_MAP.dat")
    run = prepare_linearization(LinearizationSetup(model=str(model), mooring=str(mapfile)),
                                16.0, tmp_path / "V16")
    fst = read_deck_back(run.fst)["Fst"]
    assert int(fst["CompMooring"]) == 1
    with pytest.raises(InputError, match="unknown aerodynamic setting"):
        prepare_linearization(LinearizationSetup(model=str(model), aero="vortex"), 16.0,
                              tmp_path / "x")
    with pytest.raises(InputError, match="MAP"):
        prepare_linearization(LinearizationSetup(model=str(model), mooring=str(tmp_path / "no")),
                              16.0, tmp_path / "y")
    f = tmp_path / "in.dat"
    f.write_text("1   Alpha  - a\n2   Beta   - b\n")
    set_values(f, {"Beta": 7})
    assert f.read_text() == "1   Alpha  - a\n7   Beta   - b\n"
    with pytest.raises(InputError, match="no 'Gamma' line"):
        set_values(f, {"Gamma": 1})


def test_a_model_without_its_radiation_state_space_is_refused_before_openfast(tmp_path):
    """HydroDyn's RdtnMod 2 reads <PotFile>.ss; a model that ships only the WAMIT files (the
    IEA-22 semi) gets an error naming the file and the field, not OpenFAST's FATAL ERROR after
    the deck is written."""
    from fowt_tune.simulate.linearize import check_radiation_model

    (tmp_path / "HydroData").mkdir()
    hydro = tmp_path / "HydroDyn.dat"
    hydro.write_text("---- HydroDyn ----\n1   PotMod   - potential flow\n"
                     '"HydroData/semi"   PotFile   - WAMIT root\n')
    with pytest.raises(InputError, match=r"semi\.ss is not there") as err:
        check_radiation_model(hydro)
    assert "PotFile" in str(err.value) and "HydroDyn.dat" in str(err.value)
    (tmp_path / "HydroData" / "semi.ss").write_text("")
    check_radiation_model(hydro)
    hydro.write_text(hydro.read_text().replace("1   PotMod", "0   PotMod"))
    (tmp_path / "HydroData" / "semi.ss").unlink()
    check_radiation_model(hydro)   # no potential flow: nothing to linearize there
