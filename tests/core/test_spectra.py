"""Spectral statistics (fowt_tune.core.spectra) against closed forms, rainflow counting of
synthetic Gaussian records and Monte-Carlo maxima."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fowt_tune.core import spectra


def _record(psd_fn, duration, dt, seed):
    """A Gaussian record with one-sided PSD psd_fn(w) [per rad/s] by random phases."""
    n = int(round(duration / dt))
    w = 2 * math.pi * np.fft.rfftfreq(n, dt)
    dw = w[1] - w[0]
    amp = np.sqrt(2.0 * psd_fn(w) * dw)
    phase = np.random.default_rng(seed).uniform(0, 2 * math.pi, len(w))
    spec = 0.5 * n * amp * np.exp(1j * phase)
    return np.fft.irfft(spec, n)


def test_moments_of_a_flat_band_are_closed_form():
    a, b, c = 0.5, 2.0, 3.0
    w = np.linspace(a, b, 20001)
    m0, m1, m2, m4 = spectra.psd_moments(np.full_like(w, c), w)
    two_pi = 2 * math.pi
    assert m0 == pytest.approx(c * (b - a))
    assert m1 == pytest.approx(c * (b**2 - a**2) / (2 * two_pi))
    assert m2 == pytest.approx(c * (b**3 - a**3) / (3 * two_pi**2))
    assert m4 == pytest.approx(c * (b**5 - a**5) / (5 * two_pi**4))


def test_narrow_band_dirlik_is_the_rayleigh_closed_form():
    # a narrow band at w0: ranges are Rayleigh with E[S^m] = (2 sqrt(2 m0))^m Γ(1 + m/2),
    # cycles at w0/2π
    w0, half = 1.3, 0.002
    w = np.linspace(w0 - half, w0 + half, 401)
    psd = np.full_like(w, 2.0)
    m0 = spectra.psd_moments(psd, w)[0]
    for m in (3.0, 4.0):
        expected = (w0 / (2 * math.pi) * (2 * math.sqrt(2 * m0)) ** m
                    * math.gamma(1 + m / 2)) ** (1 / m)
        assert spectra.dirlik_del(psd, w, m) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("m", [3.0, 4.0])
def test_dirlik_matches_rainflow_of_a_broadband_record(m):
    from fowt_tune.simulate.stats import damage_equivalent_load

    # a platform-like low-frequency peak plus a wave band plus a tower peak
    def psd(w):
        peak = lambda w0, z, s: s / ((1 - (w / w0) ** 2) ** 2 + (2 * z * w / w0) ** 2)
        return peak(0.2, 0.15, 1.0) + peak(0.8, 0.1, 0.3) + peak(2.8, 0.05, 0.02)

    w = np.linspace(1e-3, 12.0, 24000)
    dels = [damage_equivalent_load(_record(psd, 3600.0, 0.05, seed), 3600.0, m=m)
            for seed in range(6)]
    assert spectra.dirlik_del(psd(w), w, m) == pytest.approx(np.mean(dels), rel=0.05)


def test_davenport_expected_maximum_matches_monte_carlo():
    def psd(w):
        return 1.0 / ((1 - (w / 0.6) ** 2) ** 2 + (2 * 0.2 * w / 0.6) ** 2)

    w = np.linspace(1e-3, 10.0, 20000)
    m0, _, m2, _ = spectra.psd_moments(psd(w), w)
    g, excursion = spectra.expected_maximum(m0, m2, duration=600.0)
    maxima = [np.max(_record(psd, 600.0, 0.05, seed)) for seed in range(300)]
    assert excursion == pytest.approx(np.mean(maxima), rel=0.03)
    assert g == pytest.approx(excursion / math.sqrt(m0))
    assert 3.0 < g < 4.0


def test_rotor_wind_psd_integrates_to_the_rotor_effective_variance():
    # the point spectrum integrates to sigma² (up to the tail); the disc average removes some
    mean, sigma, hub, radius = 14.0, 2.0, 150.0, 120.0
    w = np.logspace(-5, 2, 20000)
    point = np.trapezoid(spectra.kaimal_spectrum(w / (2 * math.pi), mean, sigma, hub)
                         / (2 * math.pi), w)
    rotor = np.trapezoid(spectra.rotor_wind_psd(w, mean, sigma, hub, radius), w)
    assert point == pytest.approx(sigma**2, rel=0.01)
    assert 0.2 * sigma**2 < rotor < point          # 1.30 of 4.0 for a 120-m rotor
    assert spectra.ntm_sigma(14.0, spectra.TURBULENCE_CATEGORIES["B"]) == pytest.approx(
        0.14 * (0.75 * 14.0 + 5.6))


def test_rotor_harmonic_gain_n0_is_the_disc_average_and_vanishes_for_a_coherent_field():
    f = np.array([1e-3, 0.02, 0.1, 0.5])
    g0 = spectra.rotor_harmonic_gain(f, 16.0, 150.0, 120.0, 0, radial_nodes=24,
                                     azimuth_nodes=96)
    np.testing.assert_allclose(g0, spectra.rotor_average_gain(f, 16.0, 150.0, 120.0),
                               rtol=2e-3, atol=1e-5)
    # a rotor of 1 mm sees a coherent field: no azimuthal harmonics
    tiny = spectra.rotor_harmonic_gain(f, 16.0, 150.0, 1e-3, 3)
    np.testing.assert_allclose(tiny, 0.0, atol=1e-5)              # G_0 is 1 there
    assert (spectra.rotor_harmonic_gain(f, 16.0, 150.0, 120.0, 3) >= 0).all()


def test_rotational_sampling_moves_variance_to_3p_and_keeps_the_low_frequencies():
    mean, hub, radius, omega = 18.0, 150.0, 120.0, 0.79
    sigma = spectra.ntm_sigma(mean, spectra.TURBULENCE_CATEGORIES["B"])
    w = np.linspace(1e-3, 12.0, 24000)
    disc = spectra.rotor_wind_psd(w, mean, sigma, hub, radius)
    rot = spectra.rotationally_sampled_psd(w, mean, sigma, hub, radius, omega)
    f = w / (2 * math.pi)
    low = f < 0.05
    np.testing.assert_allclose(np.trapezoid(rot[low], w[low]), np.trapezoid(disc[low], w[low]),
                               rtol=2e-3)
    three_p = 3 * omega / (2 * math.pi)
    band = np.abs(f - three_p) < 0.05
    assert np.trapezoid(rot[band], w[band]) > 50 * np.trapezoid(disc[band], w[band])
    # the harmonic terms are the shifted spectra: at 3P exactly, S_u(0+)·G_3(0+) dominates
    assert rot[np.argmin(np.abs(f - three_p))] > rot[np.argmin(np.abs(f - three_p - 0.1))]
