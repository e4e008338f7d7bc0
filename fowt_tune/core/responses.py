"""Frequency, pole-zero, root-locus and step responses of the linear model (issue 6).

Computation only (numpy, scipy imported inside the functions); :mod:`fowt_tune.outputs.plots`
draws what these functions return, so every figure shows numbers the tests check.

State x = (theta, omega, phi, phidot), inputs u_c = (beta, tau_g), u_d = (v, w)
(docs/method.md §2), then the filter states of ROSCO's loop: every closed loop is
:func:`fowt_tune.core.rosco_loop.build_loop` (the paper's A = A0 + Bc·K0 with its settings
``LoopSettings.ideal()``).

- Waves: phi/w through the second column of Bd, coupled (from A) and decoupled (the
  paper's G_plt of eq:plt_dyn, rotor held at constant speed, k_P = k_I = 0,
  dFa/dOmega·omega neglected): G_plt(s) = (dTaw/dw / J_t)/(s² + 2·zeta·nu_plt·s + nu_plt²).
- Blade-pitch step: an open-loop pitch input beta_ol added to the feedback, entering through
  Bc[:, 0] with the closed-loop A (the paper's NMPZ section, eq4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import laws, nmpz
from .model import Gains, STATES

PHI, PHIDOT, OMEGA, THETA = STATES.index("phi"), STATES.index("phidot"), \
    STATES.index("omega"), STATES.index("theta")

# --------------------------------------------------------------------------- frequency


def damped_band(nu_plt):
    """The paper's band I_damped = [nu_plt/√2, √2·nu_plt].

    Parameters
    ----------
    nu_plt : array_like
        Natural platform pitch frequency. [rad/s]

    Returns
    -------
    lo, hi : numpy.ndarray
        Band edges. [rad/s]
    """
    nu_plt = np.asarray(nu_plt, float)
    return nu_plt / np.sqrt(2.0), nu_plt * np.sqrt(2.0)


def frequency_grid(nu_plt, n=600, decades=1.5):
    """Log-spaced angular frequencies centred on nu_plt, ``decades`` either side.

    Parameters
    ----------
    nu_plt : float
        [rad/s]
    n : int
        Number of frequencies.
    decades : float
        Half-width of the grid in decades.

    Returns
    -------
    numpy.ndarray, shape (n,)
        [rad/s]
    """
    return float(nu_plt) * np.logspace(-decades, decades, n)


def wave_response(plant, gains, omega, settings=None):
    """phi/w of the coupled closed loop: e_phi·(jωI − A)⁻¹·Bd[:, 1].

    Parameters
    ----------
    plant : Plant
    gains : Gains
        All four gains (A = A0 + Bc·K0).
    omega : array_like, shape (nw,)
        [rad/s]
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs (filters, actuator); default the paper's loop A0 + Bc·K0.

    Returns
    -------
    numpy.ndarray, complex, shape (plant.shape + (nw,))
        Platform pitch per wave input. [rad per unit of w; rad/(N·m) for dTaw/dw = 1]
    """
    from .rosco_loop import frequency_response

    loop = _loop(plant, gains, settings)
    return frequency_response(loop.A, loop.B[..., :, 2:3], loop.C[:1], omega)[..., 0, 0]


def decoupled_wave_response(plant, k_beta, omega):
    """The paper's G_plt,1,2(jω) = (dTaw/dw/J_t)/(−ω² + 2j·zeta·nu_plt·ω + nu_plt²).

    zeta is :func:`fowt_tune.core.laws.decoupled_platform_damping` at ``k_beta``
    (eq:plt_dyn_param): the rotor is held at constant speed.

    Parameters
    ----------
    plant : Plant
    k_beta : array_like
        Broadcasting with the plant. [s]
    omega : array_like, shape (nw,)
        [rad/s]

    Returns
    -------
    numpy.ndarray, complex, shape (broadcast + (nw,))
        [rad per unit of w]
    """
    zeta = np.asarray(laws.decoupled_platform_damping(plant, k_beta))[..., None]
    nu = np.asarray(plant.nu_plt)[..., None]
    s = 1j * np.asarray(omega, float)
    return (np.asarray(plant.dTaw_dw / plant.J_t)[..., None]
            / (s * s + 2.0 * zeta * nu * s + nu * nu))


@dataclass
class WaveBode:
    """Bode data of phi/w at one operating point (figure 3).

    Attributes
    ----------
    frequency : numpy.ndarray, shape (nw,)
        [rad/s]
    k_beta : numpy.ndarray, shape (nk,)
        The k_beta of each curve (0 and the tuned value). [s]
    coupled, decoupled : numpy.ndarray, complex, shape (nk, nw)
        Coupled closed loop and the paper's G_plt. [rad per unit of w]
    static_gain : float
        dTaw/dw / K_t, the decoupled response at ω = 0 (the normalisation). [rad per unit]
    zeta_decoupled : numpy.ndarray, shape (nk,)
        Formula damping of each curve. [-]
    nu_plt : float
        [rad/s]
    band : (float, float)
        I_damped. [rad/s]
    stable : numpy.ndarray of bool, shape (nk,)
        Whether the coupled closed loop of each curve is stable (an unstable loop has no
        steady response: its curve is only the transfer function's magnitude).
    """

    frequency: np.ndarray
    k_beta: np.ndarray
    coupled: np.ndarray
    decoupled: np.ndarray
    static_gain: float
    zeta_decoupled: np.ndarray
    nu_plt: float
    band: tuple
    stable: np.ndarray = None


def _loop(plant, gains, settings=None):
    """build_loop of the gains: the paper's loop (with its k_tau_g) when ``settings`` is None
    or ideal, else ROSCO's loop of ``settings`` (no k_tau_g: ROSCO does not run it)."""
    from .rosco_loop import LoopSettings, build_loop

    paper = settings is None or settings == LoopSettings.ideal()
    return build_loop(plant, gains.k_P, gains.k_I, gains.k_beta,
                      gains.k_tau_g if paper else 0.0, settings=settings)


def wave_bode(plant, gains, omega=None, k_betas=None, settings=None) -> WaveBode:
    """phi/w for k_beta = 0 and the tuned k_beta at one operating point.

    Parameters
    ----------
    plant : Plant
        One operating point (shape ()).
    gains : Gains
        Tuned gains at that point (scalars).
    omega : array_like, optional
        Frequencies [rad/s]; default :func:`frequency_grid` around nu_plt.
    k_betas : sequence of float, optional
        Default (0, tuned k_beta). [s]
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs; default the paper's loop.

    Returns
    -------
    WaveBode
    """
    nu = float(plant.nu_plt)
    omega = frequency_grid(nu) if omega is None else np.asarray(omega, float)
    ks = np.array([0.0, float(gains.k_beta)] if k_betas is None else k_betas, float)
    coupled = np.stack([wave_response(plant, gains.replace(k_beta=k), omega, settings)
                        for k in ks])
    decoupled = np.stack([decoupled_wave_response(plant, k, omega) for k in ks])
    stable = np.array([np.max(np.linalg.eigvals(_loop(plant, gains.replace(k_beta=k),
                                                      settings).A).real) < 0.0 for k in ks])
    lo, hi = damped_band(nu)
    return WaveBode(frequency=omega, k_beta=ks, coupled=coupled, decoupled=decoupled,
                    static_gain=float(plant.dTaw_dw / plant.K_t),
                    zeta_decoupled=np.asarray(laws.decoupled_platform_damping(plant, ks)),
                    nu_plt=nu, band=(float(lo), float(hi)), stable=stable)


# --------------------------------------------------------------------------- poles, zeros


@dataclass
class PoleZeroMap:
    """Closed-loop poles and blade-pitch zeros per operating point (figure 4).

    Attributes
    ----------
    poles : numpy.ndarray, complex, shape (..., 4)
        Eigenvalues of A. [rad/s]
    phi_zeros : numpy.ndarray, complex, shape (..., 2)
        Zeros of beta → phi: the origin and z of eq6b. [rad/s]
    omega_zeros : numpy.ndarray, complex, shape (..., 3)
        Zeros of beta → omega: the origin and the roots of N21/s (with k_tau_g). [rad/s]
    """

    poles: np.ndarray
    phi_zeros: np.ndarray
    omega_zeros: np.ndarray


def pole_zero_data(plant, gains, settings=None) -> PoleZeroMap:
    """Poles of the closed loop and the zeros of beta_ol → phi and beta_ol → omega.

    The pitch feedback (k_P, k_I, k_beta) does not move these zeros; k_tau_g moves the omega
    zeros (method.md §6). Zeros come from :mod:`fowt_tune.core.nmpz` (tested against
    :func:`fowt_tune.core.rosco_loop.transmission_zeros`).

    Parameters
    ----------
    plant : Plant
    gains : Gains
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs: its poles (filter poles included); default the paper's loop.
        Filters and actuator add no finite zero (at constant torque), so the zeros stay.

    Returns
    -------
    PoleZeroMap
    """
    A = _loop(plant, gains, settings).A
    poles = np.linalg.eigvals(A)
    z_phi = np.asarray(nmpz.phi_zero(plant), complex)
    origin = np.zeros(z_phi.shape, complex)
    z_om = nmpz.omega_zeros(plant, np.broadcast_to(gains.k_tau_g, plant.shape))
    return PoleZeroMap(poles=poles, phi_zeros=np.stack([origin, z_phi], axis=-1),
                       omega_zeros=np.concatenate([origin[..., None], z_om], axis=-1))


@dataclass
class RootLocus:
    """Closed-loop eigenvalues against k_beta at one operating point (figure 5).

    Attributes
    ----------
    k_beta : numpy.ndarray, shape (nk,)
        [s]
    eigenvalues : numpy.ndarray, complex, shape (nk, 4)
        [rad/s]
    platform_eigenvalue : numpy.ndarray, complex, shape (nk,)
        Platform-mode eigenvalue (Im >= 0), by modal participation. [rad/s]
    rotor_eigenvalue : numpy.ndarray, complex, shape (nk,)
        [rad/s]
    zeta_plt : numpy.ndarray, shape (nk,)
        Coupled platform damping ratio. [-]
    zeta_plt_decoupled : numpy.ndarray, shape (nk,)
        The paper's formula at each k_beta. [-]
    stable : numpy.ndarray of bool, shape (nk,)
    k_beta_tuned : float
        [s]
    stable_interval : (float, float)
        Stable k_beta interval around the tuned value (may be ±inf or NaN). [s]
    """

    k_beta: np.ndarray
    eigenvalues: np.ndarray
    platform_eigenvalue: np.ndarray
    rotor_eigenvalue: np.ndarray
    zeta_plt: np.ndarray
    zeta_plt_decoupled: np.ndarray
    stable: np.ndarray
    k_beta_tuned: float
    stable_interval: tuple


def root_locus(plant, gains, k_beta=None, n=241, settings=None, include_tuned=False) -> RootLocus:
    """Platform mode against k_beta (eig(A) on a k_beta grid, ``loop_modes``).

    Parameters
    ----------
    plant : Plant
        One operating point (shape ()).
    gains : Gains
        Scalars; ``gains.k_beta`` is the tuned value marked on the figure.
    k_beta : array_like, optional
        Grid [s]; default spans 0, the tuned value and the finite ends of the stable
        interval, with a quarter of that span added on each side.
    n : int
        Grid size of the default grid.
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs; default the paper's loop.
    include_tuned : bool
        Add ``gains.k_beta`` itself to the grid (so the locus passes through the tuned
        closed loop exactly).

    Returns
    -------
    RootLocus
    """
    from .rosco_loop import loop_modes
    from .rosco_stability import stable_k_beta_interval

    k_tuned = float(gains.k_beta)
    loop = _loop(plant, gains, settings)
    lo, hi = (float(x) for x in stable_k_beta_interval(loop, k_tuned))
    if k_beta is None:
        marks = [0.0, k_tuned] + [v for v in (lo, hi) if np.isfinite(v)]
        a, b = min(marks), max(marks)
        span = max(b - a, abs(k_tuned), 1.0)
        k_beta = np.linspace(a - 0.25 * span, b + 0.25 * span, n)
    k_beta = np.asarray(k_beta, float)
    if include_tuned:
        k_beta = np.union1d(k_beta, [k_tuned])
    modes = loop_modes(loop.with_k_beta(k_beta, k_tuned))
    return RootLocus(k_beta=k_beta, eigenvalues=modes.eigenvalues,
                     platform_eigenvalue=modes.platform_eigenvalue,
                     rotor_eigenvalue=modes.rotor_eigenvalue, zeta_plt=modes.zeta_plt,
                     zeta_plt_decoupled=np.asarray(
                         laws.decoupled_platform_damping(plant, k_beta)),
                     stable=modes.stable, k_beta_tuned=k_tuned, stable_interval=(lo, hi))


def track_branches(eigenvalues):
    """Eigenvalues re-ordered along a parameter grid so that each column is one branch.

    Row k is matched to the branches' linear extrapolation from rows k-2, k-1 by nearest
    neighbour: the closest (branch, eigenvalue) pair is assigned first, then the closest of
    the rest, and so on. A mode thus keeps its column through a crossing or a change of
    modal labels, provided the grid is fine compared with the eigenvalues' spacing.

    Parameters
    ----------
    eigenvalues : array_like, complex, shape (nk, m)
        Eigenvalues at each grid value (any order within a row). [rad/s]

    Returns
    -------
    numpy.ndarray, complex, shape (nk, m)
        Row k is a permutation of row k of the input. [rad/s]
    """
    lam = np.asarray(eigenvalues, complex)
    out = lam.copy()
    m = lam.shape[1]
    for k in range(1, lam.shape[0]):
        guess = out[k - 1] if k < 2 else 2.0 * out[k - 1] - out[k - 2]
        cost = np.abs(guess[:, None] - lam[k][None, :])
        order = np.argsort(cost, axis=None)
        free_b, free_e = np.ones(m, bool), np.ones(m, bool)
        left = m
        for flat in order:
            b, e = divmod(int(flat), m)
            if free_b[b] and free_e[e]:
                out[k, b] = lam[k, e]
                free_b[b] = free_e[e] = False
                left -= 1
                if not left:
                    break
    return out


def branch_of(branches, k_index, value):
    """Column of ``branches`` whose value at row ``k_index`` is nearest to ``value``.

    Parameters
    ----------
    branches : numpy.ndarray, complex, shape (nk, m)
        From :func:`track_branches`. [rad/s]
    k_index : int
        Grid row where the mode is identified (e.g. the tuned k_beta).
    value : complex
        The mode's eigenvalue there (e.g. the platform eigenvalue by participation). [rad/s]

    Returns
    -------
    int
    """
    return int(np.argmin(np.abs(np.asarray(branches)[k_index] - complex(value))))


# --------------------------------------------------------------------------- step


@dataclass
class StepResponse:
    """States after a blade-pitch step beta_ol = amplitude·1(t − t_step), from x = 0.

    Attributes
    ----------
    time : numpy.ndarray, shape (nt,)
        [s]
    beta_ol : numpy.ndarray
        Open-loop pitch input. [rad]
    theta, omega, phi, phidot : numpy.ndarray
        Perturbations of the integrated generator speed [rad], generator speed [rad/s],
        platform pitch [rad] and its rate [rad/s].
    t_step : float
        [s]
    amplitude : float
        [rad]
    stable : bool
        All eigenvalues of A have Re < 0.
    max_real : float
        Largest real part of the eigenvalues of A. [1/s]
    """

    time: np.ndarray
    beta_ol: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    phi: np.ndarray
    phidot: np.ndarray
    t_step: float
    amplitude: float
    stable: bool
    max_real: float = float("nan")

    def states(self):
        """(nt, 4) array in the state order (theta, omega, phi, phidot)."""
        return np.stack([self.theta, self.omega, self.phi, self.phidot], axis=-1)

    def columns(self):
        """The response as numpy columns: t [s], beta_ol [rad], theta [rad], omega [rad/s],
        phi [rad], phidot [rad/s].

        Returns
        -------
        dict of str -> numpy.ndarray
        """
        return {"t": self.time, "beta_ol": self.beta_ol, "theta": self.theta,
                "omega": self.omega, "phi": self.phi, "phidot": self.phidot}

    def frame(self):
        """The response as a pandas DataFrame (:meth:`columns`; SI)."""
        import pandas as pd

        return pd.DataFrame(self.columns())


def step_matrices(plant, gains, settings=None):
    """A (closed loop) and b (pitch-command input) of the step response, one point.

    Parameters
    ----------
    plant : Plant
        One operating point.
    gains : Gains
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs (its filters and actuator: b is ``Loop.B[:, 0]``, the additive
        command at beta_c); default the paper's loop (b = Bc[:, 0]).

    Returns
    -------
    A : numpy.ndarray, shape (m, m)
        m = 4 for the paper's loop; the plant states (theta, omega, phi, phidot) come first.
    b : numpy.ndarray, shape (m,)
    """
    loop = _loop(plant, gains, settings)
    return loop.A, loop.B[..., :, 0]


def step_response(plant, gains, duration=200.0, t_step=10.0, dt=0.05,
                  amplitude=np.radians(1.0), settings=None) -> StepResponse:
    """Time response of the linear model to a blade-pitch step at ``t_step``.

    Exact at the samples for the constant input after the step (zero-order hold: the
    matrix exponential of the augmented matrix [[A, b], [0, 0]]·dt, as
    ``scipy.signal.lsim`` does, without the seconds scipy.signal takes to import); zero
    state before the step; the time grid contains ``t_step`` exactly.

    Parameters
    ----------
    plant : Plant
        One operating point (shape ()).
    gains : Gains
        Scalars; the feedback stays active, beta_ol adds to it.
    duration : float
        End time. [s]
    t_step : float
        Step time. [s]
    dt : float
        Output sample interval. [s]
    amplitude : float
        Step height of beta_ol. [rad] (default 1 deg)
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        ROSCO's loop, where beta_ol adds to the pitch command ahead of its actuator
        (:func:`step_matrices`); default the paper's loop.

    Returns
    -------
    StepResponse
        The plant states; ``stable`` and ``max_real`` are those of the whole loop.
    """
    from scipy.linalg import expm

    if not duration > t_step >= 0.0:
        raise ValueError("need duration > t_step >= 0")
    A, b = step_matrices(plant, gains, settings)
    m = A.shape[-1]
    before = np.arange(0.0, t_step, dt)
    after = t_step + np.arange(0.0, duration - t_step + 0.5 * dt, dt)
    augmented = np.zeros((m + 1, m + 1))
    augmented[:m, :m], augmented[:m, m] = A, b
    hold = expm(augmented * dt)
    step_map, input_map = hold[:m, :m], hold[:m, m] * float(amplitude)
    x = np.zeros((after.size, m))
    for k in range(1, after.size):
        x[k] = step_map @ x[k - 1] + input_map
    X = np.concatenate([np.zeros((before.size, m)), x])
    t = np.concatenate([before, after])
    beta = np.where(t >= t_step, float(amplitude), 0.0)
    max_real = float(np.linalg.eigvals(A).real.max())
    return StepResponse(time=t, beta_ol=beta, theta=X[:, THETA], omega=X[:, OMEGA],
                        phi=X[:, PHI], phidot=X[:, PHIDOT], t_step=float(t_step),
                        amplitude=float(amplitude), stable=max_real < 0,
                        max_real=max_real)


@dataclass
class StepTheory:
    """Initial and final values of the step response, from the matrices (per unit step).

    Attributes
    ----------
    initial_rate : numpy.ndarray, shape (4,)
        dx/dt at t_step+ = b (initial value theorem: lim s·sX(s) = C·B), plant states
        (zero behind an actuator). [per rad]
    initial_acceleration : numpy.ndarray, shape (4,)
        d²x/dt² at t_step+ = A·b, plant states. [per rad]
    final_value : numpy.ndarray, shape (4,)
        −A⁻¹·b for a stable A (final value theorem), plant states; NaN otherwise. [per rad]
    stable : bool
    """

    initial_rate: np.ndarray
    initial_acceleration: np.ndarray
    final_value: np.ndarray
    stable: bool


def step_theory(plant, gains, settings=None) -> StepTheory:
    """Initial/final value theorems for a unit pitch step (one point).

    Parameters
    ----------
    plant : Plant
        One operating point.
    gains : Gains
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        ROSCO's loop (:func:`step_matrices`); default the paper's loop.

    Returns
    -------
    StepTheory
    """
    A, b = step_matrices(plant, gains, settings)
    n = len(STATES)
    stable = bool(np.linalg.eigvals(A).real.max() < 0)
    final = -np.linalg.solve(A, b)[:n] if stable else np.full(n, np.nan)
    return StepTheory(initial_rate=b[:n].copy(), initial_acceleration=(A @ b)[:n],
                      final_value=final, stable=stable)


def static_phi_no_feedback(plant):
    """Steady phi per unit pitch step with no feedback (K0 = 0); theta ramps, omega settles.

    phi_ss/beta = h_t/K_t·(dFa/dbeta − dFa/dOmega·dTa/dbeta/dTa/dOmega); its sign is
    opposite to the initial phi motion exactly when there is a phi-NMPZ (with
    dTa/dOmega, dFa/dbeta < 0).

    Returns
    -------
    numpy.ndarray
        [rad/rad]
    """
    p = plant
    return p.h_t / p.K_t * (p.dFa_dbeta - p.dFa_dOmega * p.dTa_dbeta / p.dTa_dOmega)


def nearest_point(wind_speeds, wind):
    """Index of the operating point nearest ``wind`` (first on ties).

    Parameters
    ----------
    wind_speeds : array_like
        [m/s]
    wind : float
        [m/s]

    Returns
    -------
    int
    """
    ws = np.asarray(wind_speeds, float)
    return int(np.argmin(np.abs(ws - float(wind))))


def result_gains(result, index=None) -> Gains:
    """The tuned gains of a TuningResult (all points, or one point by index).

    Parameters
    ----------
    result : TuningResult
    index : int, optional
        One operating point (all points if None).
    """
    cols = {k: np.asarray(result.columns[k], float) for k in ("k_P", "k_I", "k_beta", "k_tau_g")}
    if index is not None:
        cols = {k: v[index] for k, v in cols.items()}
    return Gains(**cols)
