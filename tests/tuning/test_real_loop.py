"""The schedule, check --case and the coupled strategy read the loop ROSCO runs (issue 11)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.core import nmpz
from fowt_tune.core.model import Gains
from fowt_tune.core.rosco_loop import LoopSettings, build_loop, loop_modes
from fowt_tune.inputs.case import load_case
from fowt_tune.tuning.inputs import analysis_inputs
from fowt_tune.tuning.schedule import closed_loop_analysis, loop_analysis, tune
from tests.conftest import paper_matrix

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
SHIPPED = ROOT / "examples" / "iea15_volturnus" / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"


@pytest.fixture(scope="module")
def quickstart():
    return tune(load_case(CASE))


def _plant_and_gains():
    inputs = analysis_inputs(load_case(CASE))
    plant, above = inputs.plant.take(0), inputs.above[0]
    plant = plant.take(np.where(above)[0])
    from fowt_tune.core import laws

    k_P, k_I = laws.speed_pi_gains(plant, 1.0, 0.2)
    n = plant.shape[0]
    return plant, Gains(k_P=k_P, k_I=k_I, k_beta=np.linspace(-2.0, 12.0, n),
                        k_tau_g=np.linspace(0.0, 3e6, n))


def test_ideal_settings_reproduce_the_papers_closed_forms():
    """The paper's loop (every block off) through the numerical path (Rosenbrock zeros,
    exact affine interval) equals the paper's closed forms: eq6b's phi zero, the omega
    zeros of N21; the interval's bounds are where an eigenvalue of A0 + Bc·K0 crosses the
    imaginary axis; its *_ideal columns are its main columns."""
    plant, gains = _plant_and_gains()
    paper = closed_loop_analysis(plant, gains)
    assert closed_loop_analysis(plant, gains, settings=LoopSettings.ideal()).keys() == \
        paper.keys()
    num = loop_analysis(plant, gains, LoopSettings.ideal(), numeric_zeros=True)
    np.testing.assert_allclose(num["phi_nmpz_zero"], nmpz.phi_zero(plant), rtol=1e-6)
    closed = nmpz.omega_zeros(plant, gains.k_tau_g)[..., 0]   # a conjugate pair: compare
    np.testing.assert_allclose(num["omega_zero"].real, closed.real, rtol=1e-6)  # Re and |Im|
    np.testing.assert_allclose(np.abs(num["omega_zero"].imag), np.abs(closed.imag), rtol=1e-6)
    checked = 0
    for i in range(plant.shape[0]):
        g = gains
        for bound, inward in ((num["k_beta_stable_min"][i], 1), (num["k_beta_stable_max"][i], -1)):
            if not np.isfinite(bound):
                continue
            step = 1e-6 * (1 + abs(bound))
            for k, sign in ((bound + inward * step, -1), (bound - inward * step, 1)):
                A = paper_matrix(plant.take(i), Gains(k_P=g.k_P[i], k_I=g.k_I[i], k_beta=k,
                                                      k_tau_g=g.k_tau_g[i]))
                assert sign * np.linalg.eigvals(A).real.max() > 0, (i, bound)
            checked += 1
    assert checked >= 5
    for name in ("zeta_plt", "nu_plt", "zeta_rot", "nu_rot", "stable"):
        np.testing.assert_array_equal(paper[f"{name}_ideal"],
                                      paper[f"{name}_coupled" if name != "stable" else name])


def test_batched_stable_interval_equals_the_per_point_interval():
    from fowt_tune.core.rosco_stability import stable_k_beta_interval

    plant, gains = _plant_and_gains()
    s = LoopSettings.from_discon({"F_LPFCornerFreq": 1.58, "F_FlCornerFreq": [0.18, 1.0],
                                  "F_FlHighPassFreq": 0.065})
    loop = build_loop(plant, gains.k_P, gains.k_I, 0.0, settings=s)
    lo, hi = stable_k_beta_interval(loop, 0.0, 0.0)
    for i in range(plant.shape[0]):
        one = build_loop(plant.take(i), gains.k_P[i], gains.k_I[i], 0.0, settings=s)
        lo1, hi1 = stable_k_beta_interval(one, 0.0, 0.0)
        np.testing.assert_allclose([lo[i], hi[i]], [lo1, hi1], rtol=1e-9)
        for k, ok in ((lo1 + 1e-3 * abs(lo1) + 1e-6, True), (lo1 - 1e-3 * abs(lo1) - 1e-6,
                                                             False)):
            if np.isfinite(lo1):
                assert loop_modes(one.with_k_beta(k, 0.0)).stable == ok


def test_check_case_on_the_shipped_file_is_stable_everywhere_above_rated():
    """Issue 11's done-when: ROSCO's shipped IEA-15/VolturnUS-S file, with its own filters,
    on the OpenFAST-linearisation case: stable at every above-rated point (the paper's loop
    says unstable at 11-14 m/s). Its one error is the full-order `overspeed` at 23-24 m/s
    (tests/tuning/test_full_order_gate.py)."""
    from fowt_tune.cli.main import main

    out = CliRunner().invoke(main, ["check", str(SHIPPED), "--case", str(CASE),
                                    "--format", "json"])
    assert out.exit_code == 1, out.output
    doc = json.loads(out.stdout)
    assert {f["code"] for f in doc["findings"] if f["severity"] == "error"} == {"overspeed"}
    rows = pd.DataFrame(doc["closed_loop"])
    assert len(rows) == 14 and rows.stable.all()
    assert (rows.zeta_plt_coupled > 0).all()
    assert not rows.stable_ideal[rows.wind_speed <= 14].any()
    # ROSCO's loop rebuilt here, independently of fowt_tune's loop model: the 2-DOF plant of
    # docs/method.md §2 written out from the case and the sensitivity table, and ROSCO 2.10's
    # controller (Filters.f90, Controllers.f90 as method.md §7 and §9 describe them) as
    # python-control blocks made from the file's values, closed with ct.interconnect
    from fowt_tune.readers.discon import read_discon

    disc = read_discon(SHIPPED)
    case = load_case(CASE)
    inputs = analysis_inputs(case)
    points, above = inputs.points[0], inputs.above[0]
    rows = rows.sort_values("wind_speed").reset_index(drop=True)
    assert np.allclose(rows.wind_speed, points.wind_speed[above])
    ours = loop_modes(build_loop(*_file_plant_and_gains(disc, case, points),
                                 settings=LoopSettings.from_discon(disc)).A)
    for i, w in enumerate(rows.wind_speed):
        lam = np.linalg.eigvals(_rosco_closed_loop(disc, case, points, w).A)
        assert rows.stable[i] == bool(np.all(lam.real < 0)), w
        zeta = -lam.real / np.abs(lam)
        # check's platform damping is the damping ratio of one of ROSCO's closed-loop modes
        # (the JSON report carries 10 significant digits)
        assert np.min(np.abs(zeta - rows.zeta_plt_coupled[i])) <= 1e-8, w
        assert ours.zeta_plt[i] == pytest.approx(rows.zeta_plt_coupled[i], rel=1e-8, abs=1e-10)


def _file_plant_and_gains(disc, case, points):
    """fowt-tune's plant at the above-rated points and the gains ROSCO reads from ``disc``,
    for build_loop (the loop check analyses)."""
    from fowt_tune.core.rosco_loop import gains_from_discon

    inputs = analysis_inputs(case)
    above = inputs.above[0]
    plant = inputs.plant.take(0).take(np.where(above)[0])
    return (plant, *gains_from_discon(disc, points.pitch[above], points.wind_speed[above]))


def _second_order(w, zeta):
    import control as ct

    return ct.tf([w * w], [1.0, 2.0 * zeta * w, w * w])


def _notch(w, beta_num, beta_den):
    import control as ct

    return ct.tf([1.0, 2.0 * beta_num * w, w * w], [1.0, 2.0 * beta_den * w, w * w])


def _rosco_closed_loop(disc, case, points, wind_speed, k_tau_g=0.0):
    """The closed loop ROSCO 2.10 runs with ``disc`` at one operating point, built from
    docs/method.md and the file's values with python-control (no fowt_tune loop code);
    with ``k_tau_g`` [N·m·s/rad] the paper's torque feedback tau_g = k_tau_g·phidot, which
    ROSCO does not run, added to it."""
    import control as ct

    i = int(np.argmin(np.abs(points.wind_speed - wind_speed)))
    t, p = case.turbine, case.platform
    N, J_r, h, J_t, K_t, D_t = (t.gearbox_ratio, t.rotor_inertia, t.hub_height,
                               p.pitch_inertia, p.pitch_stiffness, p.pitch_damping)
    a = N / J_r
    dTa_dW, dFa_dW = points.dTa_dOmega[i] / N, points.dFa_dOmega[i] / N  # per generator speed
    # states (omega, phi, phidot); inputs (beta, tau_g); outputs (omega, phidot)
    A = [[a * dTa_dW, 0.0, -h * a * points.dTa_dV[i]],
         [0.0, 0.0, 1.0],
         [h / J_t * dFa_dW, -K_t / J_t, -(D_t + h * h * points.dFa_dV[i]) / J_t]]
    B = [[a * points.dTa_dbeta[i], -N * a], [0.0, 0.0], [h / J_t * points.dFa_dbeta[i], 0.0]]
    plant = ct.ss(A, B, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], np.zeros((2, 2)),
                  inputs=["beta", "tau_g"], outputs=["omega", "phidot"], name="plant")
    value = disc.get
    # generator-speed filter and notches
    w_lp = value("F_LPFCornerFreq")
    speed = (ct.tf([w_lp], [1.0, w_lp]) if value("F_LPFType") == 1
             else _second_order(w_lp, value("F_LPFDamping")))
    freqs, nums, dens = (np.atleast_1d(value(k)) for k in
                         ("F_NotchFreqs", "F_NotchBetaNum", "F_NotchBetaDen"))
    for k in np.atleast_1d(value("F_GenSpdNotch_Ind") or ()) if value("F_GenSpdNotch_N") else ():
        speed = speed * _notch(freqs[k - 1], nums[k - 1], dens[k - 1])
    # PI on (PC_RefSpd - omega_f), gains interpolated on the steady pitch
    kp = np.interp(points.pitch[i], value("PC_GS_angles"), value("PC_GS_KP"))
    ki = np.interp(points.pitch[i], value("PC_GS_angles"), value("PC_GS_KI"))
    pi = -ct.tf([kp, ki], [1.0, 0.0])
    # Fl_Mode 2: -Fl_Kp times the integral of the filtered nacelle pitch acceleration, i.e.
    # the filtered pitch rate; Fl_Kp interpolated on the wind speed
    assert value("Fl_Mode") == 2
    w_fl, z_fl = value("F_FlCornerFreq")
    floating = _second_order(w_fl, z_fl) * ct.tf([1.0, 0.0], [1.0, value("F_FlHighPassFreq")])
    for k in np.atleast_1d(value("F_TwrTopNotch_Ind") or ()) if value("F_TwrTopNotch_N") else ():
        floating = floating * _notch(freqs[k - 1], nums[k - 1], dens[k - 1])
    fl_kp = np.interp(points.wind_speed[i], np.atleast_1d(value("Fl_U")),
                      np.atleast_1d(value("Fl_Kp")))
    # pitch actuator on the command
    mode, w_pa = value("PA_Mode"), value("PA_CornerFreq")
    actuator = (ct.tf([1.0], [1.0]) if mode == 0 else ct.tf([w_pa], [1.0, w_pa]) if mode == 1
                else _second_order(w_pa, value("PA_Damping")))
    assert value("VS_ConstPower") == 0  # constant torque above rated: tau_g perturbation 0
    blocks = [plant,
              ct.ss(speed * pi, inputs="omega", outputs="beta_pi", name="speed"),
              ct.ss(-fl_kp * floating, inputs="phidot", outputs="beta_fl", name="floating"),
              ct.ss(actuator, inputs="beta_cmd", outputs="beta", name="actuator"),
              ct.summing_junction(["beta_pi", "beta_fl"], "beta_cmd", name="sum"),
              ct.ss([], [], [], [[k_tau_g]], inputs="phidot", outputs="tau_fb", name="torque"),
              ct.summing_junction(["tau_d", "tau_fb"], "tau_g", name="torque_sum")]
    return ct.interconnect(blocks, inplist=["tau_d"], outlist=["omega"])


def test_quickstart_is_stable_on_the_loop_it_writes(quickstart, tmp_path):
    """The README quick start: the coupled design is stable at every above-rated point of
    the loop ROSCO runs with the written DISCON.IN (read back, its own filters)."""
    from fowt_tune.outputs.files import tuning_files, write_outputs
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.rosco.verify import verify_discon

    f = quickstart.frame[quickstart.frame.above_rated]
    assert f.stable.all()
    write_outputs(tuning_files(quickstart, tmp_path, report=False))
    disc = read_discon(tmp_path / "DISCON.IN")
    written, used = LoopSettings.from_discon(disc), LoopSettings.from_discon(quickstart.discon)
    np.testing.assert_allclose(written.F_FlCornerFreq, used.F_FlCornerFreq, rtol=1e-11)
    assert written.F_FlHighPassFreq == pytest.approx(used.F_FlHighPassFreq, rel=1e-11)
    assert written.F_LPFCornerFreq == pytest.approx(used.F_LPFCornerFreq, rel=1e-11)
    assert (written.F_LPFType, written.PA_Mode, written.VS_ConstPower) == \
        (used.F_LPFType, used.PA_Mode, used.VS_ConstPower)
    loop, _ = verify_discon(disc, quickstart.case)
    np.testing.assert_allclose(loop.zeta_plt_coupled, f.zeta_plt_coupled, rtol=1e-8,
                               atol=1e-10)


def _brute_force_best(plant, k_P, k_I, candidates, target, floors):
    """Per candidate filter, the best admissible platform damping per point over a fixed grid
    of 701 k_beta (±400 s, log-spaced to 0.01 s, and linear in ±20 s): no search."""
    ks = np.concatenate([-np.geomspace(400.0, 0.01, 150), np.linspace(-20.0, 20.0, 401),
                         np.geomspace(0.01, 400.0, 150)])
    out = []
    for s in candidates:
        loop = build_loop(plant, k_P, k_I, 0.0, settings=s)
        m = loop_modes(loop.A[:, None] + ks[None, :, None, None]
                       * (loop.b_k[:, None, :, None] * loop.c_k))
        ok = (m.max_real < -1e-6) & (m.zeta_rot >= floors[0]) & (m.nu_rot >= floors[1])
        best = np.max(np.where(ok, m.zeta_plt, -np.inf), axis=1)
        out.append(np.where(np.isfinite(best), best, np.nan))
    return np.array(out)


@pytest.mark.parametrize("target, floors", [(0.25, (0.7, 0.08)), (0.25, (0.0, 0.0)),
                                            (0.12, (0.7, 0.08))])
def test_the_filter_is_chosen_for_the_worst_point(target, floors):
    """One filter serves every wind speed, chosen for the worst point (issue 28 item 4): a
    brute-force scan over the same filters and a fixed k_beta grid finds no filter whose
    worst score (point_scores: the ratio of reached to asked damping, less 1 below the floor)
    is higher than the design's by more than 0.005. Five above-rated points of the example,
    ROSCO's PI; with and without recommended's rotor-mode floors; 0.12 is reachable
    everywhere (score 1). Where a filter reaches the target the scan's best is at least it."""
    from fowt_tune.core import laws
    from fowt_tune.tuning.floating_design import (candidate_filters, design_floating_feedback,
                                                  point_scores)

    inputs = analysis_inputs(load_case(CASE))
    plant = inputs.plant.take(0)
    pick = np.isin(inputs.points[0].wind_speed, (11.0, 12.0, 13.0, 16.0, 24.0))
    plant = plant.take(np.flatnonzero(pick))
    k_P, k_I = laws.speed_pi_gains(plant, 1.0, 0.2)
    settings = LoopSettings.from_discon(tune(load_case(CASE)).discon)
    asked = np.full(plant.shape, target)
    d = design_floating_feedback(plant, k_P, k_I, settings, asked, zeta_rot_min=floors[0],
                                 nu_rot_min=floors[1])
    ours = np.min(point_scores(d.zeta_plt, d.reachable, asked))
    assert ours == pytest.approx(d.score, abs=1e-12)
    brute = _brute_force_best(plant, k_P, k_I, candidate_filters(settings), asked, floors)
    scores = np.min(point_scores(brute, brute >= asked, asked), axis=1)
    assert scores.max() <= ours + 0.005, (scores.max(), ours)
    # the design's own damping is within reach of its filter, and no better than the scan
    # allows beyond its resolution
    j = [s.F_FlCornerFreq for s in candidate_filters(settings)].index(d.settings.F_FlCornerFreq)
    assert np.all(d.zeta_plt[~d.reachable] <= brute[j][~d.reachable] + 2e-3)
    if target == 0.12:
        assert ours == 1.0 and d.reachable.all()


