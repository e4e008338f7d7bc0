"""The data behind the figures (issue 6): Bode, pole-zero, root locus and step responses
checked against independent state-space computations and the analytic theorems; the PNG
files and the ``plot`` / ``step`` commands; and that no figure code runs unless asked."""

from __future__ import annotations

import subprocess
import sys

import control as ct
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from fowt_tune.core import laws, nmpz
from fowt_tune import paper
from fowt_tune.core import responses as R
from fowt_tune.inputs.errors import InputError
from fowt_tune.core.model import Gains
from fowt_tune.core.plant import Plant

from tests.conftest import EXAMPLE_CASE, IEA15, PAPER_NMPZ_CASES, random_plant


def resonance_peak(zeta, nu):
    """Peak of a 2nd-order low-pass |1/(1 − r² + 2j·zeta·r)|, r = ω/nu (analytic).

    Parameters
    ----------
    zeta : array_like
        Damping ratio, 0 < zeta < 1/√2 for a peak. [-]
    nu : array_like
        Natural frequency. [rad/s]

    Returns
    -------
    frequency : numpy.ndarray
        nu·sqrt(1 − 2·zeta²); NaN where there is no peak. [rad/s]
    height : numpy.ndarray
        1/(2·zeta·sqrt(1 − zeta²)), relative to the static gain; NaN where no peak. [-]
    """
    zeta = np.asarray(zeta, float)
    ok = (zeta > 0) & (zeta < 1.0 / np.sqrt(2.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        freq = np.where(ok, np.asarray(nu, float) * np.sqrt(1.0 - 2.0 * zeta**2), np.nan)
        height = np.where(ok, 1.0 / (2.0 * zeta * np.sqrt(1.0 - zeta**2)), np.nan)
    return freq, height


def default_points(result, count=3):
    """Indices of up to ``count`` pitch-controlled points spread over the schedule
    (first, middle, last above rated; all rows if none is above rated).

    Parameters
    ----------
    result : TuningResult
    count : int
        How many points at most.

    Returns
    -------
    list of int
    """
    flags = np.asarray(result.columns["above_rated"], bool)
    above = np.flatnonzero(flags)
    rows = above if above.size else np.arange(flags.size)
    if rows.size <= count:
        return [int(i) for i in rows]
    pick = np.unique(np.round(np.linspace(0, rows.size - 1, count)).astype(int))
    return [int(rows[i]) for i in pick]


def hand_matrices(p, g):
    """A = A0 + Bc·K0 and Bd written out from docs/method.md §2 / the paper's eq4Matrix
    (one point, scalars), independently of fowt_tune.core.model."""
    a = p.N_g / p.J_r
    A = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [a * p.dTa_dbeta * g.k_I, a * (p.dTa_dOmega + g.k_P * p.dTa_dbeta), 0.0,
         a * (-p.h_t * p.dTa_dV + g.k_beta * p.dTa_dbeta - g.k_tau_g * p.N_g)],
        [0.0, 0.0, 0.0, 1.0],
        [g.k_I * p.h_t / p.J_t * p.dFa_dbeta, p.h_t / p.J_t * (p.dFa_dOmega + g.k_P * p.dFa_dbeta),
         -p.K_t / p.J_t, (-p.D_t - p.h_t**2 * p.dFa_dV + g.k_beta * p.h_t * p.dFa_dbeta) / p.J_t],
    ], dtype=float)
    b_beta = np.array([0.0, a * p.dTa_dbeta, 0.0, p.h_t / p.J_t * p.dFa_dbeta])
    b_wave = np.array([0.0, 0.0, 0.0, p.dTaw_dw / p.J_t])
    return A, b_beta, b_wave


def random_gains(rng, p, n):
    k_P, k_I = laws.speed_pi_gains(p, rng.uniform(0.5, 1.2, n), rng.uniform(0.05, 0.4, n))
    return Gains(k_P=k_P, k_I=k_I, k_beta=rng.uniform(-5, 5, n),
                 k_tau_g=-rng.uniform(0, 1, n) * p.h_t / p.N_g * p.dTa_dV)


