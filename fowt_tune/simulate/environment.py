"""Wind and wave inputs of a simulation, as time series on a uniform grid.

Wind (hub-height, horizontal, along +x = downwind)
    ``constant:V`` (or just ``V``), ``steps:V0@t0,V1@t1,...`` (piecewise constant from each
    time on), ``file:PATH`` (two columns: time [s], speed [m/s], comma or whitespace separated,
    ``#`` comments; linearly interpolated, held constant beyond its ends) and
    ``kaimal:V,CATEGORY[,seed=N]`` — turbulent wind at the hub point with the IEC 61400-1
    (ed. 3) normal turbulence model and Kaimal spectrum of the longitudinal component::

        sigma_u = I_ref·(0.75·V + 5.6)                 (NTM; I_ref = 0.16 / 0.14 / 0.12 for
                                                        categories A / B / C, or ``ti=...``
                                                        to give sigma_u/V directly)
        Lambda  = 0.7·z_hub (z_hub < 60 m) else 42 m,   L_u = 8.1·Lambda
        S_u(f)  = sigma_u²·4·L_u/V / (1 + 6·f·L_u/V)^(5/3)          [m²/s²/Hz]

    synthesised as a sum of cosines at f_k = k/T (T the duration), amplitudes
    sqrt(2·S_u(f_k)·Δf) and uniform random phases from ``numpy.random.default_rng(seed)``
    (inverse real FFT), so a seed gives the same wind for the same duration and grid; the
    variance is that of the spectrum truncated at 1/T (content below 1/T is missing).

    The simulator flies the *rotor-effective* wind (``average=rotor``, the default): the
    longitudinal wind averaged over the rotor disc of radius R, whose spectrum is the point
    spectrum times the disc-averaged IEC coherence (IEC 61400-1 ed. 3, B.3, as TurbSim's
    IEC coherence model)::

        Coh(r, f) = exp(−12·sqrt((f·r/V)² + (0.12·r/L_c)²)),   L_c = 8.1·Lambda
        S_eff(f)  = S_u(f)·gamma²(f),  gamma²(f) = ∫₀^{2R} Coh(r, f)·p_R(r) dr

    with p_R the distance density of two uniform points of a disc,
    p_R(r) = 4r/(πR²)·(arccos(r/2R) − (r/2R)·sqrt(1 − (r/2R)²)) (:func:`rotor_average_gain`).
    ``average=point`` flies the hub-point wind instead (more high-frequency load than any
    rotor sees).

Waves (platform pitch moment, first-order, heading 0: waves travel along +x, aligned with
the wind)
    ``none``, ``regular:H,T`` (height [m], period [s]), ``jonswap:Hs,Tp[,gamma][,seed=N]`` and
    ``file:PATH`` (two columns: time [s], pitch moment [N·m], positive nose-down).

    The moment comes from the WAMIT first-order excitation file (``.3``; columns PER, BETA,
    I, Mod, Pha [deg], Re, Im). WAMIT nondimensionalises the exciting force of mode i per unit
    wave amplitude A as ``X̄_i = X_i / (rho·g·A·ULEN^m)``, m = 2 for forces (i = 1..3) and
    m = 3 for moments (i = 4..6), and the force in time is ``Re(A·X_i·exp(iωt))`` for a wave
    elevation ``Re(A·exp(iωt))`` at the origin. So the pitch moment (mode 5, positive by the
    right-hand rule about +y: nose toward +x, i.e. nose-down/downwind as phi) is::

        tau_w(t) = rho·g·ULEN³ · Σ_k a_k·|X̄_5(ω_k)|·cos(ω_k·t + ∠X̄_5(ω_k) + ε_k)

    with a_k = H/2 (regular) or sqrt(2·S(ω_k)·Δω) for the JONSWAP spectrum (DNV-RP-C205)::

        S(ω) = (1 − 0.287·ln γ)·5/16·Hs²·ωp⁴·ω⁻⁵·exp(−5/4·(ω/ωp)⁻⁴)·γ^exp(−(ω−ωp)²/(2σ²ωp²)),
        σ = 0.07 (ω ≤ ωp), 0.09 (ω > ωp),   ωp = 2π/Tp.

    X̄_5 is interpolated linearly (real and imaginary parts) in ω and set to zero outside the
    file's frequency range. rho = 1025 kg/m³, g = 9.80665 m/s², ULEN = 1 m by default (the
    VolturnUS-S files use ULEN = 1: their hydrostatic C55 × rho·g equals 2.19e9 N·m/rad).
    Second-order (slow-drift) loads, heave/surge coupling and the wave-induced relative
    velocity at the rotor are not modelled.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.spectra import (GAIN_BLOCK, TURBULENCE_CATEGORIES, iec_coherence,  # noqa: F401
                            jonswap_spectrum, kaimal_spectrum, rotor_average_gain)
from ..inputs.errors import InputError, read_user_text
from ..readers.wamit import WaveExcitation

#: Sea-water density and gravity used with WAMIT data. [kg/m³], [m/s²]
RHO_WATER = 1025.0
GRAVITY = 9.80665


@dataclass(frozen=True)
class WindSpec:
    """A wind input. ``kind`` is constant | steps | file | kaimal (see module docstring)."""

    kind: str
    mean: float = 0.0
    steps: tuple = ()              # ((time, speed), ...)
    path: Path | None = None
    turbulence: float | None = None  # sigma_u / V for kaimal (from I_ref or ti)
    i_ref: float | None = None
    seed: int = 0
    text: str = ""
    average: str = "rotor"           # kaimal: rotor (disc-averaged) | point (hub point)


@dataclass(frozen=True)
class WaveSpec:
    """A wave input. ``kind`` is none | regular | jonswap | file (see module docstring)."""

    kind: str
    height: float = 0.0            # H (regular) or Hs (jonswap) [m]
    period: float = 0.0            # T (regular) or Tp (jonswap) [s]
    gamma: float = 3.3
    seed: int = 0
    path: Path | None = None
    text: str = ""


def _split_options(body: str):
    positional, options = [], {}
    for part in [p.strip() for p in body.split(",") if p.strip()]:
        if "=" in part:
            key, value = part.split("=", 1)
            options[key.strip().lower()] = value.strip()
        else:
            positional.append(part)
    return positional, options


def _number(text, what, source, positive=True):
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"{what}: '{text}' is not a number", field=source) from None
    if not math.isfinite(value) or (positive and value <= 0):
        raise InputError(f"{what} must be a positive number, got {text}", field=source)
    return value


def _seed(options, source):
    if "seed" not in options:
        return 0
    try:
        seed = int(options["seed"])
    except ValueError:
        raise InputError(f"seed must be an integer, got {options['seed']!r}",
                         field=source) from None
    if not 0 <= seed < 2**63:
        raise InputError(f"seed must be an integer in [0, 2**63), got {seed}", field=source)
    return seed


def parse_wind(text: str, base: Path | None = None) -> WindSpec:
    """Parse a wind specification (``16``, ``constant:16``, ``steps:12@0,14@100``,
    ``file:wind.csv``, ``kaimal:16,B,seed=3`` or ``kaimal:16,ti=0.1,seed=3``).

    Parameters
    ----------
    text : str
    base : Path, optional
        Folder that relative file names are resolved from (default: working directory).

    Returns
    -------
    WindSpec

    Raises
    ------
    InputError
        For an unknown kind, a missing or non-numeric value or an unknown category.
    """
    src = "--wind"
    text = str(text).strip()
    kind, _, body = text.partition(":")
    kind = kind.strip().lower()
    if not body:
        try:
            return WindSpec("constant", mean=_number(kind, "wind speed", src), text=text)
        except InputError:
            if kind not in ("constant", "steps", "file", "kaimal"):
                raise InputError(f"unknown wind '{text}' (expected V, constant:V, "
                                 f"steps:V@t,..., file:PATH or kaimal:V,CATEGORY[,seed=N])",
                                 field=src) from None
    if kind == "constant":
        return WindSpec("constant", mean=_number(body, "wind speed", src), text=text)
    if kind == "steps":
        steps = []
        for part in [p for p in body.split(",") if p.strip()]:
            speed, _, time = part.partition("@")
            steps.append((_number(time or "0", "step time", src, positive=False),
                          _number(speed, "step wind speed", src)))
        if not steps:
            raise InputError("steps: give speed@time pairs, e.g. steps:12@0,14@100", field=src)
        steps.sort()
        return WindSpec("steps", mean=steps[0][1], steps=tuple(steps), text=text)
    if kind == "file":
        path = Path(body.strip())
        if base is not None and not path.is_absolute():
            path = base / path
        data = _read_two_columns(path, "wind file")
        return WindSpec("file", mean=float(data[0, 1]), path=path, text=text)
    if kind == "kaimal":
        positional, options = _split_options(body)
        if not positional:
            raise InputError("kaimal: give the mean speed, e.g. kaimal:16,B,seed=1", field=src)
        mean = _number(positional[0], "mean wind speed", src)
        i_ref = None
        if "ti" in options:
            ti = _number(options["ti"], "turbulence intensity", src, positive=False)
            if ti < 0:
                raise InputError("ti must be >= 0", field=src)
        else:
            category = (positional[1] if len(positional) > 1 else "B").upper()
            if category not in TURBULENCE_CATEGORIES:
                raise InputError(f"unknown turbulence category '{category}' (expected "
                                 f"{', '.join(TURBULENCE_CATEGORIES)} or ti=...)", field=src)
            i_ref = TURBULENCE_CATEGORIES[category]
            ti = i_ref * (0.75 * mean + 5.6) / mean
        average = options.get("average", "rotor").lower()
        if average not in ("rotor", "point"):
            raise InputError(f"average must be 'rotor' (the rotor-effective wind) or 'point' "
                             f"(the hub point), got {options['average']!r}", field=src)
        return WindSpec("kaimal", mean=mean, turbulence=ti, i_ref=i_ref,
                        seed=_seed(options, src), text=text, average=average)
    raise InputError(f"unknown wind kind '{kind}' (constant, steps, file, kaimal)", field=src)


def parse_waves(text: str, base: Path | None = None) -> WaveSpec:
    """Parse a wave specification (``none``, ``regular:H,T``, ``jonswap:Hs,Tp[,gamma][,seed=N]``
    or ``file:PATH`` with time [s] and pitch moment [N·m]).

    Parameters
    ----------
    text : str
        The specification.
    base : Path, optional
        Folder that relative ``file:`` paths are relative to.

    Returns
    -------
    WaveSpec

    Raises
    ------
    InputError
    """
    src = "--waves"
    text = str(text or "none").strip()
    kind, _, body = text.partition(":")
    kind = kind.strip().lower()
    if kind in ("none", "still", ""):
        return WaveSpec("none", text=text)
    positional, options = _split_options(body)
    if kind == "regular":
        if len(positional) != 2:
            raise InputError("regular waves: give height and period, e.g. regular:2,10",
                             field=src)
        return WaveSpec("regular", height=_number(positional[0], "wave height", src),
                        period=_number(positional[1], "wave period", src), text=text)
    if kind == "jonswap":
        if len(positional) < 2:
            raise InputError("jonswap: give Hs and Tp, e.g. jonswap:1.5,11,2,seed=1",
                             field=src)
        gamma = _number(positional[2], "peak enhancement gamma", src) if len(
            positional) > 2 else _number(options.get("gamma", 3.3), "peak enhancement "
                                         "gamma", src)
        if not 1 <= gamma <= 20:
            raise InputError(f"gamma must be in [1, 20], got {gamma:g}", field=src)
        return WaveSpec("jonswap", height=_number(positional[0], "Hs", src),
                        period=_number(positional[1], "Tp", src), gamma=gamma,
                        seed=_seed(options, src), text=text)
    if kind == "file":
        path = Path(body.strip())
        if base is not None and not path.is_absolute():
            path = base / path
        _read_two_columns(path, "wave moment file")
        return WaveSpec("file", path=path, text=text)
    raise InputError(f"unknown wave kind '{kind}' (none, regular, jonswap, file)", field=src)


def _read_two_columns(path: Path, what: str) -> np.ndarray:
    path = Path(path)
    lines = read_user_text(path, what, errors="replace").splitlines()
    rows = []
    for lineno, raw in enumerate(lines, start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.replace(",", " ").replace(";", " ").split()
        try:
            values = [float(p) for p in parts[:2]]
        except ValueError:
            if not rows:
                continue          # a header line
            raise InputError(f"not a number in '{raw.strip()}'", path=path,
                             line=lineno) from None
        if len(values) < 2 or not all(map(math.isfinite, values)):
            raise InputError("expected two finite numbers (time, value)", path=path,
                             line=lineno)
        rows.append(values)
    if len(rows) < 1:
        raise InputError(f"the {what} has no data rows", path=path)
    data = np.array(rows)
    if (np.diff(data[:, 0]) <= 0).any():
        raise InputError("times must be strictly increasing", path=path)
    return data


# --------------------------------------------------------------------------- spectra
@functools.lru_cache(maxsize=16)
def _rotor_amplitude_gain(mean, hub_height, rotor_radius, n_freq, duration):
    """sqrt(gamma²) at f_k = k/duration, k < n_freq, read-only: the rotor-effective wind of
    one mean speed and grid is shared by every tuning and seed flown on it. [-]"""
    gain = np.sqrt(rotor_average_gain(np.arange(n_freq) / duration, mean, hub_height,
                                      rotor_radius))
    gain.flags.writeable = False
    return gain


def _random_sum(amplitudes, phases, n_period, n):
    """x_j = Σ_k a_k·cos(2π·k·j/n_period + phase_k), k = 0..n_period/2, j = 0..n−1, via the
    inverse real FFT over one period (repeated beyond it)."""
    spec = np.zeros(n_period // 2 + 1, complex)
    m = min(len(amplitudes), len(spec))
    spec[:m] = 0.5 * n_period * amplitudes[:m] * np.exp(1j * phases[:m])
    one = np.fft.irfft(spec, n_period)
    return one[np.arange(n) % n_period]


def _period_samples(period, time_step, n):
    if period is None:
        return n
    n_period = int(round(period / time_step))
    if n_period < 2:
        raise InputError(f"the period {period:g} s is shorter than two samples")
    return n_period


def _phases(seed, n_freq):
    """Uniform phases of the first ``n_freq`` frequencies: the same seed gives the same
    phase to the same frequency whatever the sampling step."""
    return np.random.default_rng(seed).uniform(0.0, 2 * math.pi, n_freq)


# --------------------------------------------------------------------------- series
def wind_series(spec: WindSpec, time_step: float, n: int, hub_height: float,
                period: float | None = None, rotor_radius: float | None = None) -> np.ndarray:
    """Wind speed at t_j = j·time_step, j = 0..n−1 (rotor-effective with ``rotor_radius``).

    Parameters
    ----------
    spec : WindSpec
    time_step : float
        Grid spacing. [s]
    n : int
        Number of samples.
    hub_height : float
        For the Kaimal length scale. [m]
    period : float, optional
        Period of the synthesised turbulence, the frequency step is 1/period (default
        n·time_step). Keep it fixed to get the same wind at another time step. [s]
    rotor_radius : float, optional
        Kaimal wind with ``average=rotor``: average it over a rotor disc of this radius
        (:func:`rotor_average_gain`); without it, the hub-point wind. [m]

    Returns
    -------
    numpy.ndarray
        Wind speed. [m/s]
    """
    t = np.arange(n) * time_step
    if spec.kind == "constant":
        return np.full(n, spec.mean)
    if spec.kind == "steps":
        times = np.array([s[0] for s in spec.steps])
        speeds = np.array([s[1] for s in spec.steps])
        idx = np.searchsorted(times, t, side="right") - 1
        return speeds[np.clip(idx, 0, len(speeds) - 1)]
    if spec.kind == "file":
        data = _read_two_columns(spec.path, "wind file")
        return np.interp(t, data[:, 0], data[:, 1])
    if spec.kind == "kaimal":
        sigma = spec.turbulence * spec.mean
        n_period = _period_samples(period, time_step, n)
        duration = n_period * time_step
        f = np.arange(n_period // 2 + 1) / duration
        amp = np.sqrt(2.0 * kaimal_spectrum(f, spec.mean, sigma, hub_height) / duration)
        if rotor_radius is not None and spec.average == "rotor":
            amp *= _rotor_amplitude_gain(float(spec.mean), float(hub_height),
                                         float(rotor_radius), len(f), float(duration))
        amp[0] = 0.0
        return spec.mean + _random_sum(amp, _phases(spec.seed, len(f)), n_period, n)
    raise ValueError(spec.kind)


def _interp_excitation(exc: WaveExcitation, omega):
    re_ = np.interp(omega, exc.omega, exc.x.real, left=0.0, right=0.0)
    im_ = np.interp(omega, exc.omega, exc.x.imag, left=0.0, right=0.0)
    return re_ + 1j * im_


def wave_series(spec: WaveSpec, time_step: float, n: int, excitation: WaveExcitation | None,
                *, rho: float = RHO_WATER, g: float = GRAVITY, ulen: float | None = None,
                period: float | None = None):
    """Wave elevation at the origin and first-order pitch moment at t_j = j·time_step.

    Parameters
    ----------
    spec : WaveSpec
    time_step : float
        [s]
    n : int
        Number of samples.
    excitation : WaveExcitation or None
        Needed for regular and JONSWAP waves.
    rho, g : float
        Water density [kg/m³], gravity [m/s²].
    ulen : float, optional
        WAMIT length scale ULEN; default ``excitation.ulen``. [m]
    period : float, optional
        Period of the irregular sea (frequency step 2π/period; default n·time_step). [s]

    Returns
    -------
    elevation : numpy.ndarray
        Wave elevation at the origin (NaN for ``file``). [m]
    moment : numpy.ndarray
        Pitch moment, positive nose-down. [N·m]
    """
    t = np.arange(n) * time_step
    if spec.kind == "none":
        return np.zeros(n), np.zeros(n)
    if spec.kind == "file":
        data = _read_two_columns(spec.path, "wave moment file")
        return np.full(n, np.nan), np.interp(t, data[:, 0], data[:, 1])
    if excitation is None:
        raise InputError(f"waves '{spec.text}' need a WAMIT excitation file (--wamit FILE.3)")
    scale = rho * g * (excitation.ulen if ulen is None else ulen) ** 3
    if spec.kind == "regular":
        w = 2.0 * math.pi / spec.period
        x = complex(_interp_excitation(excitation, np.array([w]))[0])
        if x == 0:
            raise InputError(f"the wave period {spec.period:g} s is outside the WAMIT file's "
                             f"range", path=excitation.path)
        a = 0.5 * spec.height
        return a * np.cos(w * t), scale * a * np.abs(x) * np.cos(w * t + np.angle(x))
    n_period = _period_samples(period, time_step, n)
    dw = 2.0 * math.pi / (n_period * time_step)
    w = np.arange(n_period // 2 + 1) * dw
    amp = np.sqrt(2.0 * jonswap_spectrum(w, spec.height, spec.period, spec.gamma) * dw)
    phases = _phases(spec.seed, len(w))
    x = _interp_excitation(excitation, w)
    elevation = _random_sum(amp, phases, n_period, n)
    moment = scale * _random_sum(amp * np.abs(x), phases + np.angle(x), n_period, n)
    return elevation, moment
