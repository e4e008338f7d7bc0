"""ROSCO's loop closed around the full-order plant: closed-loop matrices, labelled modes and
frequency responses, batched over operating points and variants.

The controller is the project's one model of ROSCO 2.10 (:mod:`fowt_tune.core.rosco_loop`):
the generator-speed chain ``LoopSettings.speed_chain`` (low-pass, notches), the PI with its
integral of the filtered speed, the floating feedback ``k_beta·F(s)`` on the nacelle pitch
rate (``floating_chain``: ROSCO filters the nacelle IMU's rotational acceleration NcIMURAys,
avrSWAP 83, and integrates it, which is the same linear filter on its rate), the actuator
chain (ROSCO's PA filter, the turbine's actuator, the hold delay) and the torque law
(constant torque, or constant power ``k_cp·omega_f``)::

    theta'  = omega_f,                     omega_f = S(gen_speed)
    beta_c  = k_P·omega_f + k_I·theta + k_beta·F(nacelle_pitch_rate)
    beta    = P(beta_c)                    (plant input "pitch")
    tau_g   = k_cp·omega_f                 (plant input "gen_torque")

(:func:`fowt_tune.core.rosco_loop.controller`: the one controller model, without the
paper's k_tau_g, which ROSCO does not run); :func:`close_loop` connects it to a
:class:`~fowt_tune.core.full_plant.FullPlant` (sensors: its outputs ``gen_speed`` and
``nacelle_pitch_rate``), with any feedthrough of the plant solved exactly. Closed around the
2-DOF plant this gives the matrix of :func:`fowt_tune.core.rosco_loop.build_loop` (tested).

Closed-loop modes (:func:`loop_modes`) are labelled by participation: the share of group g
in closed-loop eigenvalue i is Σ_j |V_ji·W_ij|·shares_jg over the plant's states j (their
open-loop group shares), with the PI integral counted as ``rotor`` (as the 2-DOF loop's
rotor mode is its (theta, omega) pair) and the filter states as ``controller``. Each main
group (platform pitch, surge, heave, tower fore-aft, rotor) gets the oscillatory or real
mode where its share is largest, one mode per group (assigned greedily: the largest share
of any group in any mode first, then the next among the modes and groups left);
from one wind speed to the next a mode keeps its label when its eigenvalue moves less than
the gap to any other candidate (:func:`track_modes`), so close modes do not swap labels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .full_plant import DISTURBANCES, GROUPS, MAIN_GROUPS, FullPlant
from .rosco_loop import Controller, LoopModes, eigensystem
from .rosco_loop import frequency_response as _transfer_response


@dataclass
class ClosedLoop:
    """The full-order plant and ROSCO's controller in feedback, batched.

    State (plant states, then controller states). Disturbances: the plant's inputs other
    than pitch and torque (:data:`fowt_tune.core.full_plant.DISTURBANCES`: wind [m/s], wave
    elevation [m], platform surge and heave force [N] and pitch moment [N·m]); outputs:
    every plant output, then ``blade_pitch`` [rad] and ``gen_torque_command`` [N·m]
    (perturbations).

    Attributes
    ----------
    A : numpy.ndarray, shape (..., m, m)
        [1/s]
    B : numpy.ndarray, shape (..., m, len(DISTURBANCES))
        Disturbances.
    C : numpy.ndarray, shape (..., p + 2, m)
    D : numpy.ndarray, shape (..., p + 2, len(DISTURBANCES))
    outputs : tuple of str
    shares : numpy.ndarray, shape (..., m, len(LOOP_GROUPS))
        Group shares of each state: the plant's, then the controller's (its PI integral
        ``theta`` counted as ``rotor``, the other filter states as ``controller``).
    n_plant : int
        Number of plant states.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    outputs: tuple
    shares: np.ndarray
    n_plant: int

    def output(self, name) -> int:
        """Row of output ``name``.

        Parameters
        ----------
        name : str

        Returns
        -------
        int
        """
        return self.outputs.index(name)


#: Label columns of closed-loop shares: the plant groups, then the controller.
LOOP_GROUPS = GROUPS + ("controller",)


