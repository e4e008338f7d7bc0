"""The floor on platform damping (issue 28 item 4): a finding whatever the strategy and the
declared target, a warning at the default 0.05 and an error where the case or
--zeta-plt-floor sets it; the report's verdict names the lowest damping; ``recommended``
never aims below a floor within reach."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from fowt_tune.cli.main import main
from fowt_tune.core.rosco_loop import build_loop, loop_modes
from fowt_tune.core.rosco_stability import stable_k_beta_interval
from fowt_tune.inputs.case import load_case
from fowt_tune.tuning.inputs import analysis_inputs
from fowt_tune.tuning.schedule import tune
from tests.conftest import EXAMPLE_CASE, ROSCO_SHIPPED_DISCON


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _codes(doc):
    return {f["code"]: f for r in doc.get("reports", [doc]) for f in r["findings"]}


def test_roscos_shipped_file_is_stable_with_its_damping_below_the_default_floor():
    """check --case on ROSCO's shipped IEA-15 file: stable at every above-rated point, and a
    warning where its damping (the check's own table) is below 0.05, naming the lowest. Its
    one error is the full-order `overspeed` at 23-24 m/s (tests/tuning/test_full_order_gate.py),
    so it exits 1. With --zeta-plt-floor 0.05 the same points are an error too; without --case
    the flag is refused (exit 2)."""
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import verify_discon

    res = run("check", ROSCO_SHIPPED_DISCON, "--case", EXAMPLE_CASE, "--format", "json")
    assert res.exit_code == 1, res.output
    codes = _codes(json.loads(res.stdout))
    assert {c for c, f in codes.items() if f["severity"] == "error"} == {"overspeed"}
    warning = codes["damping_below_default_floor"]
    assert warning["severity"] == "warning" and "unstable" not in codes
    table, _ = verify_discon(read_discon(ROSCO_SHIPPED_DISCON), load_case(EXAMPLE_CASE),
                             as_frame=False)
    assert table["stable"].all()
    zeta = table["zeta_plt_coupled"]
    low = list(table["wind_speed"][zeta < 0.05])
    assert low and warning["wind_speeds"] == low
    assert f"lowest {zeta.min():.3g}" in warning["message"]
    # the next step follows the file, not the case: ROSCO's file declares no strategy, and
    # the case's own design (recommended, the committed quick start) does clear the floor
    # there, so the finding points to it, though the case is on recommended
    assert load_case(EXAMPLE_CASE).control.k_beta_strategy == "recommended"
    assert "k_beta_strategy: recommended designs the floating feedback" in warning["message"]
    import pandas as pd

    from tests.conftest import ROOT

    quick = pd.read_csv(ROOT / "schedules" / "iea15_quickstart" / "schedule.csv", comment="#")
    assert (quick.set_index("wind_speed").loc[low, "zeta_plt_coupled"] > 0.05).all()
    res = run("check", ROSCO_SHIPPED_DISCON, "--case", EXAMPLE_CASE, "--zeta-plt-floor", 0.05,
              "--format", "json")
    assert res.exit_code == 1
    assert _codes(json.loads(res.stdout))["damping_below_floor"]["severity"] == "error"
    res = run("check", ROSCO_SHIPPED_DISCON, "--zeta-plt-floor", 0.05)
    assert res.exit_code == 2 and "needs --case" in res.output


def test_a_file_that_meets_its_low_target_gets_the_floor_finding(tmp_path):
    """The coupled design asked for 0.03 reaches it (no damping_below_target), yet the
    damping is below the floor: a warning by default (exit 0), an error with the flag or the
    case field (exit 1); report.md's verdict names the lowest damping and never says
    'within the target's tolerance'."""
    out = tmp_path / "low"
    res = run("schedule", EXAMPLE_CASE, "-o", out, "--strategy", "coupled", "--zeta-plt",
              0.03, "--format", "json", "--allow", "overspeed")
    assert res.exit_code == 0, res.output
    codes = _codes(json.loads(res.stdout))
    assert "damping_below_default_floor" in codes and "damping_below_target" not in codes
    verdict = (out / "report.md").read_text().split("## Verdict", 1)[1].split("##", 1)[0]
    assert "within the target's tolerance" not in verdict
    assert "below the floor 0.05" in verdict and "ζ_plt = 0.03 (at " in verdict
    res = run("schedule", EXAMPLE_CASE, "-o", tmp_path / "err", "--strategy", "coupled",
              "--zeta-plt", 0.03, "--zeta-plt-floor", 0.05, "--format", "json")
    assert res.exit_code == 1
    assert _codes(json.loads(res.stdout))["damping_below_floor"]["severity"] == "error"
    case = yaml.safe_load(EXAMPLE_CASE.read_text())
    case["control"].update(zeta_plt_floor=0.05, zeta_plt=0.03, k_beta_strategy="coupled")
    for key in ("sensitivities", "performance_file", "plant_model"):
        case[key] = str(EXAMPLE_CASE.parent / case[key])
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(case))
    assert run("schedule", path, "-o", tmp_path / "field", "-q").exit_code == 1


