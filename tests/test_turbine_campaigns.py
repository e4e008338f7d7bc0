"""The OpenFAST comparisons of the other turbines (benchmarks/bench_openfast_turbines.py):
the summary pairs seeds and computes changes and targets as stated; the initial surge is
the moored static equilibrium (checked against MoorPy's own linear stiffness)."""

from __future__ import annotations

import math
import re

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


def test_pitch_ranges_of_a_decaying_trace():
    """Over the first and the last 50 s of 2·exp(-a t)·sin(w t) (200 s): the range is the
    largest minus the smallest of the window's end values and its extrema, which lie at
    w t = atan(w / a) + k·pi (closed form)."""
    a, w = 0.01, 0.2
    t = np.arange(0.0, 200.0001, 0.01)

    def f(x):
        return 2.0 * math.exp(-a * x) * math.sin(w * x)

    extrema = [(math.atan(w / a) + k * math.pi) / w for k in range(20)]
    first, last = bench.pitch_ranges({"t": t.tolist(), "phi_deg": [f(x) for x in t]})
    for got, (lo, hi) in ((first, (0.0, 50.0)), (last, (150.0, 200.0))):
        values = [f(lo), f(hi)] + [f(x) for x in extrema if lo <= x <= hi]
        assert got == pytest.approx(max(values) - min(values), rel=1e-5)


def test_speed_pi_at_floor_of_a_half_wave_above_the_floor(tmp_path):
    """PC_PICommand = floor + A·max(0, sin t) over whole periods, read back from a ROSCO-style
    debug file: the PI is within the tolerance d of the floor where sin t < d/A, a share
    1/2 + asin(d/A)/pi, and its mean height above the floor is A/pi (closed forms)."""
    amplitude, floor = 0.01, 0.05
    t = np.linspace(0.0, 20 * math.pi, 20001)[:-1]
    command = floor + amplitude * np.maximum(0.0, np.sin(t))
    rows = "\n".join(f"{a:.10f} {b:.10f} {c:.10f} 11.5" for a, b, c in zip(t, command,
                                                                          np.full_like(t, floor)))
    path = tmp_path / "x.RO.dbg"
    path.write_text(" Generated by a test\n Time PC_PICommand PC_MinPit WE_Vw\n"
                    " (sec) [rad] [rad] [m/s]\n" + rows + "\n")
    dbg = bench.read_rosco_debug(path)
    assert list(dbg.columns) == ["Time", "PC_PICommand", "PC_MinPit", "WE_Vw"]
    share, above = bench.speed_pi_at_floor(dbg)
    d = bench.FLOOR_TOLERANCE
    # 2000 samples a period: each of its two crossings is placed to 1/2000 of a period
    assert share == pytest.approx(0.5 + math.asin(d / amplitude) / math.pi, abs=1e-3)
    assert above == pytest.approx(amplitude / math.pi, rel=1e-3)


# ----------------------------------------------------------------------------- committed OC3

OC3 = bench.TURBINES["oc3"]


@pytest.fixture(scope="module")
def oc3_outputs():
    return bench.read_outputs("oc3")


def test_oc3_readme_block_is_the_committed_csvs(oc3_outputs):
    results, summary = oc3_outputs
    text = (OC3.folder / "README.md").read_text()
    begin, end = text.index(bench.README_BEGIN), text.index(bench.README_END)
    assert text[begin:end] == bench.readme_block("oc3", results, summary), \
        "regenerate: python benchmarks/bench_openfast_turbines.py oc3 --collect"


def test_oc3_summary_is_the_results(oc3_outputs):
    results, summary = oc3_outputs
    fresh = bench.summarize(results, OC3.reference)
    assert len(fresh) == len(summary)
    if len(fresh):
        assert list(fresh.metric) == list(summary.metric)
        assert list(fresh.tuning) == list(summary.tuning)
        for col in ("reference", "value"):
            np.testing.assert_allclose(summary[col], fresh[col], rtol=2e-5, err_msg=col)
        # change = value / reference - 1 from two 6-digit numbers: known to (1 + change)·1e-5
        np.testing.assert_allclose(summary.change, fresh.change, rtol=0,
                                   atol=2e-5 * (1 + np.abs(fresh.change).max()), err_msg="change")
    # the planned matrix is all there, flown or not
    planned = bench.plan("oc3", OC3.out / "runs")
    assert len(results) == len(planned)


def test_oc3_every_flight_names_its_file_commit_and_tools(oc3_outputs):
    """Provenance: the DISCON.IN flown is the committed file of its label (same sha256), the
    commit is a clean 40-digit one, OpenFAST's version and build are recorded."""
    from fowt_tune.provenance import file_sha256

    results, _ = oc3_outputs
    flown = results[results.status == "ok"]
    assert len(flown) >= 1
    files = {label: file_sha256(path) for label, path in OC3.tunings.items()}
    for _, r in flown.iterrows():
        assert r.discon_sha256 == files[r.tuning], f"{r.tuning}: the committed file changed"
        assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?", str(r.commit)), r.commit
        assert str(r.openfast_version) and len(str(r.openfast_sha256)) == 64
        if r.kind == "turbulent":
            assert len(str(r.turbsim_sha256)) == 64


def test_oc3_decays_hold_the_models_damping(oc3_outputs):
    """The decay rows' model columns are `check --case`'s coupled platform mode of that file
    at that wind speed (rosco.verify, recomputed here)."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import verify_discon

    results, _ = oc3_outputs
    decays = results[(results.kind == "decay") & (results.status == "ok")]
    case = load_case(OC3.case)
    for _, r in decays.iterrows():
        path = OC3.tunings[r.tuning]
        frame, _ = verify_discon(read_discon(path), case, path=path)
        row = frame[frame.wind_speed == r.wind_speed].iloc[0]
        assert r.model_zeta_plt == pytest.approx(row.zeta_plt_coupled, rel=1e-4, abs=1e-6)
        assert r.model_nu_plt_rad_s == pytest.approx(row.nu_plt_coupled, rel=1e-4)


def test_oc3_trim_columns_are_the_case_and_the_file(oc3_outputs):
    """The model's trim pitch and zeta0 of each flown row are those of schedule.csv that
    `fowt-tune schedule` wrote from the same case (the committed recommended schedule); the
    file's minimum pitch is its PS_BldPitchMin table (PS_Mode 1) interpolated at the wind
    speed, read here from the file's text, or PC_FinePit (PS_Mode 0)."""
    results, _ = oc3_outputs
    schedule = pd.read_csv(OC3.tunings["recommended"].parent / "schedule.csv", comment="#")
    flown = results[results.status == "ok"]
    assert len(flown) and flown.flown_pitch_deg.notna().all()
    for _, r in flown.iterrows():
        row = schedule[schedule.wind_speed == r.wind_speed].iloc[0]
        assert r.trim_pitch_deg == pytest.approx(math.degrees(row.pitch), abs=1e-4)
        assert r.model_zeta0_plt == pytest.approx(row.zeta0_plt, rel=1e-4)
        text = OC3.tunings[r.tuning].read_text().splitlines()

        def value(name):
            line = next(x for x in text if re.search(rf"!\s*{name}\b", x))
            return np.asarray(line.split("!")[0].split(), float)

        if int(value("PS_Mode")[0]):
            floor = np.interp(r.wind_speed, value("PS_WindSpeeds"), value("PS_BldPitchMin"))
        else:
            floor = value("PC_FinePit")[0]
        assert r.pitch_floor_deg == pytest.approx(math.degrees(floor), abs=1e-4)