def iea_plant(**changes):
    """IEA-15/VolturnUS-S with the paper's nmpz1_false derivatives (SI)."""
    values = dict(IEA15, dTa_dV=2980.9e3, dFa_dV=354.8e3, dTa_dOmega=-58597.1e3,
                  dFa_dOmega=-5658.0e3, dTa_dbeta=-152347.8e3, dFa_dbeta=-16052.2e3)
    values.update(changes)
    return Plant(**values)


# --------------------------------------------------------------------------- Bode


def test_wave_response_equals_resolvent_from_hand_written_matrices(rng):
    p = random_plant(rng, 8)
    g = random_gains(rng, p, 8)
    w = np.array([0.01, 0.07, 0.2, 0.23, 0.9, 3.0])
    H = R.wave_response(p, g, w)                       # batched over points and frequencies
    assert H.shape == (8, 6)
    for i in range(8):
        pi, gi = p.take(i), Gains(k_P=g.k_P[i], k_I=g.k_I[i], k_beta=g.k_beta[i],
                                  k_tau_g=g.k_tau_g[i])
        A, _, b = hand_matrices(pi, gi)
        for j, wj in enumerate(w):
            ref = np.linalg.inv(1j * wj * np.eye(4) - A)[2] @ b    # C (jwI − A)^-1 B
            assert H[i, j] == pytest.approx(ref, rel=1e-9, abs=0)


def test_decoupled_g_plt_is_the_papers_second_order_filter(rng):
    p = random_plant(rng, 5)
    k_beta = rng.uniform(-3, 3, 5)
    w = np.logspace(-2, 1, 50)
    G = R.decoupled_wave_response(p, k_beta, w)
    for i in range(5):
        pi = p.take(i)
        # (sI − A_plt)^-1 B_d, second column, first row (eq:plt_dyn)
        A_plt = np.array([[0, 1], [-pi.K_t / pi.J_t,
                                   (-pi.D_t - pi.h_t**2 * pi.dFa_dV
                                    + k_beta[i] * pi.h_t * pi.dFa_dbeta) / pi.J_t]])
        b = np.array([0.0, pi.dTaw_dw / pi.J_t])
        ref = [np.linalg.solve(1j * wj * np.eye(2) - A_plt, b)[0] for wj in w]
        np.testing.assert_allclose(G[i], ref, rtol=1e-10)
        # normalised form: (dTaw/dw/K_t) / (1 − r² + 2j·zeta·r)
        zeta = laws.decoupled_platform_damping(pi, k_beta[i])
        r = w / pi.nu_plt
        np.testing.assert_allclose(G[i], pi.dTaw_dw / pi.K_t / (1 - r**2 + 2j * zeta * r),
                                   rtol=1e-10)


@pytest.mark.parametrize("zeta", [0.03, 0.1, 0.25, 0.5])
def test_g_plt_peak_frequency_and_height_match_the_analytic_values(zeta):
    p = iea_plant()
    # k_beta giving this decoupled damping
    k_beta = laws.k_beta_zeta(p, zeta)
    nu = float(p.nu_plt)
    w = nu * np.linspace(0.3, 1.5, 200001)
    mag = np.abs(R.decoupled_wave_response(p, k_beta, w)) / (p.dTaw_dw / p.K_t)
    f_peak, h_peak = resonance_peak(zeta, nu)
    assert f_peak == pytest.approx(nu * np.sqrt(1 - 2 * zeta**2), rel=1e-12)
    assert h_peak == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta**2)), rel=1e-12)
    assert w[np.argmax(mag)] == pytest.approx(f_peak, abs=2 * (w[1] - w[0]))
    assert mag.max() == pytest.approx(h_peak, rel=1e-8)
    assert mag.max() == pytest.approx(1 / (2 * zeta), rel=zeta**2 + 1e-3)  # issue's ≈ 1/(2ζ)
    assert np.isnan(resonance_peak(0.8, nu)[0])  # no peak above 1/√2


def test_coupled_response_reduces_to_g_plt_when_the_rotor_is_decoupled(rng):
    """k_P = k_I = 0 and dFa/dOmega = 0: the phi row no longer sees omega, so phi/w of the
    full closed loop is exactly the paper's G_plt (at any k_beta, k_tau_g)."""
    p = random_plant(rng, 6)
    p.dFa_dOmega[:] = 0.0
    g = Gains(k_beta=rng.uniform(-4, 4, 6), k_tau_g=rng.uniform(-1e7, 1e7, 6))
    w = np.logspace(-2.5, 1, 80)
    np.testing.assert_allclose(R.wave_response(p, g, w),
                               R.decoupled_wave_response(p, g.k_beta, w), rtol=1e-9)


