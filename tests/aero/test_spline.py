"""The numpy bicubic spline against scipy's FITPACK spline and against exact cubics."""

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import RectBivariateSpline

from fowt_tune.readers.cp_surface import read_cp_surface
from fowt_tune.aero.rotor import surface_spline
from fowt_tune.aero.spline import BicubicSpline, interpolation_knots

ROOT = Path(__file__).resolve().parents[2]
CP_FILE = ROOT / "examples" / "iea15_volturnus" / "Cp_Ct_Cq.IEA15MW.txt"
DERIVATIVES = [(0, 0), (1, 0), (0, 1), (1, 1)]


def assert_close(ours, fitpack, rel=1e-12):
    scale = np.max(np.abs(fitpack))
    np.testing.assert_allclose(ours, fitpack, rtol=0, atol=rel * scale)


@pytest.mark.parametrize("name", ["cp", "ct", "cq"])
def test_iea15_surfaces_match_fitpack(name):
    surface = read_cp_surface(CP_FILE)
    table = getattr(surface, name)
    ours = surface_spline(surface, table)
    fitpack = RectBivariateSpline(surface.pitch, surface.tsr, table.T, kx=3, ky=3, s=0)
    np.testing.assert_allclose(ours.tx, fitpack.get_knots()[0], rtol=0, atol=0)
    np.testing.assert_allclose(ours.ty, fitpack.get_knots()[1], rtol=0, atol=0)
    rng = np.random.default_rng(15)
    span_b = surface.pitch[-1] - surface.pitch[0]
    span_l = surface.tsr[-1] - surface.tsr[0]
    # Points inside and beyond the table (FITPACK clamps to the edge), plus the nodes.
    beta = np.concatenate([rng.uniform(surface.pitch[0] - 0.1 * span_b,
                                       surface.pitch[-1] + 0.1 * span_b, 3000),
                           np.repeat(surface.pitch, len(surface.tsr))])
    lam = np.concatenate([rng.uniform(surface.tsr[0] - 0.1 * span_l,
                                      surface.tsr[-1] + 0.1 * span_l, 3000),
                          np.tile(surface.tsr, len(surface.pitch))])
    for dx, dy in DERIVATIVES:
        assert_close(ours.ev(beta, lam, dx=dx, dy=dy), fitpack.ev(beta, lam, dx=dx, dy=dy))
    grid_b = np.linspace(surface.pitch[0], surface.pitch[-1], 41)
    grid_l = np.linspace(surface.tsr[0], surface.tsr[-1], 37)
    for dx, dy in DERIVATIVES:
        assert_close(ours(grid_b, grid_l, dx=dx, dy=dy), fitpack(grid_b, grid_l, dx=dx, dy=dy))
    # Interpolating: the nodes return the table.
    np.testing.assert_allclose(ours(surface.pitch, surface.tsr), table.T, rtol=0,
                               atol=1e-12 * np.max(np.abs(table)))


@pytest.mark.parametrize("seed", range(6))
def test_random_grids_match_fitpack(seed):
    rng = np.random.default_rng(seed)
    nx, ny = rng.integers(4, 25, size=2)
    x = np.cumsum(rng.uniform(0.05, 2.0, nx)) - 3.0
    y = np.cumsum(rng.uniform(0.05, 2.0, ny))
    z = rng.normal(size=(nx, ny))
    ours = BicubicSpline(x, y, z)
    fitpack = RectBivariateSpline(x, y, z, kx=3, ky=3, s=0)
    px = rng.uniform(x[0] - 1, x[-1] + 1, (40, 25))    # 2-D input keeps its shape
    py = rng.uniform(y[0] - 1, y[-1] + 1, (40, 25))
    for dx, dy in DERIVATIVES:
        got = ours.ev(px, py, dx=dx, dy=dy)
        assert got.shape == px.shape
        assert_close(got, fitpack.ev(px, py, dx=dx, dy=dy))
        assert_close(ours(x, y, dx=dx, dy=dy, grid=True), fitpack(x, y, dx=dx, dy=dy))


def test_reproduces_a_bicubic_polynomial_exactly():
    # Not-a-knot cubic interpolation is exact for cubics: closed-form values and derivatives.
    x = np.array([0.0, 0.3, 1.1, 1.5, 2.6, 3.0])
    y = np.array([-1.0, -0.2, 0.4, 1.7, 2.0])
    p = lambda s: 1 - 2 * s + 0.5 * s**2 - 0.3 * s**3       # noqa: E731
    dp = lambda s: -2 + s - 0.9 * s**2                       # noqa: E731
    q = lambda s: 2 + s - 0.7 * s**2 + 0.2 * s**3            # noqa: E731
    dq = lambda s: 1 - 1.4 * s + 0.6 * s**2                  # noqa: E731
    spline = BicubicSpline(x, y, p(x)[:, None] * q(y)[None, :])
    u = np.linspace(0, 3, 23)
    v = np.linspace(-1, 2, 23)
    np.testing.assert_allclose(spline.ev(u, v), p(u) * q(v), atol=1e-12)
    np.testing.assert_allclose(spline.ev(u, v, dx=1), dp(u) * q(v), atol=1e-11)
    np.testing.assert_allclose(spline.ev(u, v, dy=1), p(u) * dq(v), atol=1e-11)
    np.testing.assert_allclose(spline.ev(u, v, dx=1, dy=1), dp(u) * dq(v), atol=1e-11)


def test_knots_and_bad_input():
    x = np.arange(7.0)
    np.testing.assert_array_equal(interpolation_knots(x), [0, 0, 0, 0, 2, 3, 4, 6, 6, 6, 6])
    with pytest.raises(ValueError, match="strictly increasing"):
        BicubicSpline([0, 1, 1, 2], np.arange(4.0), np.zeros((4, 4)))
    with pytest.raises(ValueError, match="shape"):
        BicubicSpline(np.arange(4.0), np.arange(5.0), np.zeros((4, 4)))
    with pytest.raises(ValueError, match="derivative"):
        BicubicSpline(np.arange(4.0), np.arange(4.0), np.zeros((4, 4))).ev(1.0, 1.0, dx=2)


def test_gradient_in_one_pass_matches_fitpack():
    surface = read_cp_surface(CP_FILE)
    ours = surface_spline(surface, surface.ct)
    fitpack = RectBivariateSpline(surface.pitch, surface.tsr, surface.ct.T, kx=3, ky=3, s=0)
    rng = np.random.default_rng(3)
    beta = rng.uniform(surface.pitch[0], surface.pitch[-1], (30, 7))
    lam = rng.uniform(surface.tsr[0], surface.tsr[-1], (30, 7))
    value, d_beta, d_lam = ours.ev_gradient(beta, lam)
    assert value.shape == beta.shape
    assert_close(value, fitpack.ev(beta, lam))
    assert_close(d_beta, fitpack.ev(beta, lam, dx=1))
    assert_close(d_lam, fitpack.ev(beta, lam, dy=1))
