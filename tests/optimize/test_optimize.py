"""The design space, the search and the files of ``fowt-tune optimize``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.inputs.case import load_case
from fowt_tune.readers.discon import parse_discon, read_discon
from fowt_tune.tuning import optimize as opt


ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
#: small enough to be quick, large enough to find feasible designs on the example's 2-DOF plant
SMALL = opt.Settings(population=24, generations=10, seed=3)
#: the reproducibility runs
TINY = opt.Settings(population=8, generations=2, seed=2)


@pytest.fixture(scope="module")
def case():
    return load_case(EXAMPLE / "case.yaml")


@pytest.fixture(scope="module")
def rosco():
    return read_discon(ROSCO_FILE)


@pytest.fixture(scope="module")
def problem(case, rosco):
    return opt.build_problem(case, rosco, SMALL, model="2-DOF")


@pytest.fixture(scope="module")
def result(case, rosco):
    return opt.optimize(case, rosco, rosco, SMALL, model="2-DOF")


def test_decoded_gains_are_the_pi_law_and_the_knots(problem):
    """ROSCO reads back (PC_GS_* at the points' pitch, Fl_Kp at the knots) the paper's law
    k_I = −nu²/b, k_P = −(a_r + 2·zeta·nu)/b and the knot values; between the PI knots nu
    and zeta are the template's own law (its gains inverted) moved by the piecewise-linear
    difference at the knots."""
    from fowt_tune.core.rosco_loop import gains_from_discon

    space = problem.space
    x = space.default(problem.template).copy()
    names = list(space.names)
    knots = [(0.15, 1.0), (0.2, 1.1), (0.25, 0.9)]
    for i, (w, z) in enumerate(knots):
        x[names.index(f"pi_omega_{i}")], x[names.index(f"pi_zeta_{i}")] = w, z
    x[names.index("fl_kp_1")] = -12.5
    values = problem.values(x)
    k_P, k_I, k_beta = gains_from_discon(values, space.pitch, space.wind_speed)
    plant = space.plant
    a, b = plant.a * plant.dTa_dOmega, plant.a * plant.dTa_dbeta
    # the template's law, inverted from ROSCO's own PC_GS_KP/KI at each point
    t_P, t_I, _ = gains_from_discon(problem.template, space.pitch, space.wind_speed)
    nu_t = np.sqrt(-np.asarray(t_I) * b)
    zeta_t = (-np.asarray(t_P) * b - a) / (2 * nu_t)
    u = space.wind_speed
    nu = nu_t + np.interp(u, space.pi_knots, [w for w, _ in knots]
                          - np.interp(space.pi_knots, u, nu_t))
    zeta = zeta_t + np.interp(u, space.pi_knots, [z for _, z in knots]
                              - np.interp(space.pi_knots, u, zeta_t))
    np.testing.assert_allclose(np.interp(space.pi_knots, u, nu)[[0, 2]], [0.15, 0.25])
    np.testing.assert_allclose(k_I, -nu**2 / b, rtol=1e-9)
    np.testing.assert_allclose(k_P, -(a + 2 * zeta * nu) / b, rtol=1e-9)
    _, _, at_knots = gains_from_discon(values, np.zeros(4), space.fl_knots)
    assert -at_knots[1] == pytest.approx(-12.5)
    assert values["Fl_U"] == tuple(space.fl_knots)


def test_default_design_is_the_templates_pi_at_every_point(problem, rosco):
    """The default design gives ROSCO's own gains at every point (ROSCO's PC_GS table read
    at the points' pitch), so its speed loop is the baseline's."""
    from fowt_tune.core.rosco_loop import gains_from_discon

    space = problem.space
    values = problem.values(space.default(problem.template))
    ours = gains_from_discon(values, space.pitch, space.wind_speed)
    theirs = gains_from_discon(rosco, space.pitch, space.wind_speed)
    np.testing.assert_allclose(ours[0], theirs[0], rtol=1e-9)
    np.testing.assert_allclose(ours[1], theirs[1], rtol=1e-9)


def test_default_design_keeps_the_templates_filters(problem, rosco):
    values = problem.values(problem.space.default(problem.template))
    assert values["F_FlCornerFreq"] == pytest.approx(tuple(rosco.get("F_FlCornerFreq")))
    assert values["F_FlHighPassFreq"] == pytest.approx(rosco.get("F_FlHighPassFreq"))
    assert values["F_LPFType"] == rosco.get("F_LPFType")
    assert values["F_LPFCornerFreq"] == pytest.approx(rosco.get("F_LPFCornerFreq"))
    assert values["Fl_Kp"] == pytest.approx((float(np.atleast_1d(rosco.get("Fl_Kp"))[0]),) * 4)


def test_peak_shaving_holds_the_thrust(case, problem):
    """The steady thrust with the pitch at max(steady pitch, PS_BldPitchMin) stays within
    ps_percent of the largest steady thrust (Ct from the surface, independently)."""
    from fowt_tune.readers.cp_surface import read_cp_surface
    from fowt_tune.aero.rotor import surface_spline

    s = problem.space.ps_schedule
    surface = read_cp_surface(case.performance_file)
    ct = surface_spline(surface, surface.ct)
    v = s["wind_speed"]
    thrust = lambda beta: ct.ev(beta, s["tsr"]) * v**2  # noqa: E731 (∝ thrust)
    steady = thrust(s["pitch"])
    for p in (0.8, 0.9):
        table = np.array(problem.space._peak_shaving(p))
        first = np.where(s["template_table"] <= s["fine_pitch"] + 1e-9)[0][0]
        held = thrust(np.maximum(table, s["pitch"]))[first:]
        assert held.max() <= p * steady.max() * 1.01
    lo, hi = problem.space._peak_shaving(0.8), problem.space._peak_shaving(0.95)
    assert np.all(np.array(lo) >= np.array(hi) - 1e-12)


def test_combine_closed_forms():
    w = np.array([1.0, 3.0])
    v = np.array([2.0, 4.0])
    assert opt.combine(v, w, "del4") == pytest.approx((0.25 * 16 + 0.75 * 256) ** 0.25)
    assert opt.combine(v, w, "rms") == pytest.approx(math.sqrt(0.25 * 4 + 0.75 * 16))
    assert opt.combine(v, w, "mean") == pytest.approx(3.5)


def test_baseline_meets_its_own_relative_constraints(result):
    g = opt.constraints(result.baseline, result.baseline, 0.79168)
    names = list(opt.CONSTRAINTS)
    for n in ("overspeed_baseline", "platform_pitch", "mean_power", "pitch_travel",
              "del_each"):
        assert g[names.index(n)] <= 1e-12, n


def test_same_seed_same_designs_serial_or_parallel(case, rosco):
    from fowt_tune.parallel import TaskPool

    first = opt.optimize(case, rosco, rosco, TINY, model="2-DOF")
    with TaskPool(workers=2, backend="processes") as pool:
        again = opt.optimize(case, rosco, rosco, TINY, pool=pool, model="2-DOF")
    np.testing.assert_array_equal(np.array(first.archive.X), np.array(again.archive.X))
    np.testing.assert_array_equal(np.array(first.archive.F), np.array(again.archive.F))
    assert first.best == again.best
    other = opt.optimize(case, rosco, rosco, opt.Settings(population=8, generations=2, seed=3),
                         model="2-DOF")
    assert not np.array_equal(np.array(first.archive.X), np.array(other.archive.X))


def test_chosen_is_feasible_and_front_non_dominated(result):
    assert result.best is not None
    assert np.all(result.archive.G[result.best] <= 0)
    F = np.array([result.archive.F[i][:2] for i in result.front])
    for f in F:
        assert not np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1))
    assert np.all(np.diff(F[:, 0]) >= 0)


def test_written_file_flies_what_was_predicted(case, result, tmp_path):
    """The DISCON.IN text (patched template, read back as ROSCO reads it) gives the archived
    predictions: the design goes through the one mapping, nothing else."""
    from fowt_tune.rosco.writer import patch_template

    index = result.best if result.best is not None else 0
    text = patch_template(ROSCO_FILE.read_text(), result.changes(index), force=True)
    disc = parse_discon(text, tmp_path / "DISCON.IN")
    again = result.problem.predict([disc])[0]
    for key in ("tower_del_m4", "platform_pitch_std", "ms", "mean_power"):
        np.testing.assert_allclose(again[key], result.archive.predictions[index][key],
                                   rtol=1e-6, err_msg=key)


def test_choose_on_a_known_archive():
    """Feasible designs only; the chosen one has the least first objective; the front is the
    non-dominated feasible set, sorted by the first objective."""
    a = opt.Archive()
    rows = [((3.0, 1.0), 0.0), ((1.0, 3.0), 0.0), ((2.0, 2.0), 0.0), ((2.5, 2.5), 0.0),
            ((0.5, 0.5), 1.0), ((1.5, 4.0), 0.0)]
    for f, g in rows:
        a.F.append(np.array([f[0], f[1], 0.0]))
        a.G.append(np.array([g]))
    best, front = opt._choose(a, 0)
    assert best == 1
    assert list(front) == [1, 2, 0]


def test_rayleigh_bins_are_cdf_differences():
    v = np.array([12.0, 14.0, 18.0, 22.0])
    p = opt.rayleigh_bin_probabilities(v, "I", lower=10.74, upper=25.0)
    edges = np.array([10.74, 13.0, 16.0, 20.0, 25.0])
    cdf = 1 - np.exp(-np.pi / 4 * (edges / 10.0) ** 2)
    np.testing.assert_allclose(p, np.diff(cdf), rtol=1e-12)
    assert opt.rayleigh_bin_probabilities(v, "III").sum() < opt.rayleigh_bin_probabilities(
        v, "I").sum()


def test_the_search_predicts_with_the_one_predictor_on_the_full_order_plant(case, rosco):
    """Where the case has a plant model the search's predictions are predict_plant's on it
    (ROSCO's loop around the full-order plant, drag and waves), at the case's points."""
    from fowt_tune.tuning.predict import case_plant, environment, predict_plant

    res = opt.optimize(case, rosco, rosco, opt.Settings(population=8, generations=1, seed=1))
    assert res.problem.model == "full-order"
    full = case_plant(case)
    sub = full.take([list(full.wind_speed).index(v) for v in res.problem.wind_speed])
    direct = predict_plant(sub, [rosco], environment(case, sub.wind_speed))
    for key in ("tower_del_m4", "platform_pitch_std", "rotor_speed_max", "speed_loop_ms"):
        np.testing.assert_allclose(res.baseline[key], direct.values[key][0], rtol=1e-9,
                                   err_msg=key)


def test_mean_power_without_turbulence_is_the_steady_power(case, problem):
    """sigma -> 0: rated power where the pitch is free; the Cp power where the peak-shaving
    floor holds the pitch above the steady pitch (closed form on the Cp surface)."""
    from fowt_tune.aero.rotor import surface_spline
    from fowt_tune.readers.cp_surface import read_cp_surface

    v = problem.wind_speed
    calm = opt.power_model(case, v, np.full(len(v), 1e-6))
    power = opt.mean_power(calm, {"PS_Mode": 0, "PC_FinePit": 0.0})
    np.testing.assert_allclose(power, case.turbine.rated_power, rtol=1e-9)
    floor = {"PS_Mode": 1, "PS_WindSpeeds": [3.0, 25.0], "PS_BldPitchMin": [0.3, 0.3],
             "PC_FinePit": 0.0}
    t = case.turbine
    surface = read_cp_surface(case.performance_file)
    tsr = t.rated_rotor_speed * t.rotor_radius / v
    cp = surface_spline(surface, surface.cp).ev(np.full(len(v), 0.3), tsr)
    steady = np.minimum(t.rated_power, t.generator_efficiency * 0.5 * t.air_density * math.pi
                        * t.rotor_radius**2 * v**3 * cp)
    np.testing.assert_allclose(opt.mean_power(calm, floor), steady, rtol=1e-6)
    assert (steady < t.rated_power).any()


def test_turbulence_costs_power_near_rated(problem):
    power = opt.mean_power(problem.power, {"PS_Mode": 0, "PC_FinePit": 0.0})
    assert power[0] < power[-1] <= 15e6 * (1 + 1e-12)


def test_group_steps_are_the_patched_files_predictions(case, rosco, problem, tmp_path):
    """Each 'moved alone' row is the prediction of ROSCO's file text with that group's lines
    taken from the chosen file (patched and read back as ROSCO reads it), combined by the
    closed forms of the objectives; both files' rows are their own predictions."""
    from fowt_tune.rosco.writer import patch_template

    chosen_path = EXAMPLE / "optimize" / "full_order" / "DISCON.IN"
    chosen = read_discon(chosen_path)
    w = opt.point_weights(problem.wind_speed, case, "I")
    rows = opt.group_steps(problem, rosco, chosen, w)
    assert [r["step"] for r in rows] == (["baseline"] + ["alone"] * len(opt.GROUP_ENTRIES)
                                         + ["all but"] * len(opt.GROUP_ENTRIES) + ["chosen"])
    p = w / w.sum()
    texts = [ROSCO_FILE.read_text()]
    for entries in opt.GROUP_ENTRIES.values():
        texts.append(patch_template(ROSCO_FILE.read_text(),
                                    {k: chosen.get(k) for k in entries}, force=True))
    texts.append(chosen_path.read_text())
    files = [parse_discon(t, tmp_path / f"{i}.IN") for i, t in enumerate(texts)]
    preds = problem.predict(files)
    expect = rows[:1 + len(opt.GROUP_ENTRIES)] + rows[-1:]
    for row, pred in zip(expect, preds):
        np.testing.assert_allclose(row["del"], np.sum(p * pred["tower_del_m4"] ** 4) ** 0.25,
                                   rtol=1e-9, err_msg=row["group"])
        np.testing.assert_allclose(row["platform_pitch"],
                                   np.sqrt(np.sum(p * pred["platform_pitch_std"] ** 2)),
                                   rtol=1e-9, err_msg=row["group"])
        np.testing.assert_allclose(row["mean_power"], np.sum(p * pred["mean_power"]),
                                   rtol=1e-9, err_msg=row["group"])
        np.testing.assert_allclose(row["del_change"], row["del"] / rows[0]["del"] - 1.0)
    assert rows[0]["del_change"] == 0.0
    # the two files share their peak-shaving entries: moving them changes nothing
    shaving = rows[list(opt.GROUP_ENTRIES).index("peak shaving") + 1]
    assert shaving["del"] == rows[0]["del"]


def test_attribution_csv_and_its_table(case, rosco, problem):
    """attribution.csv reads back to the rows, and the README table shows its changes."""
    import io

    import pandas as pd

    from fowt_tune.outputs.optimize import attribution_markdown, render_attribution_csv

    chosen = read_discon(EXAMPLE / "optimize" / "full_order" / "DISCON.IN")
    rows = opt.group_steps(problem, rosco, chosen, opt.point_weights(problem.wind_speed,
                                                                     case, "I"))
    text = render_attribution_csv(rows, ["commit abc"])
    table = pd.read_csv(io.StringIO(text), comment="#")
    assert text.startswith("# commit abc\n# units: -,-,N.m,rad,rad/s,W,")
    np.testing.assert_allclose(table.lifetime_tower_del_m4, [r["del"] for r in rows],
                               rtol=1e-12)
    md = attribution_markdown(table).splitlines()
    assert len(md) == 2 + len(rows)
    speed_pi = md[2 + list(opt.GROUP_ENTRIES).index("speed PI") + 1]
    assert speed_pi.startswith("| moved alone | speed PI | ")
    assert f"{100 * rows[2]['del_change']:+.1f} %" in speed_pi


def test_relaxations_on_a_known_archive():
    """Dropping a constraint admits the designs that violate only it: the best of them by
    the objective, and per point the lowest DEL among them (counted by hand)."""
    from types import SimpleNamespace

    n_c = len(opt.CONSTRAINTS)
    a = opt.Archive()
    base_del = np.array([10.0, 20.0])
    designs = [  # (lifetime objective, per-point DEL, violated constraint or None)
        (9.0, [9.0, 19.0], None),
        (8.0, [7.0, 19.5], None),
        (5.0, [5.0, 15.0], "speed_bandwidth"),
        (4.0, [4.0, 30.0], "ms"),
        (3.0, [3.0, 3.0], ("ms", "speed_bandwidth")),
    ]
    for f, d, bad in designs:
        g = np.full(n_c, -1.0)
        for name in ((bad,) if isinstance(bad, str) else bad or ()):
            g[opt.CONSTRAINTS.index(name)] = 0.5
        a.F.append(np.array([f, 1.0, 1.0]))
        a.G.append(g)
        a.predictions.append({"tower_del_m4": np.array(d)})
    base = {"tower_del_m4": base_del, "platform_pitch_std": np.ones(2),
            "pitch_travel_rate": np.ones(2)}
    res = SimpleNamespace(archive=a, settings=opt.Settings(), weights=np.array([1.0, 1.0]),
                          baseline=base)
    f_base = np.sqrt(np.sqrt((10.0**4 + 20.0**4) / 2))      # (Σ p·DEL⁴ / Σ p)^(1/4)
    rows = {r["relaxed"]: r for r in opt.relaxations(res)}
    assert list(rows) == ["none", *opt.CONSTRAINTS]
    assert rows["none"]["designs"] == 2 and rows["none"]["archive_index"] == 1
    np.testing.assert_allclose(rows["none"]["objective_change"], 8.0 / f_base - 1.0)
    np.testing.assert_allclose(rows["none"]["del_change"], [7 / 10 - 1, 19 / 20 - 1])
    assert rows["speed_bandwidth"]["archive_index"] == 2
    np.testing.assert_allclose(rows["speed_bandwidth"]["del_change"], [5 / 10 - 1, 15 / 20 - 1])
    assert rows["ms"]["archive_index"] == 3
    np.testing.assert_allclose(rows["ms"]["del_change"], [4 / 10 - 1, 19 / 20 - 1])
    assert rows["stable"]["archive_index"] == 1
