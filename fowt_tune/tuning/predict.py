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
from dataclasses import dataclass, field

import numpy as np

from ..core import spectra
from ..core.full_loop import close_loop, frequency_response, loop_modes
from ..core.full_plant import MAIN_GROUPS, FullPlant
from ..core.rosco_loop import Controller, LoopSettings, controller, gains_from_discon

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
    "tower_del_m4": "N·m", "rotor_speed_max": "rad/s",
}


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

    def wind_psd(self, w, rotor_speed=None):
        """Rotor-effective wind PSD, shape (n, nw). [m²/s²·s/rad]

        With ``rotor_speed`` (n,) [rad/s] the rotationally sampled collective wind of a
        three-bladed rotor (:func:`fowt_tune.core.spectra.rotationally_sampled_psd`),
        else the disc average alone (:func:`fowt_tune.core.spectra.rotor_wind_psd`)."""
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
        return np.stack([spectra.jonswap_spectrum(w, hs, tp, self.wave_gamma)
                         if hs > 0 else np.zeros_like(w)
                         for hs, tp in zip(self.wave_height, self.wave_period)])


def _schedule(value, wind_speed):
    if isinstance(value, dict):
        return np.interp(wind_speed, value["wind_speed"], value["value"])
    return np.broadcast_to(np.asarray(value, float), np.shape(wind_speed)).astype(float)


def environment(case, wind_speed) -> Environment:
    """The case's site at some wind speeds (module docstring).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    wind_speed : array_like
        [m/s]

    Returns
    -------
    Environment
    """
    v = np.asarray(wind_speed, float)
    site = case.site
    if site.turbulence_intensity is not None:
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


