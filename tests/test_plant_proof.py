"""The committed proof tables of issue 31 (benchmarks/bench_plant_proof.py): the README's
section is the markdown of the csv, the csv names the sources it was computed from (their
sha256 as committed) and its model numbers are today's model's."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from benchmarks import bench_plant_proof as proof
from fowt_tune.provenance import file_sha256


@pytest.fixture(scope="module")
def table():
    return pd.read_csv(proof.OUT)


def test_readme_section_is_the_csv(table):
    text = proof.README.read_text()
    assert proof.markdown(table) in text
    assert proof.replace_section(text, proof.markdown(table)) == text


def test_csv_names_its_sources_and_files(table):
    checked = table[~table.kind.isin(["wind", "flight"])]   # a flight's run folder is not
    #                                                         committed
    for source, sha in set(zip(checked.source, checked.source_sha256)):
        assert file_sha256(proof.ROOT / source) == sha, f"{source} changed: regenerate"
    assert not table.source.str.startswith("/").any()
    for tuning, sha in set(zip(table.tuning, table.discon_sha256)):
        assert file_sha256(proof.FILES[tuning]) == sha
    assert table.commit.str.len().ge(40).all()
    turb = table[table.kind == "turbulent"]
    assert set(turb.seeds) == {3} and set(turb.wind_speed) == {14.0, 18.0, 22.0}


def test_model_columns_are_the_models(table):
    # the eigenvalue columns from the committed plant model and files, recomputed
    from fowt_tune.core.full_loop import close_loop, loop_modes
    from fowt_tune.inputs.plant_model import read_plant_model
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.tuning import predict as P

    model = read_plant_model(proof.EXAMPLE / "plant_model.npz")
    decays = table[table.kind == "decay"]
    for (tuning, v), g in decays.groupby(["tuning", "wind_speed"]):
        plant = model.take([list(model.wind_speed).index(v)])
        [(_, ctrl)] = P._controllers(plant, [read_discon(proof.FILES[tuning])])
        modes = loop_modes(close_loop(plant, ctrl))
        for mode, group in (("platform", "platform_pitch"), ("surge", "surge")):
            nu, zeta = (float(x[0, 0]) for x in modes.of(group))
            row = g.set_index("metric").full_order_eigenvalue
            assert row[f"{mode}_nu"] == pytest.approx(nu, rel=1e-4)
            assert row[f"{mode}_zeta"] == pytest.approx(zeta, abs=1e-5)
    # the turbulent OpenFAST means are the campaign csv's
    flights = pd.read_csv(proof.OPENFAST / "results.csv")
    r = table[(table.kind == "turbulent") & (table.tuning == "rosco") & (table.wind_speed == 18)
              & (table.metric == "twr_del_MNm")].iloc[0]
    of = flights[(flights.engine == "openfast") & (flights.kind == "turbulent")
                 & (flights.tuning == "rosco") & (flights.wind_speed == 18)]
    assert r.openfast == pytest.approx(of.twr_del_MNm.mean(), rel=1e-5)
    assert math.isfinite(r.full_order) and np.isfinite(table.full_order).all()


def test_dirlik_del_of_an_openfast_flight_is_its_rainflow_del():
    # OpenFAST's TwrBsMyt of one 600-s turbulent flight (the full-order-chosen file, 18 m/s,
    # seed 1): Dirlik's DEL from the record's own spectrum is its rainflow DEL within 3 %
    # (measured -2.4 % at m = 3, -1.8 % at m = 4); the narrow-band (Rayleigh) estimate of the
    # same spectrum is 10 % too high, so the test tells the methods apart.
    from fowt_tune.core import spectra
    from fowt_tune.simulate.stats import damage_equivalent_load

    record = pd.read_csv(proof.TOWER_RECORD, comment="#")
    x = record.tower_base_moment_kNm.to_numpy() * 1e3
    f, p = proof.periodogram(x, float(record.time.diff().median()))
    w, psd = 2 * math.pi * f, p / (2 * math.pi)
    flown = pd.read_csv(proof.EXAMPLE / "optimize" / "flights.csv")
    flown = flown[(flown.tuning == "full_order") & (flown.wind_speed == 18) & (flown.seed == 1)]
    for m in (3.0, 4.0):
        rainflow = damage_equivalent_load(x, 600.0, m=m)
        assert float(spectra.dirlik_del(psd, w, m)) == pytest.approx(rainflow, rel=0.03)
    # the record is that flight: its rainflow DEL is the one the flight's result recorded
    assert damage_equivalent_load(x, 600.0, m=3.0) * 1e-6 == pytest.approx(
        float(flown.twr_del_MNm.iloc[0]), rel=1e-4)
    m0, _, m2, _ = spectra.psd_moments(psd, w)
    narrow = (math.sqrt(m2 / m0) * (2 * math.sqrt(2 * m0)) ** 3 * math.gamma(2.5)) ** (1 / 3)
    assert narrow > 1.1 * damage_equivalent_load(x, 600.0, m=3.0)


def test_periodogram_keeps_the_variance_and_on_grid_the_band_variances():
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.standard_normal(4001)) * 0.1 + rng.standard_normal(4001)
    f, p = proof.periodogram(x, 0.05)
    assert p.sum() * (f[1] - f[0]) == pytest.approx(x.var(), rel=1e-12)
    w = np.geomspace(0.01, 2 * math.pi * 10.0, 500)
    psd = proof.on_grid(f, p, w)
    edges = np.concatenate([[0.0], 0.5 * (w[1:] + w[:-1]), [w[-1]]])
    inside = (f > edges[250] / (2 * math.pi)) & (f < edges[450] / (2 * math.pi))
    band = psd[250:450] @ np.diff(edges)[250:450]
    assert band == pytest.approx(p[inside].sum() * (f[1] - f[0]), rel=0.02)


@pytest.mark.parametrize("tuning", ["rosco", "recommended"])
@pytest.mark.parametrize("wind_speed", [16.0, 20.0])
def test_model_driven_by_roscos_startup_offset_flies_the_openfast_decay(tuning, wind_speed):
    # OpenFAST's decays are not free decays: ROSCO's floating feedback starts with an offset
    # (Fl_PitCom minus the floating chain of the recorded nacelle rate). The closed-loop model
    # driven by it follows OpenFAST's platform pitch and rotor speed over the first 100 s;
    # released alone it does not
    from fowt_tune.inputs.plant_model import read_plant_model
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.tuning import predict as P

    traces = pd.read_csv(proof.OPENFAST / "plant" / "decay_traces.csv")
    g = traces[(traces.tuning == tuning) & (traces.wind_speed == wind_speed)]
    t = g.time.to_numpy()
    model = read_plant_model(proof.EXAMPLE / "plant_model.npz")
    plant = model.take([list(model.wind_speed).index(wind_speed)])
    discon = read_discon(proof.FILES[tuning])
    [(_, ctrl)] = P._controllers(plant, [discon])
    offset = proof.startup_offset(g, discon, wind_speed)
    assert 1.0 < math.degrees(abs(offset).max()) < 4.0
    flown = g[["platform_pitch_deg", "rotor_speed_rpm"]].to_numpy()
    flown = flown - flown[t >= 150].mean(axis=0)             # OpenFAST's steady state
    first = t <= 100.0

    def error(y):
        e = flown[first] - y[first][:, [0, 2]]
        return np.sqrt((e ** 2).mean(axis=0) / (flown[first] ** 2).mean(axis=0))

    forced = error(proof.model_decay(plant, ctrl, 0.5, t, offset))
    free = error(proof.model_decay(plant, ctrl, 0.5, t))
    assert (forced < 0.5).all(), forced
    assert (free > 0.6).all(), free
