"""Spectral predictions (fowt_tune.tuning.predict) against a time-domain Monte-Carlo run of
the same closed loop, and the wave and drag paths of the full-order plant."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fowt_tune.core import spectra
from fowt_tune.core.full_loop import close_loop, frequency_response
from fowt_tune.inputs.plant_model import read_plant_model
from fowt_tune.readers.discon import read_discon
from fowt_tune.tuning import predict as P

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "iea15_volturnus"
ROSCO_FILE = EXAMPLE / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"


@pytest.fixture(scope="module")
def plant18():
    plant = read_plant_model(EXAMPLE / "plant_model.npz")
    return plant.take([list(plant.wind_speed).index(18.0)])


def test_spectral_std_equals_a_time_domain_run_of_the_same_loop(plant18):
    # wind only (no sea, no drag): the std from the PSD integral against the std of the
    # loop simulated in time (exact zero-order-hold discretisation) under a random-phase
    # wind of the same spectrum
    from scipy.linalg import expm

    [(_, ctrl)] = P._controllers(plant18, [read_discon(ROSCO_FILE)])
    loop = close_loop(plant18, ctrl)
    v, sigma = 18.0, spectra.ntm_sigma(18.0, 0.14)
    w = P.frequency_grid()
    S = spectra.rotationally_sampled_psd(w, v, sigma, 150.0, 120.97, 0.79)
    H = frequency_response(loop, w, outputs=("platform_pitch", "tower_base_moment"))[0, 0]
    std = np.sqrt(np.trapezoid(np.abs(H[:, :, 0]) ** 2 * S[:, None], w, axis=0))
    dt, duration = 0.1, 4 * 3600.0
    n = int(duration / dt)
    freq = np.fft.rfftfreq(n, dt) * 2 * math.pi
    amp = np.sqrt(2 * np.interp(freq, w, S, left=0.0, right=0.0) * (freq[1] - freq[0]))
    rng = np.random.default_rng(7)
    u = np.fft.irfft(0.5 * n * amp * np.exp(1j * rng.uniform(0, 2 * math.pi, len(freq))), n)
    A, B = loop.A[0, 0], loop.B[0, 0][:, 0]
    m = len(A)
    M = expm(np.block([[A, B[:, None]], [np.zeros((1, m + 1))]]) * dt)
    Ad, Bd = M[:m, :m], M[:m, m]
    C = loop.C[0, 0][[loop.output("platform_pitch"), loop.output("tower_base_moment")]]
    x = np.zeros(m)
    y = np.empty((n, 2))
    for k in range(n):
        y[k] = C @ x
        x = Ad @ x + Bd * u[k]
    sim = y[int(600 / dt):].std(axis=0)
    np.testing.assert_allclose(sim, std, rtol=0.05)


def test_wamit_excitation_and_the_linearizations_own_agree_in_the_wave_band(plant18):
    # two routes from wave elevation to platform pitch: the 2021 files' state-space
    # excitation and WAMIT's .3 through the platform-load inputs (the shipped files' fit
    # is a different one: they agree within its error, 35 %)
    [(_, ctrl)] = P._controllers(plant18, [read_discon(ROSCO_FILE)])
    loop = close_loop(plant18, ctrl)
    w = np.linspace(0.5, 1.2, 30)
    H = frequency_response(loop, w, outputs=("platform_pitch",))[0, 0][:, 0, :]
    lin_route = np.abs(H[:, 1])
    wamit_route = np.abs((H * P._wave_columns(plant18, w)).sum(axis=-1))
    assert P.has_platform_loads(plant18)
    ratio = wamit_route / lin_route
    assert np.median(ratio) == pytest.approx(1.0, abs=0.35)


def test_drag_linearization_damps_the_surge_mode(plant18):
    # zero velocity: HydroDyn's quadratic drag gives no damping; at 0.16 m/s of surge
    # velocity std its equivalent linear damping B·sqrt(8/π)·σ must raise the surge mode's
    # damping by about c/(2·m·ν) (m the surge mass of the mode, ν its frequency)
    from fowt_tune.core.full_loop import loop_modes

    [(_, ctrl)] = P._controllers(plant18, [read_discon(ROSCO_FILE)])
    base = loop_modes(close_loop(plant18, ctrl)).of("surge")
    sigma = np.array([[[0.16, 0.0, 0.0]]])
    drag = loop_modes(close_loop(P._with_drag(plant18, sigma), ctrl)).of("surge")
    c = plant18.hydro["quadratic_drag"][0, 0] * math.sqrt(8 / math.pi) * 0.16
    added = float(drag[1][0, 0] - base[1][0, 0])
    # surge mass with added mass ~ 2.7e7..3.7e7 kg at 0.056 rad/s
    assert c / (2 * 3.7e7 * 0.056) < added < c / (2 * 2.0e7 * 0.056)


def test_case_predictions_of_the_example_rank_and_run(tmp_path):
    from fowt_tune.inputs.case import load_case

    case = load_case(EXAMPLE / "case.yaml")
    table = P.case_predictions(case, [read_discon(ROSCO_FILE)], names=["rosco"],
                               wind_speeds=[14.0, 18.0])
    assert table.values["platform_pitch_std"].shape == (1, 2)
    assert table.stable.all()
    # in still water the 14 m/s surge mode grows until the drag stops it (test_surge_mode)
    assert list(table.still_water_stable[0]) == [False, True]
    assert 0.2 < table.surge_limit_cycle[0, 0] < 3.0 and table.surge_limit_cycle[0, 1] == 0
    assert any("surge limit cycle" in line or "bounds it at a surge amplitude" in line
               for line in table.notes)
    # the peak factor is Davenport's for the rotor speed's up-crossing rate over 600 s
    assert (2.3 < table.peak_factor).all() and (table.peak_factor < 3.5).all()
    frame = P.prediction_frame(table)
    assert list(frame.design) == ["rosco", "rosco"]
    assert list(frame.still_water_stable) == [False, True]
    text = P.prediction_table_text(table)
    assert "tower-base DEL [MN.m]" in text and "wind 18 m/s" in text
    assert "still water: surge limit cycle" in text


def test_kept_psds_are_the_wind_and_sea_responses_of_the_closed_loop(plant18):
    # keep_psd: the tower-base moment's PSD by disturbance against the closed loop's own
    # frequency response (no drag, so one closed loop): |H_wind|²·S_wind and |H_sea|²·S_sea,
    # and the variances the table reports are their integrals
    from fowt_tune.inputs.case import load_case

    case = load_case(EXAMPLE / "case.yaml")
    env = P.environment(case, plant18.wind_speed)
    design = read_discon(ROSCO_FILE)
    table = P.predict_plant(plant18, [design], env, drag=False, still_water=False,
                            modes=False, keep_psd=True)
    w = table.psd["w"]
    [(_, ctrl)] = P._controllers(plant18, [design])
    H = frequency_response(close_loop(plant18, ctrl), w, outputs=("tower_base_moment",))[0, 0]
    from fowt_tune.core.full_plant import DISTURBANCES

    factor = P._wave_columns(plant18, w)            # closed-loop columns: the disturbances
    sea = sum(H[:, 0, j] * factor[:, j] for j in range(len(DISTURBANCES)))
    rotor = np.asarray(plant18.op["rotor_speed"])
    wind = np.abs(H[:, 0, DISTURBANCES.index("wind")]) ** 2 * env.wind_psd(w, rotor)[0]
    kept = table.psd["tower_base_moment"]
    np.testing.assert_allclose(kept["wind"][0, 0], wind, rtol=1e-6, atol=1e-9 * wind.max())
    np.testing.assert_allclose(kept["sea"][0, 0], np.abs(sea) ** 2 * env.wave_psd(w)[0],
                               rtol=1e-6, atol=1e-9 * kept["sea"].max())
    var = np.trapezoid(kept["wind"] + kept["sea"], w, axis=-1)
    np.testing.assert_allclose(np.sqrt(var), table.values["tower_base_moment_std"], rtol=1e-12)
