"""The slow surge mode of ROSCO's loop on the full-order plant, against OpenFAST's own free
decays (examples/iea15_volturnus/openfast/plant/decay_traces.csv, written by
``benchmarks/bench_openfast_plant.py --traces``) and against a nonlinear time-domain run of
the same loop with HydroDyn's quadratic drag."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fowt_tune.core.full_loop import close_loop, loop_modes
from fowt_tune.core.full_plant import DISTURBANCES
from fowt_tune.inputs.plant_model import read_plant_model
from fowt_tune.readers.discon import read_discon
from fowt_tune.simulate.modal_fit import decay_modes
from fowt_tune.tuning import predict as P

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
TRACES = EXAMPLE / "openfast" / "plant" / "decay_traces.csv"
CHANNELS = ["platform_pitch_deg", "platform_surge_m", "rotor_speed_rpm"]


@pytest.fixture(scope="module")
def rosco_loop():
    plant = read_plant_model(EXAMPLE / "plant_model.npz")
    plant = plant.take([list(plant.wind_speed).index(v) for v in (12.0, 16.0)])
    [(_, ctrl)] = P._controllers(plant, [read_discon(ROSCO_FILE)])
    return plant, ctrl


def _openfast_surge_mode(wind_speed):
    table = pd.read_csv(TRACES)
    flight = table[(table.tuning == "rosco") & (table.wind_speed == wind_speed)]
    assert len(flight) > 300 and flight.discon_sha256.str.len().eq(64).all()
    t, Y = flight.time.to_numpy(), flight[CHANNELS].to_numpy()
    keep = t >= 20.0                       # past the release transient of the rotor and tower
    Y = Y[keep] - Y[keep].mean(axis=0)
    modes = [m for m in decay_modes(t[keep], Y, order=12, dt=1.0, max_modes=4)
             if 0.04 < m.nu < 0.08]
    return max(modes, key=lambda m: m.share[1])


def test_openfast_decays_have_the_surge_mode_of_the_model(rosco_loop):
    # no drag at rest: the model's still-water surge mode is the one OpenFAST's 0.5-deg
    # decays show, undamped at 16 m/s and growing at 12 m/s (ROSCO's shipped file)
    plant, ctrl = rosco_loop
    nu, zeta = loop_modes(close_loop(plant, ctrl)).of("surge")
    nu, zeta = nu[0], zeta[0]
    at16 = _openfast_surge_mode(16.0)
    assert at16.nu == pytest.approx(nu[1], rel=0.05)            # 0.055 vs 0.057 rad/s
    assert at16.zeta == pytest.approx(zeta[1], abs=0.01)        # 0.000 vs +0.001
    at12 = _openfast_surge_mode(12.0)
    assert at12.nu == pytest.approx(nu[0], rel=0.12)            # 0.063 vs 0.061 rad/s
    assert at12.zeta < 0.0 and zeta[0] < 0.0                    # -0.13 vs -0.040
    # what keeps OpenFAST's turbulent flights bounded: the drag at the sea's velocities
    stable = loop_modes(close_loop(P._with_drag(plant, np.array([[[0.16, 0.0, 0.0]] * 2])),
                                   ctrl)).of("surge")[1][0]
    assert (stable > 0.0).all()                                  # +0.018, +0.063


def test_surge_limit_cycle_is_where_the_drag_stops_the_growth(rosco_loop):
    # nonlinear run of the same loop, the surge drag -B11·|v|·v fed back every step (the
    # linear part discretised exactly): the oscillation settles at the describing-function
    # amplitude that surge_limit_cycle finds
    from scipy.linalg import expm

    plant, ctrl = rosco_loop
    amplitude, still = P.surge_limit_cycle(plant, ctrl)
    assert not still[0, 0] and still[0, 1] and amplitude[0, 1] == 0.0
    a12 = amplitude[0, 0]
    assert 1.0 < a12 < 8.0
    loop = close_loop(plant.take([0]), ctrl.__class__(
        A=ctrl.A[:, :1], B=ctrl.B[:, :1], C=ctrl.C[:, :1], D=ctrl.D[:, :1],
        states=ctrl.states))
    A = loop.A[0, 0]
    b = loop.B[0, 0][:, DISTURBANCES.index("surge_force")]
    c_v = loop.C[0, 0][loop.output("platform_surge_rate")]
    c_x = loop.C[0, 0][loop.output("platform_surge")]
    drag = plant.hydro["quadratic_drag"][0, 0]
    dt, n = 0.2, 30000
    m = len(A)
    M = expm(np.block([[A, b[:, None]], [np.zeros((1, m + 1))]]) * dt)
    Ad, Bd = M[:m, :m], M[:m, m]
    x = np.zeros(m)
    x[:plant.n_states] = 0.5 * plant.releases["platform_surge"][0]
    surge = np.empty(n)
    for k in range(n):
        v = c_v @ x
        surge[k] = c_x @ x
        x = Ad @ x + Bd * (-drag * abs(v) * v)
    late = surge[-int(1500 / dt):]
    settled = 0.5 * (late.max() - late.min())
    assert settled == pytest.approx(a12, rel=0.15)
    assert math.isfinite(settled)
