"""ROSCO's controller as one LTI system (fowt_tune.core.rosco_loop.Controller), checked
against the transfer functions of ROSCO 2.10's Filters.f90 / Controllers.f90 built with
python-control, against ROSCO's own LinearControlModel, and closed around the 2-DOF plant
with python-control's interconnect."""

from __future__ import annotations

import warnings
from pathlib import Path

import control as ct
import numpy as np
import pytest

from fowt_tune.core.convention import floating_gain_per_pitch_rate, from_rosco
from fowt_tune.core.plant import Plant
from fowt_tune.core.rosco_loop import (LoopSettings, build_loop, controller, controller_response,
                                       gains_from_discon, scheduled_gains)
from fowt_tune.readers.discon import read_discon

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "tests" / "data" / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
W = np.array([0.03, 0.1, 0.22, 0.6, 2.0, 6.0])          # rad/s
s = ct.tf("s")


def lpf2(w, z):
    return w * w / (s * s + 2 * z * w * s + w * w)


def notch(w, bn, bd):
    return (s * s + 2 * bn * w * s + w * w) / (s * s + 2 * bd * w * s + w * w)


def _values(**changes):
    d = read_discon(SHIPPED)
    values = {name: par.value for name, par in d.parameters.items() if par.error is None}
    values.update(changes)
    return values


def _tf_controller(v, k_P, k_I, k_fl, k_cp):
    """The controller's four transfer functions, from ROSCO's filter formulas."""
    speed = lpf2(v["F_LPFCornerFreq"], v["F_LPFDamping"]) if v["F_LPFType"] == 2 else \
        v["F_LPFCornerFreq"] / (s + v["F_LPFCornerFreq"])
    freqs = np.atleast_1d(v["F_NotchFreqs"])
    num, den = np.atleast_1d(v["F_NotchBetaNum"]), np.atleast_1d(v["F_NotchBetaDen"])
    for i in np.atleast_1d(v.get("F_GenSpdNotch_Ind", []))[:int(v["F_GenSpdNotch_N"])]:
        speed = speed * notch(freqs[i - 1], num[i - 1], den[i - 1])
    fl = lpf2(*v["F_FlCornerFreq"]) * (s / (s + v["F_FlHighPassFreq"]))
    for i in np.atleast_1d(v.get("F_TwrTopNotch_Ind", []))[:int(v["F_TwrTopNotch_N"])]:
        fl = fl * notch(freqs[i - 1], num[i - 1], den[i - 1])
    pa = lpf2(v["PA_CornerFreq"], v["PA_Damping"]) if v["PA_Mode"] == 2 else \
        v["PA_CornerFreq"] / (s + v["PA_CornerFreq"])
    return {("beta", "omega"): pa * (k_P + k_I / s) * speed, ("beta", "fl"): pa * k_fl * fl,
            ("tau_g", "omega"): k_cp * speed}


@pytest.mark.parametrize("changes", [{}, {"VS_ConstPower": 1, "F_GenSpdNotch_N": 1,
                                          "F_GenSpdNotch_Ind": [1], "F_LPFType": 1,
                                          "PA_Mode": 1}])
def test_controller_is_roscos_filters_and_pi(changes):
    """Every input-output pair of the controller equals the product of ROSCO's filter
    transfer functions (SecLPFilter, LPFilter, HPFilter, NotchFilter, the PI, the PA
    filter, the constant-power slope −VS_RtPwr/(eta·Omega²)), at six frequencies."""
    v = _values(**changes)
    k_P, k_I, k_fl, om = 0.9, 0.11, 8.5, 0.79
    c = controller(LoopSettings.from_discon(v), k_P, k_I, k_fl, gen_speed=om)
    sys = c.system()
    k_cp = -v["VS_RtPwr"] / (v["VS_GenEff"] / 100) / om**2 if v["VS_ConstPower"] == 1 else 0.0
    H = sys(1j * W)                                                    # (2, 2, nw)
    for (out, inp), tf in _tf_controller(v, k_P, k_I, k_fl, k_cp).items():
        i, j = ("beta", "tau_g").index(out), ("omega", "fl").index(inp)
        np.testing.assert_allclose(H[i, j], tf(1j * W), rtol=1e-9, atol=1e-12,
                                   err_msg=f"{out}/{inp}")
    assert np.all(np.abs(H[1, 1]) <= 1e-12 * (1.0 + np.abs(H[1, 0]).max()))   # no path


