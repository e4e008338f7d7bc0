"""Time-domain simulation with ROSCO in the loop (fowt_tune.simulate, fowt-tune simulate)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from fowt_tune.inputs.errors import InputError
from fowt_tune.readers.wamit import read_wamit_excitation
from fowt_tune.simulate import environment as env
from fowt_tune.simulate import stats

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"
from tests.conftest import WAMIT_EXCITATION as WAMIT


# --------------------------------------------------------------------------- no ROSCO needed
def test_parse_wind_and_waves():
    assert env.parse_wind("16").mean == 16.0
    k = env.parse_wind("kaimal:16,B,seed=3")
    assert k.kind == "kaimal" and k.seed == 3
    assert k.turbulence == pytest.approx(0.14 * (0.75 * 16 + 5.6) / 16)
    s = env.parse_wind("steps:14@100,12@0")
    assert s.steps == ((0.0, 12.0), (100.0, 14.0))
    w = env.parse_waves("jonswap:1.5,11,2,seed=4")
    assert (w.height, w.period, w.gamma, w.seed) == (1.5, 11.0, 2.0, 4)
    for bad in ("fast", "kaimal:16,Z", "constant:-3", "steps:"):
        with pytest.raises(InputError):
            env.parse_wind(bad)
    for bad in ("regular:2", "jonswap:1.5", "tsunami:3"):
        with pytest.raises(InputError):
            env.parse_waves(bad)


def test_step_wind_series():
    spec = env.parse_wind("steps:12@0,14@1.0")
    v = env.wind_series(spec, 0.25, 8, 150.0)
    assert list(v) == [12, 12, 12, 12, 14, 14, 14, 14]


def test_time_series_files(tmp_path):
    wind = tmp_path / "wind.csv"
    wind.write_text("time,speed\n0,10\n10,20\n")
    v = env.wind_series(env.parse_wind(f"file:{wind}"), 1.0, 12, 150.0)
    assert list(v) == [10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 20]
    moment = tmp_path / "moment.txt"
    moment.write_text("# t [s]  M [N.m]\n0 0\n2 2e6\n")
    _, m = env.wave_series(env.parse_waves(f"file:{moment}"), 0.5, 5, None)
    assert list(m) == [0, 0.5e6, 1e6, 1.5e6, 2e6]
    bad = tmp_path / "bad.csv"
    bad.write_text("0 1\n0 2\n")
    with pytest.raises(InputError, match="strictly increasing"):
        env.parse_wind(f"file:{bad}")
    with pytest.raises(InputError, match="not found"):
        env.parse_waves(f"file:{tmp_path / 'nope.csv'}")


def test_kaimal_variance_and_seeds():
    spec = env.parse_wind("kaimal:16,B,seed=1")
    v = env.wind_series(spec, 0.05, 72000, 150.0)
    sigma = 0.14 * (0.75 * 16 + 5.6)
    # 1 h of wind: the spectrum below 1/T holds < 2 % of the variance; the rest is sampled
    assert np.std(v) == pytest.approx(sigma, rel=0.1)
    assert np.mean(v) == pytest.approx(16.0, abs=1e-9)
    again = env.wind_series(spec, 0.05, 72000, 150.0)
    other = env.wind_series(env.parse_wind("kaimal:16,B,seed=2"), 0.05, 72000, 150.0)
    assert np.array_equal(v, again) and not np.allclose(v, other)
    # same seed and period at half the step: the same wind at the common times, up to the
    # content the finer grid adds between 10 and 20 Hz (0.3 % of the variance: 5.6 % of sigma)
    fine = env.wind_series(spec, 0.025, 144000, 150.0, period=3600.0)[::2]
    coarse = env.wind_series(spec, 0.05, 72000, 150.0, period=3600.0)
    assert np.std(fine - coarse) < 0.07 * sigma


def test_rotor_average_gain_is_the_disc_mean_of_the_iec_coherence():
    """gamma²(f) against an independent Monte-Carlo mean of the IEC coherence over pairs of
    uniform points of the rotor disc (R = 120.97 m, 14 m/s, hub 150 m); a vanishing rotor
    gives the point wind; the gain falls with frequency."""
    rng = np.random.default_rng(0)
    radius, mean, hub = 120.97, 14.0, 150.0
    n = 400_000
    rad, ang = radius * np.sqrt(rng.uniform(size=(2, n))), rng.uniform(0, 2 * np.pi, (2, n))
    dist = np.hypot(rad[0] * np.cos(ang[0]) - rad[1] * np.cos(ang[1]),
                    rad[0] * np.sin(ang[0]) - rad[1] * np.sin(ang[1]))
    f = np.array([0.0, 0.005, 0.02, 0.05, 0.1])
    lc = 8.1 * 42.0
    samples = [np.exp(-12 * np.sqrt((fk * dist / mean) ** 2 + (0.12 * dist / lc) ** 2))
               for fk in f]
    mc = np.array([x.mean() for x in samples])
    se = np.array([x.std() / np.sqrt(n) for x in samples])     # Monte-Carlo standard error
    gain = env.rotor_average_gain(f, mean, hub, radius)
    assert np.all(np.abs(gain - mc) < 4 * se + 1e-6), (gain, mc, se)
    assert np.all(np.diff(gain) < 0) and gain[0] < 1.0
    np.testing.assert_allclose(env.rotor_average_gain(f, mean, hub, 1e-3), 1.0, atol=1e-4)


def test_rotor_average_gain_in_blocks_equals_the_full_quadrature():
    """The blocked evaluation that skips nodes whose coherence underflows to 0 gives the
    Gauss-Legendre sum over all nodes at once (written out here with numpy), to round-off,
    at 100 Hz as at 0 Hz; and the series cache hands back the same read-only gain."""
    radius, hub = 120.97, 150.0
    x, w = np.polynomial.legendre.leggauss(200)
    r = radius * (x + 1.0)
    q = r / (2 * radius)
    weights = w * radius * 4 * r / (np.pi * radius**2) * (np.arccos(q) - q * np.sqrt(1 - q**2))
    lc = 8.1 * 42.0
    f = np.arange(0, 60001, 7) / 600.0                         # up to 100 Hz
    for mean in (3.0, 14.0, 25.0):
        coh = np.exp(-12 * np.sqrt((f[:, None] * r / mean) ** 2 + (0.12 * r / lc) ** 2))
        full = (coh * weights).sum(axis=1) / weights.sum()
        gain = env.rotor_average_gain(f, mean, hub, radius)
        np.testing.assert_allclose(gain, full, rtol=1e-13, atol=0)
    assert env.rotor_average_gain(f, 14.0, hub, radius)[-1] < 1e-3   # nodes were skipped
    cached = env._rotor_amplitude_gain(14.0, hub, radius, 101, 600.0)
    assert cached is env._rotor_amplitude_gain(14.0, hub, radius, 101, 600.0)
    assert not cached.flags.writeable
    np.testing.assert_array_equal(cached, np.sqrt(env.rotor_average_gain(
        np.arange(101) / 600.0, 14.0, hub, radius)))


def test_point_evaluation_of_cp_and_ct_is_fitpack_s0_spline():
    """The simulator's plain-float Cp/Ct (the inner loop) against scipy's
    RectBivariateSpline(s=0) of the same table, at random points and on the grid's edges."""
    from scipy.interpolate import RectBivariateSpline

    from fowt_tune.aero.rotor import surface_spline
    from fowt_tune.simulate.model import cp_ct_evaluator

    surface = FowtModel.from_case(load_case(CASE)).surface()
    cp_ct = cp_ct_evaluator(surface_spline(surface, surface.cp),
                            surface_spline(surface, surface.ct))
    rng = np.random.default_rng(4)
    pitch = np.concatenate([rng.uniform(surface.pitch[0], surface.pitch[-1], 500),
                            surface.pitch[[0, -1]], surface.pitch[[0, -1]]])
    tsr = np.concatenate([rng.uniform(surface.tsr[0], surface.tsr[-1], 500),
                          surface.tsr[[0, -1]], surface.tsr[[-1, 0]]])
    got = np.array([cp_ct(b, lam) for b, lam in zip(pitch, tsr)])
    for k, table in enumerate((surface.cp, surface.ct)):
        fitpack = RectBivariateSpline(surface.pitch, surface.tsr, table.T, kx=3, ky=3, s=0)
        want = fitpack.ev(pitch, tsr)
        np.testing.assert_allclose(got[:, k], want, rtol=1e-10, atol=1e-12 * np.abs(want).max())