# Measured (100 s decays)# Measured (100 s decays): quickstart 14 m/s schedule 0.2397, sim 0.2449; zeta_0.25 14 m/s
# schedule -0.0519, sim -0.0548. At 12 m/s the quickstart's schedule (OpenFAST-table
# sensitivities) says 0.133 while the simulator (Cp-surface aerodynamics) flies 0.152 and its
# own linearisation says 0.155: a sensitivity-source gap, not a loop-model error
# (benchmarks/bench_real_loop_schedules.py prints every combination).
@pytest.mark.parametrize("name, wind", [("iea15_quickstart", 14.0),
                                        ("iea15_zeta_0.25", 14.0)])
def test_committed_schedule_damping_matches_a_free_decay(name, wind):
    """The committed schedule.csv's zeta_plt_coupled (filtered loop) against the platform
    damping fitted to a free decay flown by ROSCO's libdiscon in the 2-DOF model of the same
    case (ideal actuator, as the schedule): within 0.01. All tunings at 12, 14, 18, 22 m/s:
    benchmarks/bench_real_loop_schedules.py."""
    import sys

    from fowt_tune.rosco.runner import library_path

    library_path()  # the rosco test dependency: missing is a failure, never a skip
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from bench_real_loop_schedules import schedule_vs_decay
    finally:
        sys.path.pop(0)
    z_sched, r = schedule_vs_decay(name, wind, duration=100.0,
                                   offset_deg=0.1 if wind > 14 or "zeta" not in name else 0.02)
    assert r["ok"], r["error"]
    assert r["zeta_sim"] == pytest.approx(z_sched, abs=0.01)
    assert math.isfinite(r["zeta_lin"])