def _controllers(plant, designs):
    """One batched controller per filter structure: [(design indices, Controller)]."""
    gains = [gains_from_discon(d, plant.op["pitch"], plant.wind_speed) for d in designs]
    ctrls = [controller(LoopSettings.from_discon(d), *g, gen_speed=plant.op.get("gen_speed"))
             for d, g in zip(designs, gains)]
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
    σ is the harmonic one); it enters as −B_F·B_eq·C_v (B_F the platform-load columns, C_v
    the velocity rows).
    """
    from ..core.full_plant import INPUTS

    cols = [INPUTS.index(n) for n, _, _ in PLATFORM_DOFS]
    rows = [plant.output(v) for _, v, _ in PLATFORM_DOFS]
    dofs = [d for _, _, d in PLATFORM_DOFS]
    bq = plant.hydro["quadratic_drag"][np.ix_(dofs, dofs)]
    b_eq = bq * factor * np.asarray(sigma_v)[..., None, :]
    A = plant.A - plant.B[..., cols] @ b_eq @ plant.C[..., rows, :]
    return FullPlant(wind_speed=plant.wind_speed, A=A, B=plant.B, C=plant.C, D=plant.D,
                     outputs=plant.outputs, shares=plant.shares, op=plant.op,
                     gearbox_ratio=plant.gearbox_ratio, source=plant.source,
                     releases=plant.releases, hydro=plant.hydro)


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


def _output_psd(H, wave_factor, Sv, Se):
    """PSD of each output: the wind through column 0, the sea through the wave factors."""
    hw = H[..., 0]
    he = (H * wave_factor[:, None, :]).sum(axis=-1)
    return np.abs(hw) ** 2 * Sv[..., :, None] + np.abs(he) ** 2 * Se[..., :, None]


def predict_plant(plant: FullPlant, designs, env: Environment, *, names=None, w=None,
                  model="full-order", drag=True, still_water=True) -> PredictionTable:
    """Spectral predictions of several designs on a full-order plant (module docstring).

    With the platform-load inputs (:func:`has_platform_loads`) the sea acts through the
    WAMIT first-order excitation and HydroDyn's quadratic drag is linearized at the
    predicted platform velocities (``drag``; :data:`DRAG_ITERATIONS` rounds from no drag).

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

    Returns
    -------
    PredictionTable
    """
    w = frequency_grid() if w is None else np.asarray(w, float)
    designs = list(designs)
    names = tuple(names) if names is not None else tuple(f"design {i + 1}"
                                                         for i in range(len(designs)))
    speed_row = "rotor_speed" if "rotor_speed" in plant.outputs else "gen_speed"
    speed_scale = 1.0 if speed_row == "rotor_speed" else 1.0 / plant.gearbox_ratio
    rotor_op = np.asarray(plant.op.get("rotor_speed", plant.op["gen_speed"] * speed_scale))
    Sv, Se = env.wind_psd(w, rotor_op), env.wave_psd(w)
    factor = _wave_columns(plant, w)
    loads = has_platform_loads(plant)
    outs = ("platform_pitch", speed_row, "blade_pitch", "tower_base_moment")
    vel = tuple(v for _, v, _ in PLATFORM_DOFS) if loads else ()
    n_d, n_wind = len(designs), plant.n_points
    out = {k: np.zeros((n_d, n_wind)) for k in STATISTICS}
    modes_out = {g: (np.zeros((n_d, n_wind)), np.zeros((n_d, n_wind))) for g in MAIN_GROUPS}
    stable, peak = np.zeros((n_d, n_wind), bool), np.zeros((n_d, n_wind))
    still, cycle = np.zeros((n_d, n_wind), bool), np.zeros((n_d, n_wind))
    for idx, ctrl in _controllers(plant, designs):
        if still_water:
            cycle[idx], still[idx] = surge_limit_cycle(plant, ctrl)
        sigma_v = np.zeros((len(idx), n_wind, len(vel)))
        for _ in range(DRAG_ITERATIONS if (loads and drag) else 1):
            current = _with_drag(plant, sigma_v) if (loads and drag) else plant
            loop = close_loop(current, ctrl)
            modes = loop_modes(loop)
            H = frequency_response(loop, w, modes, outputs=outs + vel)
            psd = _output_psd(H, factor, Sv, Se)                   # (V, n, nw, p)
            if vel:
                sigma_v = np.sqrt(np.trapezoid(psd[..., len(outs):], w, axis=-2))
        var = np.trapezoid(psd, w, axis=-2)
        k = {name: i for i, name in enumerate(outs)}
        out["platform_pitch_std"][idx] = np.sqrt(var[..., k["platform_pitch"]])
        out["rotor_speed_std"][idx] = np.sqrt(var[..., k[speed_row]]) * speed_scale
        out["blade_pitch_std"][idx] = np.sqrt(var[..., k["blade_pitch"]])
        out["tower_base_moment_std"][idx] = np.sqrt(var[..., k["tower_base_moment"]])
        rate = np.trapezoid(psd[..., k["blade_pitch"]] * w**2, w, axis=-1)
        out["pitch_travel_rate"][idx] = math.sqrt(2.0 / math.pi) * np.sqrt(rate)
        for m in DEL_SLOPES:
            out[f"tower_del_m{m:g}"][idx] = spectra.dirlik_del(
                psd[..., k["tower_base_moment"]], w, m, duration=DURATION, f_ref=F_REF)
        m0, _, m2, _ = spectra.psd_moments(psd[..., k[speed_row]] * speed_scale**2, w)
        g, excursion = spectra.expected_maximum(m0, m2, duration=DURATION)
        out["rotor_speed_max"][idx] = rotor_op + excursion
        peak[idx] = g
        stable[idx] = modes.stable
        for g_name in MAIN_GROUPS:
            nu, zeta = modes.of(g_name)
            modes_out[g_name][0][idx] = nu
            modes_out[g_name][1][idx] = zeta
    table = PredictionTable(designs=names, wind_speed=plant.wind_speed.copy(), values=out,
                            modes=modes_out, stable=stable, peak_factor=peak,
                            rotor_speed=rotor_op, model=model,
                            still_water_stable=still if still_water else None,
                            surge_limit_cycle=cycle if still_water else None)
    if loads:
        table.notes.append("waves: WAMIT first-order excitation; HydroDyn quadratic drag "
                           "linearized at the predicted platform velocities")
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


def case_predictions(case, designs, *, names=None, wind_speeds=None,
                     plant_model=None) -> PredictionTable:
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

    Returns
    -------
    PredictionTable

    Raises
    ------
    InputError
        No full-order plant, or a wind speed the plant has no operating point at.
    """
    from ..inputs.errors import InputError

    notes = []
    plant = case_plant(case, plant_model, notes=notes)
    if plant is None:
        raise InputError("the case has no full-order plant: give plant_model: (a file from "
                         "`fowt-tune plant`) or openfast_lin: in the case, or --plant-model",
                         path=case.path)
    if wind_speeds is None:
        index = np.flatnonzero(above_rated(plant, case.turbine.rated_wind_speed,
                                           case.turbine.min_pitch))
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
    table = predict_plant(sub, designs, env, names=names)
    carried = wave_input_carries_excitation(sub)
    if not has_platform_loads(sub) and not carried.all():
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
