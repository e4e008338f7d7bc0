"""Modal identification of free decays (fowt_tune.simulate.modal_fit) on records of known
modes, and on the decay of the full-order closed loop against its eigenvalues."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fowt_tune.simulate.modal_fit import decay_modes, era


def platform_mode(modes, channel=0):
    """The mode with the largest amplitude in a channel (default: the first, platform pitch).

    Parameters
    ----------
    modes : list of DecayMode
    channel : int

    Returns
    -------
    DecayMode or None
    """
    if not modes:
        return None
    return max(modes, key=lambda m: m.amplitude[channel])


def damped_sum(t, modes):
    """Σ_i Re(r_i·e^(λ_i t)) of (eigenvalue, residue) pairs (a test helper and a check).

    Parameters
    ----------
    t : array_like
        [s]
    modes : sequence of (complex, complex)

    Returns
    -------
    numpy.ndarray
    """
    t = np.asarray(t, float)
    return sum(np.real(r * np.exp(lam * t)) for lam, r in modes) + 0.0 * t


def _record(modes, mix, t, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    Y = np.column_stack([damped_sum(t, [(lam, r * m) for (lam, r), m in zip(modes, row)])
                         for row in mix])
    Y += 0.01 * t[:, None] * 1e-3                                  # a slow drift
    return Y + noise * rng.standard_normal(Y.shape) * Y.std(axis=0)


def _lam(nu, zeta):
    return complex(-zeta * nu, nu * math.sqrt(1 - zeta**2))


MODES = [(_lam(0.057, 0.03), 1.0), (_lam(0.16, 0.30), 0.8), (_lam(0.30, 0.33), 0.5)]
MIX = [(0.3, 1.0, 0.6), (1.0, 0.1, 0.05), (0.2, 0.7, 1.0)]       # pitch, surge, rotor


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_three_modes_on_three_channels_are_separated(noise):
    t = np.arange(0.0, 195.0, 0.05)
    found = decay_modes(t, _record(MODES, MIX, t, noise=noise), max_modes=3)
    assert len(found) == 3
    for (lam, _), mode in zip(MODES, found):
        assert mode.nu == pytest.approx(abs(lam), rel=0.01)
        assert mode.zeta == pytest.approx(-lam.real / abs(lam), abs=0.01)
    # the platform-pitch channel's dominant mode is the 0.16 rad/s one
    assert platform_mode(found, channel=0).nu == pytest.approx(0.16, rel=0.01)


def test_era_of_a_single_mode_is_exact():
    t = np.arange(0.0, 120.0, 0.05)
    lam = _lam(0.2, 0.1)
    y = damped_sum(t, [(lam, 1.0 + 0.5j)])[:, None]
    found = era(t, y, order=2)
    assert np.min(np.abs(found - lam)) < 1e-6


def test_full_order_decay_modes_are_the_loop_eigenvalues():
    # the linear closed loop's own decay: the identified platform mode is one of its
    # eigenvalues (like-for-like check of the fit against the model)
    from pathlib import Path

    from scipy.linalg import expm

    from fowt_tune.core.full_loop import close_loop, loop_modes
    from fowt_tune.core.rosco_loop import LoopSettings, controller, gains_from_discon
    from fowt_tune.inputs.plant_model import read_plant_model
    from fowt_tune.readers.discon import read_discon

    root = Path(__file__).resolve().parents[2]
    plant = read_plant_model(root / "examples" / "iea15_volturnus" / "plant_model.npz")
    plant = plant.take([list(plant.wind_speed).index(16.0)])
    values = read_discon(root / "examples" / "iea15_volturnus"
                         / "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN")
    k_P, k_I, k_beta = gains_from_discon(values, plant.op["pitch"], plant.wind_speed)
    loop = close_loop(plant, controller(LoopSettings.from_discon(values), k_P, k_I, k_beta))
    modes = loop_modes(loop)
    t = np.arange(0.0, 200.0, 0.05)
    # the free response y = C·exp(A·t)·x0 (plant released, controller at rest), stepped
    # with the exact transition matrix
    x = np.zeros(loop.A.shape[-1])
    x0 = plant.releases["platform_pitch"][0] * math.radians(1.0)
    x[:x0.size] = x0
    step = expm(loop.A[0] * (t[1] - t[0]))
    C = loop.C[0][[loop.output(o) for o in ("platform_pitch", "platform_surge", "rotor_speed")]]
    y = np.empty((t.size, 3))
    for k in range(t.size):
        y[k] = C @ x
        x = step @ x
    found = decay_modes(t[t >= 5], y[t >= 5], max_modes=4)
    lam = modes.eigenvalues[0]
    for mode in found:
        nearest = lam[np.argmin(np.abs(np.abs(lam) - mode.nu) + np.abs(
            -lam.real / np.abs(lam) - mode.zeta))]
        assert mode.nu == pytest.approx(abs(nearest), rel=0.02)
        assert mode.zeta == pytest.approx(-nearest.real / abs(nearest), abs=0.02)
