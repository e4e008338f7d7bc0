"""Quadratic platform-pitch damping of HydroDyn's Morison (strip-theory) members.

HydroDyn applies viscous drag on every member, with or without potential flow (``PropPot``
switches off only the strip-theory added mass, Froude-Krylov and buoyancy): per unit length
``-1/2 rho Cd D |v_n| v_n`` with v_n the velocity normal to the member axis, and at each
joint below the still-water level the axial drag ``-1/2 rho AxCd |A_n| |v.n| (v.n) n`` on
the net member-end area ``A_n`` (the vector sum of the end areas pi D^2/4 of the members
meeting there, each along the member's outward axis). For a rigid pitch rotation
``phidot`` about the platform reference point the velocity at r is ``phidot w`` with
``w = y x (r - r_ref)``, so both give a pitch moment ``-B phidot |phidot|`` with

    B = 1/2 rho ( sum over members  int Cd D |w_n|^3 dl  +  sum over joints AxCd |A_n| |w.n|^3 )

(for any direction e, ``(r x |w_e| w_e).y = |w_e|^3``), evaluated at rest over the wetted
length (z < 0). This is the ``B`` of ``M = -B phidot |phidot|`` that the 2-DOF simulator
uses (``platform.pitch_quadratic_damping``), and the part of HydroDyn's additional
``AddBQuad(5,5)`` a Morison model carries instead.

Not counted (each reported in the notes): rectangular members, marine growth, and wave or
current velocities (they change the relative velocity, not this still-water coefficient).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

#: Integration points per member (midpoint rule on the wetted length: the integrand is C2).
POINTS_PER_MEMBER = 400


@dataclass
class MorisonDrag:
    """Pitch quadratic damping of the Morison members.

    Attributes
    ----------
    members : float
        Lateral drag along the members. [N·m·s²/rad²]
    joints : float
        Axial (end) drag at the joints. [N·m·s²/rad²]
    notes : list of str
        What was not counted.
    """

    members: float = 0.0
    joints: float = 0.0
    notes: list = field(default_factory=list)

    @property
    def total(self) -> float:
        """members + joints. [N·m·s²/rad²]"""
        return self.members + self.joints


def _as_list(value, n):
    if value is None:
        return [None] * n
    if isinstance(value, (list, tuple, np.ndarray)):
        return list(value)
    return [value] * n


def _wetted(z1, z2):
    """The part of a member below the still-water level, as fractions (lo, hi) of its length
    from joint 1."""
    if z1 < 0.0 and z2 < 0.0:
        return 0.0, 1.0
    if z1 >= 0.0 and z2 >= 0.0:
        return 0.0, 0.0
    cut = z1 / (z1 - z2)
    return (0.0, cut) if z1 < 0.0 else (cut, 1.0)


def _member_cd(hd, index, member_id, mod, s, z, path):
    """Drag coefficient along a member: s in [0, 1] from joint 1, z depth [m]."""
    if mod == 1:
        return np.full_like(s, float(hd["CylSimplCd"]))
    if mod == 2:
        depth = np.asarray(hd.get("CylDpth") or [], float)
        cd = np.asarray(hd.get("CylDpthCd") or [], float)
        if depth.size == 0:
            raise InputError(f"member {member_id}: MCoefMod = 2 but no depth-based "
                             "coefficients (NCoefDpthCyl = 0)", path=path)
        order = np.argsort(depth)
        return np.interp(-z, depth[order], cd[order])
    if mod == 3:
        ids = [int(i) for i in _as_list(hd.get("MemberID_HydCCyl"), 0)]
        if member_id not in ids:
            raise InputError(f"member {member_id}: MCoefMod = 3 but no member-based "
                             "coefficients for it", path=path)
        k = ids.index(member_id)
        cd1 = float(hd["CylMemberCd1"][k])
        cd2 = float(hd["CylMemberCd2"][k])
        return cd1 + (cd2 - cd1) * s
    raise InputError(f"member {member_id}: MCoefMod = {mod}, expected 1, 2 or 3",
                     path=path)


def pitch_quadratic_drag(hd: dict, rho: float, *, reference_z: float = 0.0,
                         path=None) -> MorisonDrag:
    """The quadratic pitch damping B of HydroDyn's Morison members (module docstring).

    Parameters
    ----------
    hd : dict
        openfast-io's ``fst_vt['HydroDyn']`` (joints, cylindrical property sets, the
        simple/depth/member drag coefficients, axial coefficients, members).
    rho : float
        Water density. [kg/m³]
    reference_z : float
        Height of the platform reference point (the pitch axis) above the still-water
        level. [m]
    path : Path, optional
        The HydroDyn file, for errors.

    Returns
    -------
    MorisonDrag

    Raises
    ------
    InputError
        For a member naming a missing joint, property set or coefficient set.
    """
    out = MorisonDrag()
    n_members = int(hd.get("NMembers", 0) or 0)
    if n_members == 0:
        return out
    joint_ids = [int(j) for j in hd["JointID"]]
    pos = {j: np.array([float(hd["Jointxi"][k]), float(hd["Jointyi"][k]),
                        float(hd["Jointzi"][k])]) for k, j in enumerate(joint_ids)}
    ax_of = {j: int(hd["JointAxID"][k]) for k, j in enumerate(joint_ids)}
    ax_ids = [int(a) for a in _as_list(hd.get("AxCoefID"), 0)]
    ax_cd = {a: float(hd["AxCd"][k]) for k, a in enumerate(ax_ids)}
    props = {int(p): float(d) for p, d in zip(_as_list(hd.get("CylPropSetID"), 0),
                                             _as_list(hd.get("CylPropD"), 0))}
    geometry = _as_list(hd.get("MSecGeom"), n_members)
    ref = np.array([0.0, 0.0, float(reference_z)])
    y = np.array([0.0, 1.0, 0.0])
    end_area = {j: np.zeros(3) for j in joint_ids}
    skipped = []
    for k in range(n_members):
        member = int(hd["MemberID"][k])
        if geometry[k] not in (None, 1):
            skipped.append(member)
            continue
        j1, j2 = int(hd["MJointID1"][k]), int(hd["MJointID2"][k])
        p1, p2 = int(hd["MPropSetID1"][k]), int(hd["MPropSetID2"][k])
        for j in (j1, j2):
            if j not in pos:
                raise InputError(f"member {member} names joint {j}, which is not defined",
                                 path=path)
        for p in (p1, p2):
            if p not in props:
                raise InputError(f"member {member} names cylindrical property set {p}, "
                                 "which is not defined", path=path)
        a, b = pos[j1], pos[j2]
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            raise InputError(f"member {member} has zero length (joints {j1} and {j2} "
                             "coincide)", path=path)
        axis = (b - a) / length
        d1, d2 = props[p1], props[p2]
        end_area[j1] += math.pi / 4.0 * d1 ** 2 * (-axis)
        end_area[j2] += math.pi / 4.0 * d2 ** 2 * axis
        lo, hi = _wetted(a[2], b[2])
        if hi <= lo:
            continue
        s = lo + (hi - lo) * (np.arange(POINTS_PER_MEMBER) + 0.5) / POINTS_PER_MEMBER
        r = a[None, :] + s[:, None] * (b - a)[None, :]
        w = np.cross(y, r - ref)
        w_n = w - (w @ axis)[:, None] * axis[None, :]
        speed = np.linalg.norm(w_n, axis=1)
        diameter = d1 + (d2 - d1) * s
        cd = _member_cd(hd, k, member, int(hd["MCoefMod"][k]), s, r[:, 2], path)
        out.members += float(0.5 * rho * np.sum(cd * diameter * speed ** 3)
                             * length * (hi - lo) / POINTS_PER_MEMBER)
    for j, area in end_area.items():
        size = float(np.linalg.norm(area))
        cd = ax_cd.get(ax_of[j], 0.0)
        if pos[j][2] >= 0.0 or size == 0.0 or cd == 0.0:
            continue
        normal = area / size
        w = np.cross(y, pos[j] - ref)
        out.joints += 0.5 * rho * cd * size * abs(float(w @ normal)) ** 3
    if skipped:
        out.notes.append(f"rectangular members {', '.join(map(str, skipped))}: their drag "
                         "is not counted in pitch_quadratic_damping")
    if int(hd.get("NMGDepths", 0) or 0) > 0:
        out.notes.append("marine growth is not counted in pitch_quadratic_damping")
    return out
