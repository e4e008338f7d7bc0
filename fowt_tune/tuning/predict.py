"""Spectral predictions of what a DISCON.IN makes an OpenFAST flight do (issue 31 item 3).

For each design (the DISCON values ROSCO reads) and each above-rated operating point of the
case's full-order plant (:mod:`fowt_tune.core.full_plant`), ROSCO's loop is closed
(:mod:`fowt_tune.core.full_loop`) and driven by two independent stationary inputs:

- the rotor-effective wind: IEC Kaimal spectrum of the hub-point wind with the normal
  turbulence model of the case's ``site.turbulence`` category (or ``site.turbulence_intensity``),
  averaged over the rotor disc with the IEC coherence (:func:`fowt_tune.core.spectra.rotor_wind_psd`,
  as the 2-DOF engine builds its wind);
- the JONSWAP sea of ``site.wave_height`` / ``site.wave_period`` / ``site.wave_gamma`` at that
  wind speed, through the plant's wave-elevation input (OpenFAST's linearized HydroDyn
  excitation, when the linearization carries it: :func:`wave_input_carries_excitation`).

Each output's PSD is S_y(ω) = |H_yv(jω)|²·S_v(ω) + |H_yη(jω)|²·S_η(ω) on :func:`frequency_grid`;
from it (:mod:`fowt_tune.core.spectra`):

- the standard deviations of platform pitch, rotor speed, blade pitch and TwrBsMyt;
- the pitch travel rate E|β̇| = sqrt(2/π)·σ_β̇ (Gaussian; ×3600 s is the campaign's deg/h);
- the tower-base DEL of TwrBsMyt by Dirlik, m = 3 and m = 4, 1-Hz equivalent over 600 s;
- the expected maximum rotor speed over 600 s: the operating rotor speed plus Davenport's
  peak factor g (about 3.3–3.6 here, returned as ``peak_factor``) times its standard
  deviation.

Stability is judged twice where the plant has HydroDyn's quadratic drag
(:func:`has_platform_loads`): ``stable`` in the case's sea, the drag linearized at the
predicted platform velocities, and ``still_water_stable`` at rest (a free decay in still
water: no drag at zero velocity). Between the two lies the slow surge mode: above rated the
speed PI makes the thrust fall as the relative wind rises, a negative damping on the ~100-s
surge mode that radiation and a quasi-static mooring barely resist. OpenFAST's own 12 m/s
decay of ROSCO's shipped file grows in surge as the model says (tests/simulate/
test_surge_mode.py); the quadratic drag bounds it. :func:`surge_limit_cycle` gives the
amplitude where it does (harmonic balance: the drag's equivalent damping
(8/3π)·B·ω·a on a surge oscillation of amplitude a).

Everything is vectorised over designs × operating points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..core import spectra
from ..core.full_loop import (PlantResponse, close_feedback, close_loop, loop_modes,
                              plant_response)
from ..core.full_plant import DISTURBANCES, MAIN_GROUPS, FullPlant
from ..core.rosco_loop import (Controller, LoopSettings, controller, controller_response,
                               gains_from_discon)

#: Duration of the statistics (the campaign's 100–700 s window) and the DEL reference
#: frequency. [s], [Hz]
DURATION = 600.0
F_REF = 1.0
#: Wöhler slopes of the tower-base DEL. [-]
DEL_SLOPES = (3.0, 4.0)
#: The statistics in a :class:`PredictionTable` and their units.
STATISTICS = {
    "platform_pitch_std": "rad", "rotor_speed_std": "rad/s", "blade_pitch_std": "rad",
    "tower_base_moment_std": "N·m", "pitch_travel_rate": "rad/s", "tower_del_m3": "N·m",
    "tower_del_m4": "N·m", "rotor_speed_max": "rad/s", "speed_loop_ms": "-",
    "speed_loop_bandwidth": "rad/s",
}
#: Outputs whose PSDs ``predict_plant(..., keep_psd=True)`` keeps.
PSD_OUTPUTS = ("platform_pitch", "rotor_speed", "tower_base_moment", "blade_pitch")


def frequency_grid(n_log=360, n_band=360, band=(0.02, 0.6), span=(2e-3, 15.0)):
    """Frequencies of the spectral integrals: a log grid plus a dense linear platform band.

    Parameters
    ----------
    n_log : int
        Log-spaced points over ``span``.
    n_band : int
        Linear points over ``band`` (surge and platform modes, lightly damped).
    band : tuple of float
        [rad/s]
    span : tuple of float
        [rad/s]

    Returns
    -------
    numpy.ndarray
        Sorted, unique. [rad/s]
    """
    w = np.concatenate([np.logspace(math.log10(span[0]), math.log10(span[1]), n_log),
                        np.linspace(band[0], band[1], n_band)])
    return np.unique(w)


@dataclass
class Environment:
    """Wind and sea per operating point.

    Attributes
    ----------
    wind_speed : numpy.ndarray, shape (n,)
        [m/s]
    sigma : numpy.ndarray, shape (n,)
        Hub-point longitudinal wind standard deviation. [m/s]
    wave_height, wave_period : numpy.ndarray, shape (n,)
        JONSWAP Hs [m] and Tp [s].
    wave_gamma : float
        [-]
    hub_height, rotor_radius : float
        [m]
    """

    wind_speed: np.ndarray
    sigma: np.ndarray
    wave_height: np.ndarray
    wave_period: np.ndarray
    wave_gamma: float
    hub_height: float
    rotor_radius: float
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def wind_psd(self, w, rotor_speed=None):
        """Rotor-effective wind PSD, shape (n, nw). [m²/s²·s/rad]

        With ``rotor_speed`` (n,) [rad/s] the rotationally sampled collective wind of a
        three-bladed rotor (:func:`fowt_tune.core.spectra.rotationally_sampled_psd`),
        else the disc average alone (:func:`fowt_tune.core.spectra.rotor_wind_psd`).
        Kept per grid and rotor speed (the environment does not change)."""
        key = ("wind", np.asarray(w, float).tobytes(),
               None if rotor_speed is None else np.asarray(rotor_speed, float).tobytes())
        if key not in self._cache:
            self._cache[key] = self._wind_psd(w, rotor_speed)
        return self._cache[key]

    def _wind_psd(self, w, rotor_speed):
        if rotor_speed is None:
            return np.stack([spectra.rotor_wind_psd(w, v, s, self.hub_height,
                                                    self.rotor_radius)
                             for v, s in zip(self.wind_speed, self.sigma)])
        return np.stack([spectra.rotationally_sampled_psd(w, v, s, self.hub_height,
                                                          self.rotor_radius, om)
                         for v, s, om in zip(self.wind_speed, self.sigma,
                                             np.broadcast_to(rotor_speed,
                                                             self.wind_speed.shape))])

    def wave_psd(self, w):
        """Wave-elevation PSD, shape (n, nw). [m²·s/rad]"""
        key = ("wave", np.asarray(w, float).tobytes())
        if key not in self._cache:
            self._cache[key] = self._wave_psd(w)
        return self._cache[key]

    def _wave_psd(self, w):
        return np.stack([spectra.jonswap_spectrum(w, hs, tp, self.wave_gamma)
                         if hs > 0 else np.zeros_like(w)
                         for hs, tp in zip(self.wave_height, self.wave_period)])


def _schedule(value, wind_speed):
    if isinstance(value, dict):
        return np.interp(wind_speed, value["wind_speed"], value["value"])
    return np.broadcast_to(np.asarray(value, float), np.shape(wind_speed)).astype(float)


def environment(case, wind_speed, *, turbulence=None) -> Environment:
    """The case's site at some wind speeds (module docstring).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    wind_speed : array_like
        [m/s]
    turbulence : str, optional
        IEC turbulence category (A+, A, B, C) in place of the site's.

    Returns
    -------
    Environment
    """
    v = np.asarray(wind_speed, float)
    site = case.site
    if turbulence is not None:
        sigma = spectra.ntm_sigma(v, spectra.TURBULENCE_CATEGORIES[turbulence])
    elif site.turbulence_intensity is not None:
        sigma = site.turbulence_intensity * v
    else:
        sigma = spectra.ntm_sigma(v, spectra.TURBULENCE_CATEGORIES[site.turbulence])
    radius = case.turbine.rotor_radius
    if radius is None:
        raise ValueError("the spectral predictions need turbine.rotor_radius")
    return Environment(wind_speed=v, sigma=np.asarray(sigma, float),
                       wave_height=_schedule(site.wave_height, v),
                       wave_period=_schedule(site.wave_period, v),
                       wave_gamma=float(site.wave_gamma), hub_height=case.turbine.hub_height,
                       rotor_radius=float(radius))


@dataclass
class PredictionTable:
    """Predicted statistics, arrays of shape (n_designs, n_wind) (module docstring).

    Attributes
    ----------
    designs : tuple of str
    wind_speed : numpy.ndarray, shape (n_wind,)
        [m/s]
    values : dict of str -> numpy.ndarray
        :data:`STATISTICS` (SI units).
    modes : dict of str -> tuple of numpy.ndarray
        Closed-loop (nu [rad/s], zeta [-]) of each main group, (n_designs, n_wind) each.
    stable : numpy.ndarray of bool, shape (n_designs, n_wind)
    peak_factor : numpy.ndarray, shape (n_designs, n_wind)
        Davenport's g of the rotor speed over :data:`DURATION`. [-]
    rotor_speed : numpy.ndarray, shape (n_wind,)
        Operating rotor speed (the mean of the prediction). [rad/s]
    model : str
        ``full-order`` or ``2-DOF``.
    notes : list of str
    still_water_stable : numpy.ndarray of bool, shape (n_designs, n_wind), optional
        Stable at rest, no drag (module docstring); None: the same as ``stable``.
    surge_limit_cycle : numpy.ndarray, shape (n_designs, n_wind), optional
        Surge amplitude at which the quadratic drag stops a still-water instability
        (:func:`surge_limit_cycle`; 0 where stable at rest, inf where drag cannot). [m]
    max_real : numpy.ndarray, shape (n_designs, n_wind), optional
        Largest real part of the closed loop's eigenvalues in the sea; < 0 is stable. [1/s]
    psd : dict, optional
        With ``predict_plant(..., keep_psd=True)``: ``w`` the frequency grid [rad/s] and, per
        output (:data:`PSD_OUTPUTS`), its one-sided PSD split by disturbance,
        ``{"wind": array, "sea": array}`` of shape (n_designs, n_wind, nw) [unit²·s/rad]
        (SI: rad, rad/s of the rotor, N·m).
    """

    designs: tuple
    wind_speed: np.ndarray
    values: dict
    modes: dict
    stable: np.ndarray
    peak_factor: np.ndarray
    rotor_speed: np.ndarray
    model: str
    notes: list = field(default_factory=list)
    still_water_stable: np.ndarray | None = None
    surge_limit_cycle: np.ndarray | None = None
    max_real: np.ndarray | None = None
    psd: dict | None = None

    def __getattr__(self, name):
        values = self.__dict__.get("values", {})
        if name in values:
            return values[name]
        raise AttributeError(name)


def above_rated(plant: FullPlant, rated_wind_speed=None, min_pitch=0.0):
    """Operating points the pitch controller governs.

    Parameters
    ----------
    plant : FullPlant
    rated_wind_speed : float, optional
        [m/s] (points at or above it); default: points whose steady pitch exceeds
        ``min_pitch`` by 0.5 deg.
    min_pitch : float
        [rad]

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
    """
    if rated_wind_speed is not None:
        return plant.wind_speed >= rated_wind_speed
    return plant.op["pitch"] > min_pitch + math.radians(0.5)


def _controllers(plant, designs, settings=None, gains=None):
    """One batched controller per filter structure: [(design indices, Controller)]."""
    if gains is None:
        gains = [gains_from_discon(d, plant.op["pitch"], plant.wind_speed) for d in designs]
    if settings is None:
        settings = [LoopSettings.from_discon(d) for d in designs]
    ctrls = [controller(st, *g, gen_speed=plant.op.get("gen_speed"))
             for st, g in zip(settings, gains)]
    groups = {}
    for i, c in enumerate(ctrls):
        groups.setdefault(c.states, []).append(i)
    out = []
    for states, idx in groups.items():
        out.append((idx, Controller(A=np.stack([ctrls[i].A for i in idx]),
                                    B=np.stack([ctrls[i].B for i in idx]),
                                    C=np.stack([ctrls[i].C for i in idx]),
                                    D=np.stack([ctrls[i].D for i in idx]), states=states)))
    return out


#: Platform loads of the drag and the wave excitation: (input, velocity output, DOF 0-5).
PLATFORM_DOFS = (("surge_force", "platform_surge_rate", 0),
                 ("heave_force", "platform_heave_rate", 2),
                 ("pitch_moment", "platform_pitch_rate", 4))
#: Rounds of the drag's stochastic linearization (the velocity std settles in 3–4). [-]
DRAG_ITERATIONS = 4
#: Designs whose responses are held in memory at once (about 8 MB each here; larger
#: chunks cost more in page faults than they save in calls). [-]
DESIGN_CHUNK = 2


def has_platform_loads(plant: FullPlant) -> bool:
    """True when the plant carries the platform-load inputs and the WAMIT data they need.

    Parameters
    ----------
    plant : FullPlant

    Returns
    -------
    bool
    """
    return bool(plant.hydro) and all(v in plant.outputs for _, v, _ in PLATFORM_DOFS) \
        and bool(np.all(plant.op.get("force_inputs", 0.0)))


def _wave_columns(plant, w):
    """Per disturbance, the factor that turns a unit wave elevation into it, shape (nw, k).

    With the platform loads: the WAMIT first-order excitation on surge, heave and pitch
    (the flown model's HydroDyn ExctnMod 1), and no linearized excitation; without them,
    the linearization's own wave-elevation input.
    """
    from ..core.full_plant import DISTURBANCES

    out = np.zeros((len(w), len(DISTURBANCES)), complex)
    if has_platform_loads(plant):
        om = plant.hydro["omega"]
        for k, (name, _, _) in enumerate(PLATFORM_DOFS):
            x = plant.hydro["excitation"][k]
            inside = (w >= om[0]) & (w <= om[-1])
            out[inside, DISTURBANCES.index(name)] = (np.interp(w[inside], om, x.real)
                                                     + 1j * np.interp(w[inside], om, x.imag))
    else:
        out[:, DISTURBANCES.index("wave")] = 1.0
    return out


def _with_drag(plant, sigma_v, factor=math.sqrt(8.0 / math.pi)):
    """The plant with HydroDyn's quadratic drag linearized for Gaussian velocities.

    F_i = −Σ_j B_ij·|v_j|·v_j has the equivalent linear damping B_ij·sqrt(8/π)·σ_j (the
    stochastic linearization of |v|·v; ``factor`` 8/3π with velocity amplitudes in place of
    σ is the harmonic one): the static feedback F = f + G·v, G = −B_eq, on the
    platform-load inputs (columns F) from the velocity outputs v = C_v·x + D_v·u, closed
    exactly with the model's feedthrough: R = (I − G·D_vF)⁻¹, and A + B_F·R·G·C_v,
    B + B_F·R·G·D_v, C + D_F·R·G·C_v, D + D_F·R·G·D_v (f stays an input: the wave loads).
    """
    from ..core.full_plant import INPUTS

    cols = [INPUTS.index(n) for n, _, _ in PLATFORM_DOFS]
    rows = [plant.output(v) for _, v, _ in PLATFORM_DOFS]
    G = -_equivalent_drag(plant, sigma_v, factor)
    Cv, Dv = plant.C[..., rows, :], plant.D[..., rows, :]
    RG = np.linalg.solve(np.eye(len(cols)) - G @ Dv[..., cols], G)
    BF, DF = plant.B[..., cols], plant.D[..., cols]
    return replace(plant, A=plant.A + BF @ RG @ Cv, B=plant.B + BF @ RG @ Dv,
                   C=plant.C + DF @ RG @ Cv, D=plant.D + DF @ RG @ Dv)


def _equivalent_drag(plant, sigma_v, factor=math.sqrt(8.0 / math.pi)):
    """B_ij·factor·σ_j of the platform DOFs, shape sigma_v.shape[:-1] + (3, 3)."""
    dofs = [d for _, _, d in PLATFORM_DOFS]
    bq = plant.hydro["quadratic_drag"][np.ix_(dofs, dofs)]
    return bq * factor * np.asarray(sigma_v)[..., None, :]


#: Largest surge velocity amplitude :func:`surge_limit_cycle` searches, and its bisection
#: steps. [m/s], [-]
LIMIT_CYCLE_VELOCITY = 3.0
LIMIT_CYCLE_STEPS = 14


def _max_real(plant, ctrl):
    return np.linalg.eigvals(close_loop(plant, ctrl).A).real.max(axis=-1)


def surge_limit_cycle(plant: FullPlant, ctrl):
    """Surge amplitude at which HydroDyn's quadratic drag stops a still-water instability.

    A surge oscillation of velocity amplitude V meets the drag's describing-function damping
    (8/3π)·B_11·V (B = ``AddBQuad``, the surge term only: the conservative choice). The
    smallest V that makes the closed loop stable is found by bisection; the amplitude is
    V/ν with ν the closed-loop surge frequency at rest. 0 where the loop is stable at rest;
    inf where no V up to :data:`LIMIT_CYCLE_VELOCITY` does it (not a surge limit cycle) or
    the plant has no drag data.

    Parameters
    ----------
    plant : FullPlant
    ctrl : fowt_tune.core.rosco_loop.Controller
        Batched over designs (leading axis) as :func:`predict_plant` closes it.

    Returns
    -------
    amplitude : numpy.ndarray, shape (designs, n_wind)
        [m]
    still_stable : numpy.ndarray of bool, shape (designs, n_wind)
    """
    rest = _max_real(plant, ctrl)
    still = rest < 0.0
    amplitude = np.where(still, 0.0, np.inf)
    if still.all() or not has_platform_loads(plant):
        return amplitude, still
    cols = np.flatnonzero((~still).reshape(-1, still.shape[-1]).any(axis=0))
    sub = plant.take(cols)
    part = Controller(A=ctrl.A[..., cols, :, :], B=ctrl.B[..., cols, :, :],
                      C=ctrl.C[..., cols, :, :], D=ctrl.D[..., cols, :, :], states=ctrl.states)
    nu, _ = loop_modes(close_loop(sub, part)).of("surge")
    factor = 8.0 / (3.0 * math.pi)

    def stable_at(v):
        sigma = np.zeros(v.shape + (len(PLATFORM_DOFS),))
        sigma[..., 0] = v
        return _max_real(_with_drag(sub, sigma, factor), part) < 0.0

    hi = np.full(nu.shape, LIMIT_CYCLE_VELOCITY)
    reach = stable_at(hi) & ~still[..., cols]
    lo = np.zeros(nu.shape)
    for _ in range(LIMIT_CYCLE_STEPS):
        mid = 0.5 * (lo + hi)
        ok = stable_at(mid)
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
    amplitude[..., cols] = np.where(reach, hi / np.maximum(nu, 1e-9), amplitude[..., cols])
    return amplitude, still


def predict_plant(plant: FullPlant, designs, env: Environment, *, names=None, w=None,
                  model="full-order", drag=True, still_water=True, modes=True,
                  response: PlantResponse | None = None, keep_psd=False) -> PredictionTable:
    """Spectral predictions of several designs on a full-order plant (module docstring).

    With the platform-load inputs (:func:`has_platform_loads`) the sea acts through the
    WAMIT first-order excitation and HydroDyn's quadratic drag is linearized at the
    predicted platform velocities (``drag``; :data:`DRAG_ITERATIONS` rounds from no drag).

    The responses come from the open plant's response, computed once
    (:func:`fowt_tune.core.full_loop.plant_response`), with each design's controller
    (:func:`fowt_tune.core.rosco_loop.controller_response`) and the linearized drag closed
    around it frequency by frequency (:func:`fowt_tune.core.full_loop.feedback_response`);
    the closed loop's matrix is formed only for its eigenvalues (stability, and the
    labelled modes with ``modes``). The speed loop's robustness is the peak of its input
    sensitivity with every other loop closed, Ms = max_w |1 + C_PI·G_r|, C_PI the PI's
    pitch command per generator speed and G_r the generator-speed response to an additive
    pitch command (through the actuator chain) of the closed loop: S = 1/(1 + L) with L the
    loop opened at the PI. Its bandwidth (:func:`sensitivity_bandwidth`, the lowest
    frequency where |S| reaches 1/√2) is how fast the speed loop recovers from a gust.

    Parameters
    ----------
    plant : FullPlant
        The operating points to predict (e.g. the above-rated ones).
    designs : sequence of mapping
        DISCON values per design (``.get(name, default)``, ROSCO's names and units).
    env : Environment
        At the plant's wind speeds.
    names : sequence of str, optional
        Design labels (default ``design 1``, ...).
    w : numpy.ndarray, optional
        Frequency grid (default :func:`frequency_grid`). [rad/s]
    model : str
        Recorded in the table.
    drag : bool
        Linearize the quadratic drag (with the platform-load inputs).
    still_water : bool
        Also judge stability at rest and find the surge limit cycle
        (:func:`surge_limit_cycle`; up to :data:`LIMIT_CYCLE_STEPS` + 2 eigenvalue
        problems per design); False leaves ``still_water_stable`` and
        ``surge_limit_cycle`` None.
    modes : bool
        Label the closed-loop modes (else :attr:`PredictionTable.modes` is NaN).
    response : PlantResponse, optional
        The plant's response on ``w``, computed once for many calls.
    keep_psd : bool
        Keep the outputs' PSDs, by disturbance (:attr:`PredictionTable.psd`).

    Returns
    -------
    PredictionTable
    """
    from ..core.full_plant import INPUTS

    w = (response.w if response is not None else frequency_grid()) if w is None \
        else np.asarray(w, float)
    designs = list(designs)
    names = tuple(names) if names is not None else tuple(f"design {i + 1}"
                                                         for i in range(len(designs)))
    speed_row = "rotor_speed" if "rotor_speed" in plant.outputs else "gen_speed"
    speed_scale = 1.0 if speed_row == "rotor_speed" else 1.0 / plant.gearbox_ratio
    rotor_op = np.asarray(plant.op.get("rotor_speed", plant.op["gen_speed"] * speed_scale))
    Sv, Se = env.wind_psd(w, rotor_op), env.wave_psd(w)
    loads = has_platform_loads(plant)
    dofs = [d for _, _, d in PLATFORM_DOFS]
    with_drag = loads and drag and bool(np.any(
        plant.hydro["quadratic_drag"][np.ix_(dofs, dofs)]))
    if response is None or len(response.w) != len(w) or np.any(response.w != w):
        response = plant_response(plant, w)
    # disturbances: wind, the sea (every wave column with its factor), an additive pitch
    factor = _wave_columns(plant, w)
    E = np.zeros((len(w), len(INPUTS), 3), complex)
    E[:, INPUTS.index("wind"), 0] = 1.0
    for j, name in enumerate(DISTURBANCES):
        E[:, INPUTS.index(name), 1] += factor[:, j]
    E[:, INPUTS.index("pitch"), 2] = 1.0
    vel = [plant.output(v) for _, v, _ in PLATFORM_DOFS] if with_drag else []
    outs = ("platform_pitch", speed_row, "tower_base_moment")
    rows = [plant.output(o) for o in outs]
    n_d, n_wind, nw = len(designs), plant.n_points, len(w)
    settings = [LoopSettings.from_discon(d) for d in designs]
    gains = [gains_from_discon(d, plant.op["pitch"], plant.wind_speed) for d in designs]
    # the plant's response on the rows and columns the loops need, frequency-last, with a
    # selector row for the blade pitch actually applied: rows (gen speed, outputs, blade
    # pitch, velocities, nacelle pitch rate), columns (pitch = an additive pitch, wind, sea,
    # loads, torque); the controller's own sensor and input come last, dropped once closed
    load_cols = [INPUTS.index(n) for n, _, _ in PLATFORM_DOFS] if vel else []
    pitch_row = np.zeros((n_wind, nw, 1, len(INPUTS)), complex)
    pitch_row[..., 0, INPUTS.index("pitch")] = 1.0
    Hr = np.concatenate([response.H[..., [plant.output("gen_speed")] + rows, :], pitch_row,
                         response.H[..., vel + [plant.output("nacelle_pitch_rate")], :]],
                        axis=-2)
    H0 = np.concatenate([Hr[..., [INPUTS.index("pitch")]], Hr @ E[..., :2],
                         Hr[..., load_cols + [INPUTS.index("gen_torque")]]], axis=-1)
    H0 = np.ascontiguousarray(np.moveaxis(H0, -3, -1))
    n_rows, n_cols = H0.shape[-3:-1]
    i_out = list(range(1, 1 + len(rows)))
    i_beta = 1 + len(rows)
    i_vel = list(range(i_beta + 1, i_beta + 1 + len(vel)))
    out = {key: np.zeros((n_d, n_wind)) for key in STATISTICS}
    peak = np.zeros((n_d, n_wind))
    used = np.zeros((n_d, n_wind, len(vel)))
    k = {name: i for i, name in enumerate(outs + ("blade_pitch",))}
    kept = ({o: {"wind": np.zeros((n_d, n_wind, nw)), "sea": np.zeros((n_d, n_wind, nw))}
             for o in PSD_OUTPUTS} if keep_psd else None)
    for chunk in np.array_split(np.arange(n_d), max(1, math.ceil(n_d / DESIGN_CHUNK))):
        crs = [controller_response(settings[i], *gains[i], w, gen_speed=plant.op.get(
            "gen_speed")) for i in chunk]
        K = np.stack([np.moveaxis(np.broadcast_to(c.K, (n_wind, nw, 2, 2)), 1, -1)
                      for c in crs])
        # ROSCO's controller closed: columns pitch (now an additive pitch command), wind,
        # sea, loads
        Hd = Hc = close_feedback(H0, K, [0, n_rows - 1], [0, n_cols - 1],
                                 rows=range(n_rows - 1), columns=range(n_cols - 1))
        if with_drag:
            # the drag's stochastic linearization from no drag: each round closes the drag
            # at the last round's velocity std on the velocity rows' wind and sea columns
            # alone, the last one on the rows the statistics read
            j_load = list(range(3, 3 + len(load_cols)))
            hv = Hc[..., i_vel, 1:3, :]
            for it in range(DRAG_ITERATIONS - 1):
                if it:
                    hv = close_feedback(Hc, G, i_vel, j_load, rows=i_vel, columns=[1, 2])
                psd_v = (np.abs(hv[..., 0, :]) ** 2 * Sv[..., None, :]
                         + np.abs(hv[..., 1, :]) ** 2 * Se[..., None, :])
                used[chunk] = np.sqrt(np.trapezoid(psd_v, w, axis=-1))
                G = -_equivalent_drag(plant, used[chunk])[..., None].astype(complex)
            Hd = close_feedback(Hc, G, i_vel, j_load, rows=range(i_beta + 1),
                                columns=[0, 1, 2])
        Hd = np.moveaxis(Hd, -1, -3)                          # (d, n, nw, rows, columns)
        j_dist = [1, 2]
        j_pitch = 0
        resp = Hd[..., i_out + [i_beta], :]
        psd = (np.abs(resp[..., j_dist[0]]) ** 2 * Sv[..., None]
               + np.abs(resp[..., j_dist[1]]) ** 2 * Se[..., None])   # (d, n, nw, 4)
        var = np.trapezoid(psd, w, axis=-2)
        if kept is not None:
            for o in PSD_OUTPUTS:
                j, scale = ((k[speed_row], speed_scale**2) if o == "rotor_speed"
                            else (k[o], 1.0))
                kept[o]["wind"][chunk] = np.abs(resp[..., j, j_dist[0]]) ** 2 * Sv * scale
                kept[o]["sea"][chunk] = np.abs(resp[..., j, j_dist[1]]) ** 2 * Se * scale
        out["platform_pitch_std"][chunk] = np.sqrt(var[..., k["platform_pitch"]])
        out["rotor_speed_std"][chunk] = np.sqrt(var[..., k[speed_row]]) * speed_scale
        out["blade_pitch_std"][chunk] = np.sqrt(var[..., k["blade_pitch"]])
        out["tower_base_moment_std"][chunk] = np.sqrt(var[..., k["tower_base_moment"]])
        rate = np.trapezoid(psd[..., k["blade_pitch"]] * w**2, w, axis=-1)
        out["pitch_travel_rate"][chunk] = math.sqrt(2.0 / math.pi) * np.sqrt(rate)
        for m in DEL_SLOPES:
            out[f"tower_del_m{m:g}"][chunk] = spectra.dirlik_del(
                psd[..., k["tower_base_moment"]], w, m, duration=DURATION, f_ref=F_REF)
        m0, _, m2, _ = spectra.psd_moments(psd[..., k[speed_row]] * speed_scale**2, w)
        peak[chunk], excursion = spectra.expected_maximum(m0, m2, duration=DURATION)
        out["rotor_speed_max"][chunk] = rotor_op + excursion
        # S = 1 + C_PI·(generator speed per additive pitch command)·actuator
        pi_law = np.stack([np.broadcast_to(c.pi_law, (n_wind, nw)) for c in crs])
        actuator = np.stack([c.actuator for c in crs])[:, None, :]
        sensitivity = 1.0 + pi_law * Hd[..., 0, j_pitch] * actuator
        out["speed_loop_ms"][chunk] = np.abs(sensitivity).max(axis=-1)
        out["speed_loop_bandwidth"][chunk] = sensitivity_bandwidth(np.abs(sensitivity), w)
    stable = np.zeros((n_d, n_wind), bool)
    max_real = np.zeros((n_d, n_wind))
    modes_out = {g: (np.full((n_d, n_wind), np.nan), np.full((n_d, n_wind), np.nan))
                 for g in MAIN_GROUPS}
    still, cycle = np.zeros((n_d, n_wind), bool), np.zeros((n_d, n_wind))
    current = _with_drag(plant, used) if with_drag else plant
    for idx, ctrl in _controllers(plant, designs, settings, gains):
        if still_water:
            cycle[idx], still[idx] = surge_limit_cycle(plant, ctrl)
        sub = current if not with_drag else replace(current, A=current.A[idx],
                                                    B=current.B[idx], C=current.C[idx],
                                                    D=current.D[idx])
        loop = close_loop(sub, ctrl)
        if modes:
            labelled = loop_modes(loop)
            max_real[idx] = labelled.max_real
            for g_name in MAIN_GROUPS:
                nu, zeta = labelled.of(g_name)
                modes_out[g_name][0][idx] = nu
                modes_out[g_name][1][idx] = zeta
        else:
            max_real[idx] = np.linalg.eigvals(loop.A).real.max(axis=-1)
        stable[idx] = max_real[idx] < 0.0
    table = PredictionTable(designs=names, wind_speed=plant.wind_speed.copy(),
                            values={key: np.asarray(out[key], float) for key in STATISTICS},
                            modes=modes_out, stable=stable, peak_factor=np.asarray(peak),
                            rotor_speed=rotor_op, model=model, max_real=max_real,
                            still_water_stable=still if still_water else None,
                            surge_limit_cycle=cycle if still_water else None,
                            psd=None if kept is None else {"w": w, **kept})
    if loads:
        table.notes.append("waves: WAMIT first-order excitation"
                           + ("; HydroDyn quadratic drag linearized at the predicted "
                              "platform velocities" if with_drag else ""))
        for d, name in enumerate(names):
            bad = ~still[d] & stable[d]
            if still_water and bad.any():
                winds = ", ".join(f"{v:g}" for v in plant.wind_speed[bad])
                table.notes.append(
                    f"{name}: in still water the surge mode is negatively damped at {winds} "
                    f"m/s (the speed PI's thrust feedback; OpenFAST's decays show it); "
                    f"HydroDyn's quadratic drag bounds it at a surge amplitude of "
                    f"{np.min(cycle[d][bad]):.1f}-{np.max(cycle[d][bad]):.1f} m; "
                    f"damped in the case's sea")
    return table


def sensitivity_bandwidth(magnitude, w, level=1.0 / math.sqrt(2.0)):
    """The lowest frequency where a sensitivity's magnitude first reaches ``level``.

    The speed loop's disturbance-rejection bandwidth (Skogestad & Postlethwaite, §2.4.5:
    ω_B, where |S(jω)| first crosses 1/√2 from below): below it a gust's speed error is
    rejected, above it not. Interpolated linearly in log ω between the grid's frequencies
    (so the value moves continuously with the design).

    Parameters
    ----------
    magnitude : numpy.ndarray, shape (..., nw)
        |S(jω)| on ``w``. [-]
    w : numpy.ndarray, shape (nw,)
        Increasing. [rad/s]
    level : float
        [-]

    Returns
    -------
    numpy.ndarray, shape (...)
        [rad/s]; ``w[0]`` where |S| starts above ``level``, ``w[-1]`` where it never
        reaches it.
    """
    s = np.asarray(magnitude, float)
    w = np.asarray(w, float)
    above = s >= level
    k = np.argmax(above, axis=-1)
    k_prev = np.maximum(k - 1, 0)
    s1 = np.take_along_axis(s, k[..., None], -1)[..., 0]
    s0 = np.take_along_axis(s, k_prev[..., None], -1)[..., 0]
    lw1, lw0 = np.log(w[k]), np.log(w[k_prev])
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(s1 > s0, (level - s0) / (s1 - s0), 1.0)
    out = np.exp(lw0 + np.clip(frac, 0.0, 1.0) * (lw1 - lw0))
    out = np.where(k == 0, w[0], out)
    return np.where(above.any(axis=-1), out, w[-1])


def wave_input_carries_excitation(plant: FullPlant, *, rel=1e-6):
    """True where the plant's wave-elevation input moves the platform.

    OpenFAST's linearized HydroDyn carries the first-order wave excitation in its
    wave-elevation input only with state-space excitation (``ExctnMod = 2``); otherwise the
    column is zero.

    Parameters
    ----------
    plant : FullPlant
    rel : float
        Threshold on the column relative to the largest entry of B. [-]

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
    """
    from ..core.full_plant import INPUTS

    col = np.abs(plant.B[..., INPUTS.index("wave")]).max(axis=-1)
    return col > rel * np.abs(plant.B).max(axis=(-1, -2))


def case_plant(case, plant_model=None, *, notes=None):
    """The full-order plant of a case: its model file, or its ``openfast_lin`` files.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    plant_model : str or Path, optional
        A model file that overrides the case's ``plant_model``.
    notes : list, optional
        Receives a note when ``.lin`` files are converted in this call.

    Returns
    -------
    FullPlant or None
        None when the case has neither (the 2-DOF model then stands).
    """
    from ..inputs.plant_model import plant_from_lin, read_plant_model

    path = plant_model if plant_model is not None else case.plant_model
    if path is not None:
        return read_plant_model(path)
    if case.source_kind == "openfast_lin":
        from ..readers.openfast_lin import expand_lin_globs

        files = expand_lin_globs(case.source)
        if notes is not None:
            notes.append(f"converted {len(files)} .lin files for this run; convert them once "
                         f"with `fowt-tune plant` and name the file as plant_model:")
        return plant_from_lin(files)
    return None


def case_two_dof_plant(case, inputs=None, *, structure=None, wave_excitation=None):
    """The 2-DOF plant of a case's above-rated operating points, as a FullPlant.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
        Already built inputs of the case (variant 0 is used).
    structure : fowt_tune.core.full_plant.Structure, optional
        The rigid tower and RNA of the tower-base moment (default: thrust × hub height).
    wave_excitation : tuple, optional
        (omega [rad/s], complex pitch moment per metre of wave amplitude [N·m/m]).

    Returns
    -------
    tuple
        (:class:`FullPlant` of :func:`fowt_tune.core.full_plant.two_dof_plant` at the
        above-rated points, their core :class:`~fowt_tune.core.plant.Plant`).

    Raises
    ------
    InputError
        No above-rated point.
    """
    from ..core.full_plant import Structure, two_dof_plant
    from ..inputs.errors import InputError
    from .inputs import analysis_inputs

    if inputs is None:
        inputs = analysis_inputs(case)
    above = np.asarray(inputs.above[0], bool)
    if not above.any():
        raise InputError("the case has no above-rated operating point", path=case.path)
    points = inputs.points[0]
    core = inputs.plant.take(0).take(above)
    rated = float(case.turbine.rated_rotor_speed)
    speed = getattr(points, "rotor_speed", None)
    speed = (np.full(int(above.sum()), rated) if speed is None
             else np.asarray(speed, float)[above])
    speed = np.where(np.isfinite(speed), speed, rated)
    plant = two_dof_plant(core, np.asarray(points.wind_speed, float)[above],
                          pitch=np.asarray(points.pitch, float)[above], rotor_speed=speed,
                          structure=structure or Structure(),
                          wave_excitation=wave_excitation)
    return plant, core


def case_predictions(case, designs, *, names=None, wind_speeds=None,
                     plant_model=None, keep_psd=False) -> PredictionTable:
    """Spectral predictions of a case's designs at its above-rated points (module docstring).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    designs : sequence of mapping
        DISCON values (ROSCO names) per design, e.g. :func:`fowt_tune.readers.discon.read_discon`.
    names : sequence of str, optional
    wind_speeds : array_like, optional
        Operating points of the plant to predict (default: the above-rated ones). [m/s]
    plant_model : str or Path, optional
        Overrides the case's ``plant_model``.
    keep_psd : bool
        Keep the outputs' PSDs (:attr:`PredictionTable.psd`).

    Returns
    -------
    PredictionTable

    Raises
    ------
    InputError
        A wind speed the plant has no operating point at.

    Notes
    -----
    Without a full-order plant the case's 2-DOF plant
    (:func:`case_two_dof_plant`, its above-rated points) is predicted.
    """
    from ..inputs.errors import InputError

    notes = []
    plant = case_plant(case, plant_model, notes=notes)
    model = "full-order"
    if plant is None:
        plant, _ = case_two_dof_plant(case)
        model = "2-DOF"
        notes.append("the case has no full-order plant (plant_model: or openfast_lin:): the "
                     "2-DOF plant of its sensitivities, rigid tower (thrust × hub height), "
                     "no waves")
    if wind_speeds is None:
        index = (np.arange(plant.n_points) if model == "2-DOF" else
                 np.flatnonzero(above_rated(plant, case.turbine.rated_wind_speed,
                                            case.turbine.min_pitch)))
    else:
        index = []
        for v in np.atleast_1d(np.asarray(wind_speeds, float)):
            hit = np.flatnonzero(np.abs(plant.wind_speed - v) < 1e-6)
            if not len(hit):
                raise InputError(f"the plant has no operating point at {v:g} m/s (it has "
                                 f"{', '.join(f'{x:g}' for x in plant.wind_speed)})",
                                 field="--wind")
            index.append(int(hit[0]))
    sub = plant.take(np.asarray(index, int))
    env = environment(case, sub.wind_speed)
    table = predict_plant(sub, designs, env, names=names, model=model, keep_psd=keep_psd)
    carried = wave_input_carries_excitation(sub)
    if model == "full-order" and not has_platform_loads(sub) and not carried.all():
        notes.append("the linearization's wave-elevation input carries no excitation at "
                     + ", ".join(f"{v:g}" for v in sub.wind_speed[~carried])
                     + " m/s: those predictions have no waves")
    table.notes.extend(notes)
    return table


#: Printed rows: (label, statistic, key, scale to the printed unit).
_ROWS = (
    ("platform pitch [deg]", "std", "platform_pitch_std", 180.0 / math.pi),
    ("rotor speed [rpm]", "std", "rotor_speed_std", 30.0 / math.pi),
    ("rotor speed [rpm]", "max (600 s)", "rotor_speed_max", 30.0 / math.pi),
    ("blade pitch [deg]", "std", "blade_pitch_std", 180.0 / math.pi),
    ("blade pitch [deg/h]", "travel", "pitch_travel_rate", 3600.0 * 180.0 / math.pi),
    ("tower-base moment [MN.m]", "std", "tower_base_moment_std", 1e-6),
    ("tower-base DEL [MN.m]", "m=3, N_ref=600", "tower_del_m3", 1e-6),
    ("tower-base DEL [MN.m]", "m=4, N_ref=600", "tower_del_m4", 1e-6),
)


def prediction_frame(table: PredictionTable):
    """One row per design and wind speed, SI columns (the CSV of ``predict --output``).

    Parameters
    ----------
    table : PredictionTable

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    rows = []
    for d, name in enumerate(table.designs):
        for j, v in enumerate(table.wind_speed):
            row = {"design": name, "wind_speed": float(v), "model": table.model,
                   "stable": bool(table.stable[d, j]),
                   "still_water_stable": bool(table.stable[d, j]
                                              if table.still_water_stable is None
                                              else table.still_water_stable[d, j]),
                   "surge_limit_cycle": float(0.0 if table.surge_limit_cycle is None
                                              else table.surge_limit_cycle[d, j])}
            row.update({k: float(table.values[k][d, j]) for k in STATISTICS})
            row["peak_factor"] = float(table.peak_factor[d, j])
            for g, (nu, zeta) in table.modes.items():
                row[f"{g}_nu"] = float(nu[d, j])
                row[f"{g}_zeta"] = float(zeta[d, j])
            rows.append(row)
    return pd.DataFrame(rows)


