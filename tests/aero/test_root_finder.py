"""The bracketing root finder of fowt_tune.aero.rotor against closed forms."""

import numpy as np


def test_bracketing_root_finder_is_as_exact_as_bisection_in_fewer_evaluations():
    """bisect_root against closed forms: x³ = k (roots k^(1/3)) to a few ulps, and a flat
    start (x^9, a root of multiplicity 9 at 0.5) still converges inside its bracket."""
    from fowt_tune.aero.rotor import bisect_root

    calls = []

    def cubic(x):
        calls.append(1)
        return x**3 - np.array([2.0, 10.0, 0.5])

    root = bisect_root(cubic, np.zeros(3), np.full(3, 3.0))
    np.testing.assert_allclose(root, np.array([2.0, 10.0, 0.5]) ** (1 / 3), rtol=4e-16)
    assert len(calls) < 30  # bisection needs 61
    flat = bisect_root(lambda x: (x - 0.5) ** 9, np.array(0.0), np.array(0.8))
    assert abs(flat - 0.5) < 0.05