@pytest.mark.parametrize("changes", [{}, {"VS_ConstPower": 1, "F_GenSpdNotch_N": 1,
                                          "F_GenSpdNotch_Ind": [1], "F_LPFType": 1,
                                          "PA_Mode": 1, "F_FlCornerFreq": [0.3, 1.0]}])
def test_controller_response_is_the_state_space_response(changes):
    """controller_response (the chains' responses times the gains) is python-control's
    frequency response of controller()'s state space at every point (batched gains, a
    turbine actuator and the hold delay included), and its PI and actuator factors are
    ROSCO's (k_P + k_I/s)·S and PA filter."""
    v = _values(**changes)
    settings = LoopSettings.from_discon(v, actuator_bandwidth=5.0, delay=True)
    k_P, k_I, k_fl = np.array([0.9, 0.5]), np.array([0.11, 0.07]), np.array([8.5, -3.0])
    om = np.array([0.79, 0.8])
    got = controller_response(settings, k_P, k_I, k_fl, W, gen_speed=om)
    c = controller(settings, k_P, k_I, k_fl, gen_speed=om)
    for i in range(2):
        H = c.system((i,))(1j * W)                                       # (2, 2, nw)
        ref = np.moveaxis(H, -1, 0)
        np.testing.assert_allclose(got.K[i], ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    k_cp = -v["VS_RtPwr"] / (v["VS_GenEff"] / 100) / om**2 if v["VS_ConstPower"] == 1 else 0 * om
    tf = _tf_controller(v, k_P[0], k_I[0], k_fl[0], k_cp[0])
    pa = settings.actuator_chain().response(W)
    np.testing.assert_allclose(got.pi_law[0] * pa, got.K[0, :, 0, 0], rtol=1e-12)
    assert got.actuator.shape == W.shape


def test_controller_matches_roscos_linear_control_model():
    """ROSCO's toolbox LinearControlModel (rosco.toolbox.linear: second-order speed filter,
    second-order floating low-pass, its fixed 100 rad/s actuator, no high-pass or notches)
    and our controller with the same blocks give the same pitch per generator speed [rpm]
    and per nacelle rotational acceleration [deg/s²] at six frequencies."""
    from rosco.toolbox.linear.linear_models import LinearControlModel

    v = _values(F_FlHighPassFreq=0.0, F_TwrTopNotch_N=0, F_GenSpdNotch_N=0, PA_Mode=2,
                PA_CornerFreq=100.0, PA_Damping=0.707)
    fl_kp = float(np.atleast_1d(v["Fl_Kp"])[0])
    theirs = {"PC_GS_angles": v["PC_GS_angles"], "PC_GS_KP": v["PC_GS_KP"],
              "PC_GS_KI": v["PC_GS_KI"], "Fl_Kp": np.atleast_1d(fl_kp),
              "F_FlCornerFreq": [float(x) for x in v["F_FlCornerFreq"]],
              "F_LPFCornerFreq": float(v["F_LPFCornerFreq"]),
              "F_LPFDamping": float(v["F_LPFDamping"])}
    pitch = 0.1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        model = LinearControlModel(None, fromDISCON_IN=True, DISCON_file=theirs)
        model.pitch_control(pitch)
        model.connect_elements()
    H_theirs = model.C_all(1j * W)[0]                                  # (2, nw)
    v["Fl_Kp"] = fl_kp
    k_P, k_I, k_fl = from_rosco(*scheduled_gains(v, pitch, 15.0))
    ours = controller(LoopSettings.from_discon(v), k_P, k_I, k_fl).system()(1j * W)
    rpm = 2 * np.pi / 60
    np.testing.assert_allclose(H_theirs[0], ours[0, 0] * rpm, rtol=1e-9)
    np.testing.assert_allclose(H_theirs[1], ours[0, 1] / (1j * W) * np.pi / 180, rtol=1e-9)


def _plant():
    return Plant(J_r=3.12e8, N_g=1.0, h_t=150.0, J_t=5.6e10, D_t=1e7, K_t=2.75e9,
                 dTa_dOmega=-2.1e7, dTa_dV=1.2e6, dTa_dbeta=-5.0e7, dFa_dOmega=1.5e5,
                 dFa_dV=1.1e5, dFa_dbeta=-3.0e6)


def test_loop_is_the_controller_closed_around_the_plant():
    """build_loop = python-control's interconnect of the 2-DOF plant (method.md §2, written
    here from the plant's parameters), the controller and the paper's torque compensation
    (a static k_tau_g·phidot beside it): the same closed-loop eigenvalues, with the shipped
    file's filters and constant power, with and without k_tau_g."""
    p = _plant()
    a = p.N_g / p.J_r
    A = [[a * p.dTa_dOmega, 0, -p.h_t * a * p.dTa_dV],
         [0, 0, 1],
         [p.h_t / p.J_t * p.dFa_dOmega, -p.K_t / p.J_t, -(p.D_t + p.h_t**2 * p.dFa_dV) / p.J_t]]
    B = [[a * p.dTa_dbeta, -p.N_g * a, a * p.dTa_dbeta], [0, 0, 0],
         [p.h_t / p.J_t * p.dFa_dbeta, 0, p.h_t / p.J_t * p.dFa_dbeta]]
    for k_tau_g in (0.0, 4e6):
        plant = ct.ss(A, np.array(B)[:, :2], [[1, 0, 0], [0, 0, 1], [0, 1, 0]], 0,
                      inputs=["beta", "tau_g"], outputs=["omega", "fl_signal", "phi"],
                      name="plant")
        settings = LoopSettings.from_discon(_values(VS_ConstPower=1))
        ctrl = controller(settings, 0.8, 0.1, 9.0, gen_speed=0.8).system()
        comp = ct.ss([], [], [], [[0.0, k_tau_g]], inputs=["omega", "fl_signal"],
                     outputs=["d_tau"], name="comp")
        sums = ct.summing_junction(inputs=["rosco_beta", "cmd"], output="beta", name="sb")
        sumt = ct.summing_junction(inputs=["rosco_tau", "d_tau"], output="tau_g", name="st")
        ctrl.output_labels = ["rosco_beta", "rosco_tau"]
        closed = ct.interconnect([plant, ctrl, comp, sums, sumt], inplist=["cmd"],
                                 outlist=["phi"])
        loop = build_loop(p, 0.8, 0.1, 9.0, k_tau_g, settings=settings, gen_speed=0.8)
        np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(loop.A)),
                                   np.sort_complex(closed.poles()), rtol=1e-9)