def test_damped_band_and_bode_data_of_the_example(example_result):
    lo, hi = R.damped_band(0.221)
    assert (lo, hi) == pytest.approx((0.221 / np.sqrt(2), 0.221 * np.sqrt(2)))
    assert hi / lo == pytest.approx(2.0)
    i = default_points(example_result)[1]
    plant, gains = example_result.plant.take(i), R.result_gains(example_result, i)
    bode = R.wave_bode(plant, gains)
    assert bode.band == pytest.approx(R.damped_band(plant.nu_plt))
    assert list(bode.k_beta) == [0.0, float(gains.k_beta)]
    # decoupled curves start at the static gain and carry the formula's damping
    np.testing.assert_allclose(np.abs(bode.decoupled[:, 0]) / bode.static_gain, 1.0, rtol=1e-3)
    assert bode.zeta_decoupled[1] == pytest.approx(
        example_result.frame["zeta_plt_decoupled"].iloc[i])
    np.testing.assert_allclose(bode.coupled[1], R.wave_response(plant, gains, bode.frequency))


# --------------------------------------------------------------------------- poles, zeros


def test_pole_zero_data_matches_numeric_transmission_zeros_and_eigenvalues(rng):
    p = random_plant(rng, 10)
    g = random_gains(rng, p, 10)
    pz = R.pole_zero_data(p, g)
    for i in range(10):
        gi = Gains(k_P=g.k_P[i], k_I=g.k_I[i], k_beta=g.k_beta[i], k_tau_g=g.k_tau_g[i])
        A, b, _ = hand_matrices(p.take(i), gi)
        np.testing.assert_allclose(np.sort_complex(pz.poles[i]),
                                   np.sort_complex(np.linalg.eigvals(A)), rtol=1e-9, atol=1e-12)
        for row, zeros in ((2, pz.phi_zeros[i]), (1, pz.omega_zeros[i])):
            c = np.eye(4)[row]
            numeric = ct.ss(A, b[:, None], c[None, :], 0).zeros()   # python-control
            assert numeric.size == zeros.size
            for z in zeros:
                assert np.min(np.abs(numeric - z)) <= 1e-6 * (1 + abs(z))


def _settings(result):
    from fowt_tune.core.rosco_loop import LoopSettings

    return LoopSettings.from_discon(result.discon)


def test_pole_zero_flags_agree_with_the_schedule(example_result):
    f = example_result.frame
    pz = R.pole_zero_data(example_result.plant, R.result_gains(example_result),
                          _settings(example_result))
    np.testing.assert_array_equal((pz.phi_zeros.real > 0).any(axis=-1), f["phi_nmpz"].to_numpy(bool))
    np.testing.assert_array_equal((pz.omega_zeros.real > 0).any(axis=-1), f["omega_nmpz"].to_numpy(bool))
    np.testing.assert_array_equal(pz.poles.real.max(axis=-1) < 0, f["stable"].to_numpy(bool))


def test_root_locus_agrees_with_the_stable_interval_and_the_schedule(example_result):
    f = example_result.frame
    for i in default_points(example_result):
        plant, gains = example_result.plant.take(i), R.result_gains(example_result, i)
        rl = R.root_locus(plant, gains, settings=_settings(example_result))
        lo, hi = rl.stable_interval
        assert (lo, hi) == pytest.approx((f["k_beta_stable_min"].iloc[i],
                                          f["k_beta_stable_max"].iloc[i]), nan_ok=True)
        # eig(A) is stable inside the Routh–Hurwitz interval and unstable just beyond it
        inside = (rl.k_beta > lo) & (rl.k_beta < hi)
        margin = 1e-5 * (1 + np.abs(rl.k_beta))
        strictly = (rl.k_beta > lo + margin) & (rl.k_beta < hi - margin)
        assert np.all(rl.stable[strictly])
        assert inside.any() == np.isfinite(lo)
        for edge, side in ((lo, -1.0), (hi, 1.0)):
            if np.isfinite(edge):
                k_out = edge + side * 1e-4 * (1 + abs(edge))
                assert not R.root_locus(plant, gains, k_beta=[k_out],
                                        settings=_settings(example_result)).stable[0]
        # tuned value on the grid reproduces the schedule's coupled damping
        at = R.root_locus(plant, gains, k_beta=[rl.k_beta_tuned],
                          settings=_settings(example_result))
        assert at.zeta_plt[0] == pytest.approx(f["zeta_plt_coupled"].iloc[i], rel=1e-9)
        assert at.zeta_plt_decoupled[0] == pytest.approx(f["zeta_plt_decoupled"].iloc[i])


