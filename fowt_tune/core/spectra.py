"""Spectra of wind and sea, and the spectral statistics of a linear response.

Wind (IEC 61400-1 ed. 3): the Kaimal spectrum of the longitudinal component at the hub, the
IEC coherence (B.3) and its mean over the rotor disc, which turns the point spectrum into the
rotor-effective wind's (:func:`rotor_average_gain`; the 2-DOF engine flies this wind,
:mod:`fowt_tune.simulate.environment`). Sea: the JONSWAP spectrum (DNV-RP-C205).

Statistics of a stationary Gaussian response with one-sided PSD S(ω) [unit²·s/rad]:

- spectral moments in Hz, m_k = ∫ f^k·S_f(f) df = ∫ (ω/2π)^k·S(ω) dω (:func:`psd_moments`);
- fatigue by Dirlik's rainflow-range density (Dirlik 1985; e.g. Halfpenny 1999), the
  damage-equivalent load range over ``duration`` with N_ref = f_ref·duration cycles, as
  :func:`fowt_tune.simulate.stats.damage_equivalent_load` counts a record
  (:func:`dirlik_del`);
- the expected largest value over a duration T by Davenport's peak factor (Davenport 1964),
  g = sqrt(2·ln(ν₀T)) + 0.5772/sqrt(2·ln(ν₀T)), ν₀ = sqrt(m2/m0) the mean up-crossing rate
  (:func:`expected_maximum`).

Pure numpy; no I/O.
"""

from __future__ import annotations

import functools
import math

import numpy as np

#: IEC 61400-1 turbulence categories: I_ref. [-]
TURBULENCE_CATEGORIES = {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}
#: Frequencies per block of :func:`rotor_average_gain` (bounds its memory). [-]
GAIN_BLOCK = 1024
#: Euler's constant in Davenport's peak factor. [-]
EULER_GAMMA = 0.5772156649015329


@functools.lru_cache(maxsize=8)
def _gauss_legendre(nodes):
    """Gauss–Legendre nodes and weights on [−1, 1] (cached: an eigenvalue problem)."""
    return np.polynomial.legendre.leggauss(nodes)


def kaimal_spectrum(f, mean, sigma, hub_height):
    """IEC 61400-1 Kaimal spectrum of the longitudinal wind component.

    Parameters
    ----------
    f : array_like
        Frequency. [Hz]
    mean : float
        Mean hub-height wind speed. [m/s]
    sigma : float
        Standard deviation of the longitudinal component. [m/s]
    hub_height : float
        Hub height above the ground or sea surface. [m]

    Returns
    -------
    numpy.ndarray
        One-sided spectral density. [m²/s²/Hz]
    """
    lam = 0.7 * hub_height if hub_height < 60.0 else 42.0
    length = 8.1 * lam
    f = np.asarray(f, float)
    return sigma**2 * 4.0 * length / mean / (1.0 + 6.0 * f * length / mean) ** (5.0 / 3.0)


def iec_coherence(distance, f, mean, hub_height):
    """IEC 61400-1 (ed. 3, B.3) coherence of the longitudinal wind between two points.

    Parameters
    ----------
    distance : array_like
        Separation in the rotor plane. [m]
    f : array_like
        Frequency. [Hz]
    mean : float
        Mean hub-height wind speed. [m/s]
    hub_height : float
        [m] (the scale Lambda = 0.7·z below 60 m, else 42 m; L_c = 8.1·Lambda).

    Returns
    -------
    numpy.ndarray
        Coherence in [0, 1]. [-]
    """
    lam = 0.7 * hub_height if hub_height < 60.0 else 42.0
    lc = 8.1 * lam
    r = np.asarray(distance, float)
    return np.exp(-12.0 * np.sqrt((np.asarray(f, float) * r / mean) ** 2
                                  + (0.12 * r / lc) ** 2))


