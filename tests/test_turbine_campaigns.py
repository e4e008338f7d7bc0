"""The OpenFAST comparisons of the other turbines (benchmarks/bench_openfast_turbines.py):
the summary pairs seeds and computes changes and targets as stated; the initial surge is
the moored static equilibrium (checked against MoorPy's own linear stiffness)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from benchmarks import bench_openfast_turbines as bench


def _row(tuning, v, seed, std, power=5.0, kind="turbulent"):
    row = dict(engine="openfast", turbine="oc3", kind=kind, tuning=tuning, wind_speed=v,
               seed=seed, duration=700.0, skip=100.0, status="ok")
    for m in bench.campaign.TARGETS:
        row[m] = 1.0
    row.update(ptfm_pitch_std_deg=std, power_mean_MW=power, oscillation=1.0)
    return row


def test_summary_pairs_the_seeds_both_tunings_flew():
    results = pd.DataFrame([
        _row("ref", 14.0, 1, 1.0), _row("ref", 14.0, 2, 3.0), _row("ref", 14.0, 3, 100.0),
        _row("new", 14.0, 1, 0.5), _row("new", 14.0, 2, 2.5),
        _row("new", 14.0, 3, 0.1) | {"status": "failed"}])
    s = bench.summarize(results, "ref")
    std = s[s.metric == "ptfm_pitch_std_deg"].iloc[0]
    # seeds 1 and 2 only (seed 3 failed for "new"): (1 + 3)/2 against (0.5 + 2.5)/2
    assert std.seeds == 2 and std.reference == 2.0 and std.value == 1.5
    assert std.change == pytest.approx(-0.25) and std.met == "yes"
    power = s[s.metric == "power_mean_MW"].iloc[0]
    assert power.met == "yes" and power.target == "within 0.5%"


def test_tables_come_from_the_summary_alone():
    results = pd.DataFrame([_row("ref", 18.0, 1, 2.0), _row("new", 18.0, 1, 2.2)])
    text = bench.markdown(bench.summarize(results, "ref"), "ref")
    assert "**new against ref, turbulent, statistics over 100-700 s**" in text
    assert "| 18 | 1 | platform pitch std [deg] | 2.000 | 2.200 | +10.0% | lower than ref " \
           "| NO |" in text


def test_oscillation_ratio_of_a_growing_and_a_steady_record():
    t = np.arange(0.0, 700.0, 0.05)
    steady = pd.DataFrame({"time": t, "phi": 0.01 * np.sin(0.2 * t)})
    growing = pd.DataFrame({"time": t, "phi": 0.01 * np.exp(0.005 * t) * np.sin(0.2 * t)})
    assert bench.oscillation(steady, skip=100.0) == pytest.approx(1.0, abs=0.02)
    # the envelope grows by exp(0.005 * 400) = 7.4 between the two 200-s windows' middles
    assert bench.oscillation(growing, skip=100.0) == pytest.approx(math.exp(2.0), rel=0.05)


#: The OC3-Hywind lines (Jonkman 2010, NREL/TP-500-47535, table 3-1; the delta connection
#: lumped into one line per fairlead as FAST's certification test 24) in MoorDyn v2's layout.
OC3_MOORDYN = """--------------------- MoorDyn Input File ------------------------------------
OC3-Hywind lines
---------------------- LINE TYPES ------------------------------------------
Name  Diam  MassDen  EA  BA/-zeta  EI  Cd  Ca  CdAx  CaAx
(-)  (m)  (kg/m)  (N)  (N-s/-)  (N-m^2)  (-)  (-)  (-)  (-)
main  0.09  77.7066  384.243e6  -0.8  0.0  1.6  1.0  0.1  0.0
---------------------- POINTS --------------------------------
ID  Attachment  X  Y  Z  M  V  CdA  CA
(-)  (-)  (m)  (m)  (m)  (kg)  (m^3)  (m^2)  (-)
1  Fixed  853.87  0.0  -320.0  0  0  0  0
2  Fixed  -426.94  739.47  -320.0  0  0  0  0
3  Fixed  -426.94  -739.47  -320.0  0  0  0  0
4  Vessel  5.2  0.0  -70.0  0  0  0  0
5  Vessel  -2.6  4.5  -70.0  0  0  0  0
6  Vessel  -2.6  -4.5  -70.0  0  0  0  0
---------------------- LINES --------------------------------------
Line  LineType  AttachA  AttachB  UnstrLen  NumSegs  Outputs
(-)  (-)  (-)  (-)  (m)  (-)  (-)
1  main  1  4  902.2  20  -
2  main  2  5  902.2  20  -
3  main  3  6  902.2  20  -
---------------------- SOLVER OPTIONS ---------------------------------------
0.001  DTM  - time step (s)
------------------------- END --------------------------------------
"""


def test_initial_surge_is_the_moored_equilibrium(tmp_path):
    """For a small thrust the surge is thrust over the lines' linear surge stiffness (MoorPy's
    coupled stiffness, as init derives K_t); pitched by phi, the fairleads 70 m below the
    reference point swing 70·sin(phi) upwind, and the platform surges as much further to
    keep the lines' tension."""
    from fowt_tune.inputs.openfast_model import mooring_stiffness

    moordyn = tmp_path / "OC3_MoorDyn.dat"
    moordyn.write_text(OC3_MOORDYN)
    k11 = mooring_stiffness(moordyn, 320.0)[0, 0]
    assert bench.moored_surge(moordyn, 320.0, 1e4) == pytest.approx(1e4 / k11, rel=0.02)
    shift = bench.moored_surge(moordyn, 320.0, 1e4, pitch=0.05) - \
        bench.moored_surge(moordyn, 320.0, 1e4)
    assert shift == pytest.approx(70.0 * math.sin(0.05), rel=0.05)


def test_map_file_keeps_the_moordyn_lines(tmp_path):
    """The MAP++ file linearizations use in place of MoorDyn: the same line type (diameter,
    mass per length, EA), anchors at the sea bed (MAP's `depth`), fairleads and unstretched
    lengths, read back from its tables."""
    moordyn = tmp_path / "OC3_MoorDyn.dat"
    moordyn.write_text(OC3_MOORDYN)
    text = bench.map_from_moordyn(moordyn, 320.0)
    sections = {}
    for line in text.splitlines():
        if line.startswith("---"):
            name = line.strip("- ").split("-")[0].strip()
            sections[name] = []
        elif not line.startswith("(") and line.split():
            sections[name].append(line.split())
    types = sections["LINE DICTIONARY"][1:]
    assert [[float(x) for x in types[0][1:4]]] == [[0.09, 77.7066, 384.243e6]]
    nodes = sections["NODE PROPERTIES"][1:]
    assert [n[1] for n in nodes] == ["fix"] * 3 + ["Vessel"] * 3
    assert [n[4] for n in nodes[:3]] == ["depth"] * 3
    assert [float(n[2]) for n in nodes] == [853.87, -426.94, -426.94, 5.2, -2.6, -2.6]
    assert [float(n[4]) for n in nodes[3:]] == [-70.0] * 3
    lines = sections["LINE PROPERTIES"][1:]
    assert [(r[2], r[3], r[4]) for r in lines] == [("902.2", "1", "4"), ("902.2", "2", "5"),
                                                  ("902.2", "3", "6")]