# --------------------------------------------------------------------------- step


def damped_case():
    """A clearly stable closed loop (heavily damped platform, speed PI)."""
    p = iea_plant(D_t=2.0e10)
    k_P, k_I = laws.speed_pi_gains(p, 1.0, 0.2)
    return p, Gains(k_P=k_P, k_I=k_I, k_beta=0.5)


@pytest.mark.parametrize("feedback", [False, True])
def test_step_response_equals_scipy_lsim_also_with_a_pole_at_zero(feedback):
    """The zero-order-hold propagation gives scipy.signal.lsim's samples, with the loop
    closed and for a singular A (no feedback: the rotor angle integrates)."""
    from scipy import signal

    p = iea_plant(D_t=2.0e10)
    g = damped_case()[1] if feedback else Gains()
    A, b = R.step_matrices(p, g)
    resp = R.step_response(p, g, duration=80.0, t_step=5.0, dt=0.1, amplitude=0.02)
    after = resp.time >= 5.0
    _, _, x = signal.lsim(signal.StateSpace(A, b[:, None], np.eye(4), np.zeros((4, 1))),
                          np.full(after.sum(), 0.02), resp.time[after] - 5.0)
    np.testing.assert_allclose(resp.states()[after], x, rtol=1e-9, atol=1e-14)
    assert feedback or abs(np.linalg.det(A)) < 1e-12 * np.abs(A).max() ** 4


def test_step_on_roscos_loop_agrees_with_the_schedule_and_the_integral_action(example_result):
    """`step` on the loop ROSCO runs with the tuning's DISCON.IN: with every block off it is
    the paper's step bit for bit; with the file's filters and actuator, at every above-rated
    point, its verdict is schedule.csv's `stable` (the paper's loop: `stable_ideal`), and a
    stable loop settles where the PI's integral cancels the step (closed form: omega = phi =
    phidot = 0, theta = -beta_ol/k_I, whatever the filters, their DC gains being 1 or 0)."""
    from fowt_tune.core.rosco_loop import LoopSettings

    res = example_result
    f = res.columns
    settings = LoopSettings.from_discon(res.discon)
    rows = np.flatnonzero(f["above_rated"])
    for i in rows:
        plant, gains = res.plant.take(i), R.result_gains(res, i)
        paper_step = R.step_response(plant, gains, duration=30.0, t_step=1.0, dt=0.1)
        ideal = R.step_response(plant, gains, duration=30.0, t_step=1.0, dt=0.1,
                                settings=LoopSettings.ideal())
        assert np.array_equal(ideal.states(), paper_step.states())
        rosco = R.step_response(plant, gains, duration=30.0, t_step=1.0, dt=0.1,
                                settings=settings)
        assert rosco.stable == bool(f["stable"][i]) and paper_step.stable == bool(
            f["stable_ideal"][i])
        theory = R.step_theory(plant, gains, settings)
        if theory.stable:
            np.testing.assert_allclose(theory.final_value, [-1.0 / float(gains.k_I), 0, 0, 0],
                                       rtol=1e-9, atol=1e-9)
    assert bool(f["stable"][rows].all()) and not bool(f["stable_ideal"][rows].all())
    i = int(rows[np.argmax(f["wind_speed"][rows] == 14.0)])
    plant, gains = res.plant.take(i), R.result_gains(res, i)
    long = R.step_response(plant, gains, duration=3000.0, t_step=1.0, dt=1.0, amplitude=0.01,
                           settings=settings)
    np.testing.assert_allclose(long.states()[-1], [-0.01 / float(gains.k_I), 0, 0, 0],
                               atol=1e-8)


