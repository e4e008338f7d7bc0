"""Write ``snapshot.json``: what the 2-DOF simulator gives for a fixed set of flights.

A snapshot, not a derivation: ``tests/simulate/test_simulate_snapshot.py`` checks that a
change of the simulator's implementation (not of its physics) leaves every statistic equal
to 1e-9 relative. The flights use frozen copies of committed DISCON.IN files (beside this
script, PerfFileName pointed at the example's Cp file) and the model parameters stored in the
snapshot, so a retuning of the examples does not move them.

Run from the repository root: ``python tests/data/simulate_snapshot/make_snapshot.py``
(the snapshot committed was made at 2098f21, the simulator before issue 29's speed-up).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
WAMIT = EXAMPLE / "HydroData" / "IEA-15-240-RWT-UMaineSemi.3"
#: Tower and RNA of the README's 18 m/s example (examples/iea15_volturnus/simulation).
STRUCTURE = dict(tower_base_height=15.0, rna_mass=1.017e6, tower_mass=1.263e6,
                 tower_cm_height=71.0)

#: name -> flight. ``discon`` names a file beside this script; ``model`` overrides the
#: example case's model parameters.
FLIGHTS = {
    "quickstart_steady_regular": dict(
        discon="quickstart", wind="14", waves="regular:2,10", duration=600.0, dt=0.01),
    "quickstart_turbulent_jonswap": dict(
        discon="quickstart", wind="kaimal:14,B,seed=1", waves="jonswap:1.5,11,2,seed=1",
        duration=600.0, dt=0.01),
    "coupled_18_structure": dict(
        discon="coupled_0.25", wind="kaimal:18,B,seed=1", waves="jonswap:1.5,11,2,seed=1",
        duration=300.0, dt=0.01, model=dict(structure=STRUCTURE)),
    "zeta_steps_ideal_actuator_decay": dict(
        discon="zeta_0.25", wind="steps:12@0,17@30", waves="none", duration=120.0, dt=0.02,
        phi_offset_deg=2.0, model=dict(actuator_bandwidth=math.inf, quadratic_damping=0.0)),
    "reference_point_wind_fine_step": dict(
        discon="reference", wind="kaimal:16,A,seed=3,average=point", waves="regular:1,8",
        duration=60.0, dt=0.005),
    "quickstart_below_rated": dict(
        discon="quickstart", wind="kaimal:8,B,seed=2", waves="none", duration=120.0,
        dt=0.01),
    "zeta_stiff_actuator_diverges": dict(
        discon="zeta_0.25", wind="kaimal:16,B", waves="none", duration=60.0, dt=0.05,
        model=dict(actuator_bandwidth=100.0)),
}


def base_model():
    """The example case's model parameters (JSON-able, performance file relative to ROOT)."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.simulate.model import FowtModel

    d = FowtModel.from_case(load_case(EXAMPLE / "case.yaml")).to_dict()
    d["performance_file"] = Path(d["performance_file"]).resolve().relative_to(ROOT).as_posix()
    return d


def model_of(params: dict, flight: dict):
    """The FowtModel of stored parameters with the flight's overrides."""
    from fowt_tune.simulate.model import FowtModel, Structure

    d = dict(params, **{k: v for k, v in flight.get("model", {}).items() if k != "structure"})
    d["structure"] = dict(params["structure"], **flight.get("model", {}).get("structure", {}))
    d["performance_file"] = str(ROOT / d["performance_file"])
    model = FowtModel.from_dict(d)
    assert isinstance(model.structure, Structure)
    return model


def fly(params: dict, flight: dict):
    """Run one flight; returns the SimulationResult."""
    from fowt_tune.readers.wamit import read_wamit_excitation
    from fowt_tune.simulate import environment as env
    from fowt_tune.simulate.run import simulate

    waves = env.parse_waves(flight["waves"])
    excitation = (read_wamit_excitation(WAMIT) if waves.kind in ("regular", "jonswap")
                  else None)
    return simulate(model_of(params, flight), HERE / f"{flight['discon']}_DISCON.IN",
                    env.parse_wind(flight["wind"]), waves, duration=flight["duration"],
                    dt=flight["dt"], excitation=excitation,
                    phi_offset=math.radians(flight.get("phi_offset_deg", 0.0)))


def _number(x):
    x = float(x)
    return x if math.isfinite(x) else repr(x)


def outcome(run) -> dict:
    """What the snapshot keeps of a run: status, per-channel statistics, fatigue, last row."""
    from fowt_tune.simulate.stats import fatigue

    data = run.data
    channels = {}
    for name in data.columns:
        x = np.asarray(data[name], float)
        finite = x[np.isfinite(x)]
        with np.errstate(over="ignore"):       # a diverging run's std overflows to inf
            channels[name] = (dict(min=_number(finite.min()), mean=_number(finite.mean()),
                                   max=_number(finite.max()), std=_number(finite.std()),
                                   last=_number(x[-1]), finite=int(finite.size))
                              if finite.size else dict(finite=0))
    out = dict(rows=len(data), partial=bool(run.partial), error=run.error,
               clipped=int(run.clipped), messages=list(run.messages), channels=channels)
    if len(data) > 2:
        fat = fatigue(data, skip=float(data["time"].iloc[len(data) // 10]))
        out["fatigue"] = {k: _number(v) for k, v in fat.items()}
    return out


def main(argv=None):
    names = (argv or sys.argv[1:]) or list(FLIGHTS)
    params = base_model()
    snapshot = dict(model=params, flights={})
    for name in names:
        run = fly(params, FLIGHTS[name])
        snapshot["flights"][name] = dict(FLIGHTS[name], outcome=outcome(run))
        print(f"{name}: {len(run.data)} rows, ok={run.ok}, wall {run.wall_time:.1f} s",
              file=sys.stderr)
    return snapshot


def provenance_of_run() -> dict:
    """The simulator's commit (``$SNAPSHOT_COMMIT`` for an exported tree) and tool versions."""
    import os
    import platform
    import subprocess
    from importlib.metadata import version

    import fowt_tune

    commit = os.environ.get("SNAPSHOT_COMMIT") or subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=Path(fowt_tune.__file__).parent, capture_output=True,
        text=True).stdout.strip()
    out = dict(commit=commit, python=platform.python_version())
    for package in ("numpy", "pandas", "rosco", "rainflow"):
        out[f"{package}_version"] = version(package)
    return out


if __name__ == "__main__":
    snap = main()
    snap["provenance"] = provenance_of_run()
    (HERE / "snapshot.json").write_text(json.dumps(snap, indent=1, sort_keys=True) + "\n")
