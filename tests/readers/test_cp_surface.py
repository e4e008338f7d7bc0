"""Cp/Ct surface source: reader, steady schedule, derivatives; checked against ROSCO itself."""

import contextlib
import io
import math
import os
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.inputs.errors import InputError
from fowt_tune.readers.cp_surface import read_cp_surface
from fowt_tune.aero.rotor import (
    REGION_ABOVE_RATED, REGION_BELOW_RATED, REGION_TORQUE_LIMITED, aero_derivatives,
    optimal_tsr, steady_schedule)
from fowt_tune.tuning.inputs import operating_points_from_cp_surface

ROOT = Path(__file__).resolve().parents[2]
CP_FILE = ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt"
CASE_FILE = ROOT / "examples" / "iea15_volturnus" / "case.yaml"

# IEA-15-240-RWT (docs/method.md §8)
R, RHO, OMEGA_R, P_RATED, ETA = 120.97, 1.225, 0.79168, 15e6, 0.95756
IEA15 = dict(rotor_radius=R, air_density=RHO, rated_rotor_speed=OMEGA_R,
             rated_power=P_RATED, generator_efficiency=ETA)


@pytest.fixture(scope="module")
def surface():
    return read_cp_surface(CP_FILE)


# --------------------------------------------------------------------------- reader


def test_reads_rosco_file(surface):
    assert surface.cp.shape == surface.ct.shape == surface.cq.shape == (26, 36)
    assert surface.pitch[0] == pytest.approx(math.radians(-5.0))
    assert surface.pitch[-1] == pytest.approx(math.radians(30.0))
    assert surface.tsr[0] == 2.0 and surface.tsr[-1] == 14.5
    assert surface.wind_speed[0] == pytest.approx(10.74)
    # rows = TSR, columns = pitch: first value of the file, and Cp = TSR * Cq
    assert surface.cp[0, 0] == pytest.approx(0.007251)
    np.testing.assert_allclose(surface.cp, surface.tsr[:, None] * surface.cq, rtol=0.01,
                               atol=1e-3)


def _lines():
    return CP_FILE.read_text().splitlines()