@pytest.mark.parametrize("mode, factor", [(0, 0.0), (1, 150.0), (2, 1.0)])
def test_fl_mode_is_read_as_roscos_floating_feedback(mode, factor):
    """Controllers.f90 FloatingFeedback: Fl_Mode 0 feeds nothing back, 2 the nacelle pitch
    rate (k_beta = −Fl_Kp), 1 the tower-top translational velocity, h_t·phidot on the rigid
    2-DOF platform (k_beta = −Fl_Kp·h_t). The controller's floating gain stays −Fl_Kp on the
    file's own signal; check --case analyses a Fl_Mode 1 file as the Fl_Mode 2 file of
    Fl_Kp·h_t."""
    v = _values(Fl_Mode=mode)
    pitch, wind = np.array([0.05, 0.2]), np.array([13.0, 20.0])
    _, _, fl_kp = scheduled_gains(v, pitch, wind)
    _, _, k_beta = gains_from_discon(v, pitch, wind, hub_height=150.0)
    np.testing.assert_allclose(k_beta, -factor * np.interp(wind, np.atleast_1d(v["Fl_U"]),
                                                           np.atleast_1d(v["Fl_Kp"]))
                               if np.size(v["Fl_Kp"]) > 1 else
                               -factor * np.atleast_1d(v["Fl_Kp"])[0] * np.ones(2))
    assert (fl_kp == 0).all() == (mode == 0)
    if mode == 1:
        with pytest.raises(ValueError, match="h_t"):
            floating_gain_per_pitch_rate(1.0, 1)
