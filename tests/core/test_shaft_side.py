"""The one change of shaft side (core.plant.to_generator / to_rotor) against the physics it
must keep: power and kinetic energy are the same on both shafts, and the chain rule."""

from __future__ import annotations

import numpy as np
import pytest

from fowt_tune.core.plant import to_generator, to_rotor

N_G = np.array([1.0, 97.0, 250.0])  # direct drive, NREL 5 MW, a fast gearbox


def test_power_and_kinetic_energy_are_the_same_on_both_shafts():
    speed, torque, inertia = 0.79168, 2.0e7, 3.5e8     # rad/s, N·m, kg·m² on the rotor
    gen_speed = to_generator(speed, N_G, "speed")
    gen_torque = to_generator(torque, N_G, "torque")
    np.testing.assert_allclose(gen_speed, speed * N_G, rtol=1e-15)
    np.testing.assert_allclose(gen_torque * gen_speed, torque * speed, rtol=1e-15)
    # an inertia on the generator shaft, seen on the rotor: the same kinetic energy
    gen_inertia = 534.116                              # kg·m² (NREL 5 MW GenIner)
    np.testing.assert_allclose(0.5 * to_rotor(gen_inertia, N_G, "inertia") * speed**2,
                               0.5 * gen_inertia * gen_speed**2, rtol=1e-14)


def test_a_derivative_per_speed_follows_the_chain_rule():
    def torque(rotor_speed):                           # an aerodynamic torque curve [N·m]
        return 1.2e7 - 3.0e7 * rotor_speed + 4.0e6 * rotor_speed**2

    w, h = 0.7, 1e-6
    per_rotor_speed = (torque(w + h) - torque(w - h)) / (2 * h)
    for n in N_G:
        per_gen_speed = (torque((n * w + n * h) / n) - torque((n * w - n * h) / n)) / (2 * n * h)
        assert to_generator(per_rotor_speed, n, "per_speed") == pytest.approx(per_gen_speed,
                                                                                rel=1e-8)


@pytest.mark.parametrize("quantity", ["speed", "torque", "per_speed", "inertia"])
def test_to_rotor_undoes_to_generator(quantity):
    x = np.array([0.3, -2.5e6, 7.0])
    np.testing.assert_allclose(to_rotor(to_generator(x, 97.0, quantity), 97.0, quantity), x,
                               rtol=1e-15)