def rotor_average_gain(f, mean, hub_height, rotor_radius, nodes=200):
    """gamma²(f): the rotor-effective wind's spectrum over the point spectrum.

    The mean of :func:`iec_coherence` over two independent uniform points of the rotor disc,
    by Gauss–Legendre quadrature over their distance r with the disc's distance density
    p_R(r) = 4r/(πR²)·(arccos(r/2R) − (r/2R)·sqrt(1 − (r/2R)²)) on [0, 2R].

    Evaluated in blocks of :data:`GAIN_BLOCK` frequencies (memory bounded whatever the
    length of ``f``); in each block the nodes whose coherence underflows to exactly 0 at
    the block's lowest frequency are left out of the sum (they add nothing: the coherence
    falls with f and with r).

    Parameters
    ----------
    f : array_like
        Frequency. [Hz]
    mean : float
        Mean hub-height wind speed. [m/s]
    hub_height : float
        [m]
    rotor_radius : float
        [m]
    nodes : int
        Quadrature nodes.

    Returns
    -------
    numpy.ndarray
        gamma² in (0, 1], the shape of ``f``. [-]
    """
    x, w = _gauss_legendre(nodes)
    r = rotor_radius * (x + 1.0)                     # [0, 2R], increasing
    q = r / (2.0 * rotor_radius)
    density = 4.0 * r / (math.pi * rotor_radius**2) * (np.arccos(q) - q * np.sqrt(1.0 - q**2))
    weights = w * rotor_radius * density             # ∫ p_R dr = 1
    total = weights.sum()
    f = np.asarray(f, float)
    flat = f.reshape(-1)
    out = np.empty(flat.shape)
    for start in range(0, flat.size, GAIN_BLOCK):
        block = flat[start:start + GAIN_BLOCK]
        nonzero = np.flatnonzero(iec_coherence(r, block.min(), mean, hub_height))
        # whole groups of nodes, so the sum runs over the same lanes as over all nodes
        used = min(nodes, -(-(int(nonzero[-1]) + 1 if nonzero.size else 0) // 32) * 32)
        coh = iec_coherence(r[:used], block[:, None], mean, hub_height)
        out[start:start + GAIN_BLOCK] = coh @ weights[:used] / total
    return out.reshape(f.shape)


def jonswap_spectrum(omega, hs, tp, gamma):
    """JONSWAP wave spectrum (DNV-RP-C205 form, see module docstring).

    Parameters
    ----------
    omega : array_like
        Wave frequency. [rad/s]
    hs : float
        Significant wave height. [m]
    tp : float
        Peak period. [s]
    gamma : float
        Peak enhancement factor. [-]

    Returns
    -------
    numpy.ndarray
        One-sided spectral density of the elevation. [m²·s/rad]
    """
    w = np.asarray(omega, float)
    wp = 2.0 * math.pi / tp
    out = np.zeros_like(w)
    pos = w > 0
    w = w[pos]
    sigma = np.where(w <= wp, 0.07, 0.09)
    pm = 5.0 / 16.0 * hs**2 * wp**4 * w**-5 * np.exp(-1.25 * (w / wp) ** -4)
    out[pos] = (1.0 - 0.287 * math.log(gamma)) * pm * gamma ** np.exp(
        -((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
    return out


def ntm_sigma(mean, i_ref):
    """IEC normal turbulence model: sigma_u = I_ref·(0.75·V + 5.6).

    Parameters
    ----------
    mean : array_like
        Hub-height mean wind speed. [m/s]
    i_ref : float
        Reference turbulence intensity (:data:`TURBULENCE_CATEGORIES`). [-]

    Returns
    -------
    numpy.ndarray
        [m/s]
    """
    return i_ref * (0.75 * np.asarray(mean, float) + 5.6)


def rotor_wind_psd(w, mean, sigma, hub_height, rotor_radius):
    """One-sided PSD of the rotor-effective wind speed per rad/s.

    The Kaimal spectrum times the disc-averaged coherence (:func:`rotor_average_gain`),
    S_ω(ω) = S_f(ω/2π)·γ²(ω/2π)/(2π).

    Parameters
    ----------
    w : array_like
        [rad/s]
    mean : float
        [m/s]
    sigma : float
        Standard deviation of the hub-point longitudinal wind. [m/s]
    hub_height : float
        [m]
    rotor_radius : float
        [m]

    Returns
    -------
    numpy.ndarray
        [m²/s²·s/rad]
    """
    f = np.asarray(w, float) / (2.0 * math.pi)
    return (kaimal_spectrum(f, mean, sigma, hub_height)
            * rotor_average_gain(f, mean, hub_height, rotor_radius) / (2.0 * math.pi))


def psd_moments(psd, w):
    """Spectral moments m0, m1, m2, m4 in Hz of a one-sided PSD given per rad/s.

    Trapezoidal rule over ``w`` (any increasing grid).

    Parameters
    ----------
    psd : array_like, shape (..., nw)
        S(ω). [unit²·s/rad]
    w : array_like, shape (nw,)
        [rad/s]

    Returns
    -------
    m0, m1, m2, m4 : numpy.ndarray, shape (...)
        [unit²·Hz^k]
    """
    psd = np.asarray(psd, float)
    f = np.asarray(w, float) / (2.0 * math.pi)
    return tuple(np.trapezoid(psd * f**k, np.asarray(w, float), axis=-1) for k in (0, 1, 2, 4))


def dirlik_del(psd, w, m, duration=600.0, f_ref=1.0):
    """Damage-equivalent load range of a Gaussian response by Dirlik's method.

    With x_m = (m1/m0)·sqrt(m2/m4), γ = m2/sqrt(m0·m4) and
    D1 = 2(x_m − γ²)/(1 + γ²), R = (γ − x_m − D1²)/(1 − γ − D1 + D1²),
    D2 = (1 − γ − D1 + D1²)/(1 − R), D3 = 1 − D1 − D2, Q = 1.25(γ − D3 − D2·R)/D1, the
    rainflow range S has the density p(S) = [D1/Q·e^(−Z/Q) + D2·Z/R²·e^(−Z²/2R²) +
    D3·Z·e^(−Z²/2)]/(2·sqrt(m0)), Z = S/(2·sqrt(m0)), so
    E[S^m] = (2·sqrt(m0))^m·[D1·Q^m·Γ(1 + m) + 2^(m/2)·Γ(1 + m/2)·(D2·|R|^m + D3)].
    Cycles occur at the peak rate E[P] = sqrt(m4/m2); over ``duration`` they do the damage
    of N_ref = f_ref·duration cycles of range DEL = (E[P]·E[S^m]/f_ref)^(1/m).

    Parameters
    ----------
    psd : array_like, shape (..., nw)
        One-sided PSD of the load. [unit²·s/rad]
    w : array_like, shape (nw,)
        [rad/s]
    m : float
        Wöhler slope (a number, not an array). [-]
    duration : float
        [s] (the DEL does not depend on it for a stationary process; kept for the
        definition).
    f_ref : float
        [Hz]

    Returns
    -------
    numpy.ndarray, shape (...)
        DEL range. [unit]
    """
    gamma_fn = math.gamma
    m0, m1, m2, m4 = psd_moments(psd, w)
    with np.errstate(invalid="ignore", divide="ignore"):
        xm = m1 / m0 * np.sqrt(m2 / m4)
        g = m2 / np.sqrt(m0 * m4)
        d1 = 2.0 * (xm - g**2) / (1.0 + g**2)
        r = (g - xm - d1**2) / (1.0 - g - d1 + d1**2)
        d2 = (1.0 - g - d1 + d1**2) / (1.0 - r)
        d3 = 1.0 - d1 - d2
        q = 1.25 * (g - d3 - d2 * r) / d1
        moment = (2.0 * np.sqrt(m0)) ** m * (
            d1 * q**m * gamma_fn(1.0 + m)
            + 2.0 ** (m / 2.0) * gamma_fn(1.0 + m / 2.0) * (d2 * np.abs(r) ** m + d3))
        cycles = np.sqrt(m4 / m2) * duration
        out = (cycles * moment / (f_ref * duration)) ** (1.0 / m)
    return np.where(m0 > 0, out, 0.0)


def expected_maximum(m0, m2, duration=600.0):
    """Davenport's peak factor and the expected largest excursion over a duration.

    Parameters
    ----------
    m0 : array_like
        Variance. [unit²]
    m2 : array_like
        Second spectral moment in Hz. [unit²·Hz²]
    duration : float
        [s]

    Returns
    -------
    g : numpy.ndarray
        Peak factor (module docstring). [-]
    excursion : numpy.ndarray
        g·sqrt(m0): the expected maximum over the mean. [unit]
    """
    m0 = np.asarray(m0, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        nu0 = np.sqrt(np.asarray(m2, float) / m0)
        a = np.sqrt(2.0 * np.log(np.maximum(nu0 * duration, math.e)))
    g = a + EULER_GAMMA / a
    return g, g * np.sqrt(m0)


def rotor_harmonic_gain(f, mean, hub_height, rotor_radius, harmonic, *, radial_nodes=12,
                        azimuth_nodes=48):
    """G_n(f): the n-th azimuthal harmonic of the IEC coherence over the rotor.

    G_n(f) = ∫∫ w(r1)·w(r2)·C_n(r1, r2, f) dr1 dr2 with the disc weight w(r) = 2r/R² and
    C_n = (1/2π)∫ Coh(d, f)·cos(nθ) dθ, d² = r1² + r2² − 2·r1·r2·cos θ: G_0 is the
    disc-average gain γ² (:func:`rotor_average_gain`, by another quadrature), and G_n with
    n a multiple of the blade count is the part of the turbulence that the rotating blades
    sample at n times the rotor frequency (:func:`rotor_wind_psd`).

    Parameters
    ----------
    f : array_like
        Frequency. [Hz]
    mean : float
        [m/s]
    hub_height : float
        [m]
    rotor_radius : float
        [m]
    harmonic : int
        n. [-]
    radial_nodes, azimuth_nodes : int
        Gauss–Legendre nodes in radius and uniform nodes in azimuth.

    Returns
    -------
    numpy.ndarray
        The shape of ``f``. [-]
    """
    dd, kernel = _harmonic_kernel(rotor_radius, harmonic, radial_nodes, azimuth_nodes)
    f = np.asarray(f, float)
    flat = f.reshape(-1)
    out = np.empty(flat.shape)
    for start in range(0, flat.size, 256):
        block = flat[start:start + 256]
        out[start:start + 256] = iec_coherence(dd, block[:, None], mean, hub_height) @ kernel
    return out.reshape(f.shape)


@functools.lru_cache(maxsize=32)
def _harmonic_kernel(rotor_radius, harmonic, radial_nodes, azimuth_nodes):
    """The distinct point distances of :func:`rotor_harmonic_gain`'s quadrature and their
    weights: the integrand is symmetric in r1 ↔ r2 and in θ ↔ 2π − θ (the midpoint nodes
    pair up), so each distance is kept once with the weights of its copies summed."""
    x, wx = _gauss_legendre(radial_nodes)
    r = 0.5 * rotor_radius * (x + 1.0)
    w = 0.5 * rotor_radius * wx * 2.0 * r / rotor_radius**2          # ∫ w dr = 1
    theta = (np.arange(azimuth_nodes) + 0.5) * 2.0 * math.pi / azimuth_nodes
    i, j = np.triu_indices(radial_nodes)
    half = theta[: (azimuth_nodes + 1) // 2]
    # θ_k and θ_(N−1−k) have the same cosine; the middle node of an odd N stands alone
    copies = np.where(np.arange(len(half)) == azimuth_nodes - 1 - np.arange(len(half)),
                      1.0, 2.0)
    d = np.sqrt(np.maximum(r[i, None] ** 2 + r[j, None] ** 2
                           - 2.0 * r[i, None] * r[j, None] * np.cos(half)[None, :], 0.0))
    pair = np.where(i == j, 1.0, 2.0) * w[i] * w[j]
    kernel = pair[:, None] * (copies * np.cos(harmonic * half))[None, :] / azimuth_nodes
    dd, kk = d.ravel(), kernel.ravel()
    dd.setflags(write=False)
    kk.setflags(write=False)
    return dd, kk


def rotationally_sampled_psd(w, mean, sigma, hub_height, rotor_radius, rotor_speed,
                             blades=3, harmonics=2):
    """One-sided PSD of the collective rotor-effective wind of rotating blades per rad/s.

    For a rotor of ``blades`` blades turning at Ω the collective (blade-summed) sampling of
    a frozen IEC field keeps the azimuthal harmonics n = k·blades of the coherence, each
    shifted by n·Ω (rotational sampling)::

        S(f) = Σ_n S_u(|f − n·f_Ω|)·G_n(|f − n·f_Ω|),   n = 0, ±B, ±2B, …,  f_Ω = Ω/2π

    n = 0 is the disc-averaged rotor-effective wind (:func:`rotor_wind_psd`); the others
    put turbulence energy around 3P, 6P, … (the tower-band forcing of an azimuth-averaged
    model). G_n is :func:`rotor_harmonic_gain` on a log grid, interpolated.

    Parameters
    ----------
    w : array_like
        [rad/s]
    mean : float
        [m/s]
    sigma : float
        [m/s]
    hub_height : float
        [m]
    rotor_radius : float
        [m]
    rotor_speed : float
        Ω. [rad/s]
    blades : int
    harmonics : int
        Highest k of n = ±k·blades. [-]

    Returns
    -------
    numpy.ndarray
        [m²/s²·s/rad]
    """
    f = np.asarray(w, float) / (2.0 * math.pi)
    f_rot = rotor_speed / (2.0 * math.pi)
    grid = np.logspace(-4.0, math.log10(max(4.0, f.max() + (harmonics * blades + 1) * f_rot)),
                       160)
    out = kaimal_spectrum(f, mean, sigma, hub_height) * rotor_average_gain(
        f, mean, hub_height, rotor_radius)
    for k in range(1, harmonics + 1):
        n = k * blades
        gain = np.clip(rotor_harmonic_gain(grid, mean, hub_height, rotor_radius, n), 0.0, None)
        for shifted in (np.abs(f - n * f_rot), f + n * f_rot):
            g = np.interp(np.log(np.maximum(shifted, grid[0])), np.log(grid), gain)
            out = out + kaimal_spectrum(shifted, mean, sigma, hub_height) * g
    return out / (2.0 * math.pi)
