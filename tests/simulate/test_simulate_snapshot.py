"""Snapshot test: the 2-DOF simulator's flights give the statistics of 2098f21 to 1e-9.

A snapshot, not a derivation (the physics is checked in test_simulate.py against the operating
schedule, the linear analysis and closed forms): tests/data/simulate_snapshot/snapshot.json
holds what the simulator of 2098f21 (before issue 29's speed-up of the inner loop) gave for
seven flights — the README quick start in steady wind with regular waves and in turbulence
with JONSWAP waves, the tower and RNA of the 18 m/s example, an ideal actuator with a step
wind and a decay, the hub-point wind at a finer step, below rated, and a run that leaves the
model's range. A change of implementation must leave every per-channel minimum, mean,
maximum, standard deviation and last value, and the fatigue numbers, equal to 1e-9 relative
(to the value itself, or to 1e-6 of the channel's largest magnitude for a value near zero:
the mean of phidot), and the row count, status, ROSCO messages and clip count unchanged.
Measured for the loop of issue 29 against 2098f21: at most 1.2e-13 relative, most values
bit-identical. A change of the physics regenerates the snapshot
(``python tests/data/simulate_snapshot/make_snapshot.py``) in the same commit.
"""

from __future__ import annotations

import importlib.util
import json
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parents[1] / "data" / "simulate_snapshot"
SNAPSHOT = json.loads((HERE / "snapshot.json").read_text())
RTOL = 1e-9


def _maker():
    spec = importlib.util.spec_from_file_location("make_snapshot", HERE / "make_snapshot.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def flown():
    """Every flight of the snapshot, flown now (in parallel: each is its own process)."""
    from fowt_tune.rosco.runner import library_path

    library_path()  # the rosco test dependency: missing is a failure, never a skip
    maker = _maker()
    names = list(SNAPSHOT["flights"])
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        runs = pool.map(lambda name: maker.fly(SNAPSHOT["model"], SNAPSHOT["flights"][name]),
                        names)
        return {name: maker.outcome(run) for name, run in zip(names, runs)}


def test_the_snapshot_covers_the_flights_it_promises():
    assert SNAPSHOT["provenance"]["commit"].startswith("2098f21")
    assert set(SNAPSHOT["flights"]) == set(_maker().FLIGHTS)
    outcomes = [f["outcome"] for f in SNAPSHOT["flights"].values()]
    assert sum(o["partial"] for o in outcomes) == 1          # the diverging flight
    assert any(o["clipped"] for o in outcomes)                # the Cp surface's edge
    assert max(o["rows"] for o in outcomes) == 60001          # 600 s at 0.01 s


def _close(got, want, scale):
    if isinstance(want, str) or isinstance(got, str):        # 'nan', 'inf'
        return got == want
    return abs(got - want) <= RTOL * scale


@pytest.mark.parametrize("name", list(SNAPSHOT["flights"]))
def test_flight_equals_the_snapshot(flown, name):
    want, got = SNAPSHOT["flights"][name]["outcome"], flown[name]
    for key in ("rows", "partial", "error", "clipped", "messages"):
        assert got[key] == want[key], (name, key)
    assert set(got["channels"]) == set(want["channels"])
    for channel, stats in want["channels"].items():
        mine = got["channels"][channel]
        assert mine["finite"] == stats["finite"], (name, channel)
        if not stats["finite"]:
            continue
        floor = 1e-6 * max(abs(stats["min"]), abs(stats["max"]))
        for stat in ("min", "mean", "max", "std", "last"):
            value = stats[stat]
            scale = max(abs(value), floor) if not isinstance(value, str) else 0.0
            assert _close(mine[stat], value, scale), (name, channel, stat, mine[stat], value)
    for key, value in want.get("fatigue", {}).items():
        assert _close(got["fatigue"][key], value, abs(value)), (name, key)