def prediction_table_text(table: PredictionTable) -> str:
    """The printed table: per wind speed, a row per statistic, a column per design and the
    change against the first (the layout of ``fowt-tune simulate``).

    Parameters
    ----------
    table : PredictionTable

    Returns
    -------
    str
    """
    import pandas as pd

    blocks = []
    for j, v in enumerate(table.wind_speed):
        index, rows = [], []
        for label, stat, key, scale in _ROWS:
            index.append((label, stat))
            rows.append([table.values[key][d, j] * scale for d in range(len(table.designs))])
        nu, zeta = table.modes["platform_pitch"]
        index.append(("closed-loop platform mode", "damping ratio [-]"))
        rows.append(list(zeta[:, j]))
        index.append(("closed-loop platform mode", "frequency [rad/s]"))
        rows.append(list(nu[:, j]))
        frame = pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(index),
                             columns=list(table.designs))
        ref = frame[table.designs[0]]
        for name in table.designs[1:]:
            with np.errstate(divide="ignore", invalid="ignore"):
                frame[f"{name} %"] = 100.0 * (frame[name] - ref) / ref.abs()
        still = (table.stable if table.still_water_stable is None
                 else table.still_water_stable)[:, j]
        cycle = (np.zeros(len(table.designs)) if table.surge_limit_cycle is None
                 else table.surge_limit_cycle[:, j])
        stable = ", ".join(
            f"{n}: {'stable' if s else 'UNSTABLE'}"
            + ("" if r or not s else f" (still water: surge limit cycle ~{a:.1f} m)")
            for n, s, r, a in zip(table.designs, table.stable[:, j], still, cycle))
        g = ", ".join(f"{x:.2f}" for x in table.peak_factor[:, j])
        blocks.append(f"wind {v:g} m/s ({table.model} plant; {stable}; rotor-speed peak "
                      f"factor {g})\n" + frame.to_string(float_format=lambda x: f"{x:.4g}"))
    return "\n\n".join(blocks)