def test_step_command_names_its_loop_and_gives_the_schedules_verdict():
    from fowt_tune.cli.main import main

    run = CliRunner().invoke(main, ["step", str(EXAMPLE_CASE), "--wind", "14", "--duration",
                                    "60", "-q"])
    assert run.exit_code == 0, run.output
    assert "closed loop of ROSCO with the tuning's DISCON.IN (filters and actuator): stable" \
        in run.output
    # the integral action's closed form, printed as zeros, not as round-off
    assert "final values (theory, -A^-1 b): omega 0 rad/s, phi 0 rad" in run.output
    paper_loop = CliRunner().invoke(main, ["step", str(EXAMPLE_CASE), "--wind", "14",
                                           "--duration", "60", "-q", "--loop", "paper"])
    assert "closed loop of the paper (unfiltered): UNSTABLE" in paper_loop.output
    bad = CliRunner().invoke(main, ["step", "--paper-sets", "--loop", "rosco"])
    assert bad.exit_code == 2 and "drop --loop rosco" in bad.output


def test_step_response_matches_the_matrix_exponential_and_the_value_theorems():
    from scipy.linalg import expm

    p, g = damped_case()
    A, b, _ = hand_matrices(p, g)
    assert np.linalg.eigvals(A).real.max() < -0.02
    amp = np.radians(1.0)
    resp = R.step_response(p, g, duration=600.0, t_step=10.0, dt=0.05, amplitude=amp)
    theory = R.step_theory(p, g)
    assert resp.time[0] == 0.0 and np.any(resp.time == 10.0)
    assert np.all(resp.states()[resp.time < 10.0] == 0.0)
    # exact solution x(t) = A^-1 (e^{A t} − I) b·amp at a few times after the step
    for t in (0.5, 3.0, 37.0, 250.0):
        k = int(np.argmin(np.abs(resp.time - (10.0 + t))))
        tau = resp.time[k] - 10.0
        exact = np.linalg.solve(A, (expm(A * tau) - np.eye(4)) @ b) * amp
        np.testing.assert_allclose(resp.states()[k], exact, rtol=1e-6, atol=1e-12)
    # final value theorem: x(∞) = −A^-1 b
    np.testing.assert_allclose(theory.final_value, -np.linalg.solve(A, b), rtol=1e-12)
    np.testing.assert_allclose(resp.states()[-1], theory.final_value * amp, rtol=1e-4,
                               atol=1e-9 * amp)
    assert theory.final_value[2] == pytest.approx(0.0, abs=1e-12)  # integral action: phi → 0
    # initial value theorem: dx/dt(0+) = C·B, d²phi/dt²(0+) = C·A·B
    np.testing.assert_allclose(theory.initial_rate, b)
    k = int(np.argmax(resp.time > 10.0))
    h = resp.time[k] - 10.0
    for state in (R.OMEGA, R.PHIDOT):
        slope = resp.states()[k, state] / h / amp
        assert np.sign(slope) == np.sign(b[state]) == -1.0
        assert slope == pytest.approx(b[state], rel=0.05)
    assert resp.phi[k] / (0.5 * h * h * amp) == pytest.approx((A @ b)[2], rel=0.05)


def test_static_phi_without_feedback_and_its_sign_follow_the_phi_nmpz():
    """No feedback: theta ramps (pole at 0) but phi settles at h_t/K_t·(dFa/dbeta −
    dFa/dOmega·dTa/dbeta/dTa/dOmega); it ends above zero exactly with a phi-NMPZ."""
    for ps in paper.paper_sets():
        p = ps.plant
        static = float(R.static_phi_no_feedback(p))
        A, b, _ = hand_matrices(p, Gains())
        sub = np.ix_([1, 2, 3], [1, 2, 3])            # drop theta (it only integrates omega)
        x = -np.linalg.solve(A[sub], b[[1, 2, 3]])
        assert x[1] == pytest.approx(static, rel=1e-10)
        assert (static > 0) == bool(nmpz.phi_zero(p) > 0)
        assert R.step_theory(p, Gains()).stable is False