def test_rotor_effective_wind_has_the_filtered_variance():
    """A rotor-effective Kaimal series over one period has exactly (Parseval) the variance
    Σ S_u(f_k)·gamma²(f_k)·Δf of its spectrum; same phases as the point wind (same seed);
    average=point and no rotor give the point wind."""
    spec = env.parse_wind("kaimal:14,B,seed=3")
    assert spec.average == "rotor"
    dt, n = 0.1, 6000
    eff = env.wind_series(spec, dt, n, 150.0, rotor_radius=120.97)
    point = env.wind_series(spec, dt, n, 150.0)
    f = np.arange(n // 2 + 1) / (n * dt)
    sigma = 0.14 * (0.75 * 14 + 5.6)
    s_eff = env.kaimal_spectrum(f, 14.0, sigma, 150.0) * env.rotor_average_gain(
        f, 14.0, 150.0, 120.97)
    s_eff[0] = 0.0
    assert np.var(eff) == pytest.approx(np.sum(s_eff[:-1]) / (n * dt)
                                        + 0.5 * s_eff[-1] / (n * dt), rel=1e-9)
    assert np.var(eff) < 0.8 * np.var(point)
    assert np.corrcoef(eff, point)[0, 1] > 0.8
    same = env.wind_series(env.parse_wind("kaimal:14,B,seed=3,average=point"), dt, n, 150.0,
                           rotor_radius=120.97)
    assert np.array_equal(same, point)
    with pytest.raises(InputError, match="average must be"):
        env.parse_wind("kaimal:14,B,average=disc")


def test_jonswap_spectrum_integrates_to_hs():
    w = np.linspace(0.01, 6.0, 60000)
    m0 = np.trapezoid(env.jonswap_spectrum(w, 1.5, 11.0, 2.0), w)
    assert 4.0 * math.sqrt(m0) == pytest.approx(1.5, rel=0.02)


def test_wamit_pitch_excitation_scaling():
    exc = read_wamit_excitation(WAMIT)
    assert len(exc.omega) == 100 and np.all(np.diff(exc.omega) > 0)
    # the file's first T = 125.66 s row: |X| = 108.2447, phase 96.278 deg (Re/Im consistent)
    assert exc.omega[0] == pytest.approx(2 * math.pi / 125.6637, rel=1e-6)
    assert abs(exc.x[0]) == pytest.approx(108.2447, rel=1e-5)
    assert math.degrees(np.angle(exc.x[0])) == pytest.approx(96.278, abs=1e-2)
    # regular wave: moment amplitude = rho g ULEN^3 (H/2) |X(w)|
    spec = env.parse_waves("regular:2,10")
    elev, mom = env.wave_series(spec, 0.05, 4000, exc)
    x = np.interp(2 * math.pi / 10, exc.omega, np.abs(exc.x))
    expected = 1025.0 * 9.80665 * 1.0 * x
    assert np.max(np.abs(mom)) == pytest.approx(expected, rel=0.01)
    assert np.max(elev) == pytest.approx(1.0, rel=1e-3)
    # JONSWAP: elevation std ~ Hs/4
    elev, mom = env.wave_series(env.parse_waves("jonswap:1.5,11,2,seed=1"), 0.1, 36000, exc)
    assert np.std(elev) == pytest.approx(1.5 / 4, rel=0.05)
    assert 1e7 < np.std(mom) < 1e8


def test_missing_wamit_file(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_wamit_excitation(tmp_path / "none.3")


def test_del_and_bilinear_damage_of_a_sine():
    t = np.arange(0, 100, 0.01)
    x = 5.0 * np.sin(2 * np.pi * 0.5 * t)                # 50 cycles of range 10
    assert stats.damage_equivalent_load(x, 50.0, m=3) == pytest.approx(10.0, rel=0.02)
    # N_ref = 100 cycles: (50·10^3/100)^(1/3)
    assert stats.damage_equivalent_load(x, 100.0, m=3) == pytest.approx(
        10.0 * 0.5 ** (1 / 3), rel=0.02)
    # knee at range 20: all cycles below the knee, slope 5: D = 50 (10/20)^5 / 1e6
    assert stats.bilinear_damage(x, 20.0) == pytest.approx(50 * 0.5**5 / 1e6, rel=0.03)
    assert stats.bilinear_damage(x, 5.0) == pytest.approx(50 * 2.0**3 / 1e6, rel=0.03)


# --------------------------------------------------------------------------- with ROSCO
from fowt_tune.inputs.case import load_case  # noqa: E402
from fowt_tune.cli.main import schedule as schedule_cmd  # noqa: E402

#: The tunings flown here include unstable ones on purpose (issue 13: schedule exits 1 on
#: them unless the finding is accepted).
ALLOW = ["--allow", "unstable", "--allow", "damping_below_target", "--allow", "sign",
         "--allow", "unstable_full_order", "--allow", "overspeed"]
from fowt_tune.cli.simulate import simulate as simulate_cmd  # noqa: E402
def test_a_channel_of_rosco_s_debug_file_in_fixed_width_or_loose_lines(tmp_path):
    """The .RO.dbg column is cut out of fixed-width lines as ROSCO writes them, read word by
    word from any other layout, and a last line cut short is left out either way."""
    from fowt_tune.simulate.run import _read_dbg_channel

    values = np.array([[0.0, 2.5e-1, -1.75095e-1], [0.01, 2.4e-1, 3.0e-3],
                       [0.02, -2.3e-1, 12.5]])
    head = " Generated on ... using ROSCO-2.10.6\n" + "".join(
        f"{n:>20s}" for n in ("Time", "WE_Cp", "Fl_PitCom")) + "\n" + "".join(
        f"{u:>20s}" for u in ("(sec)", "[-]", "[rad]")) + "\n"
    fixed = "".join("".join(f"{v:20.5E}" for v in row) + "\n" for row in values)
    loose = "".join("  ".join(repr(float(v)) for v in row) + " \n" for row in values)
    for i, body in enumerate((fixed, loose, fixed + "   3.00000E-02   1.1")):
        folder = tmp_path / str(i)
        folder.mkdir()
        (folder / "run.RO.dbg").write_text(head + body)
        got = _read_dbg_channel(folder, "Fl_PitCom", 4)
        np.testing.assert_allclose(got[:3], values[:, 2], rtol=1e-5)
        assert np.isnan(got[3])
    assert _read_dbg_channel(tmp_path / "0", "WE_Vw", 3) is None


def test_statistics_skip_the_start_up_by_default_and_name_their_window():
    """Default skip 100 s (a fifth of shorter flights); the table's first rows and
    run_summary name the window; its statistics are those of the samples in it."""
    import pandas as pd

    assert stats.default_skip(700.0) == 100.0 and stats.default_skip(600.0) == 100.0
    assert stats.default_skip(120.0) == pytest.approx(24.0)
    t = np.arange(0.0, 700.0 + 1e-9, 0.5)
    frames = {}
    for k, label in enumerate(("ref", "other")):
        frames[label] = pd.DataFrame({
            "time": t, "phi": 0.01 * np.sin(0.2 * t) + 0.001 * k + 0.05 * (t < 100),
            "tower_base_moment": 1e8 * (1.0 + 0.1 * np.sin(0.5 * t)),
            "power": np.full_like(t, 15e6), "pitch": np.full_like(t, 0.2 + 0.01 * k),
            "rotor_speed": np.full_like(t, 0.79)})
    table = stats.comparison_table(frames, skip=100.0)
    assert list(table.index[:2]) == [(stats.WINDOW_ROW, "from"), (stats.WINDOW_ROW, "to")]
    assert table.loc[(stats.WINDOW_ROW, "from"), "ref"] == 100.0
    assert table.loc[(stats.WINDOW_ROW, "to"), "other"] == 700.0
    assert table.loc[stats.WINDOW_ROW, "other %"].isna().all()
    kept = frames["ref"][t >= 100.0]
    assert table.loc[("platform pitch [deg]", "max"), "ref"] == pytest.approx(
        np.degrees(kept.phi.max()))           # the start-up step at t < 100 s is left out
    assert stats.table_window(table, "ref") == {"from": 100.0, "to": 700.0}
    row = stats.run_summary(frames["ref"], skip=100.0)
    assert (row["window_start"], row["window_end"]) == (100.0, 700.0)
    assert row["phi_max"] == pytest.approx(kept.phi.max())


from fowt_tune.readers.discon import read_discon  # noqa: E402
from fowt_tune.rosco.runner import library_path  # noqa: E402
from fowt_tune.simulate.model import FowtModel  # noqa: E402
from tests.simulate.linear_loop import linear_closed_loop  # noqa: E402
from fowt_tune.simulate.run import initial_state, simulate  # noqa: E402
from fowt_tune.aero.rotor import aero_derivatives, steady_schedule  # noqa: E402


def platform_period_std(data, nu_plt, *, skip=0.0, band=(0.7, 1.4)) -> float:
    """Standard deviation of platform pitch in a band around the platform frequency.

    Parameters
    ----------
    data : pandas.DataFrame
    nu_plt : float
        Platform natural frequency. [rad/s]
    skip : float
        [s]
    band : tuple of float
        Band as fractions of nu_plt. [-]

    Returns
    -------
    float
        [rad]
    """
    part = data[data["time"] >= skip]
    x = np.asarray(part["phi"], float)
    x = x - x.mean()
    dt = float(part["time"].iloc[1] - part["time"].iloc[0])
    spec = np.fft.rfft(x)
    w = 2.0 * np.pi * np.fft.rfftfreq(len(x), dt)
    keep = (w >= band[0] * nu_plt) & (w <= band[1] * nu_plt)
    filtered = np.fft.irfft(np.where(keep, spec, 0.0), len(x))
    return float(np.std(filtered))


@pytest.fixture(scope="module")
def tunings(tmp_path_factory):
    """DISCON.IN files of the example: the paper's formula for zeta_plt 0.25, the reference
    k_beta = 0, and the example's own coupled design. Every test using ROSCO takes this
    fixture."""
    library_path()  # the rosco test dependency: missing is a failure, never a skip
    out = {}
    for label, args in (("zeta", ["--strategy", "zeta", "--zeta-plt", "0.25"]),
                        ("reference", ["--strategy", "none"]), ("coupled", [])):
        folder = tmp_path_factory.mktemp(label)
        res = CliRunner().invoke(schedule_cmd,
                                 [str(CASE), "-o", str(folder), "-q"] + ALLOW + args)
        assert res.exit_code == 0, res.output
        out[label] = folder / "DISCON.IN"
    return out


@pytest.fixture(scope="module")
def model():
    return FowtModel.from_case(load_case(CASE))


@pytest.mark.parametrize("wind", [8.0, 16.0])
def test_steady_state_equals_operating_schedule(model, tunings, wind):
    """Constant wind from the steady state: ROSCO holds it (mean over 30-40 s).

    Tolerances: pitch 1e-5 rad, power 1e-4 relative (ROSCO's float32 swap array carries
    ~1e-7 relative; the rest is its filters settling). Rotor speed 1e-5 relative above rated;
    below rated 1e-3: ROSCO tracks VS_TSRopt·WE_Vw/R with its Kalman wind estimate WE_Vw,
    which reads the Cp table by linear interpolation (not our spline) and settles 0.049 %
    high at 8 m/s (8.00394 m/s, measured in the .RO.dbg), so the speed settles 0.05 % high
    on the flat top of Cp (no power change within 1e-4)."""
    case = load_case(CASE)
    run = simulate(model, tunings["zeta"], env.parse_wind(str(wind)), duration=40.0)
    assert run.ok, (run.error, run.output[-1500:])
    last = run.data[run.data.time >= 30.0]
    disc = read_discon(tunings["zeta"])
    sched = steady_schedule(model.surface(), rotor_radius=model.rotor_radius,
                            air_density=model.air_density,
                            rated_rotor_speed=case.turbine.rated_rotor_speed,
                            rated_power=case.turbine.rated_power,
                            generator_efficiency=model.generator_efficiency,
                            tsr_operational=disc["VS_TSRopt"], wind_speeds=[wind])
    om, beta = sched.rotor_speed[0], sched.pitch[0]
    assert last.pitch.mean() == pytest.approx(beta, abs=1e-5)
    above = wind > case.turbine.rated_wind_speed
    assert last.rotor_speed.mean() == pytest.approx(om, rel=1e-5 if above else 1e-3)
    p_aero = 0.5 * model.air_density * math.pi * model.rotor_radius**2 * wind**3
    cp = aero_derivatives(model.surface(), [wind], [om], [beta],
                          rotor_radius=model.rotor_radius,
                          air_density=model.air_density)["cp"][0]
    expected_power = model.generator_efficiency * p_aero * cp
    assert last.power.mean() == pytest.approx(expected_power, rel=1e-4)
    if above:
        assert last.power.mean() == pytest.approx(case.turbine.rated_power, rel=1e-4)
    # platform offset h_t·Fa/K_t
    assert last.phi.mean() == pytest.approx(model.hub_height * last.thrust.mean()
                                            / model.pitch_stiffness, rel=1e-4)


def test_halving_dt_changes_statistics_by_less_than_1_percent(model, tunings):
    """Default dt = 0.01 s against 0.005 s, turbulent wind and JONSWAP sea, 120 s (measured:
    largest change 0.41 %, the platform-pitch std; 0.02 s against 0.01 s changes it 1.07 %).
    The step is also ROSCO's sampling period, so this covers its discrete filters too."""
    exc = read_wamit_excitation(WAMIT)
    wind, waves = env.parse_wind("kaimal:20,B,seed=2"), env.parse_waves("jonswap:1.5,11,2,seed=2")
    runs = [simulate(model, tunings["zeta"], wind, waves, duration=120.0, dt=dt, excitation=exc)
            for dt in (0.01, 0.005)]
    assert all(r.ok for r in runs), [r.error for r in runs]
    coarse, fine = (stats.summary(r.data, skip=20.0) for r in runs)
    for channel in ("phi", "power", "pitch", "rotor_speed", "tower_base_moment"):
        for stat in ("mean", "std"):
            a, b = coarse[channel][stat], fine[channel][stat]
            assert abs(a - b) <= 0.01 * abs(b), (channel, stat, a, b)


def _fit_decay(t, x, zeta0, nu0):
    from scipy.optimize import curve_fit

    def f(t, a, z, w, p, c, b, tau):
        return a * np.exp(-z * w * t) * np.cos(w * np.sqrt(abs(1 - z * z)) * t + p) + c + \
            b * np.exp(-t / tau)

    popt, _ = curve_fit(f, t, x, p0=[x[0], zeta0, nu0, 0.0, 0.0, 0.0, 10.0], maxfev=20000)
    return popt[1], popt[2]


CP_CASE = ROOT / "examples" / "iea15_volturnus" / "case_cp_surface.yaml"


@pytest.fixture(scope="module")
def cp_tuning(tmp_path_factory, tunings):
    """zeta_plt 0.25 tuned from the Cp surface itself (the sensitivities the model flies)."""
    folder = tmp_path_factory.mktemp("cp_zeta")
    res = CliRunner().invoke(schedule_cmd, [str(CP_CASE), "-o", str(folder), "-q"] + ALLOW)
    assert res.exit_code == 0, res.output
    return folder / "DISCON.IN"


@pytest.mark.parametrize("wind, offset_deg", [(20.0, 0.5), (16.0, 0.1), (14.0, 0.1)])
def test_free_decay_damping_matches_linear_analysis(cp_tuning, wind, offset_deg):
    """Platform free decay (offset, constant wind, 150 s) against the linear analysis.

    1. Without ROSCO's filters (pure rate feedback, ideal actuator, no speed low-pass) the
       simulator's linearization reproduces ``schedule``'s paper-loop columns
       zeta_plt_ideal / nu_plt_ideal (1e-6: same Cp spline, same gains).
    2. With the file's filters and actuator the simulator's own linearization agrees with
       ``schedule``'s real-loop zeta_plt_coupled (core/rosco_loop, built independently from
       the same DISCON.IN) within 0.003 (20 / 16 / 14 m/s: 0.0182 / −0.0171 / −0.0500 vs
       0.0176 / −0.0156 / −0.0477; the simulator trims its own equilibrium, with its mean
       platform tilt, where schedule takes the case's operating point), and the decay
       (or growth), flown with ROSCO's libdiscon, has that damping: tolerance 0.002 on
       zeta, 0.5 % on nu.
    """
    import pandas as pd

    case = load_case(CP_CASE)
    model = FowtModel.from_case(case)
    disc = read_discon(cp_tuning)
    point = initial_state(model, disc, wind)
    frame = pd.read_csv(cp_tuning.parent / "schedule.csv", comment="#")
    row = frame[frame.wind_speed == wind].iloc[0]
    _, _, zeta_ideal, nu_ideal = linear_closed_loop(model, point, disc, ideal=True)
    assert zeta_ideal == pytest.approx(row.zeta_plt_ideal, abs=1e-6)
    assert nu_ideal == pytest.approx(row.nu_plt_ideal, rel=1e-6)
    _, _, zeta_lin, nu_lin = linear_closed_loop(model, point, disc)
    assert zeta_lin == pytest.approx(row.zeta_plt_coupled, abs=0.003)
    assert nu_lin == pytest.approx(row.nu_plt_coupled, rel=0.01)
    run = simulate(model, cp_tuning, env.parse_wind(str(wind)), duration=150.0,
                   phi_offset=math.radians(offset_deg))
    assert run.ok, run.error
    zeta, nu = _fit_decay(run.data.time.values, run.data.phi.values - point.phi, zeta_lin,
                          nu_lin)
    assert zeta == pytest.approx(zeta_lin, abs=0.002)
    assert nu == pytest.approx(nu_lin, rel=0.005)
    assert (zeta < 0) == (row.zeta_plt_coupled < 0)      # stable where the analysis says so


def test_free_decay_example_case(model, tunings):
    """The example case's schedule uses OpenFAST-linearization sensitivities, the model the
    Cp surface: at 20 m/s schedule says zeta 0.0198, the linearized model with ROSCO's
    filters 0.0127 and the simulation 0.0126 (the gap is the sensitivity source, 0.0026,
    plus ROSCO's filters and actuator, 0.0045)."""
    disc = read_discon(tunings["zeta"])
    point = initial_state(model, disc, 20.0)
    _, _, zeta_lin, nu_lin = linear_closed_loop(model, point, disc)
    run = simulate(model, tunings["zeta"], env.parse_wind("20"), duration=150.0,
                   phi_offset=math.radians(0.5))
    assert run.ok, run.error
    zeta, nu = _fit_decay(run.data.time.values, run.data.phi.values - point.phi, zeta_lin,
                          nu_lin)
    assert zeta == pytest.approx(zeta_lin, abs=0.002)
    assert nu == pytest.approx(nu_lin, rel=0.005)
    # ROSCO's floating-feedback pitch (from its .RO.dbg, LoggingLevel 1) feathers while the
    # platform pitches nose-down (Fl_Kp < 0): in phase with the platform pitch rate
    fl = run.data.Fl_PitCom.values
    assert np.isfinite(fl).all() and np.abs(fl).max() > 1e-4
    assert np.corrcoef(fl, run.data.phidot.values)[0, 1] > 0.9


def test_reference_near_rated_is_unstable_as_the_analysis_says(model, tunings):
    """k_beta = 0 at 13 m/s with the ROSCO-like PI (0.2 rad/s): the analysis says unstable;
    the simulated platform oscillation grows."""
    import pandas as pd

    frame = pd.read_csv(tunings["reference"].parent / "schedule.csv", comment="#")
    row = frame[frame.wind_speed == 13.0].iloc[0]
    assert not row.stable and row.zeta_plt_coupled < 0
    disc = read_discon(tunings["reference"])
    point = initial_state(model, disc, 13.0)
    _, _, zeta_lin, _ = linear_closed_loop(model, point, disc)
    assert zeta_lin < 0
    run = simulate(model, tunings["reference"], env.parse_wind("13"), duration=60.0,
                   phi_offset=math.radians(0.2))
    phi = run.data.phi.values - point.phi
    t = run.data.time.values
    first, last = np.abs(phi[t < 20]).max(), np.abs(phi[t > 40]).max()
    assert last > 1.5 * first


def test_rejected_discon_gives_rosco_message(tmp_path, model, tunings):
    text = tunings["zeta"].read_text()
    disc = read_discon(tunings["zeta"])
    old = next(ln for ln in text.split("\n") if "! PC_GS_angles" in ln)
    bad = "   ".join(map(repr, list(disc["PC_GS_angles"])[::-1])) + "   ! PC_GS_angles - x"
    path = tunings["zeta"].parent / "bad_DISCON.IN"
    path.write_text(text.replace(old, bad))
    run = simulate(model, path, env.parse_wind("16"), duration=5.0)
    assert run.partial and "PC_GS_angles must be non-decreasing" in run.error
    out = tmp_path / "res.csv"
    res = CliRunner().invoke(simulate_cmd, [str(CASE), "--discon", str(path), "--wind", "16",
                                            "-T", "5", "-o", str(out)])
    assert res.exit_code == 1
    assert "aviFAIL" in res.output and "PC_GS_angles must be non-decreasing" in res.output


def test_rosco_crash_keeps_partial_series(tmp_path, model, tunings):
    """A missing Cp file ends the child with a Fortran runtime error."""
    text = tunings["zeta"].read_text()
    old = next(ln for ln in text.split("\n") if "! PerfFileName" in ln)
    path = tunings["zeta"].parent / "nocp_DISCON.IN"
    path.write_text(text.replace(old, '"missing_Cp.txt"   ! PerfFileName - gone'))
    run = simulate(model, path, env.parse_wind("16"), duration=5.0)
    assert run.partial and not run.ok
    assert "ended without reporting" in run.error
    assert "Fortran runtime error" in run.output


def test_divergent_integration_is_reported_with_partial_series(tmp_path, tunings):
    """A stiff actuator (100 rad/s) with dt = 0.05 s is outside RK4's stability region."""
    stiff = FowtModel.from_case(load_case(CASE), actuator_bandwidth=100.0)
    run = simulate(stiff, tunings["zeta"], env.parse_wind("kaimal:16,B"), duration=60.0,
                   dt=0.05)
    assert run.partial and "left the model's range" in run.error
    assert 10 < len(run.data) < 1201
    out = tmp_path / "res.csv"
    res = CliRunner().invoke(simulate_cmd, [str(CASE), "--discon", str(tunings["zeta"]),
                                            "--wind", "kaimal:16,B", "-T", "60", "--dt",
                                            "0.05", "--actuator-bandwidth", "100", "-o",
                                            str(out)])
    assert res.exit_code == 1, res.output
    partial = tmp_path / "res.partial.csv"
    assert partial.exists() and not out.exists()
    assert "left the model's range" in res.output


def test_cli_missing_wamit_is_bad_input(tmp_path, tunings):
    res = CliRunner().invoke(simulate_cmd, [str(CASE), "--discon", str(tunings["zeta"]),
                                            "--wind", "16", "--waves", "jonswap:1.5,11,2",
                                            "--wamit", str(tmp_path / "missing.3"),
                                            "-o", str(tmp_path / "r.csv")])
    assert res.exit_code == 2
    assert "error:" in res.output and "not found" in res.output


def test_cli_compare_table(tmp_path, tunings):
    out = tmp_path / "res.csv"
    stats_file = tmp_path / "stats.csv"
    res = CliRunner().invoke(simulate_cmd, [
        str(CASE), "--discon", str(tunings["reference"]), "--compare", str(tunings["coupled"]),
        "--wind", "kaimal:16,B,seed=1", "--waves", "jonswap:1.5,11,2,seed=1", "--wamit",
        str(WAMIT), "-T", "300", "--skip", "50", "-o", str(out), "--stats", str(stats_file),
        "--tower-base-height", "15", "--rna-mass", "991e3", "--tower-mass", "1263e3",
        "--tower-cm-height", "71"])
    assert res.exit_code == 0, res.output
    ref_label, cpl_label = tunings["reference"].parent.name, tunings["coupled"].parent.name
    ref_file, cpl_file = tmp_path / f"res_{ref_label}.csv", tmp_path / f"res_{cpl_label}.csv"
    assert ref_file.exists() and cpl_file.exists()
    assert f"{cpl_label} %" in res.output and "tower-base DEL" in res.output
    assert "statistics window [s]" in res.output
    assert stats_file.exists() and "statistics window [s],from,50" in stats_file.read_text()
    import pandas as pd

    ref = pd.read_csv(ref_file)
    cpl = pd.read_csv(cpl_file)
    assert np.array_equal(ref.wind, cpl.wind) and np.array_equal(ref.wave_moment,
                                                                 cpl.wave_moment)
    # the coupled tuning (stable at 16 m/s per the analysis) reduces the platform-period
    # response of the reference (unstable per the analysis)
    nu = 0.19
    assert (platform_period_std(cpl, nu, skip=50) <
            0.8 * platform_period_std(ref, nu, skip=50))


def test_model_equations_quadratic_damping_and_tower_moment():
    """rhs terms one by one, and the tower-base moment of the module docstring."""
    from fowt_tune.simulate.model import Dynamics, Structure

    case = load_case(CASE)
    # the case's platform.pitch_quadratic_damping (HydroDyn AddBQuad(5,5)) by default
    assert FowtModel.from_case(case).quadratic_damping == 1.68e10
    base = FowtModel.from_case(case, quadratic_damping=0.0)
    drag = FowtModel.from_case(case, quadratic_damping=2e10)
    a, b = Dynamics(base), Dynamics(drag)
    args = (0.75, 0.05, 0.1, 0.2, 14.0, 1e7, 0.2, 1.9e7)
    ra, rb = a.rhs(*args), b.rhs(*args)
    assert rb[2] - ra[2] == pytest.approx(-2e10 * 0.1 * 0.1 / base.pitch_inertia)
    ta, fa, tsr = a.aero(14.0 - 150.0 * 0.1, 0.75, 0.2)
    assert ra[0] == pytest.approx((ta - 1.9e7) / base.rotor_inertia)
    assert ra[2] == pytest.approx((150.0 * fa + 1e7 - 2.751e9 * 0.05) / base.pitch_inertia)
    assert ra[3] == pytest.approx((0.2 - 0.2) * 2 * math.pi)
    s = Structure(tower_base_height=15.0, rna_mass=1e6, tower_mass=1.2e6,
                  tower_cm_height=70.0, tower_cm_inertia=2e9)
    m = FowtModel.from_case(case, structure=s)
    got = m.tower_base_moment(2e6, 0.05, 0.01)
    g = 9.80665
    expected = (2e6 * 135.0 + 1e6 * 135.0 * (g * math.sin(0.05) - 150.0 * 0.01)
                + 1.2e6 * 55.0 * (g * math.sin(0.05) - 70.0 * 0.01) - 2e9 * 0.01)
    assert float(got) == pytest.approx(expected)


def test_cli_sweep_summary(tmp_path, tunings):
    out = tmp_path / "sweep.csv"
    res = CliRunner().invoke(simulate_cmd, [
        str(CASE), "--discon", str(tunings["reference"]), "--compare", str(tunings["coupled"]),
        "--sweep", "--wind-speeds", "14:16:2", "--seeds", "1", "-T", "60", "-o", str(out)])
    assert res.exit_code == 0, res.output
    import pandas as pd

    table = pd.read_csv(out)
    assert len(table) == 4 and set(table.wind_speed) == {14.0, 16.0}
    assert (table.status == "ok").all() and table.DEL.notna().all()
    assert set(table.seed) == {1}
    assert "mean over seeds" in res.output
    # the default window leaves out the start: a fifth of a 60 s flight
    assert np.allclose(table.window_start, 12.0) and np.allclose(table.window_end, 60.0)
    assert "statistics over t = 12 s" in res.output
    bad = CliRunner().invoke(simulate_cmd, [str(CASE), "--discon", str(tunings["reference"]),
                                            "--sweep", "--wind-speeds", "x", "-o", str(out),
                                            "--force"])
    assert bad.exit_code == 2 and "--wind-speeds" in bad.output


def test_cli_statistics_window_is_in_the_table_and_json(tmp_path, tunings):
    """Without --skip a 60 s flight leaves out its first 12 s, and says so."""
    import json

    res = CliRunner().invoke(simulate_cmd, [str(CASE), "--discon", str(tunings["reference"]),
                                            "--wind", "14", "-T", "60", "-o",
                                            str(tmp_path / "r.csv"), "--format", "json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["statistics_window"] == {"from": pytest.approx(12.0), "to": pytest.approx(60.0)}
    rows = {(r["level_0"], r["level_1"]): r for r in data["stats"]}
    label = tunings["reference"].parent.name
    assert rows[("statistics window [s]", "to")][label] == pytest.approx(60.0)


def test_a_flight_without_rosco_s_log_has_the_same_statistics(tmp_path):
    """rosco_log=False (sweeps) flies a LoggingLevel-0 copy whose relative Cp file name is
    made absolute: every recorded channel is bit-identical, only Fl_PitCom (from the log) is
    missing."""
    snapshot = ROOT / "tests" / "data" / "simulate_snapshot"
    discon = snapshot / "quickstart_DISCON.IN"        # PerfFileName ../../../examples/...
    model = FowtModel.from_case(load_case(CASE))
    wind = env.parse_wind("kaimal:14,B,seed=2")
    kept = tmp_path / "kept"
    runs = [simulate(model, discon, wind, duration=30.0, rosco_log=log,
                     workdir=kept if not log else None) for log in (True, False)]
    assert all(r.ok for r in runs), [r.error for r in runs]
    logged, quiet = (r.data for r in runs)
    assert np.isfinite(logged.Fl_PitCom).all() and quiet.Fl_PitCom.isna().all()
    channels = [c for c in logged.columns if c != "Fl_PitCom"]
    assert logged[channels].equals(quiet[channels])
    copy = (kept / "DISCON_no_log.IN").read_text()
    assert not list(kept.glob("*.dbg"))
    cp_line = next(ln for ln in copy.splitlines() if "! PerfFileName" in ln)
    assert str((ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt").resolve()) in cp_line
    assert next(ln for ln in copy.splitlines() if "! LoggingLevel" in ln).split()[0] == "0"