def close_loop(plant: FullPlant, ctrl: Controller) -> ClosedLoop:
    """Connect ROSCO's controller to the full-order plant (module docstring).

    Parameters
    ----------
    plant : FullPlant
        n operating points.
    ctrl : Controller
        Broadcasting against (n,) on its leading axes, e.g. shape (V, n) for V variants.

    Returns
    -------
    ClosedLoop
        Batched over the broadcast shape.
    """
    i_b, i_t = plant_index("pitch"), plant_index("gen_torque")
    i_d = [plant_index(n) for n in DISTURBANCES]
    sens = [plant.output("gen_speed"), plant.output("nacelle_pitch_rate")]
    shape = np.broadcast_shapes(ctrl.A.shape[:-2], (plant.n_points,))
    r, q = plant.n_states, ctrl.A.shape[-1]
    Ap, Bp, Cp, Dp = (np.broadcast_to(M, shape + M.shape[-2:])
                      for M in (plant.A, plant.B, plant.C, plant.D))
    Ak, Bk, Ck, Dk = (np.broadcast_to(M, shape + M.shape[-2:])
                      for M in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    Bu, Bd = Bp[..., [i_b, i_t]], Bp[..., i_d]
    Cs, Dsu, Dsd = Cp[..., sens, :], Dp[..., sens, :][..., [i_b, i_t]], \
        Dp[..., sens, :][..., i_d]
    # u = Ck·xk + Dk·s,  s = Cs·x + Dsu·u + Dsd·d  =>  u = M·(Ck·xk + Dk·Cs·x + Dk·Dsd·d)
    M = np.linalg.inv(np.eye(2) - Dk @ Dsu)
    Ux = M @ Dk @ Cs                                   # u per plant state
    Uk = M @ Ck                                        # u per controller state
    Ud = M @ Dk @ Dsd                                  # u per disturbance
    Sx = Cs + Dsu @ Ux
    Sk = Dsu @ Uk
    Sd = Dsd + Dsu @ Ud
    m = r + q
    A = np.zeros(shape + (m, m))
    A[..., :r, :r] = Ap + Bu @ Ux
    A[..., :r, r:] = Bu @ Uk
    A[..., r:, :r] = Bk @ Sx
    A[..., r:, r:] = Ak + Bk @ Sk
    B = np.zeros(shape + (m, len(i_d)))
    B[..., :r, :] = Bd + Bu @ Ud
    B[..., r:, :] = Bk @ Sd
    p = len(plant.outputs)
    Cyu, Dyu, Dyd = Cp, Dp[..., [i_b, i_t]], Dp[..., i_d]
    C = np.zeros(shape + (p + 2, m))
    D = np.zeros(shape + (p + 2, len(i_d)))
    C[..., :p, :r] = Cyu + Dyu @ Ux
    C[..., :p, r:] = Dyu @ Uk
    D[..., :p, :] = Dyd + Dyu @ Ud
    C[..., p:, :r] = Ux
    C[..., p:, r:] = Uk
    D[..., p:, :] = Ud
    shares = np.zeros(shape + (m, len(LOOP_GROUPS)))
    shares[..., :r, :len(GROUPS)] = np.broadcast_to(plant.shares, shape + plant.shares.shape[-2:])
    for k, name in enumerate(ctrl.states):     # the PI integral is the rotor mode's, as in
        group = "rotor" if name == "theta" else "controller"      # the 2-DOF loop's modes
        shares[..., r + k, LOOP_GROUPS.index(group)] = 1.0
    return ClosedLoop(A=A, B=B, C=C, D=D,
                      outputs=tuple(plant.outputs) + ("blade_pitch", "gen_torque_command"),
                      shares=shares, n_plant=r)


def plant_index(name) -> int:
    """Column of plant input ``name`` (:data:`fowt_tune.core.full_plant.INPUTS`).

    Parameters
    ----------
    name : str

    Returns
    -------
    int
    """
    from .full_plant import INPUTS

    return INPUTS.index(name)


def loop_modes(loop: ClosedLoop, labels=MAIN_GROUPS, *, track_axis=-1) -> LoopModes:
    """Closed-loop modes labelled by participation (module docstring).

    Parameters
    ----------
    loop : ClosedLoop
    labels : tuple of str
        Groups to label (each gets one mode).
    track_axis : int
        Axis of the leading shape along which wind speed increases (labels are tracked
        along it); ``None`` labels every point on its own.

    Returns
    -------
    LoopModes
    """
    lam, V, W = eigensystem(loop.A)
    part = np.abs(V * np.swapaxes(W, -1, -2))              # (..., state, mode)
    sh = np.swapaxes(part, -1, -2) @ loop.shares           # (..., mode, group)
    sh = sh / np.maximum(sh.sum(axis=-1, keepdims=True), 1e-300)
    cols = [LOOP_GROUPS.index(g) for g in labels]
    batch = lam.shape[:-1]
    upper = lam.imag >= -1e-9 * (1.0 + np.abs(lam))         # one member of each pair
    score = np.where(upper[..., None], sh[..., cols], -1.0)  # (..., mode, label)
    flat_score = score.reshape((-1,) + score.shape[-2:])
    index = greedy_assignment(flat_score).reshape(batch + (len(labels),))
    if track_axis is not None and len(batch) and batch[track_axis] > 1:
        index = track_modes(lam, score, index, axis=track_axis)
    chosen = np.take_along_axis(lam, index, axis=-1)
    nu = np.abs(chosen)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -chosen.real / nu
    share = np.take_along_axis(np.moveaxis(score, -1, -2),
                               index[..., :, None], axis=-1)[..., 0]
    return LoopModes(eigenvalues=lam, labels=tuple(labels), index=index, nu=nu, zeta=zeta,
                     share=share, max_real=lam.real.max(axis=-1), vectors=V, left=W, shares=sh)


def greedy_assignment(score):
    """One distinct mode per label, the largest share first.

    Parameters
    ----------
    score : numpy.ndarray, shape (b, m, L)
        Share of label l in mode i, for b systems (−1: not eligible).

    Returns
    -------
    numpy.ndarray of int, shape (b, L)
        The mode of each label.
    """
    score = np.array(score, float)
    b, m, n_labels = score.shape
    out = np.zeros((b, n_labels), int)
    rows = np.arange(b)
    for _ in range(n_labels):
        flat = score.reshape(b, -1).argmax(axis=1)
        mode, label = np.divmod(flat, n_labels)
        out[rows, label] = mode
        score[rows, mode, :] = -np.inf
        score[rows, :, label] = -np.inf
    return out


def track_modes(lam, score, index, *, axis=-1):
    """Keep labels continuous along ``axis`` (wind speed): no swaps between neighbours.

    Walking from the first point to the last, a label keeps the mode nearest to its
    previous eigenvalue when that mode is nearer than every other candidate mode of the
    label by a factor 2 (a clear continuation) and carries at least half the share of the
    label's best mode here; otherwise the participation assignment stands. Two labels never
    take the same mode; the labels are visited again while one moves (a label whose
    continuation was held by another label gets it once that one has moved on).

    Parameters
    ----------
    lam : numpy.ndarray (complex), shape (..., m)
    score : numpy.ndarray, shape (..., m, L)
        Label shares per mode (−1 for modes not eligible).
    index : numpy.ndarray of int, shape (..., L)
        The participation assignment.
    axis : int
        The wind-speed axis of the leading shape.

    Returns
    -------
    numpy.ndarray of int, shape (..., L)
    """
    ax = axis % (lam.ndim - 1)                   # an axis of the leading (batch) shape
    lam_ = np.moveaxis(lam, ax, 0)
    score_ = np.moveaxis(score, ax, 0)
    index_ = np.moveaxis(index, ax, 0).copy()
    n_labels = index_.shape[-1]
    for k in range(1, lam_.shape[0]):
        prev = np.take_along_axis(lam_[k - 1], index_[k - 1], axis=-1)      # (..., L)
        cur = lam_[k]
        for j in [j for _ in range(n_labels) for j in range(n_labels)]:
            dist = np.abs(cur - prev[..., j][..., None])
            dist = np.where(score_[k][..., j] >= 0, dist, np.inf)
            order = np.argsort(dist, axis=-1)
            near = order[..., 0]
            d0 = np.take_along_axis(dist, order[..., :1], -1)[..., 0]
            d1 = np.take_along_axis(dist, order[..., 1:2], -1)[..., 0]
            best = np.take_along_axis(score_[k][..., j], index_[k][..., j:j + 1], -1)[..., 0]
            s_near = np.take_along_axis(score_[k][..., j], near[..., None], -1)[..., 0]
            taken = (index_[k] == near[..., None]) & (np.arange(n_labels) != j)
            ok = (d0 * 2.0 < d1) & (s_near >= 0.5 * best) & ~taken.any(axis=-1)
            index_[k][..., j] = np.where(ok, near, index_[k][..., j])
    return np.moveaxis(index_, 0, ax)


def frequency_response(loop: ClosedLoop, w, modes: LoopModes | None = None, outputs=None):
    """Closed-loop frequency response from the disturbances to the outputs.

    :func:`fowt_tune.core.rosco_loop.frequency_response` (from the eigendecomposition,
    H(jw) = C·V·diag(1/(jw − λ))·W·B + D, the loop's own when ``modes`` are given).

    Parameters
    ----------
    loop : ClosedLoop
    w : array_like, shape (nw,)
        [rad/s]
    modes : LoopModes, optional
        Its eigendecomposition (computed if not given).
    outputs : sequence of str, optional
        Output names (default: all, in the loop's order).

    Returns
    -------
    numpy.ndarray (complex), shape (..., nw, p, len(DISTURBANCES))
        Output per unit of each disturbance (:data:`fowt_tune.core.full_plant.DISTURBANCES`).
    """
    decomposition = (None if modes is None or modes.vectors is None
                     else (modes.eigenvalues, modes.vectors, modes.left))
    rows = (list(range(len(loop.outputs))) if outputs is None
            else [loop.output(o) for o in outputs])
    return _transfer_response(loop.A, loop.B, loop.C[..., rows, :], w, loop.D[..., rows, :],
                              eigen=decomposition)


# ------------------------------------------------------- many controllers around one plant
@dataclass
class PlantResponse:
    """The open-loop frequency response of a full-order plant, computed once per point.

    Attributes
    ----------
    w : numpy.ndarray, shape (nw,)
        [rad/s]
    H : numpy.ndarray (complex), shape (n, nw, p, len(INPUTS))
        Every output per every input (:data:`fowt_tune.core.full_plant.INPUTS`), with the
        plant's feedthrough.
    outputs : tuple of str
        The plant's outputs (rows of ``H``).
    """

    w: np.ndarray
    H: np.ndarray
    outputs: tuple

    def rows(self, names):
        """Row indices of some outputs."""
        return [self.outputs.index(n) for n in names]


def plant_response(plant: FullPlant, w) -> PlantResponse:
    """C·(jwI − A)⁻¹·B + D of each operating point of a plant
    (:func:`fowt_tune.core.rosco_loop.frequency_response`).

    Parameters
    ----------
    plant : FullPlant
    w : array_like, shape (nw,)
        [rad/s]

    Returns
    -------
    PlantResponse
    """
    w = np.atleast_1d(np.asarray(w, float))
    return PlantResponse(w=w, H=_transfer_response(plant.A, plant.B, plant.C, w, plant.D),
                         outputs=tuple(plant.outputs))


def close_feedback(H, K, sensors, inputs, *, rows=None, columns=None):
    """The frequency response of a system with the feedback u += K(jw)·s closed around it.

    The system's inputs ``inputs`` (columns of H) get K times its outputs ``sensors`` (rows
    of H) added::

        H' = H + H[:, inputs]·(I − K·H[sensors, inputs])⁻¹·K·H[sensors, :]

    which is the frequency response of the closed loop (:func:`close_loop` for ROSCO's
    controller, or any static feedback such as a linearized drag) without forming or
    decomposing its matrix: for many controllers around one plant only small
    (len(inputs))² solves per frequency remain. Loops closed one after the other give the
    loop closed at once. ``rows`` and ``columns`` select the part of H' computed (the loop
    itself still reads every sensor and drives every input).

    The responses are held frequency-last, (..., p, m, nw): every entry of the small
    matrices is then a contiguous run of frequencies, and the products and solves below
    are a few elementwise operations on whole runs (numpy's matmul and solve on stacks of
    2×2 or 3×3 matrices spend their time per matrix).

    Parameters
    ----------
    H : numpy.ndarray (complex), shape (..., p, m, nw)
        The system's response (e.g. :attr:`PlantResponse.H` with chosen rows and columns,
        plus selector rows for the inputs themselves, frequency-last).
    K : numpy.ndarray (complex), shape (..., len(inputs), len(sensors), nw or 1)
        The feedback (1 on the last axis: the same at every frequency), broadcasting
        against H's leading axes.
    sensors : sequence of int
        Rows of H that K reads.
    inputs : sequence of int
        Columns of H that K drives.
    rows, columns : sequence of int, optional
        The rows and columns of H' to return (default all), in that order.

    Returns
    -------
    numpy.ndarray (complex), shape: the broadcast of H and K, (..., len(rows),
    len(columns), nw)
    """
    sensors, inputs, rows, columns = (_indexer(x) for x in (sensors, inputs, rows, columns))
    Hs = H[..., sensors, :, :]
    Hr = H[..., rows, :, :]
    Hs_c, Hr_c = Hs[..., columns, :], Hr[..., columns, :]
    M = np.eye(K.shape[-3])[:, :, None] - multiply_small(K, Hs[..., inputs, :])
    out = multiply_small(Hr[..., inputs, :], solve_small(M, multiply_small(K, Hs_c)))
    out += Hr_c
    return out


def _indexer(index):
    """A slice (a view, no copy) for None or consecutive increasing indices, else a list."""
    if index is None:
        return slice(None)
    index = [int(i) for i in index]
    if index and index == list(range(index[0], index[0] + len(index))):
        return slice(index[0], index[0] + len(index))
    return index


def multiply_small(a, b):
    """a·b for stacks of small matrices held frequency-last.

    Parameters
    ----------
    a : numpy.ndarray, shape (..., p, k, nw)
    b : numpy.ndarray, shape (..., k, m, nw)
        nw may be 1 in either (the same at every frequency).

    Returns
    -------
    numpy.ndarray, shape (..., p, m, nw)
    """
    out = a[..., :, 0, None, :] * b[..., None, 0, :, :]
    for j in range(1, a.shape[-2]):
        out += a[..., :, j, None, :] * b[..., None, j, :, :]
    return out


def solve_small(M, b):
    """x = M⁻¹·b for stacks of small matrices held frequency-last: Cramer's rule up to
    3×3, LAPACK beyond.

    Parameters
    ----------
    M : numpy.ndarray, shape (..., k, k, nw)
    b : numpy.ndarray, shape (..., k, r, nw)

    Returns
    -------
    numpy.ndarray, shape (..., k, r, nw)
    """
    k = M.shape[-2]
    m = [[M[..., i, j, None, :] for j in range(k)] for i in range(k)]     # (..., 1, nw)
    if k == 1:
        return b / m[0][0][..., None, :, :]
    if k == 2:
        (a, c), (d, e) = m
        det = a * e - c * d
        return np.stack([(e * b[..., 0, :, :] - c * b[..., 1, :, :]) / det,
                         (a * b[..., 1, :, :] - d * b[..., 0, :, :]) / det], axis=-3)
    if k == 3:
        cof = [[m[(j + 1) % 3][(i + 1) % 3] * m[(j + 2) % 3][(i + 2) % 3]
                - m[(j + 1) % 3][(i + 2) % 3] * m[(j + 2) % 3][(i + 1) % 3]
                for j in range(3)] for i in range(3)]                  # adjugate[i][j]
        det = m[0][0] * cof[0][0] + m[0][1] * cof[1][0] + m[0][2] * cof[2][0]
        return np.stack([(cof[i][0] * b[..., 0, :, :] + cof[i][1] * b[..., 1, :, :]
                          + cof[i][2] * b[..., 2, :, :]) / det for i in range(3)], axis=-3)
    shape = np.broadcast_shapes(M.shape[:-3], b.shape[:-3]) + (max(M.shape[-1], b.shape[-1]),)
    Mf = np.broadcast_to(np.moveaxis(M, -1, -3), shape + M.shape[-3:-1])
    bf = np.broadcast_to(np.moveaxis(b, -1, -3), shape + b.shape[-3:-1])
    return np.moveaxis(np.linalg.solve(Mf, bf), -3, -1)