def _write(tmp_path, lines, name="bad.txt"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def _first_row_of(lines, header):
    k = next(i for i, line in enumerate(lines) if header in line)
    return next(i for i in range(k + 1, len(lines)) if lines[i].strip())


def test_short_matrix_names_file_and_line(tmp_path):
    lines = _lines()
    k = _first_row_of(lines, "Thrust coefficient")
    del lines[k + 25]  # Ct has 25 rows instead of 26
    with pytest.raises(InputError) as err:
        read_cp_surface(_write(tmp_path, lines))
    assert "thrust coefficient matrix has 25 rows, expected 26" in err.value.message
    assert err.value.path.name == "bad.txt" and err.value.line is not None


def test_short_row_names_the_line(tmp_path):
    lines = _lines()
    k = _first_row_of(lines, "Power coefficient")
    lines[k + 3] = " ".join(lines[k + 3].split()[:-1])
    with pytest.raises(InputError) as err:
        read_cp_surface(_write(tmp_path, lines))
    assert err.value.line == k + 4
    assert "35 values, expected 36" in str(err.value)


def test_non_increasing_grids(tmp_path):
    lines = _lines()
    k = _first_row_of(lines, "TSR vector")
    values = lines[k].split()
    values[3], values[4] = values[4], values[3]
    lines[k] = "  ".join(values)
    with pytest.raises(InputError) as err:
        read_cp_surface(_write(tmp_path, lines))
    assert "TSR vector must be strictly increasing" in err.value.message
    assert err.value.line == k + 1

    lines = _lines()
    k = _first_row_of(lines, "Pitch angle")
    values = lines[k].split()
    values[10] = values[9]
    lines[k] = "  ".join(values)
    with pytest.raises(InputError, match="pitch angle vector must be strictly increasing"):
        read_cp_surface(_write(tmp_path, lines))


def test_nan_row_and_bad_token(tmp_path):
    lines = _lines()
    k = _first_row_of(lines, "Power coefficient")
    lines[k + 2] = "  ".join(["nan"] * 36)
    with pytest.raises(InputError) as err:
        read_cp_surface(_write(tmp_path, lines))
    assert err.value.line == k + 3 and "non-finite" in err.value.message
    lines[k + 2] = lines[k + 2].replace("nan", "x1", 1)
    with pytest.raises(InputError, match="'x1' in the power coefficient matrix is not a number"):
        read_cp_surface(_write(tmp_path, lines))


def test_declared_count_and_missing_section(tmp_path):
    lines = _lines()
    k = _first_row_of(lines, "Pitch angle")
    lines[k] = " ".join(lines[k].split()[:-1])  # 35 pitches, header says 36
    with pytest.raises(InputError, match="35 entries, its header says 36"):
        read_cp_surface(_write(tmp_path, lines))
    lines = [line for line in _lines() if "Thrust" not in line]
    with pytest.raises(InputError):  # Ct rows now continue the Cp matrix
        read_cp_surface(_write(tmp_path, lines))


def test_missing_file(tmp_path):
    with pytest.raises(InputError) as err:
        read_cp_surface(tmp_path / "nope.txt")
    assert "not found" in err.value.message and err.value.path.name == "nope.txt"


# --------------------------------------------------------------------------- physics


def test_derivatives_are_the_exact_derivatives_of_the_spline_surface(surface):
    """Chain rule check: central differences (tiny step) of Ta, Fa built from the same
    bicubic spline equal the analytic formulas."""
    from scipy.interpolate import RectBivariateSpline

    cp = RectBivariateSpline(surface.pitch, surface.tsr, surface.cp.T)
    ct = RectBivariateSpline(surface.pitch, surface.tsr, surface.ct.T)
    area = math.pi * R**2

    def ta(om, v, b):
        return 0.5 * RHO * area * v**3 * cp.ev(b, om * R / v) / om

    def fa(om, v, b):
        return 0.5 * RHO * area * v**2 * ct.ev(b, om * R / v)

    v = np.array([6.0, 11.0, 17.0, 24.0])
    om = np.array([0.45, 0.79168, 0.79168, 0.79168])
    b = np.array([0.0, 0.06, 0.24, 0.37])
    d = aero_derivatives(surface, v, om, b, rotor_radius=R, air_density=RHO)
    h_om, h_v, h_b = 1e-6, 1e-5, 1e-7
    for f, name in ((ta, "Ta"), (fa, "Fa")):
        num = {
            "Omega": (f(om + h_om, v, b) - f(om - h_om, v, b)) / (2 * h_om),
            "V": (f(om, v + h_v, b) - f(om, v - h_v, b)) / (2 * h_v),
            "beta": (f(om, v, b + h_b) - f(om, v, b - h_b)) / (2 * h_b),
        }
        for var, value in num.items():
            np.testing.assert_allclose(d[f"d{name}_d{var}"], value, rtol=2e-5, atol=1.0)


def test_schedule_regions_and_rated_power(surface):
    sched = steady_schedule(surface, **IEA15, min_pitch=0.0)
    p_aero = P_RATED / ETA
    area = math.pi * R**2
    cp = aero_derivatives(surface, sched.wind_speed, sched.rotor_speed, sched.pitch,
                          rotor_radius=R, air_density=RHO)["cp"]
    power = 0.5 * RHO * area * sched.wind_speed**3 * cp
    above = np.array(sched.region) == REGION_ABOVE_RATED
    below = np.array(sched.region) == REGION_BELOW_RATED
    assert list(sched.wind_speed) == list(np.arange(3.0, 26.0))
    assert below[:8].all() and above[8:].all()  # rated between 10 and 11 m/s
    # above rated: rated speed, feathered, holding rated_power / efficiency exactly
    np.testing.assert_allclose(power[above], p_aero, rtol=1e-9)
    assert np.all(sched.rotor_speed[above] == OMEGA_R)
    assert np.all(np.diff(sched.pitch[above]) > 0) and sched.pitch[above][0] > 0
    # below rated: default TSR = max Cp at fine pitch, fine pitch, power below rated
    assert sched.tsr_operational == pytest.approx(optimal_tsr(surface, 0.0))
    np.testing.assert_allclose(sched.tsr[below], sched.tsr_operational)
    assert np.all(sched.pitch[below] == 0.0) and np.all(power[below] < p_aero)
    # the feathering side: more pitch lowers Cp there
    d = aero_derivatives(surface, sched.wind_speed, sched.rotor_speed, sched.pitch,
                         rotor_radius=R, air_density=RHO)
    assert np.all(d["dTa_dbeta"][above] < 0) and np.all(d["dFa_dbeta"][above] < 0)
    assert np.all(d["dTa_dOmega"][above] < 0) and np.all(d["dFa_dV"] > 0)


def test_min_rotor_speed_and_torque_limited_transition(surface):
    # minimum speed saturates region 2 (the TSR rises above the operational one)
    sched = steady_schedule(surface, **IEA15, min_rotor_speed=0.5236, wind_speeds=[5, 8])
    assert sched.rotor_speed[0] == pytest.approx(0.5236)
    assert sched.tsr[0] == pytest.approx(0.5236 * R / 5)
    # a rated speed far above the optimal TSR: rated power is reached at fine pitch before
    # rated speed; the generator torque holds its rated value P/(eta*Omega_r)
    fast = dict(IEA15, rated_rotor_speed=1.15)
    sched = steady_schedule(surface, **fast, wind_speeds=np.arange(10.0, 14.01, 0.25))
    regions = sched.region
    assert REGION_TORQUE_LIMITED in regions and regions[-1] == REGION_ABOVE_RATED
    i = regions.index(REGION_TORQUE_LIMITED)
    v, om = sched.wind_speed[i], sched.rotor_speed[i]
    cp = aero_derivatives(surface, [v], [om], [0.0], rotor_radius=R, air_density=RHO)["cp"]
    torque = 0.5 * RHO * math.pi * R**2 * v**3 * cp[0] / om
    assert torque == pytest.approx(P_RATED / ETA / 1.15, rel=1e-9)
    assert sched.tsr_operational * v / R < om < 1.15 and sched.pitch[i] == 0.0


def test_gearbox_ratio_does_not_change_the_per_rotor_speed_table(surface):
    a = operating_points_from_cp_surface(surface, **IEA15, gearbox_ratio=1.0)
    b = operating_points_from_cp_surface(surface, **IEA15, gearbox_ratio=97.0)
    for name in ("dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega", "dFa_dV", "dFa_dbeta"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_no_extrapolation(surface):
    # cut-out far above 25 m/s: the rated TSR leaves the surface (TSR >= 2)
    with pytest.raises(InputError, match="outside the surface's TSR range"):
        operating_points_from_cp_surface(surface, **IEA15, wind_speeds=[10, 50])
    # minimum speed at a low wind: TSR above the table's 14.5
    with pytest.raises(InputError, match=r"at 3 m/s .* outside the surface's TSR range"):
        operating_points_from_cp_surface(surface, **IEA15, min_rotor_speed=0.5236)
    # a surface that stops at 10 deg cannot shed the power at 25 m/s
    short = type(surface)(pitch=surface.pitch[:16], tsr=surface.tsr, cp=surface.cp[:, :16],
                          ct=surface.ct[:, :16], path=surface.path)
    with pytest.raises(InputError, match="no pitch up to 10 deg"):
        operating_points_from_cp_surface(short, **IEA15, wind_speeds=[20, 25])
    with pytest.raises(InputError, match="strictly increasing"):
        operating_points_from_cp_surface(surface, **IEA15, wind_speeds=[5, 4])


# --------------------------------------------------------------------------- vs ROSCO


@pytest.fixture(scope="module")
def rosco_tuned():
    """ROSCO's own IEA-15 example (Examples/Tune_Cases/IEA15MW.yaml + the UMaineSemi model
    shipped in the rosco wheel), tuned with rosco.toolbox.controller.tune_controller."""
    import rosco
    from rosco.toolbox import controller as rosco_controller
    from rosco.toolbox import turbine as rosco_turbine
    from rosco.toolbox.inputs.validation import load_rosco_yaml

    examples = Path(rosco.__file__).resolve().parents[1] / "Examples"
    tune_yaml = examples / "Tune_Cases" / "IEA15MW.yaml"
    assert tune_yaml.is_file(), f"the rosco test dependency lacks its Examples/: {tune_yaml}"
    with contextlib.redirect_stdout(io.StringIO()):
        inps = load_rosco_yaml(str(tune_yaml))
        paths = inps["path_params"]
        turbine = rosco_turbine.Turbine(inps["turbine_params"])
        controller = rosco_controller.Controller(inps["controller_params"])
        folder = tune_yaml.parent
        turbine.load_from_fast(paths["FAST_InputFile"],
                               os.path.join(folder, paths["FAST_directory"]),
                               rot_source="txt",
                               txt_filename=os.path.join(folder,
                                                         paths["rotor_performance_filename"]))
        controller.tune_controller(turbine)
    return turbine, controller


def _rosco_terms(turbine, controller):
    """ROSCO's above-rated locals of tune_controller, re-derived exactly as it computes them
    (its turbine object, its Cp/Ct gradient interpolants, its formulas). Checked against the
    attributes it stores (A, B_beta, B_wind, Pi_*)."""
    n = len(controller.v_above_rated) - 1  # the gain-scheduled points (rated excluded)
    v = controller.v[-n:]
    tsr, pitch, cp_op = controller.TSR_op[-n:], controller.pitch_op[-n:], controller.Cp_op[-n:]
    rho, radius, ng = turbine.rho, turbine.rotor_radius, turbine.Ng
    area = np.pi * radius**2
    dp = np.diff(turbine.pitch_initial_rad)[0]
    dl = np.diff(turbine.TSR_initial)[0]
    g_cp = np.array([turbine.Cp.interp_gradient(b, t) for b, t in zip(pitch, tsr)])
    dcp_dbeta, dcp_dtsr = g_cp[:, 0] / dp, g_cp[:, 1] / dl
    dtau_dbeta = ng / 2 * rho * area * radius * (1 / tsr) * dcp_dbeta * v**2
    dtau_dlambda = ng / 2 * rho * area * radius * v**2 * (1 / tsr**2) * (dcp_dtsr * tsr - cp_op)
    dtau_domega = dtau_dlambda * radius / v / ng
    dtau_dv = (0.5 * rho * area / turbine.rated_rotor_speed) * (
        dcp_dtsr * (-tsr / v) * v**3 + cp_op * 3 * v**2)
    terms = dict(v=v, pitch=pitch, omega=controller.omega_op[-n:], dtau_dbeta=dtau_dbeta,
                 dtau_domega=dtau_domega, dtau_dv=dtau_dv,
                 Pi_beta=controller.Pi_beta[-n:], Pi_omega=controller.Pi_omega[-n:],
                 Pi_wind=controller.Pi_wind[-n:], A=controller.A[-n:],
                 B_beta=controller.B_beta[-n:])
    # our re-derivation is ROSCO's: it reproduces what tune_controller stored
    np.testing.assert_allclose(dtau_domega / turbine.J, controller.A[-n:], rtol=1e-12)
    np.testing.assert_allclose(dtau_dbeta / turbine.J, controller.B_beta[-n:], rtol=1e-12)
    np.testing.assert_allclose(dtau_dv / turbine.J, controller.B_wind[-n:], rtol=1e-12)
    return terms


def _ours_like_rosco(turbine, controller, surface, v):
    """Our table at ROSCO's above-rated wind speeds, with ROSCO's turbine data.

    Power held above rated: ROSCO holds 1/2 rho A v_rated³ Cp(min_pitch, TSR_rated) with the
    yaml's v_rated = 10.74 m/s (its power_op, 15.69 MW electrical for this Cp file, i.e.
    16.39 MW aerodynamic), not rated_power/GenEff = 15.67 MW: the yaml's v_rated does not
    match the file's Cp. We pass the power ROSCO actually holds so the formulas are compared
    at the same operating points (with the case file's 15 MW, ours holds 15.67 MW)."""
    eta = turbine.GenEff / 100 * turbine.GBoxEff / 100
    return operating_points_from_cp_surface(
        surface, rotor_radius=turbine.rotor_radius, air_density=turbine.rho,
        rated_rotor_speed=turbine.rated_rotor_speed,
        rated_power=float(controller.power_op[-1]), generator_efficiency=eta,
        gearbox_ratio=turbine.Ng, min_pitch=controller.min_pitch,
        tsr_operational=turbine.TSR_operational, wind_speeds=v)


def test_schedule_and_sensitivities_match_rosco(rosco_tuned, surface):
    turbine, controller = rosco_tuned
    ro = _rosco_terms(turbine, controller)
    ours = _ours_like_rosco(turbine, controller, surface, ro["v"])
    ng = turbine.Ng

    np.testing.assert_allclose(ours.rotor_speed, ro["omega"], rtol=1e-12)
    # pitch: ROSCO inverts Cp(beta) by linear interpolation between the 1-deg grid pitches
    # of the spline; ours solves the spline exactly. Within 1 % (at most 0.03 deg here).
    np.testing.assert_allclose(ours.pitch, ro["pitch"], rtol=0.01)
    assert np.max(np.abs(ours.pitch - ro["pitch"])) < math.radians(0.03)
    # The derivative terms: ROSCO differentiates the table with numpy.gradient (central
    # differences, O(h²) truncation; first order at the grid edges) divided by the first
    # grid step, then interpolates that gradient table with a spline; ours is the exact
    # derivative of the spline ROSCO itself uses for Cp and Ct values
    # (test_derivatives_are_the_exact_derivatives_of_the_spline_surface). The difference
    # is the truncation error of the grid: below 1 % for every term here.
    np.testing.assert_allclose(ours.dTa_dbeta, ro["dtau_dbeta"] / ng, rtol=0.01)
    # ...the explanation, checked: ROSCO's pitch gradient is the 1-deg central difference of
    # the spline (not its derivative), 0.55 % below it at the first point (3.6 deg)
    from scipy.interpolate import RectBivariateSpline

    spline = RectBivariateSpline(surface.pitch, surface.tsr, surface.cp.T)
    h = np.diff(turbine.pitch_initial_rad)[0]
    tsr = controller.TSR_op[-len(ro["v"]):]
    central = (spline.ev(ro["pitch"] + h, tsr) - spline.ev(ro["pitch"] - h, tsr)) / (2 * h)
    dtau_central = 0.5 * turbine.rho * np.pi * turbine.rotor_radius**3 / tsr * central \
        * ro["v"]**2
    np.testing.assert_allclose(ro["dtau_dbeta"] / ng, dtau_central, rtol=2e-3)
    exact = spline.ev(ro["pitch"], tsr, dx=1)
    assert 0.003 < 1 - central[0] / exact[0] < 0.008
    np.testing.assert_allclose(ours.dTa_dOmega, ro["dtau_domega"], rtol=0.01)
    np.testing.assert_allclose(ours.dTa_dV, ro["dtau_dv"], rtol=0.01)
    np.testing.assert_allclose(ours.dFa_dbeta, ro["Pi_beta"], rtol=0.01)
    np.testing.assert_allclose(ours.dFa_dV, ro["Pi_wind"], rtol=0.01)
    # Pi_omega = dFa/dOmega changes sign near 13.6 m/s (docs/method.md §1), so a relative
    # error is meaningless next to the crossing: compare against 1 % of its range, and
    # relatively (1 %) where it is not small.
    scale = np.max(np.abs(ro["Pi_omega"]))
    np.testing.assert_allclose(ours.dFa_dOmega, ro["Pi_omega"], rtol=0, atol=0.01 * scale)
    big = np.abs(ro["Pi_omega"]) > 0.2 * scale
    assert big.sum() > 20
    np.testing.assert_allclose(ours.dFa_dOmega[big], ro["Pi_omega"][big], rtol=0.01)
    assert np.sign(ours.dFa_dOmega[0]) != np.sign(ours.dFa_dOmega[-1])


def test_pi_gains_equal_rosco_second_order_pi_before_regression(rosco_tuned, surface):
    turbine, controller = rosco_tuned
    ro = _rosco_terms(turbine, controller)
    ours = _ours_like_rosco(turbine, controller, surface, ro["v"])
    n = len(ro["v"])
    zeta, nu = controller.zeta_pc_U, controller.omega_pc_U
    assert len(zeta) == len(nu) == n

    # ROSCO's ControllerTypes.second_order_PI, without the linear-in-v regression
    kp_rosco = 1 / ro["B_beta"] * (2 * zeta * nu + ro["A"])
    ki_rosco = nu**2 / ro["B_beta"]
    # ...and with it, it reproduces the schedule ROSCO wrote (so A, B are the right inputs)
    pa, pb = np.polyfit(ro["v"], ro["A"], 1), np.polyfit(ro["v"], ro["B_beta"], 1)
    a_lin, b_lin = np.polyval(pa, ro["v"]), np.polyval(pb, ro["v"])
    np.testing.assert_allclose(controller.pc_gain_schedule.Kp,
                               (2 * zeta * nu + a_lin) / b_lin, rtol=1e-12)
    np.testing.assert_allclose(controller.pc_gain_schedule.Ki, nu**2 / b_lin, rtol=1e-12)

    # ours (docs/method.md §4), per generator speed: a_r = dTa/dOmega_rot / J_r,
    # b = N_g / J_r * dTa/dbeta, k_I = -nu²/b, k_P = -(a_r + 2 zeta nu)/b; ROSCO's = -ours
    j, ng = turbine.J, turbine.Ng

    def gains(d):
        a_r = d["dTa_dOmega"] / j
        b = ng / j * d["dTa_dbeta"]
        return -(a_r + 2 * zeta * nu) / b, -nu**2 / b

    # (1) at ROSCO's own operating points (its pitch): equal within 1 %
    at_rosco = aero_derivatives(surface, ro["v"], ro["omega"], ro["pitch"],
                                rotor_radius=turbine.rotor_radius, air_density=turbine.rho)
    # (2) at our exactly solved pitch: the first point (11.2 m/s, 3.6 deg) differs by 1.0 %
    # because ROSCO's dtau_dbeta there is 0.55 % low from its 1-deg central difference and
    # 0.4 % from its linearly interpolated pitch (0.02 deg low) -- both grid artefacts,
    # see test_schedule_and_sensitivities_match_rosco; elsewhere within 0.3 %.
    mine = {"dTa_dOmega": ours.dTa_dOmega, "dTa_dbeta": ours.dTa_dbeta}
    for d, tol in ((at_rosco, 0.01), (mine, 0.015)):
        k_p, k_i = gains(d)
        np.testing.assert_allclose(k_i, -ki_rosco, rtol=tol)
        assert np.all(k_i > 0)
        # k_P goes through zero at high wind (ROSCO's does too): relative error there is
        # meaningless, so 1 % of its range, and `tol` relative where |k_P| is not small.
        scale = np.max(np.abs(kp_rosco))
        np.testing.assert_allclose(k_p, -kp_rosco, rtol=0, atol=tol * scale)
        big = np.abs(kp_rosco) > 0.1 * scale
        np.testing.assert_allclose(k_p[big], -kp_rosco[big], rtol=tol)
    np.testing.assert_allclose(gains(mine)[0][1:], -kp_rosco[1:], rtol=0,
                               atol=0.005 * scale)
    assert k_p[0] > 0 and k_p[-1] < 0  # reported, not hidden: sign change above ~22 m/s


# --------------------------------------------------------------------------- CLI


def _run(args):
    from click.testing import CliRunner

    from fowt_tune.cli.sensitivities import sensitivities

    return CliRunner().invoke(sensitivities, [str(a) for a in args])


def test_cli_writes_a_table_that_reads_back(tmp_path, surface):
    from fowt_tune.inputs.table import read_sensitivity_table

    out = tmp_path / "table.csv"
    result = _run([CASE_FILE, "--cp-surface", CP_FILE, "-o", out, "--wind-speeds", "5:25:2"])
    assert result.exit_code == 0, result.output
    text = out.read_text()
    assert text.startswith("# fowt-tune sensitivities") and "Cp_Ct_Cq.IEA15MW.txt" in text
    table = read_sensitivity_table(out)
    direct = operating_points_from_cp_surface(surface, **IEA15, wind_speeds=np.arange(5, 26, 2))
    np.testing.assert_allclose(table.wind_speed, np.arange(5, 26, 2))
    for name in ("rotor_speed", "pitch", "dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega",
                 "dFa_dV", "dFa_dbeta"):
        np.testing.assert_allclose(getattr(table, name), getattr(direct, name), rtol=1e-9)

    # no overwrite without --force; the file is untouched
    again = _run([CASE_FILE, "--cp-surface", CP_FILE, "-o", out, "--wind-speeds", "5,6"])
    assert again.exit_code == 2 and "error:" in again.output and "--force" in again.output
    assert out.read_text() == text
    forced = _run([CASE_FILE, "--cp-surface", CP_FILE, "-o", out, "--wind-speeds", "5,6",
                   "--force"])
    assert forced.exit_code == 0 and len(read_sensitivity_table(out)) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]  # no temp files left


def test_cli_errors_exit_2_and_write_nothing(tmp_path):
    out = tmp_path / "table.csv"
    cases = [
        ["--cp-surface", tmp_path / "missing.txt"],
        ["--cp-surface", CP_FILE, "--wind-speeds", "3:60:1"],
        ["--cp-surface", CP_FILE, "--wind-speeds", "5,4"],
        ["--cp-surface", CP_FILE, "--openfast-lin", "x*.lin"],
        ["--openfast-lin", str(tmp_path / "none*.lin")],
    ]
    for extra in cases:
        result = _run([CASE_FILE, *extra, "-o", out])
        assert result.exit_code == 2, (extra, result.output)
        assert result.output.startswith("error: ") and "Traceback" not in result.output
        assert not out.exists()


# --------------------------------------------------------------------------- ROSCO-strict mode


def test_strict_reading_agrees_with_rosco_toolbox_and_sectioned_reader():
    # ROSCO's own python reader of the file is the independent reference.
    import rosco.toolbox.utilities as utilities
    with contextlib.redirect_stdout(io.StringIO()):
        pitch_rad, tsr, cp, ct, cq = utilities.load_from_txt(str(CP_FILE))
    strict = read_cp_surface(CP_FILE, strict=True)
    loose = read_cp_surface(CP_FILE)
    assert strict.table_size == (len(pitch_rad), len(tsr)) == (36, 26)
    np.testing.assert_allclose(strict.pitch, pitch_rad, rtol=1e-15)
    np.testing.assert_allclose(strict.tsr, tsr, rtol=1e-15)
    for ours, theirs in ((strict.cp, cp), (strict.ct, ct), (strict.cq, cq)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-15)
    for name in ("pitch", "tsr", "cp", "ct", "cq"):
        np.testing.assert_array_equal(getattr(strict, name), getattr(loose, name))


def _edited(tmp_path, edit):
    lines = CP_FILE.read_text().splitlines()
    edit(lines)
    path = tmp_path / "Cp.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_strict_reading_accepts_fortran_reals(tmp_path):
    def to_d(lines):
        lines[12] = " ".join(w.replace("e", "D") if "e" in w else w + "D0"
                             for w in lines[12].split())
    strict = read_cp_surface(_edited(tmp_path, to_d), strict=True)
    np.testing.assert_allclose(strict.cp, read_cp_surface(CP_FILE).cp, rtol=1e-15)


def _token_strategy():
    from hypothesis import strategies as st

    digits = st.text("0123456789", min_size=1, max_size=4)
    real = st.builds(lambda sign, a, dot, b, e, es, ed: f"{sign}{a}{dot}{b}{e}{es}{ed}" if e
                     else f"{sign}{a}{dot}{b}",
                     st.sampled_from(["", "+", "-"]), digits, st.sampled_from(["", "."]),
                     st.text("0123456789", max_size=3), st.sampled_from(["", "e", "E", "d", "D"]),
                     st.sampled_from(["", "+", "-"]), digits)
    junk = st.sampled_from(["x", "nan", "inf", "1e", "--1", ".", "1.2.3", "1_0", "e5", "0x1"])
    return st.one_of(real, real, real, junk)


def test_one_match_per_line_equals_the_token_by_token_reading():
    """fortran_reals (the strict reader's fast path) against fortran_real of each token."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from fowt_tune.readers.cp_surface import fortran_real, fortran_reals

    @settings(max_examples=400, deadline=None)
    @given(st.lists(_token_strategy(), max_size=6), st.sampled_from([" ", "  ", "\t", " \t "]),
           st.sampled_from(["", " ", "  "]))
    def check(tokens, sep, pad):
        line = pad + sep.join(tokens) + pad
        slow = [fortran_real(w) for w in line.split()]
        fast = fortran_reals(line)
        if not slow or any(v is None for v in slow):
            assert fast is None
        else:
            assert fast is not None and fast.tolist() == slow

    check()


@pytest.mark.parametrize("edit, message", [
    (lambda lines: lines.__setitem__(12, lines[12] + " 0.1"), "Cp table row 1 has 37 values"),
    (lambda lines: lines.__setitem__(13, lines[13].replace(lines[13].split()[2], "x", 1)),
     "expected the Cp table row 2 (numbers)"),
    (lambda lines: lines.__setitem__(6, lines[6] + " 99"), "expected the Cp table row 27 (numbers)"),
    (lambda lines: lines.__delitem__(slice(len(lines) - 3, None)),
     "file ends before the Cq table row"),
])
def test_strict_reading_rejects_what_rosco_rejects(tmp_path, edit, message):
    path = _edited(tmp_path, edit)
    with pytest.raises(InputError) as err:
        read_cp_surface(path, strict=True)
    assert message in str(err.value)