def test_step_facts_and_paper_claims_on_the_paper_sets():
    sets = paper.paper_sets()
    assert [s.name for s in sets] == ["nmpz1_false", "nmpz1_true", "nmpz2_false",
                                      "nmpz2_true", "both_true"]
    for ps in sets:
        # the computed verdicts reproduce what the paper states (method.md §6)
        if ps.phi_nmpz_stated is not None:
            assert bool(nmpz.phi_zero(ps.plant) > 0) == ps.phi_nmpz_stated
        if ps.omega_nmpz_stated is not None:
            assert bool(nmpz.omega_zeros(ps.plant, 0.0)[0].real > 0) == ps.omega_nmpz_stated
        resp = R.step_response(ps.plant, Gains(), duration=120.0)
        facts = paper.step_facts(resp)
        claims = paper.paper_claims(facts, bool(nmpz.phi_zero(ps.plant) > 0))
        assert claims[0].holds  # omega and phidot both decrease just after the step
        assert facts.omega_down_first and facts.phidot_down_first
        assert not facts.diverges  # no feedback: only the theta pole at 0


def test_paper_sets_match_the_shipped_csv():
    df = pd.read_csv(PAPER_NMPZ_CASES, comment="#")
    assert list(df["case"]) == [s[0] for s in paper.PAPER_SETS]
    cols = ["dTa_dV", "dFa_dV", "dTa_dOmega", "dFa_dOmega", "dTa_dbeta", "dFa_dbeta"]
    np.testing.assert_allclose(df[cols].to_numpy(float),
                               np.array([s[2:8] for s in paper.PAPER_SETS], float))


def test_nearest_point(example_result):
    ws = example_result.frame["wind_speed"].to_numpy()
    assert ws[R.nearest_point(ws, 16.4)] == 16.0
    assert ws[R.nearest_point(ws, 100.0)] == ws.max()


# --------------------------------------------------------------------------- files, CLI


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_write_plots_writes_non_empty_pngs_and_refuses_to_overwrite(example_result, tmp_path):
    from fowt_tune.outputs import plots

    out = tmp_path / "figs"
    paths = plots.write_plots(example_result, out)
    assert [p.name for p in paths] == [name for name, _ in plots.FIGURES.values()]
    for path in paths:
        data = path.read_bytes()
        assert len(data) > 5000 and data[:8] == PNG_MAGIC
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in paths)  # no temps
    before = {p: p.stat().st_mtime_ns for p in paths}
    with pytest.raises(InputError, match="exists already"):
        plots.write_plots(example_result, out)
    assert {p: p.stat().st_mtime_ns for p in paths} == before

    md = plots.plots_markdown(paths, out)
    for path in paths:
        assert f"]({path.name})" in md
    report = "# report\n\ntext\n"
    once = plots.replace_figures_section(report, md)
    assert once.startswith(report) and once.count("## Figures") == 1
    assert plots.replace_figures_section(once, md) == once

    resp = R.step_response(*damped_case(), duration=60.0)
    step_png = plots.plot_step_grid([("a", resp), ("b", resp)], tmp_path / "step.png")
    assert step_png.read_bytes()[:8] == PNG_MAGIC


def test_plot_command_writes_figures_and_refreshes_the_report(tmp_path):
    from fowt_tune.cli.main import main
    from fowt_tune.cli.plot import plot

    out = tmp_path / "out"
    runner = CliRunner()
    r = runner.invoke(main, ["schedule", str(EXAMPLE_CASE), "-o", str(out),
                             "--allow", "unstable", "--allow", "damping_below_target"])
    assert r.exit_code == 0, r.output
    r = runner.invoke(plot, [str(out), "--case", str(EXAMPLE_CASE)])
    assert r.exit_code == 0, r.output
    text = (out / "report.md").read_text()
    assert text.count("## Figures") == 1 and "![" in text and "bode_phi_wave.png" in text
    r = runner.invoke(plot, [str(out), "--case", str(EXAMPLE_CASE)])
    assert r.exit_code == 2 and "exists already" in r.stderr
    r = runner.invoke(plot, [str(out), "--case", str(EXAMPLE_CASE), "--zeta-plt", "0.3",
                             "--force"])
    assert r.exit_code == 0, r.output
    assert "--zeta-plt ignored" in r.stderr  # plot never re-tunes (tests/outputs/test_figures.py)
    assert (out / "report.md").read_text().count("## Figures") == 1


