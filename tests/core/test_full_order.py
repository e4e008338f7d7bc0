"""The full-order plant and ROSCO's loop around it (fowt_tune.core.full_plant, full_loop),
against the 2-DOF loop model, direct linear algebra and synthetic systems of known modes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fowt_tune.core.full_loop import close_loop, frequency_response, greedy_assignment, loop_modes
from fowt_tune.core.full_plant import (GROUPS, FullPlant, modal_truncation,
                                       real_modal_form, stack, structural_core)
from fowt_tune.core.model import state_matrices
from fowt_tune.core.plant import Plant
from fowt_tune.core.rosco_loop import LoopSettings, build_loop, controller


def _two_dof():
    """IEA-15-like 2-DOF plants at three operating points (per generator speed, N_g = 1)."""
    n = 3
    return Plant(J_r=np.full(n, 3.12e8), N_g=np.ones(n), h_t=np.full(n, 150.0),
                 J_t=np.full(n, 5.63e10), D_t=np.zeros(n), K_t=np.full(n, 2.75e9),
                 dTa_dOmega=np.array([-1.8e7, -5.0e7, -9.3e7]),
                 dTa_dV=np.array([1.6e6, 1.9e6, 2.1e6]),
                 dTa_dbeta=np.array([-9.0e7, -2.0e8, -2.9e8]),
                 dFa_dOmega=np.array([3.0e5, 1.0e5, -1.0e5]),
                 dFa_dV=np.array([1.1e5, 7.0e4, 6.0e4]),
                 dFa_dbeta=np.array([-4.0e6, -6.0e6, -7.0e6]))


def _as_full(plant: Plant) -> FullPlant:
    """The 2-DOF plant (omega, phi, phidot) as a FullPlant."""
    A0, Bc, Bd = state_matrices(plant)
    keep = [1, 2, 3]
    A = A0[..., keep, :][..., :, keep]
    n = A.shape[0]
    # inputs: wind, pitch, torque, wave elevation (none here), surge and heave force (none),
    # pitch moment (the 2-DOF plant's wave input is a pitch moment)
    B = np.concatenate([Bd[..., keep, :1], Bc[..., keep, :], np.zeros((n, 3, 3)),
                        Bd[..., keep, 1:]], axis=-1)
    n = A.shape[0]
    C = np.zeros((n, 3, 3))
    C[:, 0, 0] = 1.0                 # gen_speed
    C[:, 1, 2] = 1.0                 # nacelle pitch rate = phidot
    C[:, 2, 1] = 1.0                 # platform pitch
    shares = np.zeros((n, 3, len(GROUPS)))
    shares[:, 0, GROUPS.index("rotor")] = 1.0
    shares[:, 1:, GROUPS.index("platform_pitch")] = 1.0
    return FullPlant(wind_speed=np.array([12.0, 16.0, 20.0]), A=A, B=B, C=C,
                     D=np.zeros((n, 3, 7)),
                     outputs=("gen_speed", "nacelle_pitch_rate", "platform_pitch"),
                     shares=shares, op={"gen_speed": np.full(n, 0.7917)})


SETTINGS = {
    "ideal": LoopSettings.ideal(),
    "rosco_like": LoopSettings(F_LPFType=2, F_LPFCornerFreq=1.0081, F_LPFDamping=0.7,
                               F_NotchFreqs=(3.355,), F_NotchBetaNum=(0.0,),
                               F_NotchBetaDen=(0.25,), F_TwrTopNotch_Ind=(1,),
                               F_FlCornerFreq=(0.213, 1.0), F_FlHighPassFreq=0.01042,
                               PA_Mode=2, PA_CornerFreq=1.5708, PA_Damping=0.707),
    "everything": LoopSettings(F_LPFType=1, F_LPFCornerFreq=1.58, F_NotchFreqs=(2.0, 3.0),
                               F_NotchBetaNum=(0.01, 0.0), F_NotchBetaDen=(0.2, 0.25),
                               F_GenSpdNotch_Ind=(1,), F_TwrTopNotch_Ind=(2,),
                               F_FlCornerFreq=(0.18, 0.8), F_FlHighPassFreq=0.065, PA_Mode=1,
                               PA_CornerFreq=1.2, VS_ConstPower=1, VS_RtPwr=15e6,
                               VS_GenEff=95.756, PC_RefSpd=0.7917, actuator_bandwidth=6.0,
                               delay=True, DT=0.025),
}


@pytest.mark.parametrize("name", list(SETTINGS))
def test_controller_around_the_2dof_plant_is_the_2dof_loop(name):
    # one controller model: closing it around the 2-DOF plant gives build_loop's eigenvalues
    settings = SETTINGS[name]
    plant = _two_dof()
    k_P, k_I, k_beta = (np.array([0.6, 0.3, 0.2]), np.array([0.08, 0.06, 0.05]),
                        np.array([9.0, 9.2, 7.0]))
    ref = build_loop(plant, k_P, k_I, k_beta, settings=settings, gen_speed=np.full(3, 0.7917))
    loop = close_loop(_as_full(plant), controller(settings, k_P, k_I, k_beta,
                                                  gen_speed=np.full(3, 0.7917)))
    for a, b in zip(np.linalg.eigvals(ref.A), np.linalg.eigvals(loop.A)):
        np.testing.assert_allclose(np.sort_complex(a), np.sort_complex(b), rtol=1e-9,
                                   atol=1e-11)
    # and the same responses: wind -> phi of both loops
    w = np.array([0.05, 0.2, 0.7])
    H = frequency_response(loop, w, outputs=("platform_pitch",))[..., 0, 0]
    M = 1j * w[:, None, None] * np.eye(ref.A.shape[-1]) - ref.A[:, None]
    ref_H = (ref.C[0] @ np.linalg.solve(M, ref.B[:, None, :, 1:2]))[..., 0]
    np.testing.assert_allclose(H, ref_H, rtol=1e-8)


def test_controller_feedthrough_is_solved_exactly():
    # a plant whose sensed speed feeds through from the torque (D != 0): the loop's A
    # equals the one from explicit algebra with the loop equation solved
    plant = _as_full(_two_dof())
    plant.D[:, 0, 2] = 1e-9                      # gen_speed per N·m of torque
    settings = SETTINGS["everything"]
    ctrl = controller(settings, 0.6, 0.08, 9.0, gen_speed=0.7917)
    loop = close_loop(plant, ctrl)
    i = 1
    Ap, Bp, Cp, Dp = plant.A[i], plant.B[i], plant.C[i], plant.D[i]
    Ak, Bk, Ck, Dk = (M[()] if M.ndim == 2 else M for M in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    Bu, Cs, Dsu = Bp[:, 1:3], Cp[:2], Dp[:2, 1:3]
    E = np.linalg.inv(np.eye(2) - Dk @ Dsu)
    top = np.hstack([Ap + Bu @ E @ Dk @ Cs, Bu @ E @ Ck])
    bottom = np.hstack([Bk @ (Cs + Dsu @ E @ Dk @ Cs), Ak + Bk @ Dsu @ E @ Ck])
    np.testing.assert_allclose(loop.A[i], np.vstack([top, bottom]), rtol=1e-12, atol=1e-15)


def test_frequency_response_is_the_resolvent():
    rng = np.random.default_rng(3)
    plant = _as_full(_two_dof())
    loop = close_loop(plant, controller(SETTINGS["rosco_like"], 0.6, 0.08, 9.0))
    w = np.array([0.01, 0.21, 1.3, 3.0])
    H = frequency_response(loop, w)
    for i in range(3):
        M = 1j * w[:, None, None] * np.eye(loop.A.shape[-1]) - loop.A[i]
        direct = loop.C[i] @ np.linalg.solve(M, loop.B[i]) + loop.D[i]
        np.testing.assert_allclose(H[i], direct, rtol=1e-9, atol=1e-14)
    del rng


def _modal_system(modes, weights, n_in=2, n_out=3, seed=0):
    """A block-diagonal system with the given eigenvalues and input/output weights per mode,
    scrambled by a random similarity (so nothing is diagonal to start with)."""
    rng = np.random.default_rng(seed)
    blocks, B, C = [], [], []
    for lam, wt in zip(modes, weights):
        if lam.imag:
            blk = np.array([[lam.real, lam.imag], [-lam.imag, lam.real]])
        else:
            blk = np.array([[lam.real]])
        blocks.append(blk)
        B.append(wt * rng.standard_normal((blk.shape[0], n_in)))
        C.append(wt * rng.standard_normal((n_out, blk.shape[0])))
    from scipy.linalg import block_diag

    A = block_diag(*blocks)
    B, C = np.vstack(B), np.hstack(C)
    T = rng.standard_normal(A.shape) + 3 * np.eye(len(A))
    Ti = np.linalg.inv(T)
    return T @ A @ Ti, T @ B, C @ Ti, np.zeros((n_out, n_in))


def test_modal_truncation_keeps_significant_modes_exactly_and_the_dc_gain():
    modes = [-0.02 + 0.2j, -0.3 + 1.5j, -5.0 + 0j, -0.1 + 0.05j, -8.0 + 20.0j, -2.0 + 0j]
    weights = [1.0, 0.5, 1e-4, 0.8, 1e-5, 1e-4]
    A, B, C, D = _modal_system(modes, weights)
    desc = ["HD state"] * A.shape[0]
    Ar, Br, Cr, Dr, shares, kept = modal_truncation(A, B, C, D, desc, tolerance=1e-2,
                                                    keep_groups=())
    kept_lam = sorted(abs(l) for l, _ in kept)
    expected = sorted(abs(m) for m, w in zip(modes, weights) if w > 1e-2)
    np.testing.assert_allclose(kept_lam, expected, rtol=1e-9)
    np.testing.assert_allclose(-Cr @ np.linalg.solve(Ar, Br) + Dr,
                               -C @ np.linalg.solve(A, B) + D, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(shares.sum(axis=1), 1.0)
    # a dropped mode whose group must be kept stays
    Ar2, *_ , kept2 = modal_truncation(A, B, C, D, ["ED Platform pitch tilt rotation DOF"]
                                       * A.shape[0], tolerance=1e-2)
    assert Ar2.shape == A.shape


def test_real_modal_form_is_a_similarity_with_block_diagonal_a():
    A, B, C, _ = _modal_system([-0.05 + 0.3j, -1.0 + 0j, -0.2 + 2.0j], [1, 1, 1], seed=5)
    Am, Bm, Cm, shares, blocks, Ti = real_modal_form(A, B, C, ["ED x"] * len(A))
    assert [z for _, z in blocks] == [2, 1, 2]          # slowest first: |0.304|, |1|, |2.01|
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(Am)),
                               np.sort_complex(np.linalg.eigvals(A)), rtol=1e-10)
    w = 0.7
    direct = C @ np.linalg.solve(1j * w * np.eye(len(A)) - A, B)
    modal = Cm @ np.linalg.solve(1j * w * np.eye(len(A)) - Am, Bm)
    np.testing.assert_allclose(modal, direct, rtol=1e-10)
    # an initial state evolves the same in both coordinates: C·exp(At)·x0 = Cm·exp(Am t)·Ti·x0
    from scipy.linalg import expm

    x0 = np.arange(1.0, len(A) + 1)
    np.testing.assert_allclose(Cm @ expm(Am * 3.0) @ (Ti @ x0), C @ expm(A * 3.0) @ x0,
                               rtol=1e-9)


def test_structural_core_drops_exactly_what_no_response_sees():
    A = np.array([[-1.0, 0.5, 0.0, 0.0], [0.0, -2.0, 0.0, 0.0], [0.3, 0.0, -3.0, 0.0],
                  [0.0, 0.0, 0.0, -4.0]])
    B = np.array([[1.0], [0.0], [0.0], [1.0]])
    C = np.array([[1.0, 0.0, 0.0, 0.0]])
    # state 1 is not reached from the input, state 2 is seen by no output, state 3 neither
    assert list(structural_core(A, B, C)) == [0]


def test_greedy_assignment_gives_distinct_modes_largest_share_first():
    score = np.array([[[0.9, 0.8], [0.7, 0.1], [0.1, 0.3]]])
    # label 0 takes mode 0 (0.9); label 1 then takes mode 2 (0.3), not the taken mode 0
    assert greedy_assignment(score).tolist() == [[0, 2]]


def test_labels_follow_their_modes_where_two_cross():
    # two oscillatory modes of a "platform" and a "surge" group whose frequencies cross as
    # the wind speed index grows: the labels follow the continuous branches
    n = 7
    nu_p = np.linspace(0.30, 0.10, n)               # platform: falls
    nu_s = np.full(n, 0.20)                         # surge: constant, crossed at k = 3
    A = np.zeros((n, 4, 4))
    for k in range(n):
        for j, (nu, z) in enumerate(((nu_p[k], 0.2), (nu_s[k], 0.05))):
            s, o = -z * nu, nu * math.sqrt(1 - z * z)
            A[k, 2 * j:2 * j + 2, 2 * j:2 * j + 2] = [[s, o], [-o, s]]
    shares = np.zeros((n, 4, len(GROUPS)))
    shares[:, :2, GROUPS.index("platform_pitch")] = 0.6
    shares[:, :2, GROUPS.index("surge")] = 0.4      # both groups in both modes: mixed
    shares[:, 2:, GROUPS.index("surge")] = 0.55
    shares[:, 2:, GROUPS.index("platform_pitch")] = 0.45
    plant = FullPlant(wind_speed=np.arange(n, dtype=float) + 10, A=A, B=np.zeros((n, 4, 7)),
                      C=np.zeros((n, 2, 4)), D=np.zeros((n, 2, 7)),
                      outputs=("gen_speed", "nacelle_pitch_rate"), shares=shares)
    loop = close_loop(plant, controller(LoopSettings.ideal(), 0.0, 0.0, 0.0))
    modes = loop_modes(loop, labels=("platform_pitch", "surge"))
    nu, zeta = modes.of("platform_pitch")
    np.testing.assert_allclose(nu, nu_p, rtol=1e-9)
    np.testing.assert_allclose(zeta, 0.2, rtol=1e-9)
    np.testing.assert_allclose(modes.of("surge")[0], nu_s, rtol=1e-9)


def test_a_label_gets_its_continuation_back_when_another_label_moves_off_it():
    # mode A continues the platform label, but at the second point the participation
    # assignment hands A to the second label (its share there is the largest) and the
    # platform label to B; the second label then follows its own branch R and the platform
    # label must take A back (ROSCO's file on the example's plant at 19 -> 20 m/s did swap,
    # with the rotor label in the second role)
    modes_ = {"A": (0.14, 0.3), "R": (0.125, 0.9), "B": (0.29, 0.2)}
    shares_ = [{"A": (0.5, 0.3), "R": (0.05, 0.6), "B": (0.2, 0.1)},
               {"A": (0.31, 0.33), "R": (0.05, 0.32), "B": (0.29, 0.1)}]
    n = len(shares_)
    A = np.zeros((n, 6, 6))
    shares = np.zeros((n, 6, len(GROUPS)))
    for k in range(n):
        for j, name in enumerate(modes_):
            nu, z = modes_[name]
            nu *= 1.0 + 0.01 * k
            sig, om = -z * nu, nu * math.sqrt(1 - z * z)
            A[k, 2 * j:2 * j + 2, 2 * j:2 * j + 2] = [[sig, om], [-om, sig]]
            p_, r_ = shares_[k][name]
            shares[k, 2 * j:2 * j + 2, GROUPS.index("platform_pitch")] = p_
            shares[k, 2 * j:2 * j + 2, GROUPS.index("surge")] = r_
            shares[k, 2 * j:2 * j + 2, GROUPS.index("other")] = 1.0 - p_ - r_
    plant = FullPlant(wind_speed=np.arange(n, dtype=float) + 19, A=A, B=np.zeros((n, 6, 7)),
                      C=np.zeros((n, 2, 6)), D=np.zeros((n, 2, 7)),
                      outputs=("gen_speed", "nacelle_pitch_rate"), shares=shares)
    loop = close_loop(plant, controller(LoopSettings.ideal(), 0.0, 0.0, 0.0))
    modes = loop_modes(loop, labels=("platform_pitch", "surge"))
    np.testing.assert_allclose(modes.of("platform_pitch")[0], [0.14, 0.1414], rtol=1e-9)
    np.testing.assert_allclose(modes.of("surge")[0], [0.125, 0.12625], rtol=1e-9)


def test_example_platform_label_is_continuous_above_rated():
    from pathlib import Path

    from fowt_tune.inputs.plant_model import read_plant_model
    from fowt_tune.readers.discon import read_discon
    from fowt_tune.tuning.predict import _controllers

    example = Path(__file__).resolve().parents[2] / "examples" / "iea15_volturnus"
    plant = read_plant_model(example / "plant_model.npz")
    plant = plant.take(np.flatnonzero(plant.wind_speed >= 11.0))
    [(_, ctrl)] = _controllers(plant, [read_discon(
        example / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN")])
    nu, _ = loop_modes(close_loop(plant, ctrl)).of("platform_pitch")
    step = np.abs(np.diff(nu[0])) / nu[0, :-1]
    assert step.max() < 0.12          # 0.143..0.161..0.120 rad/s; the swap jumped 0.135->0.289


def test_stack_pads_with_inert_states():
    a = (np.array([[-1.0]]), np.ones((1, 7)), np.ones((2, 1)), np.zeros((2, 7)),
         np.eye(1, len(GROUPS)))
    b = (-np.eye(3), np.ones((3, 7)), np.ones((2, 3)), np.zeros((2, 7)),
         np.tile(np.eye(1, len(GROUPS)), (3, 1)))
    plant = stack([a, b], [10.0, 12.0], ("gen_speed", "nacelle_pitch_rate"))
    assert plant.A.shape == (2, 3, 3)
    assert plant.shares[0, 1:, GROUPS.index("pad")].tolist() == [1.0, 1.0]
    w = 0.3
    H = plant.C[0] @ np.linalg.solve(1j * w * np.eye(3) - plant.A[0], plant.B[0])
    np.testing.assert_allclose(H, a[2] @ np.linalg.solve(1j * w - a[0], a[1]))


def test_pitch_command_input_is_python_controls_feedback_at_the_plant_input():
    # an additive pitch command c at the plant input: python-control's positive feedback of
    # the plant (inputs pitch, torque; sensors gen_speed, nacelle rate) with ROSCO's
    # controller gives the same response c -> platform pitch, blade pitch; with a sensor
    # feedthrough from the pitch, so the loop equation is solved
    import control

    from benchmarks.bench_plant_proof import pitch_command_input

    plant = _as_full(_two_dof())
    plant.D[:, 1, 1] = 0.02                      # nacelle rate per rad of pitch
    ctrl = controller(SETTINGS["everything"], 0.6, 0.08, 9.0, gen_speed=0.7917)
    loop = close_loop(plant, ctrl)
    b, d = pitch_command_input(plant, ctrl)
    w = np.array([0.03, 0.2, 1.1])
    rows = [loop.output("platform_pitch"), loop.output("blade_pitch")]
    for i in range(3):
        M = 1j * w[:, None, None] * np.eye(loop.A.shape[-1]) - loop.A[i]
        ours = (loop.C[i][rows] @ np.linalg.solve(M, b[i][:, None]))[..., 0] + d[i][rows]
        Ap, Bp, Cp, Dp = plant.A[i], plant.B[i][:, 1:3], plant.C[i], plant.D[i][:, 1:3]
        Ak, Bk, Ck, Dk = (M_[()] if M_.ndim == 2 else M_ for M_ in (ctrl.A, ctrl.B, ctrl.C,
                                                                       ctrl.D))
        sys_k = control.ss(Ak, Bk, Ck, Dk)
        # the plant inputs u = c + K·P·u = (I - K·P)^-1·c, then phi = Cp[2]·x + Dp[2]·u
        u_of_c = control.feedback(control.ss(np.zeros((0, 0)), np.zeros((0, 2)),
                                             np.zeros((2, 0)), np.eye(2)),
                                  sys_k * control.ss(Ap, Bp, Cp[:2], Dp[:2]), sign=1)
        phi = control.series(u_of_c, control.ss(Ap, Bp, Cp[2:3], Dp[2:3]))
        H_phi = np.array([phi(1j * wk)[0, 0] for wk in w])
        H_beta = np.array([u_of_c(1j * wk)[0, 0] for wk in w])
        np.testing.assert_allclose(ours[:, 0], H_phi, rtol=1e-8)
        np.testing.assert_allclose(ours[:, 1], H_beta, rtol=1e-8)
