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
    checked = table[table.kind != "wind"]          # a flight's run folder is not committed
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
    for v, g in decays.groupby("wind_speed"):
        plant = model.take([list(model.wind_speed).index(v)])
        [(_, ctrl)] = P._controllers(plant, [read_discon(proof.FILES["rosco"])])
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
