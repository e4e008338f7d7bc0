"""The committed OpenFAST confirmation of ``fowt-tune optimize`` (issue 32 item 4): the
README's table is comparison.csv's, comparison.csv is flights.csv's, and every flight names
the DISCON.IN it flew (the committed files) and where its numbers come from."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from benchmarks import bench_openfast_optimize as bench
from fowt_tune.provenance import file_sha256


@pytest.fixture(scope="module")
def flights():
    return pd.read_csv(bench.FLIGHTS_CSV)


def test_readme_table_is_the_comparison_csv():
    text = bench.README.read_text()
    table = bench.readme_table(bench.read_comparison())
    begin, end = text.index(bench.TABLE_BEGIN), text.index(bench.TABLE_END)
    assert text[begin:end] == table, "regenerate: bench_openfast_optimize.py --collect"


def test_comparison_is_the_flights(flights):
    committed = bench.read_comparison()
    fresh = bench.compare(flights)
    assert list(committed.tuning) == list(fresh.tuning)
    assert list(committed.wind_speed) == list(fresh.wind_speed)
    assert list(committed.seeds) == list(fresh.seeds)
    for col in committed.columns[3:]:
        np.testing.assert_allclose(committed[col], fresh[col], rtol=2e-5, err_msg=col)
    # the change is the means' (not a typed number), and only seeds flown by both count
    for _, r in fresh.iterrows():
        seeds = [int(s) for s in str(r.seeds).split()]
        both = flights[(flights.wind_speed == r.wind_speed) & flights.seed.isin(seeds)]
        a = both[both.tuning == "rosco"].ptfm_pitch_std_deg.mean()
        b = both[both.tuning == r.tuning].ptfm_pitch_std_deg.mean()
        assert r.ptfm_pitch_std_deg_change_pct == pytest.approx(100 * (b / a - 1), rel=1e-9)


def test_every_flight_names_its_file_and_source(flights):
    files = {label: file_sha256(path) for label, path in bench.TUNED.items()}
    files["rosco"] = file_sha256(bench.campaign.TUNINGS["rosco"])
    for _, r in flights.iterrows():
        assert r.discon_sha256 == files[r.tuning], r.tuning
        flown_here = isinstance(r.commit, str) and len(r.commit) == 40
        assert flown_here or str(r.source).startswith("examples/iea15_volturnus/openfast/")
    campaign = flights[flights.source.astype(str).str.contains("results.csv sha256")]
    for source in set(campaign.source):
        path, sha = source.split(" sha256 ")
        assert file_sha256(bench.ROOT / path) == sha, f"{path} changed: regenerate"
    assert not math.isnan(flights[flights.tuning == "optimized"].twr_del_m4_MNm.iloc[0])
