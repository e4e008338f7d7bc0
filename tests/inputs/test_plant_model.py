"""The full-order plant from ROSCO's shipped IEA-15 UMaineSemi linearizations
(fowt_tune.inputs.plant_model) against ROSCO's own reader and its LinearControlModel, and
the reduction's effect on the closed-loop modes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rosco  # noqa: F401,E402  (a test dependency: the .lin files and ROSCO's MBC3)

from fowt_tune.core.full_loop import close_loop, loop_modes  # noqa: E402
from fowt_tune.core.full_plant import MAIN_GROUPS  # noqa: E402
from fowt_tune.core.rosco_loop import LoopSettings, controller, gains_from_discon  # noqa: E402
from fowt_tune.inputs.errors import InputError  # noqa: E402
from fowt_tune.inputs.plant_model import (plant_from_lin, point_model,  # noqa: E402
                                          read_plant_model, tower_top_slopes,
                                          write_plant_model)
from fowt_tune.readers.discon import read_discon  # noqa: E402
from fowt_tune.simulate.openfast_deck import rosco_example_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
RECOMMENDED = ROOT / "schedules" / "iea15_quickstart" / "DISCON.IN"
LIN = rosco_example_model().parent / "linearizations"


def _files(v):
    return sorted(str(p) for p in LIN.glob(f"lin_{round(v) - 5:02d}.*.lin"))


@pytest.fixture(scope="module")
def slopes():
    return tower_top_slopes(rosco_example_model())


def test_tower_top_slope_is_the_mode_shape_derivative(slopes):
    # TwFAM1Sh of ROSCO's IEA-15 tower: sum(k c_k) over the flexible length 144.386 - 15 m
    c = [0.9406819250212723, 0.34207610930975174, -1.0583487212516332, 1.2944077878307354,
         -0.5188171009101261]
    shape = np.polynomial.Polynomial([0.0, 0.0] + c)
    assert shape(1.0) == pytest.approx(1.0)
    assert slopes[1] == pytest.approx(shape.deriv()(1.0) / (144.386 - 15.0), rel=1e-9)


def _raw_average(v):
    """The azimuth-averaged matrices as ROSCO's own reader gives them (no MBC needed: these
    files have no rotating states)."""
    from rosco.toolbox.linear.getMats import get_Mats

    mat, _ = get_Mats(_files(v), verbose=False)
    return {k: np.mean(np.asarray(mat[k], float), axis=-1) for k in ("A", "B", "C", "D")}, mat


def test_converted_point_responds_as_the_raw_linearization(slopes):
    # pitch -> generator speed, platform pitch and nacelle pitch rate of the reduced model
    # against the raw azimuth average (azimuth state removed), within the reduction tolerance
    pm = point_model(_files(16), tower_slopes=slopes)
    A, B, C, D = pm["model"][:4]
    raw, mat = _raw_average(16)
    xd, ud, yd = list(mat["DescStates"]), list(mat["DescCntrlInpt"]), list(mat["DescOutput"])
    keep = [i for i, d in enumerate(xd) if not (d.startswith("ED Variable speed generator DOF")
                                               and "First time" not in d)]
    Ar = raw["A"][np.ix_(keep, keep)]
    ib = next(i for i, d in enumerate(ud) if "collective blade-pitch" in d)
    Br = raw["B"][keep, ib]
    rate = np.zeros(len(keep))
    names = [xd[i] for i in keep]
    rate[names.index(next(d for d in names if "First time derivative of Platform pitch" in d))] = 1
    rate[names.index(next(d for d in names if "First time derivative of 1st tower" in d))] = \
        slopes[1]
    rows = {"gen_speed": raw["C"][yd.index("ED GenSpeed, (rpm)"), keep] * math.pi / 30,
            "platform_pitch": raw["C"][yd.index("ED PtfmPitch, (deg)"), keep] * math.pi / 180,
            "nacelle_pitch_rate": rate}
    # the truncation drops modes below 1 % of a pair's peak response: the error of the sum
    # stays within a few of those
    w = np.logspace(-3, math.log10(12.0), 60)
    x_raw = np.linalg.solve(1j * w[:, None, None] * np.eye(len(Ar)) - Ar,
                            np.broadcast_to(Br[:, None], (len(w), len(Br), 1)))[..., 0]
    x_red = np.linalg.solve(1j * w[:, None, None] * np.eye(len(A)) - A,
                            np.broadcast_to(B[:, 1:2], (len(w), len(A), 1)))[..., 0]
    for name, row in rows.items():
        k = pm["outputs"].index(name)
        raw_h, red_h = x_raw @ row, x_red @ C[k] + D[k, 1]
        assert np.abs(red_h - raw_h).max() <= 0.03 * np.abs(raw_h).max(), name
        band = (w > 0.1) & (w < 0.5)             # the platform band, within 2 %
        assert np.abs(red_h - raw_h)[band].max() <= 0.02 * np.abs(raw_h[band]).max(), name
    assert pm["op"]["gen_speed"] == pytest.approx(0.79168, abs=5e-4)    # rated, N_g = 1
    assert pm["op"]["pitch"] == pytest.approx(0.2228, abs=1e-3)
    assert pm["wind_speed"] == 16.0


def test_closure_equals_roscos_linear_control_model(slopes):
    # ROSCO's LinearControlModel (LPF2 speed filter, LPF2 floating filter on NcIMURAys and
    # its integral, LPF2 actuator at 100 rad/s) closed around the unreduced plant has the
    # eigenvalues of our controller with the same blocks
    import control as ct
    from rosco.toolbox.linear.linear_models import LinearControlModel

    plant = plant_from_lin(_files(16), tower_slopes=slopes, tolerance=0.0)
    values = read_discon(ROSCO_FILE)
    given = {k: np.atleast_1d(values.get(k)) for k in
             ("PC_GS_angles", "PC_GS_KP", "PC_GS_KI", "F_FlCornerFreq")}
    given.update(Fl_Kp=float(np.atleast_1d(values.get("Fl_Kp"))[0]),
                 F_LPFCornerFreq=float(values.get("F_LPFCornerFreq")),
                 F_LPFDamping=float(values.get("F_LPFDamping")))
    given["F_FlCornerFreq"] = list(given["F_FlCornerFreq"])
    lcm = LinearControlModel(None, fromDISCON_IN=True, DISCON_file=given)
    lcm.pitch_control(plant.op["pitch"][0])
    lcm.connect_elements()
    K = lcm.C_all
    A, B, C = plant.A[0], plant.B[0], plant.C[0]
    rate = C[plant.output("nacelle_pitch_rate")]
    # ROSCO's controller reads GenSpeed [rpm] and NcIMURAys [deg/s²] = d/dt of the rate
    Cy = np.vstack([C[plant.output("gen_speed")] * 30 / math.pi, np.degrees(rate @ A)])
    Dy = np.vstack([0.0, np.degrees(rate @ B[:, 1])])
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    M = np.linalg.inv(np.eye(1) - Dk @ Dy)
    bp = B[:, [1]]
    rosco_A = np.block([[A + bp @ M @ Dk @ Cy, bp @ M @ Ck],
                        [Bk @ (Cy + Dy @ M @ Dk @ Cy), Ak + Bk @ Dy @ M @ Ck]])
    ours = LoopSettings.from_discon(values).replace(
        F_FlHighPassFreq=None, F_TwrTopNotch_Ind=(), PA_Mode=2, PA_CornerFreq=100.0,
        PA_Damping=0.707, VS_ConstPower=0, F_LPFType=2)
    k_P, k_I, k_beta = gains_from_discon(values, plant.op["pitch"], plant.wind_speed)
    loop = close_loop(plant, controller(ours, k_P, k_I, k_beta))
    lam_r = np.linalg.eigvals(rosco_A)
    lam_o = np.linalg.eigvals(loop.A[0])
    lam_r = lam_r[np.abs(lam_r) > 1e-7]          # ROSCO's extra integrator of d/dt(rate)
    lam_o = lam_o[np.abs(lam_o) > 1e-7]
    assert len(lam_r) == len(lam_o)
    for lam in lam_o:
        assert np.min(np.abs(lam_r - lam)) <= 1e-9 * max(1.0, abs(lam))
    del ct


@pytest.mark.parametrize("discon", [ROSCO_FILE, RECOMMENDED], ids=["rosco", "recommended"])
def test_reduction_keeps_the_main_modes_within_0005_in_damping(discon, slopes):
    speeds = (12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 24.0)
    files = [f for v in speeds for f in _files(v)]
    full = plant_from_lin(files, tower_slopes=slopes, tolerance=0.0)
    reduced = read_plant_model(EXAMPLE / "plant_model.npz").take(
        [list(read_plant_model(EXAMPLE / "plant_model.npz").wind_speed).index(v)
         for v in speeds])
    assert reduced.n_states < full.n_states
    values = read_discon(discon)
    zeta = {}
    for name, plant in (("full", full), ("reduced", reduced)):
        k_P, k_I, k_beta = gains_from_discon(values, plant.op["pitch"], plant.wind_speed)
        loop = close_loop(plant, controller(LoopSettings.from_discon(values), k_P, k_I, k_beta,
                                            gen_speed=plant.op["gen_speed"]))
        zeta[name] = loop_modes(loop).zeta
    assert np.abs(zeta["reduced"] - zeta["full"]).max() <= 0.005, MAIN_GROUPS


def test_model_file_round_trip_and_bad_files(tmp_path, slopes):
    plant = plant_from_lin(_files(20), tower_slopes=slopes)
    path = tmp_path / "plant.npz"
    write_plant_model(plant, path, provenance={"commit": "abc"})
    back = read_plant_model(path)
    for name in ("wind_speed", "A", "B", "C", "D", "shares"):
        np.testing.assert_array_equal(getattr(back, name), getattr(plant, name))
    assert back.outputs == plant.outputs and back.op.keys() == plant.op.keys()
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(InputError, match="not a fowt-tune plant model"):
        read_plant_model(tmp_path / "junk.npz")
    with pytest.raises(InputError, match="not found"):
        read_plant_model(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", header=np.array('{"format": "x"}'))
    with pytest.raises(InputError, match="not a fowt-tune full-order plant"):
        read_plant_model(tmp_path / "other.npz")


def test_missing_tower_slopes_is_a_clear_error():
    with pytest.raises(InputError, match="NcIMURVys"):
        point_model(_files(16))