def test_recommended_lowers_an_unreachable_target_and_keeps_the_floors():
    """Strategy 'recommended' with a flat 0.25 on the example: the filter is chosen for the
    worst point (no filter reaches 0.25 from 11 to 24 m/s), so the target is lowered at every
    point to the best reachable damping less 0.01, the best found here by an independent scan
    of the chosen filter's stable k_beta interval (800 gains; resolution ~2e-3), and never
    below the 0.05 floor; every point meets its target, and the coupled rotor mode keeps the
    default floors (zeta >= 0.7, nu >= 0.4 x 0.2 rad/s). With the quick start's own
    per-wind-speed target (all reachable) it gives the coupled design's k_beta."""
    from fowt_tune.core.rosco_stability import stable_k_beta_interval

    res = tune(load_case(CASE, overrides={"control.zeta_plt": 0.25,
                                          "control.k_beta_strategy": "recommended"}))
    f, d = res.frame, res.design
    rows = d.rows
    target = f.zeta_plt_target.to_numpy()[rows]
    zeta = f.zeta_plt_coupled.to_numpy()[rows]
    np.testing.assert_allclose(zeta, target, atol=1e-4)
    assert (f.zeta_rot_coupled.to_numpy()[rows] >= 0.7 - 1e-9).all()
    assert (f.nu_rot_coupled.to_numpy()[rows] >= 0.08 - 1e-9).all()
    lowered = target < 0.25 - 1e-9
    assert lowered.all() and (target >= 0.05).all()
    assert target.min() > 0.15        # the old choice gave 0.122 at 11 m/s
    assert "target_lowered" in {x.code for x in res.diagnostics}
    miss = rows[lowered]
    plant = analysis_inputs(res.case).plant.take(0).take(miss)
    k_P, k_I = f.k_P.to_numpy()[miss], f.k_I.to_numpy()[miss]
    loop = build_loop(plant, k_P, k_I, 0.0, settings=d.settings)
    lo, hi = stable_k_beta_interval(loop, 0.0, 0.0)
    ks = lo[:, None] + (np.minimum(hi, lo + 400.0) - lo)[:, None] * np.linspace(0, 1, 802)[1:-1]
    m = loop_modes(loop.A[:, None] + ks[..., None, None]
                   * (loop.b_k[:, None, :, None] * loop.c_k))
    ok = m.stable & (m.zeta_rot >= 0.7) & (m.nu_rot >= 0.08)
    best = np.max(np.where(ok, m.zeta_plt, -np.inf), axis=-1)
    np.testing.assert_allclose(target[lowered], best - 0.01, atol=3e-3)
    quick = tune(load_case(CASE))
    coupled = tune(load_case(CASE, overrides={"control.k_beta_strategy": "coupled"}))
    np.testing.assert_allclose(quick.frame.k_beta, coupled.frame.k_beta, rtol=1e-12)