def test_step_command_table_csv_and_errors(tmp_path):
    from fowt_tune.cli.plot import step

    runner = CliRunner()
    csv = tmp_path / "step.csv"
    r = runner.invoke(step, [str(EXAMPLE_CASE), "--wind", "16.4", "--duration", "100",
                             "-o", str(csv)])
    assert r.exit_code == 0, r.output
    assert "v = 16 m/s (nearest to the requested 16.4 m/s)" in r.stdout
    assert "just after the step both omega and phidot decrease\" -> model shows it" in r.stdout
    df = pd.read_csv(csv)
    assert list(df.columns) == ["t", "beta_ol", "theta", "omega", "phi", "phidot"]
    assert df["t"].iloc[-1] == pytest.approx(100.0)
    assert df["beta_ol"].iloc[-1] == pytest.approx(np.radians(1.0))
    r = runner.invoke(step, [str(EXAMPLE_CASE), "--wind", "16", "-o", str(csv)])
    assert r.exit_code == 2 and "exists already" in r.stderr
    r = runner.invoke(step, [str(EXAMPLE_CASE)])
    assert r.exit_code == 2 and r.stderr.startswith("error:") and "--wind" in r.stderr
    r = runner.invoke(step, [str(tmp_path / "missing.yaml"), "--wind", "12"])
    assert r.exit_code == 2 and "case file not found" in r.stderr


def test_step_paper_sets_reports_completion_and_verdicts():
    from fowt_tune.cli.plot import step

    r = CliRunner().invoke(step, ["--paper-sets", "--duration", "150"])
    assert r.exit_code == 0, r.output
    out = r.stdout
    assert "completed with IEA-15-240-RWT/VolturnUS-S values" in out
    assert "K_t = 2.751e+09" in out and "NOT adjusted" in out
    for name in ("nmpz1_false", "nmpz1_true", "nmpz2_true", "both_true"):
        assert name in out
    assert "the model does NOT show this" in out  # said plainly where it does not
    assert "Summary:" in out


NO_MPL = r"""
import sys
from fowt_tune.cli.main import main
import fowt_tune.cli.plot, fowt_tune.outputs.plots, fowt_tune.core.responses
main.add_command(fowt_tune.cli.plot.plot)
main.add_command(fowt_tune.cli.plot.step)
for args in (["schedule", sys.argv[1], "-o", sys.argv[2], "-q", "--allow", "unstable",
              "--allow", "damping_below_target"],
             ["step", sys.argv[1], "--wind", "15", "--duration", "50"]):
    try:
        main(args, standalone_mode=False)
    except SystemExit as exc:
        assert not exc.code, exc.code
print("MATPLOTLIB_LOADED" if any(m.split(".")[0] == "matplotlib" for m in sys.modules)
      else "NO_MATPLOTLIB")
"""


def test_no_figure_code_runs_unless_plots_are_asked_for(tmp_path):
    r = subprocess.run([sys.executable, "-c", NO_MPL, str(EXAMPLE_CASE), str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "NO_MATPLOTLIB"


DOCSTRINGS = r"""
import sys
import matplotlib.artist
from fowt_tune.outputs import plots
kwdoc = matplotlib.artist.kwdoc
plots.require_matplotlib(docstrings=sys.argv[1] == "1")
from matplotlib.lines import Line2D
fig = plots.new_figure()
fig.subplots().plot([0, 1], [1, 0], lw=2.0)
fig.canvas.draw()
print(matplotlib.artist.kwdoc is kwdoc, "agg_filter" in (Line2D.set.__doc__ or ""),
      fig.axes[0].lines[0].get_linewidth())
"""


@pytest.mark.parametrize("docstrings", [True, False])
def test_the_commands_import_matplotlib_without_its_docstrings_and_nothing_else_changes(
        docstrings):
    """The CLI's import (docstrings=False) skips matplotlib's generated property lists only:
    figures draw the same, kwdoc is put back; the library keeps the docstrings."""
    r = subprocess.run([sys.executable, "-c", DOCSTRINGS, "1" if docstrings else "0"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    restored, documented, width = r.stdout.split()
    assert restored == "True" and float(width) == 2.0
    assert documented == str(docstrings)