def test_batch_takes_the_floor_flag(tmp_path):
    """--zeta-plt-floor on batch: the variant below it fails with the error, the other
    passes it."""
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({"case": str(EXAMPLE_CASE), "mode": "grid",
                                    "vary": {"control.zeta_plt": [0.03, 0.12]}}))
    res = run("batch", path, "-o", tmp_path / "b", "-q", "--analysis-only", "--format",
              "json", "--zeta-plt-floor", 0.05)
    doc = json.loads(res.stdout)
    errors = {v["id"]: {f["code"] for f in v["findings"] if f["severity"] == "error"}
              for v in doc["variants"]}
    assert sorted("damping_below_floor" in e for e in errors.values()) == [False, True]
    assert res.exit_code == 1


def test_recommended_never_aims_below_a_floor_within_reach():
    """Asked 0.25 with a floor of 0.18: where the target is lowered, it is at least the floor
    wherever the chosen filter can reach the floor (an independent scan of its stable k_beta
    interval, resolution ~1e-3), and it is the best reachable less 0.01 elsewhere."""
    floor = 0.18
    res = tune(load_case(EXAMPLE_CASE, {"control.zeta_plt": 0.25,
                                         "control.zeta_plt_floor": floor}))
    f, d = res.frame, res.design
    rows = d.rows
    target = f.zeta_plt_target.to_numpy()[rows]
    np.testing.assert_allclose(f.zeta_plt_coupled.to_numpy()[rows], target, atol=1e-4)
    plant = analysis_inputs(res.case).plant.take(0).take(rows)
    loop = build_loop(plant, f.k_P.to_numpy()[rows], f.k_I.to_numpy()[rows], 0.0,
                      settings=d.settings)
    lo, hi = stable_k_beta_interval(loop, 0.0, 0.0)
    ks = lo[:, None] + (np.minimum(hi, lo + 400.0) - lo)[:, None] * np.linspace(0, 1, 802)[1:-1]
    m = loop_modes(loop.A[:, None] + ks[..., None, None]
                   * (loop.b_k[:, None, :, None] * loop.c_k))
    ok = (m.max_real < 0) & (m.zeta_rot >= 0.7) & (m.nu_rot >= 0.08)
    best = np.max(np.where(ok, m.zeta_plt, -np.inf), axis=-1)
    within = best >= floor + 2e-3
    assert within.any()
    assert (target[within] >= floor - 1e-9).all()
    raised = within & (best - 0.01 < floor)
    np.testing.assert_allclose(target[raised], floor, atol=1e-12)
    far = best < floor - 2e-3
    np.testing.assert_allclose(target[far], best[far] - 0.01, atol=3e-3)


def test_a_file_on_the_floor_meets_it_whatever_its_round_off():
    """The floor check has a stated tolerance (findings.FLOOR_TOLERANCE, 1e-6): a floor set to
    ROSCO's file's own lowest damping, 1e-12 relative above it (the size of a DISCON.IN's
    rounding), is met (exit 0 with its overspeed allowed, no damping_below_floor); a floor
    1e-3 above it is not (exit 1), and the finding names the lowest damping that
    verify_discon computes."""
    from fowt_tune.findings import FLOOR_TOLERANCE
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import verify_discon

    assert 0 < FLOOR_TOLERANCE <= 1e-6
    table, _ = verify_discon(read_discon(ROSCO_SHIPPED_DISCON), load_case(EXAMPLE_CASE),
                             as_frame=False)
    lowest = float(np.min(table["zeta_plt_coupled"]))
    assert lowest > 0
    on = run("check", ROSCO_SHIPPED_DISCON, "--case", EXAMPLE_CASE, "--format", "json",
             "--zeta-plt-floor", repr(lowest * (1 + 1e-12)), "--allow", "overspeed")
    assert on.exit_code == 0, on.output
    assert "damping_below_floor" not in _codes(json.loads(on.stdout))
    above = run("check", ROSCO_SHIPPED_DISCON, "--case", EXAMPLE_CASE, "--format", "json",
                "--zeta-plt-floor", repr(lowest + 1e-3), "--allow", "overspeed")
    assert above.exit_code == 1, above.output
    error = _codes(json.loads(above.stdout))["damping_below_floor"]
    assert f"lowest {lowest:.3g}" in error["message"]