def test_speed_pi_filtered_places_the_pi_on_the_loop_of_the_file():
    """control.speed_pi: filtered. On the quick start's loop the PI gains are
    filtered_speed_pi_gains of that loop (paper's law: unchanged default). On ROSCO's shipped
    loop (`schedule --template`), whose second-order speed filter and actuator filter slow
    the paper-law rotor loop, the recommended design then keeps its declared target far
    higher where it must lower the case's 0.25 (at 15-24 m/s: smallest 0.197 against 0.089,
    now at 23-24 m/s, where the case's PI is faster, 0.205-0.21 rad/s);
    both keep the coupled rotor mode above the 0.08 rad/s floor."""
    from fowt_tune.core.laws import speed_pi_gains
    from fowt_tune.core.rosco_pi import filtered_speed_pi_gains
    from fowt_tune.readers.discon import read_discon
    from tests.conftest import ROOT

    filtered = tune(load_case(CASE, overrides={"control.speed_pi": "filtered"}))
    plant = analysis_inputs(filtered.case).plant.take(0)
    # the case's nu_rot: 0.2 rad/s, 0.21 at 24 m/s (its overspeed margin)
    nu_rot = np.interp(filtered.frame.wind_speed, [1.0, 22.0, 24.0, 30.0],
                       [0.2, 0.2, 0.21, 0.21])
    np.testing.assert_allclose(filtered.frame.k_P.to_numpy(),
                               filtered_speed_pi_gains(plant, 1.0, nu_rot,
                                                       filtered.design.settings)[0], rtol=1e-12)
    np.testing.assert_allclose(tune(load_case(CASE)).frame.k_P.to_numpy(),
                               speed_pi_gains(plant, 1.0, nu_rot)[0], rtol=1e-12)
    rosco = read_discon(ROOT / "examples" / "iea15_volturnus"
                        / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN")
    template = {k: getattr(v, "value", v) for k, v in rosco.parameters.items()}
    lowest = {}
    for law in ("paper", "filtered"):
        res = tune(load_case(CASE, overrides={"control.speed_pi": law}), template=template)
        rows = res.design.rows
        high = rows[res.frame.wind_speed.to_numpy()[rows] >= 15.0]  # the case aims at 0.25
        lowest[law] = float(np.min(res.frame.zeta_plt_target.to_numpy()[high]))
        assert np.min(res.frame.nu_rot_coupled.to_numpy()[rows]) >= 0.08 - 1e-9
    assert lowest["paper"] < 0.1 and lowest["filtered"] > 0.19


def test_the_search_keeps_the_modes_of_the_k_beta_it_found():
    """Per candidate filter and point the search keeps the modes where it accepted a k_beta
    (a crossing of the target damping, secant-polished or not; or a best-reachable search)
    instead of solving them again: they equal loop_modes of the loop rebuilt at that k_beta,
    over every default filter (targets 0.05 and 0.25: most crossings accepted, most not),
    and k_beta is NaN exactly where the point is not admissible."""
    from fowt_tune.tuning.floating_design import _Search, _SearchLoops, candidate_filters

    plant, gains = _plant_and_gains()
    base = LoopSettings.from_discon(tune(load_case(CASE)).discon)
    candidates = candidate_filters(base)
    found = 0
    for target in (0.05, 0.25):
        loops = _SearchLoops(plant, gains.k_P, gains.k_I, candidates, None)
        search = _Search(loops, plant.shape[0], np.full(plant.shape, target), (None, None))
        search.search([(1, p) for p in range(plant.shape[0])], 15, 0)
        for i, s in enumerate(candidates):
            k = search.k[i]
            has = np.isfinite(k)
            assert (has == search.admissible[i]).all() or not search.known[i].all()
            if not has.any():
                continue
            loop = build_loop(plant.take(np.flatnonzero(has)), gains.k_P[has], gains.k_I[has],
                              k[has], settings=s)
            direct = loop_modes(loop.A)
            for name in ("zeta_plt", "nu_plt", "zeta_rot", "nu_rot"):
                np.testing.assert_allclose(getattr(search, name)[i][has],
                                           getattr(direct, name), rtol=1e-9, err_msg=name)
            found += has.sum()
    assert 0 < found < 2 * len(candidates) * plant.shape[0]


def test_a_shared_search_gives_the_design_of_a_fresh_one(monkeypatch):
    """Designs of the same plant, gains and filters for other targets share their loops and
    best-reachable searches (design_floating_feedback(shared=)): each design is the same
    doubles as searched afresh (k_beta, modes, chosen filter, scores), in any order of the
    targets, and a repeated target searches no pair again."""
    import fowt_tune.tuning.floating_design as fd

    plant, gains = _plant_and_gains()
    base = LoopSettings.from_discon(tune(load_case(CASE)).discon)
    searched = []
    real = fd._best_reachable

    def counted(A, *args, **kwargs):
        searched.append(A.shape[0])
        return real(A, *args, **kwargs)

    monkeypatch.setattr(fd, "_best_reachable", counted)
    targets = (0.6, 0.35)
    fresh = [fd.design_floating_feedback(plant, gains.k_P, gains.k_I, base, t,
                                         zeta_rot_min=0.5, nu_rot_min=0.05) for t in targets]
    n_fresh = sum(searched)
    searched.clear()
    shared = {}
    again = [fd.design_floating_feedback(plant, gains.k_P, gains.k_I, base, t,
                                         zeta_rot_min=0.5, nu_rot_min=0.05, shared=shared)
             for t in targets]
    assert len(shared) == 1 and n_fresh > 0
    assert sum(searched) < n_fresh
    for a, b in zip(fresh, again):
        assert a.settings == b.settings
        for name in ("k_beta", "reachable", "zeta_plt", "nu_plt", "zeta_rot", "nu_rot",
                     "k_beta_lo", "k_beta_hi"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        assert all(x == y or (x != x and y != y) for sa, sb in zip(a.scores, b.scores)
                   for x, y in zip(sa.values(), sb.values()))
