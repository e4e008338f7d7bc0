"""The simulator's work grows linearly in simulated time: a guard against complexity
regressions that never looks at a clock.

The child's time loop is run under a profile hook (``sys.setprofile``) that counts every
Python and C function call it makes; ROSCO's own work inside libdiscon is one call. For N, 2N
and 3N steps the counts must grow by the same number per step (constant work per step), and
that number stays below a budget: the loop calls per step what an RK4 step with ROSCO needs
(4 right-hand sides, 1 ROSCO call, 2 row writes, a few builtins), not numpy for each scalar
(the regression of issue 29 made about 100 calls per step).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SNAPSHOT = ROOT / "tests" / "data" / "simulate_snapshot"
#: Function calls per controller step the time loop may make. [-]
CALLS_PER_STEP_BUDGET = 40

DRIVER = r"""
import json, sys
from collections import Counter
from fowt_tune.simulate import run

settings, steps = sys.argv[1], int(sys.argv[2])
s = json.loads(open(settings).read())
s["steps"] = steps
open(settings, "w").write(json.dumps(s))
calls = Counter()

def hook(frame, event, arg):
    if event == "call":
        calls["py:" + frame.f_code.co_name] += 1
    elif event == "c_call":
        calls["c:" + getattr(arg, "__qualname__", type(arg).__name__)] += 1

loop = run._loop

def counted(*args):
    sys.setprofile(hook)
    try:
        return loop(*args)
    finally:
        sys.setprofile(None)

run._loop = counted
status = run._child(settings)
print(json.dumps(dict(status=status, total=sum(calls.values()), rosco=calls["py:call"],
                      rhs=calls["py:rhs"], names=calls)))
"""


@pytest.fixture(scope="module")
def settings(tmp_path_factory):
    """A prepared child folder (settings, wind, waves) of a turbulent quick-start flight."""
    from fowt_tune.inputs.case import load_case
    from fowt_tune.simulate import environment as env
    from fowt_tune.simulate.model import FowtModel
    from fowt_tune.simulate.run import simulate

    folder = tmp_path_factory.mktemp("child")
    model = FowtModel.from_case(load_case(ROOT / "examples" / "iea15_volturnus" / "case.yaml"))
    run = simulate(model, SNAPSHOT / "quickstart_DISCON.IN", env.parse_wind(
        "kaimal:14,B,seed=1"), duration=30.0, workdir=folder)
    assert run.ok, run.error
    return folder / "settings.json"


def _count(settings, steps):
    out = subprocess.run([sys.executable, "-c", DRIVER, str(settings), str(steps)],
                         cwd=settings.parent, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_work_per_step_is_constant_and_within_budget(settings):
    n = 500
    counts = [_count(settings, k * n) for k in (1, 2, 3)]
    assert all(c["status"] == 0 for c in counts), counts
    first, second = (b["total"] - a["total"] for a, b in zip(counts, counts[1:]))
    assert first == second, counts              # linear in steps: no growing per-step work
    per_step = first / n
    assert per_step <= CALLS_PER_STEP_BUDGET, per_step
    # one ROSCO call per step (+ the first and the last), one RK4 step of 4 stages
    for k, c in zip((1, 2, 3), counts):
        assert c["rosco"] == k * n + 2 and c["rhs"] == 4 * k * n + 1, c
