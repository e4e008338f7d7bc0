"""What a DISCON.IN is predicted to fly on a case, per above-rated wind speed (issue 32 item 2).

:func:`predict` takes the DISCON values (ROSCO names; a template's with a design's patched in)
and returns, per above-rated operating point of the case, the statistics the ``optimize``
objective and constraints are made of. Everything comes from the one loop model
(:func:`fowt_tune.core.rosco_loop.build_loop` with :meth:`LoopSettings.from_discon` and
:func:`~fowt_tune.core.rosco_loop.gains_from_discon`) and the spectra and statistics of
:mod:`fowt_tune.core.spectra` (engineer ``plant``'s, issue 31):

- **Turbulence**: the rotor-effective wind of the IEC normal turbulence model (Kaimal, the
  case's hub height and rotor radius, disc-averaged IEC coherence) drives the closed loop's
  wind input; outputs platform pitch phi, rotor speed, blade pitch beta (after ROSCO's
  actuator filter) and the tower-base fore-aft moment. The responses are Gaussian:
  std = sqrt(m0), pitch travel = E|beta'|, the expected maximum rotor speed over
  :data:`DURATION` (Davenport's peak factor) above the operating speed, the tower-base DEL
  (Dirlik, m = 3 and 4, :data:`DURATION` referred to 1 Hz).
- **Waves** (optional, :class:`Sea`): the JONSWAP sea of each wind speed (Hs, Tp, gamma)
  through the WAMIT first-order pitch excitation, |X5(w)|²·S_eta(w), on the loop's wave
  input (the platform pitch moment), uncorrelated with the wind: the output spectra add.
- **Tower-base moment (2-DOF loop)**: the rigid tower and RNA of
  :mod:`fowt_tune.simulate.model` linearised, M = (h_t − z_b)·dFa + Σ_i m_i·(z_i − z_b)·
  (g·phi − z_i·phi'') with dFa = dFa/dV·(v − h_t·phi') + dFa/dbeta·beta + dFa/dOmega·omega and
  phi'' the closed loop's own (:class:`Structure`; without it, thrust × h_t alone). The 2-DOF
  plant has no tower flexibility or surge. The full-order plant of issue 31 replaces the
  loop's plant where a case has ``.lin`` files (the same statistics).
- **Speed-loop robustness**: the input sensitivity of the speed PI with every other loop of
  ROSCO's (floating feedback, torque law, filters, actuator) closed,
  S(jw) = 1/(1 + L(jw)) = 1 + K_PI·(jwI − A)⁻¹·b with A the full closed loop, b the column of
  an additive pitch command and K_PI the PI's row (k_P on the filtered speed, k_I on its
  integral); Ms = max_w |S(jw)| (:func:`speed_loop_sensitivity`).
- **Mean power** (:func:`mean_power`): quasi-steady over the Gaussian rotor-effective wind
  v ~ N(U, sigma_v²) (sigma_v the std of the same wind spectrum),
  P(v) = min(P_rated, eta·½·rho·π·R²·v³·Cp(lambda(v), max(PC_FinePit, PS_BldPitchMin(v)))),
  lambda(v) = min(VS_TSRopt, Omega_rated·R/v): above rated the speed loop holds rated power
  wherever the pitch is free, and the peak-shaving floor (PS_Mode 1, interpolated as ROSCO
  does) costs the power the rotor cannot make with its pitch held above the optimum. A linear
  model has no mean-power effect of its own (constant torque above rated: mean power =
  rated torque × mean speed); this is the part that changes between tunings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Length of the statistics (the flights' 100–700 s window). [s]
DURATION = 600.0
#: Gauss–Hermite nodes of the mean-power expectation over the wind distribution. [-]
POWER_NODES = 32
#: Default frequency grid: from one cycle in DURATION to above the speed filters. [rad/s]
FREQUENCIES = np.geomspace(2.0 * math.pi / DURATION, 8.0, 240)

#: Gravity. [m/s²]
GRAVITY = 9.80665
#: Largest eigenvector-matrix condition number for the modal frequency response. [-]
MODAL_CONDITION_LIMIT = 1e8

#: The statistics :func:`predict` returns (arrays over the above-rated points) and units.
PREDICTED = {
    "stable": "-", "max_real": "1/s", "ms": "-",
    "platform_pitch_std": "rad", "rotor_speed_std": "rad/s", "blade_pitch_std": "rad",
    "tower_moment_std": "N·m", "pitch_travel_rate": "rad/s", "tower_del_m3": "N·m",
    "tower_del_m4": "N·m", "rotor_speed_max": "rad/s", "mean_power": "W",
}


@dataclass(frozen=True)
class Structure:
    """Rigid tower and RNA for the tower-base moment (heights above the pitch axis, SI).

    Attributes
    ----------
    tower_base_height : float
        z_b. [m]
    rna_mass : float
        At the hub. [kg]
    tower_mass : float
        [kg]
    tower_cm_height : float
        [m]
    """

    tower_base_height: float = 0.0
    rna_mass: float = 0.0
    tower_mass: float = 0.0
    tower_cm_height: float = 0.0


@dataclass(frozen=True)
class Sea:
    """The sea states and the platform's first-order pitch excitation.

    Attributes
    ----------
    wind_speed : tuple of float
        Wind speeds of the table (Hs, Tp interpolated linearly between them). [m/s]
    hs, tp : tuple of float
        Significant wave height [m] and peak period [s] at those wind speeds.
    omega : numpy.ndarray
        Frequencies of the excitation. [rad/s]
    moment : numpy.ndarray
        |pitch moment| per unit wave amplitude (rho·g·ULEN³·|X̄5|). [N·m/m]
    gamma : float
        JONSWAP peak enhancement. [-]
    """

    wind_speed: tuple
    hs: tuple
    tp: tuple
    omega: np.ndarray
    moment: np.ndarray
    gamma: float = 3.3


@dataclass
class PredictionContext:
    """The case's above-rated points and environment, built once (picklable for workers).

    Attributes
    ----------
    wind_speed, pitch, rotor_speed : numpy.ndarray, shape (n,)
        Above-rated operating points. [m/s], [rad], [rad/s]
    plant : fowt_tune.core.plant.Plant
        Shape (n,).
    gearbox_ratio : float
        [-]
    w : numpy.ndarray, shape (nw,)
        Frequency grid. [rad/s]
    wind_psd : numpy.ndarray, shape (n, nw)
        Rotor-effective wind spectrum. [m²/s²/(rad/s)]
    wind_sigma : numpy.ndarray, shape (n,)
        Its std over ``w``. [m/s]
    wave_psd : numpy.ndarray, shape (n, nw)
        Spectrum of the wave pitch moment (zeros without a sea). [(N·m)²/(rad/s)]
    structure : Structure
    turbulence : str
        IEC category.
    power : dict
        Mean-power model data: nodes ``v`` (n, q) [m/s], ``weights`` (n, q), ``tsr`` (n, q),
        ``rated_power`` [W], ``eta`` [-], ``rho_area`` [kg/m], ``spline`` (Cp(pitch, tsr)),
        or None without a rotor performance file.
    """

    wind_speed: np.ndarray
    pitch: np.ndarray
    rotor_speed: np.ndarray
    plant: object
    gearbox_ratio: float
    w: np.ndarray
    wind_psd: np.ndarray
    wind_sigma: np.ndarray
    turbulence: str
    power: dict | None
    wave_psd: np.ndarray | None = None
    structure: Structure = Structure()


def prediction_context(case, inputs=None, *, turbulence="B", w=None, sea=None,
                       structure=None) -> PredictionContext:
    """The context of :func:`predict` for a case.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
        Already built inputs of the case (variant 0 is used).
    turbulence : str
        IEC turbulence category (A+, A, B, C).
    w : array_like, optional
        Frequency grid (default :data:`FREQUENCIES`). [rad/s]
    sea : Sea, optional
        Waves (default none).
    structure : Structure, optional
        Tower and RNA (default: thrust × hub height).

    Returns
    -------
    PredictionContext
    """
    from ..core.spectra import (TURBULENCE_CATEGORIES, jonswap_spectrum, ntm_sigma,
                                psd_moments, rotor_wind_psd)
    from ..inputs.errors import InputError
    from .inputs import analysis_inputs

    if inputs is None:
        inputs = analysis_inputs(case)
    above = np.asarray(inputs.above[0], bool)
    if not above.any():
        raise InputError("the case has no above-rated operating point to optimise")
    points = inputs.points[0]
    plant = inputs.plant.take(0).take(above)
    t = case.turbine
    if not t.rotor_radius:
        raise InputError("turbine.rotor_radius is needed for the rotor-effective wind",
                         field="turbine.rotor_radius")
    u = np.asarray(points.wind_speed, float)[above]
    rotor_speed = (np.asarray(points.rotor_speed, float)[above]
                   if getattr(points, "rotor_speed", None) is not None
                   else np.full(len(u), float(t.rated_rotor_speed)))
    rotor_speed = np.where(np.isfinite(rotor_speed), rotor_speed, float(t.rated_rotor_speed))
    w = FREQUENCIES if w is None else np.asarray(w, float)
    sigma = ntm_sigma(u, TURBULENCE_CATEGORIES[turbulence])
    psd = np.stack([rotor_wind_psd(w, ui, si, float(t.hub_height), float(t.rotor_radius))
                    for ui, si in zip(u, sigma)])
    m0 = psd_moments(psd, w)[0]
    wave = np.zeros_like(psd)
    if sea is not None:
        hs = np.interp(u, sea.wind_speed, sea.hs)
        tp = np.interp(u, sea.wind_speed, sea.tp)
        gain = np.interp(w, sea.omega, sea.moment, left=0.0, right=0.0) ** 2
        wave = np.stack([jonswap_spectrum(w, h, p, sea.gamma) * gain for h, p in zip(hs, tp)])
    return PredictionContext(
        wind_speed=u, pitch=np.asarray(points.pitch, float)[above], rotor_speed=rotor_speed,
        plant=plant, gearbox_ratio=float(t.gearbox_ratio), w=w, wind_psd=psd,
        wind_sigma=np.sqrt(m0), turbulence=turbulence,
        power=_power_model(case, u, np.sqrt(m0)), wave_psd=wave,
        structure=structure or Structure())


def _power_model(case, u, sigma_v):
    perf = getattr(case, "performance_file", None)
    if perf is None:
        return None
    from ..readers.cp_surface import read_cp_surface
    from ..aero.rotor import optimal_tsr, surface_spline

    t = case.turbine
    surface = read_cp_surface(perf)
    x, wq = np.polynomial.hermite_e.hermegauss(POWER_NODES)
    v = np.maximum(u[:, None] + sigma_v[:, None] * x[None, :], 0.1)
    tsr_opt = optimal_tsr(surface, float(t.min_pitch))
    tsr = np.minimum(tsr_opt, float(t.rated_rotor_speed) * float(t.rotor_radius) / v)
    return {"v": v, "weights": np.broadcast_to(wq / wq.sum(), v.shape).copy(), "tsr": tsr,
            "rated_power": float(t.rated_power), "eta": float(t.generator_efficiency),
            "rho_area": 0.5 * float(t.air_density) * math.pi * float(t.rotor_radius) ** 2,
            "spline": surface_spline(surface, surface.cp),
            "tsr_range": (float(surface.tsr[0]), float(surface.tsr[-1])),
            "pitch_range": (float(surface.pitch[0]), float(surface.pitch[-1])),
            "fine_pitch": float(t.min_pitch)}


def pitch_floor(values, wind_speed):
    """The minimum pitch ROSCO applies at a wind speed: PC_FinePit, or the peak-shaving table.

    Parameters
    ----------
    values : mapping
        DISCON values: PS_Mode, PS_WindSpeeds [m/s], PS_BldPitchMin [rad], PC_FinePit [rad].
    wind_speed : array_like
        [m/s]

    Returns
    -------
    numpy.ndarray
        [rad]
    """
    g = values.get
    v = np.asarray(wind_speed, float)
    fine = float(g("PC_FinePit", 0.0) or 0.0)
    if int(g("PS_Mode", 0) or 0) > 0 and g("PS_WindSpeeds") is not None:
        table = np.interp(v, np.atleast_1d(np.asarray(g("PS_WindSpeeds"), float)),
                          np.atleast_1d(np.asarray(g("PS_BldPitchMin"), float)))
        return np.maximum(table, fine)
    return np.full(v.shape, fine)


def mean_power(context, values):
    """Quasi-steady mean electrical power per above-rated point (module docstring).

    Parameters
    ----------
    context : PredictionContext
    values : mapping
        DISCON values.

    Returns
    -------
    numpy.ndarray, shape (n,)
        [W]; NaN without a rotor performance file.
    """
    p = context.power
    if p is None:
        return np.full(len(context.wind_speed), np.nan)
    beta = np.maximum(pitch_floor(values, p["v"]), p["fine_pitch"])
    beta = np.clip(beta, *p["pitch_range"])
    cp = p["spline"].ev(beta, np.clip(p["tsr"], *p["tsr_range"]))
    power = np.minimum(p["rated_power"], p["eta"] * p["rho_area"] * p["v"] ** 3 * cp)
    return np.sum(power * p["weights"], axis=-1)


def mean_absolute_rate(m2):
    """E|x'| of a zero-mean Gaussian process, sqrt(2/π)·std(x'), std(x')² = (2π)²·m2.

    Parameters
    ----------
    m2 : array_like
        Second spectral moment in Hz (:func:`fowt_tune.core.spectra.psd_moments`).
        [unit²·Hz²]

    Returns
    -------
    numpy.ndarray
        [unit/s]
    """
    return math.sqrt(2.0 / math.pi) * 2.0 * math.pi * np.sqrt(np.asarray(m2, float))


def _rows(loop, settings, plant, k_P, k_I, k_beta, gearbox_ratio, structure):
    """Output rows (phi, rotor speed, beta, tower-base moment) over the loop's states, their
    feed-through D (n, 4, 2) from (wind, wave), and the speed PI's row K_PI."""
    A = loop.A
    n, m = A.shape[0], A.shape[-1]
    e = np.eye(m)
    wf = A[:, 0, :]                                       # theta' = omega_f
    k_pi = k_P[:, None] * wf + k_I[:, None] * e[0]
    beta_c = k_pi + k_beta[:, None] * loop.c_k
    act = settings.actuator_chain()
    beta = act.d * beta_c
    if act.n:
        beta[:, m - act.n:] += act.c
    h = plant.h_t[:, None]
    s = structure
    arm = h - s.tower_base_height
    thrust = (plant.dFa_dV[:, None] * (-h * e[3]) + plant.dFa_dbeta[:, None] * beta
              + plant.dFa_dOmega[:, None] * e[1])
    moment = arm * thrust
    D = np.zeros((n, 4, 2))
    D[:, 3, 0] = arm[:, 0] * plant.dFa_dV
    for mass, z in ((s.rna_mass, h), (s.tower_mass, s.tower_cm_height)):
        if mass:
            lever = mass * (z - s.tower_base_height)            # (g·phi − z·phi'')
            moment = moment + lever * (GRAVITY * e[2] - z * A[:, 3, :])
            D[:, 3, :] -= (lever * z) * loop.B[:, 3, 1:]
    C = np.stack([np.broadcast_to(e[2], (n, m)), np.broadcast_to(e[1] / gearbox_ratio, (n, m)),
                  beta, moment], axis=1)              # (n, 4, m)
    return C, D, k_pi


def speed_loop_sensitivity(A, b, k_pi, w):
    """|S(jw)| of the speed PI's loop with every other loop closed (module docstring).

    Parameters
    ----------
    A : numpy.ndarray, shape (n, m, m)
        Closed loop. [1/s]
    b : numpy.ndarray, shape (n, m)
        Column of an additive pitch command. [1/s per rad]
    k_pi : numpy.ndarray, shape (n, m)
        The PI's row of the pitch command. [rad per state unit]
    w : array_like, shape (nw,)
        [rad/s]

    Returns
    -------
    numpy.ndarray, shape (n, nw)
        [-]
    """
    return _sensitivity(_solve(A, b[..., None], w, left=k_pi[:, None, :])[0])


def _solve(A, rhs, w, left=None):
    """(jwI − A)⁻¹·rhs for A (n, m, m), rhs (n, m, k): shape (n, nw, m, k); or, with ``left``
    (n, p, m), left·(jwI − A)⁻¹·rhs of shape (n, nw, p, k). Also returns eig(A) (n, m).

    Modal: A = V·diag(lambda)·V⁻¹ once per point, then every frequency is elementwise
    (20-40x faster than a solve per frequency); a point whose eigenvector matrix is
    ill-conditioned (near-defective A) is solved frequency by frequency instead."""
    w = np.asarray(w, float)
    lam, V = np.linalg.eig(A)
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(V)
    good = np.isfinite(cond) & (cond < MODAL_CONDITION_LIMIT)
    left_v = V if left is None else left @ V
    right = np.linalg.solve(np.where(good[:, None, None], V, np.eye(A.shape[-1])),
                            rhs.astype(complex))
    resolvent = 1.0 / (1j * w[None, :, None] - lam[:, None, :])          # (n, nw, m)
    out = (left_v[:, None] * resolvent[:, :, None, :]) @ right[:, None]   # (n, nw, p, k)
    for i in np.where(~good)[0]:
        M = 1j * w[:, None, None] * np.eye(A.shape[-1]) - A[i]
        x = np.linalg.solve(M, np.broadcast_to(rhs[i], (len(w),) + rhs.shape[1:])
                            .astype(complex))
        out[i] = x if left is None else left[i] @ x
    return out, lam


def _sensitivity(response):
    """|1 + K_PI·(jwI − A)⁻¹·b| over (n, nw) from that product's (n, nw, 1, 1) values."""
    return np.abs(1.0 + response[..., 0, 0])


def predict(context, values) -> dict:
    """Predicted statistics of a DISCON mapping at the context's points (module docstring).

    Parameters
    ----------
    context : PredictionContext
    values : mapping
        DISCON values by ROSCO name (``.get(name, default)``).

    Returns
    -------
    dict of str -> numpy.ndarray, shape (n,)
        The keys of :data:`PREDICTED` (units there); the statistics are NaN where the loop is
        unstable.
    """
    from ..core.rosco_loop import LoopSettings, build_loop, gains_from_discon
    from ..core.spectra import dirlik_del, expected_maximum, psd_moments

    c = context
    settings = LoopSettings.from_discon(values)
    k_P, k_I, k_beta = gains_from_discon(values, c.pitch, c.wind_speed)
    loop = build_loop(c.plant, k_P, k_I, k_beta, settings=settings,
                      gen_speed=c.rotor_speed * c.gearbox_ratio)
    C, D, k_pi = _rows(loop, settings, c.plant, np.asarray(k_P, float),
                       np.asarray(k_I, float), np.asarray(k_beta, float), c.gearbox_ratio,
                       c.structure)
    rows = np.concatenate([C, k_pi[:, None, :]], axis=1)                  # outputs, K_PI
    X, lam = _solve(loop.A, np.stack([loop.B[:, :, 1], loop.B[:, :, 2], loop.B[:, :, 0]],
                                     axis=-1), c.w, left=rows)   # wind, wave, pitch command
    max_real = lam.real.max(axis=-1)
    stable = max_real < 0.0
    H = X[:, :, :4, :2] + D[:, None]                                      # (n, nw, 4, 2)
    sens = _sensitivity(X[:, :, 4:, 2:])
    psd = np.abs(H[..., 0]) ** 2 * c.wind_psd[:, :, None]                 # (n, nw, 4)
    if c.wave_psd is not None:
        psd = psd + np.abs(H[..., 1]) ** 2 * c.wave_psd[:, :, None]
    psd = np.moveaxis(psd, -1, 0)                                         # (4, n, nw)
    m0, _, m2, _ = psd_moments(psd, c.w)
    nan = np.where(stable, 1.0, np.nan)
    out = {
        "stable": stable, "max_real": max_real, "ms": sens.max(axis=-1) * nan,
        "platform_pitch_std": np.sqrt(m0[0]) * nan, "rotor_speed_std": np.sqrt(m0[1]) * nan,
        "blade_pitch_std": np.sqrt(m0[2]) * nan, "tower_moment_std": np.sqrt(m0[3]) * nan,
        "pitch_travel_rate": mean_absolute_rate(m2[2]) * nan,
        "tower_del_m3": dirlik_del(psd[3], c.w, 3.0, duration=DURATION) * nan,
        "tower_del_m4": dirlik_del(psd[3], c.w, 4.0, duration=DURATION) * nan,
        "rotor_speed_max": (c.rotor_speed + expected_maximum(m0[1], m2[1], DURATION)[1]) * nan,
        "mean_power": mean_power(c, values),
    }
    return out
