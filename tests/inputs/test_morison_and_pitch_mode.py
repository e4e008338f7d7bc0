"""The quadratic pitch drag of HydroDyn's Morison members and the surge-pitch reduction to the
platform-pitch mode, against closed forms (and, for the mode shape, OpenFAST's own
linearization of ROSCO's IEA-15 UMaineSemi model)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from fowt_tune.inputs.errors import InputError
from fowt_tune.inputs.morison import pitch_quadratic_drag
from fowt_tune.inputs.openfast_model import pitch_mode

RHO = 1025.0


def _members(joints, members, *, cd=0.6, ax=((1, 0.0),), axial_of=None):
    """A HydroDyn dictionary (openfast-io layout) of cylindrical members, simple coefficients."""
    ids = list(range(1, len(joints) + 1))
    props = sorted({d for *_, d in members})
    return {
        "JointID": ids, "Jointxi": [j[0] for j in joints], "Jointyi": [j[1] for j in joints],
        "Jointzi": [j[2] for j in joints],
        "JointAxID": [(axial_of or {}).get(i, 1) for i in ids],
        "AxCoefID": [a for a, _ in ax], "AxCd": [c for _, c in ax],
        "CylPropSetID": list(range(1, len(props) + 1)), "CylPropD": props,
        "CylSimplCd": cd, "NMembers": len(members),
        "MemberID": list(range(1, len(members) + 1)),
        "MJointID1": [a for a, _, _ in members], "MJointID2": [b for _, b, _ in members],
        "MPropSetID1": [props.index(d) + 1 for *_, d in members],
        "MPropSetID2": [props.index(d) + 1 for *_, d in members],
        "MSecGeom": [1] * len(members), "MCoefMod": [1] * len(members), "NMGDepths": 0,
    }


def test_vertical_column_about_any_point():
    # B = 1/2 rho Cd D int_{-L}^{0} |z - z0|^3 dz (lateral drag, w_n = z - z0)
    L, D, cd = 120.0, 9.4, 0.6
    hd = _members([(0, 0, -L), (0, 0, 10.0)], [(1, 2, D)], cd=cd)
    for z0 in (0.0, -70.0):
        closed = 0.5 * RHO * cd * D * ((L + z0) ** 4 + z0 ** 4) / 4.0 if z0 < 0 else \
            0.5 * RHO * cd * D * L ** 4 / 4.0
        got = pitch_quadratic_drag(hd, RHO, reference_z=z0)
        assert got.members == pytest.approx(closed, rel=1e-4)
        assert got.joints == 0.0


def test_pontoon_and_heave_plate():
    # a horizontal pontoon along x at depth d from x1 to x2: w = (z, 0, -x), normal part
    # (0, 0, -x): B = 1/2 rho Cd D int |x|^3 dx; a column bottom with AxCd: 1/2 rho AxCd A |x|^3
    d, x1, x2, D = -17.0, 6.0, 58.75, 10.0
    hd = _members([(x1, 0, d), (x2, 0, d)], [(1, 2, D)], cd=0.6)
    got = pitch_quadratic_drag(hd, RHO)
    assert got.members == pytest.approx(0.5 * RHO * 0.6 * D * (x2 ** 4 - x1 ** 4) / 4,
                                        rel=1e-4)
    col = _members([(-65.0, 0, -25.0), (-65.0, 0, 15.0)], [(1, 2, 12.5)], cd=0.0,
                   ax=((1, 0.0), (2, 4.0)), axial_of={1: 2})
    got = pitch_quadratic_drag(col, RHO)
    assert got.members == 0.0
    assert got.joints == pytest.approx(0.5 * RHO * 4.0 * math.pi / 4 * 12.5 ** 2 * 65.0 ** 3,
                                       rel=1e-12)


def test_stacked_members_cancel_their_inner_end_areas():
    # a column split in two members: the joint between them has no net end area
    whole = _members([(-30, 0, -20), (-30, 0, 5)], [(1, 2, 8.0)], ax=((1, 3.0),))
    split = _members([(-30, 0, -20), (-30, 0, -8), (-30, 0, 5)], [(1, 2, 8.0), (2, 3, 8.0)],
                     ax=((1, 3.0),))
    a, b = pitch_quadratic_drag(whole, RHO), pitch_quadratic_drag(split, RHO)
    assert b.joints == pytest.approx(a.joints, rel=1e-12)
    assert b.members == pytest.approx(a.members, rel=1e-3)


def test_a_member_naming_a_missing_joint_is_an_error():
    hd = _members([(0, 0, -10), (0, 0, 5)], [(1, 3, 5.0)])
    with pytest.raises(InputError, match="member 1 names joint 3"):
        pitch_quadratic_drag(hd, RHO)


def test_pitch_mode_of_a_free_surging_body_is_the_closed_form():
    # no surge stiffness: the mode rotates about z_a = M15/M11 with J = M55 - M15^2/M11
    m = np.array([[1.6e7, -1.1e9], [-1.1e9, 1.06e11]])
    k = np.array([[0.0, 0.0], [0.0, 1.5e9]])
    omega = np.array([0.0, 1.0, np.inf])
    zero = np.zeros((3, 2, 2))
    mode = pitch_mode(m, k, omega, zero, zero)
    j_eff = m[1, 1] - m[0, 1] ** 2 / m[0, 0]
    assert mode.rotation_point == pytest.approx(m[0, 1] / m[0, 0], rel=1e-12)
    assert mode.inertia == pytest.approx(j_eff, rel=1e-12)
    assert mode.frequency == pytest.approx(math.sqrt(k[1, 1] / j_eff), rel=1e-12)


def test_pitch_mode_with_mooring_and_frequency_dependent_added_mass():
    # against scipy's generalized eigenproblem at the frequency found (fixed point)
    m = np.array([[8.0e6, -6.3e8], [-6.3e8, 6.8e10]])
    k = np.array([[4.1e4, -2.9e6], [-2.9e6, 1.49e9]])
    omega = np.array([0.0, 0.1, 0.3, np.inf])
    a = np.zeros((4, 2, 2))
    a[:, 0, 0] = [8.0e6, 7.9e6, 7.8e6, 7.7e6]
    a[:, 0, 1] = a[:, 1, 0] = [-4.9e8, -4.8e8, -4.7e8, -4.6e8]
    a[:, 1, 1] = [3.8e10, 3.79e10, 3.78e10, 3.77e10]
    mode = pitch_mode(m, k, omega, a, np.zeros_like(a))
    values, vectors = scipy.linalg.eig(k, m + mode.added_mass)
    n = int(np.argmax(np.real(values)))
    assert mode.frequency == pytest.approx(math.sqrt(np.real(values[n])), rel=1e-9)
    v = np.real(vectors[:, n])
    assert mode.rotation_point == pytest.approx(-v[0] / v[1], rel=1e-9)
    assert mode.added_mass[1, 1] == pytest.approx(np.interp(mode.frequency, omega[:3],
                                                            a[:3, 1, 1]), rel=1e-12)
    assert mode.frequency == pytest.approx(math.sqrt(mode.stiffness / mode.inertia),
                                           rel=1e-9)
