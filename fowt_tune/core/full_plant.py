"""The full-order plant of a floating wind turbine at its operating points, and its reduction.

A :class:`FullPlant` is one continuous state-space model per operating point (azimuth
averaged, fixed frame: :mod:`fowt_tune.inputs.plant_model` builds it from OpenFAST
linearizations)::

    x' = A·x + B·u,   y = C·x + D·u

with the inputs of :data:`INPUTS` (in this order, SI units) and named outputs of
:data:`OUTPUT_UNITS`. Models of all points are stacked (leading axis = operating point) so
every analysis is vectorised; points whose models have fewer states are padded with inert
states (``A = -PAD_RATE``, no input, no output) labelled ``pad``.

Every state carries its **participation** in the physical groups of :data:`GROUPS`
(``shares``, summing to 1 per state): for a model read from a linearization, state k of the
modal form is open-loop mode k, whose group shares are the participation factors
|V_jk·W_kj| of the linearization's states j summed by the group their description names
(:func:`group_of`). Closed-loop modes are labelled through these shares
(:mod:`fowt_tune.core.full_loop`), so a label never depends on the state scaling.

Reduction (:func:`modal_truncation`): the model is brought to real modal form (one state per
real eigenvalue, a 2×2 block ``[[σ, ω], [−ω, σ]]`` per complex pair), and a mode is dropped
when its largest frequency-response contribution over :data:`SIGNIFICANCE_BAND` to any
input-output pair is below ``tolerance`` times that pair's peak response; a dropped mode's
static contribution ``−C_i·A_i⁻¹·B_i`` moves into ``D`` (matched DC gain). Modes of the
groups in ``keep_groups`` are always kept. Modal truncation keeps the kept modes' eigenvalues
exactly; what it changes is the closed loop, which the tests bound (the platform, surge,
heave, tower and rotor modes within 0.005 in damping).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

#: Inputs of every full-order plant, in order: hub-height wind speed [m/s], collective blade
#: pitch [rad], generator torque [N·m] (HSS), wave elevation at the platform [m] (through
#: the linearization's own wave excitation), and the generalized platform loads that act at
#: the platform reference point — surge force [N], heave force [N], pitch moment [N·m] —
#: zero columns where the source gives no way to apply them.
INPUTS = ("wind", "pitch", "gen_torque", "wave", "surge_force", "heave_force", "pitch_moment")
#: The inputs the controller drives; every other input is a disturbance.
CONTROL_INPUTS = ("pitch", "gen_torque")
#: The disturbance inputs, in order.
DISTURBANCES = tuple(name for name in INPUTS if name not in CONTROL_INPUTS)
#: Known outputs and their SI units.
OUTPUT_UNITS = {
    "gen_speed": "rad/s", "rotor_speed": "rad/s", "nacelle_pitch_rate": "rad/s",
    "platform_pitch": "rad", "platform_surge": "m", "platform_heave": "m",
    "tower_top_fa": "m", "tower_base_moment": "N·m", "rotor_thrust": "N",
    "rotor_torque": "N·m", "blade_pitch": "rad", "platform_surge_rate": "m/s",
    "platform_heave_rate": "m/s", "platform_pitch_rate": "rad/s",
}
#: Physical groups a state's participation is summed into (the last ones are everything
#: else a linearization may hold).
GROUPS = ("platform_pitch", "surge", "heave", "tower_fa", "rotor", "sway", "roll", "yaw",
          "tower_ss", "blade", "hydro", "mooring", "aero", "other", "pad")
#: The groups whose modes are always kept and reported.
MAIN_GROUPS = ("platform_pitch", "surge", "heave", "tower_fa", "rotor")
#: Decay rate of the inert padding states. [1/s]
PAD_RATE = 1.0e3
#: Frequencies over which a mode's significance is measured (log grid). [rad/s]
SIGNIFICANCE_BAND = (1e-3, 2.0 * math.pi * 2.0)

#: Description fragments (lower case) -> group, first match wins.
_GROUP_PATTERNS = (
    ("platform pitch", "platform_pitch"), ("platform horizontal surge", "surge"),
    ("platform vertical heave", "heave"), ("tower fore-aft", "tower_fa"),
    ("tower side-to-side", "tower_ss"), ("variable speed generator", "rotor"),
    ("drivetrain", "rotor"), ("platform horizontal sway", "sway"),
    ("platform roll", "roll"), ("platform yaw", "yaw"), ("flapwise", "blade"),
    ("edgewise", "blade"), ("blade", "blade"),
)


def group_of(description: str) -> str:
    """The physical group of a linearization state, from its OpenFAST description.

    Parameters
    ----------
    description : str
        E.g. ``"ED Platform pitch tilt rotation DOF (internal DOF index = DOF_P), rad"``.

    Returns
    -------
    str
        One of :data:`GROUPS`: an ElastoDyn DOF by its name; HydroDyn states ``hydro``,
        MoorDyn / MAP++ ``mooring``, AeroDyn ``aero``; anything else ``other``.
    """
    low = description.lower()
    module = low.split()[0] if low.split() else ""
    if module == "ed":
        for pattern, group in _GROUP_PATTERNS:
            if pattern in low:
                return group
        return "other"
    return {"hd": "hydro", "md": "mooring", "map": "mooring", "ad": "aero",
            "bd": "blade"}.get(module, "other")


@dataclass
class FullPlant:
    """Full-order plants at n operating points (module docstring).

    Attributes
    ----------
    wind_speed : numpy.ndarray, shape (n,)
        [m/s]
    A : numpy.ndarray, shape (n, r, r)
        [1/s]
    B : numpy.ndarray, shape (n, r, len(INPUTS))
        Inputs :data:`INPUTS`.
    C : numpy.ndarray, shape (n, p, r)
    D : numpy.ndarray, shape (n, p, len(INPUTS))
    outputs : tuple of str
        Names of the p outputs (keys of :data:`OUTPUT_UNITS`), SI units.
    shares : numpy.ndarray, shape (n, r, len(GROUPS))
        Participation of each state in each group (rows sum to 1).
    op : dict of str -> numpy.ndarray, shape (n,)
        Operating point: ``rotor_speed`` [rad/s], ``gen_speed`` [rad/s], ``pitch`` [rad] and
        the steady value of every output that the source gives (SI).
    gearbox_ratio : float
        Generator over rotor speed. [-]
    source : str
        Where the model came from (files, version), for reports.
    releases : dict of str -> numpy.ndarray, shape (n, r)
        The state of a unit displacement of a DOF from the steady state (e.g.
        ``platform_pitch``: 1 rad, everything else at rest), the initial state of a free
        decay. [state per rad or m]
    hydro : dict
        What the platform-load inputs need (empty without them): ``omega`` (nw,) [rad/s],
        ``excitation`` (3, nw) complex first-order wave loads per metre of wave amplitude
        on surge, heave, pitch [N/m, N/m, N·m/m], ``quadratic_drag`` (6, 6) HydroDyn's
        AddBQuad.
    """

    wind_speed: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    outputs: tuple
    shares: np.ndarray
    op: dict = field(default_factory=dict)
    gearbox_ratio: float = 1.0
    source: str = ""
    releases: dict = field(default_factory=dict)
    hydro: dict = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        """Number of operating points."""
        return len(self.wind_speed)

    @property
    def n_states(self) -> int:
        """States per point (padding included)."""
        return self.A.shape[-1]

    def output(self, name) -> int:
        """Row of output ``name``.

        Parameters
        ----------
        name : str

        Returns
        -------
        int

        Raises
        ------
        KeyError
            When the plant has no such output.
        """
        try:
            return self.outputs.index(name)
        except ValueError:
            raise KeyError(f"the full-order plant has no output '{name}' (it has "
                           f"{', '.join(self.outputs)})") from None

    def take(self, index) -> FullPlant:
        """The plants at some operating points.

        Parameters
        ----------
        index : int, slice or array of int

        Returns
        -------
        FullPlant
        """
        index = np.atleast_1d(np.arange(self.n_points)[index])
        return replace(self, wind_speed=self.wind_speed[index], A=self.A[index],
                       B=self.B[index], C=self.C[index], D=self.D[index],
                       shares=self.shares[index],
                       op={k: np.asarray(v)[index] for k, v in self.op.items()},
                       releases={k: np.asarray(v)[index] for k, v in self.releases.items()})


def group_shares(A, descriptions):
    """Participation of the linearization's groups in each eigenvalue of A.

    Parameters
    ----------
    A : numpy.ndarray, shape (m, m)
    descriptions : sequence of str
        One OpenFAST description per state (:func:`group_of`).

    Returns
    -------
    eigenvalues : numpy.ndarray (complex), shape (m,)
        [1/s]
    vectors : numpy.ndarray (complex), shape (m, m)
        Right eigenvectors (columns).
    shares : numpy.ndarray, shape (m, len(GROUPS))
        Participation |V_jk·W_kj| summed per group, normalised per eigenvalue. [-]
    """
    lam, V = np.linalg.eig(np.asarray(A, float))
    W = np.linalg.inv(V)
    part = np.abs(V * W.T)                                       # (state j, mode k)
    member = np.zeros((len(descriptions), len(GROUPS)))
    for j, d in enumerate(descriptions):
        member[j, GROUPS.index(group_of(d))] = 1.0
    shares = part.T @ member
    total = shares.sum(axis=1, keepdims=True)
    return lam, V, shares / np.where(total > 0, total, 1.0)


def real_modal_form(A, B, C, descriptions):
    """The real modal form of one state-space model, with each mode's group shares.

    Parameters
    ----------
    A : numpy.ndarray, shape (m, m)
    B : numpy.ndarray, shape (m, k)
    C : numpy.ndarray, shape (p, m)
    descriptions : sequence of str
        State descriptions (:func:`group_of`).

    Returns
    -------
    Am, Bm, Cm : numpy.ndarray
        The same model in the modal coordinates z = T⁻¹·x: A block diagonal (1×1 per real
        eigenvalue, ``[[σ, ω], [−ω, σ]]`` per complex pair, slowest first).
    shares : numpy.ndarray, shape (m, len(GROUPS))
        Each modal state's group shares (both states of a pair carry the pair's).
    blocks : list of tuple
        (first state, size) of each mode.
    Ti : numpy.ndarray, shape (m, m)
        The map from the original states to the modal ones, z = Ti·x.
    """
    lam, V, sh = group_shares(A, descriptions)
    order = np.lexsort((-lam.imag, np.abs(lam)))
    cols, shares, blocks, used = [], [], [], np.zeros(len(lam), bool)
    for k in order:
        if used[k] or lam[k].imag < -1e-12 * max(1.0, abs(lam[k])):
            continue
        used[k] = True
        if abs(lam[k].imag) <= 1e-12 * max(1.0, abs(lam[k])):
            blocks.append((len(cols), 1))
            cols.append(V[:, k].real / np.linalg.norm(V[:, k].real))
            shares.append(sh[k])
        else:
            partner = np.argmin(np.abs(lam - np.conj(lam[k])) + np.where(used, np.inf, 0.0))
            used[partner] = True
            v = V[:, k] / np.linalg.norm(V[:, k])
            blocks.append((len(cols), 2))
            cols += [v.real, v.imag]
            shares += [sh[k], sh[k]]
    T = np.column_stack(cols)
    Ti = np.linalg.inv(T)
    Am = Ti @ A @ T
    for start, size in blocks:       # exact block structure (the rest is round-off)
        blk = Am[start:start + size, start:start + size].copy()
        Am[start:start + size, :] = 0.0
        Am[:, start:start + size] = 0.0
        Am[start:start + size, start:start + size] = blk
    return Am, Ti @ B, C @ T, np.array(shares), blocks, Ti


def structural_core(A, B, C):
    """The states that the inputs reach and the outputs see, by the sparsity of A, B, C.

    A state no input reaches through the nonzero entries of A, or that no output sees, has
    no part in any input-output response at any frequency (e.g. HydroDyn's sway, roll and
    yaw radiation states in a model without those DOFs); removing them is exact.

    Parameters
    ----------
    A : numpy.ndarray, shape (m, m)
    B : numpy.ndarray, shape (m, k)
    C : numpy.ndarray, shape (p, m)

    Returns
    -------
    numpy.ndarray of int
        Indices of the states to keep, in order.
    """
    G = np.abs(np.asarray(A)) > 0                    # G[i, j]: state j drives state i
    reach = np.abs(np.asarray(B)).sum(axis=1) > 0
    seen = np.abs(np.asarray(C)).sum(axis=0) > 0
    for _ in range(len(G)):
        more = reach | G[:, reach].any(axis=1)
        if (more == reach).all():
            break
        reach = more
    for _ in range(len(G)):
        more = seen | G[seen, :].any(axis=0)
        if (more == seen).all():
            break
        seen = more
    return np.flatnonzero(reach & seen)


def modal_truncation(A, B, C, D, descriptions, *, tolerance=1e-3,
                     keep_groups=MAIN_GROUPS, band=SIGNIFICANCE_BAND, n_freq=400,
                     releases=None):
    """Modal truncation with matched DC gain of one model (module docstring).

    The states outside :func:`structural_core` are removed first (exactly).

    Parameters
    ----------
    A : numpy.ndarray, shape (m, m)
    B : numpy.ndarray, shape (m, k)
    C : numpy.ndarray, shape (p, m)
    D : numpy.ndarray, shape (p, k)
    descriptions : sequence of str
        State descriptions (:func:`group_of`).
    tolerance : float
        A mode is kept when its response reaches this fraction of an input-output pair's
        peak response somewhere in ``band``. [-]
    keep_groups : tuple of str
        Groups whose dominant modes are always kept.
    band : tuple of float
        Frequency range of the significance test. [rad/s]
    n_freq : int
        Log-spaced frequencies in ``band``.
    releases : dict of str -> numpy.ndarray, optional
        Initial states in the original coordinates (shape (m,)), e.g. a unit platform-pitch
        displacement, to express in the reduced model's coordinates.

    Returns
    -------
    Ar, Br, Cr, Dr : numpy.ndarray
        The reduced model (modal coordinates).
    shares : numpy.ndarray, shape (r, len(GROUPS))
    kept : list of tuple
        (eigenvalue [1/s], dominant group) of each kept mode.
    reduced_releases : dict of str -> numpy.ndarray
        Each release projected on the kept modes (shape (r,); only with ``releases``).
    """
    core = structural_core(A, B, C)
    A, B, C = A[np.ix_(core, core)], B[core], C[:, core]
    Am, Bm, Cm, shares, blocks, Ti = real_modal_form(A, B, C, [descriptions[i] for i in core])
    w = np.logspace(math.log10(band[0]), math.log10(band[1]), n_freq)
    contributions = list(_complex_contributions(Am, Bm, Cm, blocks, w))
    full = np.abs(sum(contributions) + D)           # the modes' responses add up (+ D)
    peak = full.max(axis=0)
    peak = np.where(peak > 0, peak, np.inf)
    keep_idx = [GROUPS.index(g) for g in keep_groups]
    keep, dropped_dc = [], np.zeros_like(D, dtype=float)
    for (s, z), contrib in zip(blocks, contributions):
        blk = Am[s:s + z, s:s + z]
        significant = (np.abs(contrib).max(axis=0) / peak).max() >= tolerance
        main = int(np.argmax(shares[s])) in keep_idx
        singular = abs(np.linalg.det(blk)) < 1e-14
        if significant or main:
            keep.append((s, z))
        elif not singular:
            dropped_dc -= Cm[:, s:s + z] @ np.linalg.solve(blk, Bm[s:s + z])
        # a singular dropped block carries no response (insignificant at every frequency)
    idx = np.concatenate([np.arange(s, s + z) for s, z in keep]).astype(int)
    kept = []
    for s, z in keep:
        blk = Am[s:s + z, s:s + z]
        lam = complex(blk[0, 0], blk[0, 1]) if z == 2 else complex(blk[0, 0])
        kept.append((lam, GROUPS[int(np.argmax(shares[s]))]))
    out = (Am[np.ix_(idx, idx)], Bm[idx], Cm[:, idx], D + dropped_dc, shares[idx], kept)
    if releases is None:
        return out
    return out + ({name: Ti[idx] @ np.asarray(x0, float)[core] for name, x0 in releases.items()},)


def _complex_contributions(Am, Bm, Cm, blocks, w):
    """C_i·(jwI − A_i)⁻¹·B_i of each modal block, shape (len(w), p, k) each."""
    for s, z in blocks:
        a, b, c = Am[s:s + z, s:s + z], Bm[s:s + z], Cm[:, s:s + z]
        M = 1j * w[:, None, None] * np.eye(z) - a
        yield c @ np.linalg.solve(M, np.broadcast_to(b, (len(w),) + b.shape).astype(complex))


def stack(models, wind_speed, outputs, *, op=None, gearbox_ratio=1.0, source="",
          releases=None) -> FullPlant:
    """Stack per-point models of different sizes into one :class:`FullPlant` (padding).

    Parameters
    ----------
    models : list of tuple
        ``(A, B, C, D, shares)`` per operating point.
    wind_speed : array_like, shape (n,)
        [m/s]
    outputs : tuple of str
    op : dict, optional
        Operating point values per point (:class:`FullPlant`).
    gearbox_ratio : float
        [-]
    source : str
    releases : list of dict, optional
        Per point, name -> initial state (shape (r_i,)) (:class:`FullPlant`).

    Returns
    -------
    FullPlant
    """
    r = max(m[0].shape[0] for m in models)
    n = len(models)
    p, k = models[0][2].shape[0], models[0][1].shape[1]
    A = np.zeros((n, r, r))
    B = np.zeros((n, r, k))
    C = np.zeros((n, p, r))
    D = np.zeros((n, p, k))
    S = np.zeros((n, r, len(GROUPS)))
    for i, (a, b, c, d, sh) in enumerate(models):
        m = a.shape[0]
        A[i, :m, :m], B[i, :m], C[i, :, :m], D[i], S[i, :m] = a, b, c, d, sh
        A[i, m:, m:] = -PAD_RATE * np.eye(r - m)
        S[i, m:, GROUPS.index("pad")] = 1.0
    rel = {}
    for name in (releases[0] if releases else {}):
        rel[name] = np.zeros((n, r))
        for i, point in enumerate(releases):
            rel[name][i, :len(point[name])] = point[name]
    return FullPlant(wind_speed=np.asarray(wind_speed, float), A=A, B=B, C=C, D=D,
                     outputs=tuple(outputs), shares=S, op=dict(op or {}),
                     gearbox_ratio=float(gearbox_ratio), source=source, releases=rel)


# ------------------------------------------------------------------ the 2-DOF plant
#: Gravity of the rigid tower's restoring moment. [m/s²]
GRAVITY = 9.80665


@dataclass(frozen=True)
class Structure:
    """Rigid tower and RNA data for the tower-base moment of a 2-DOF model (SI), heights
    above the platform pitch axis: the 2-DOF plant's (:func:`two_dof_plant`) and the 2-DOF
    simulator's.

    Attributes
    ----------
    tower_base_height : float
        Height of the tower base z_b. [m]
    rna_mass : float
        Rotor-nacelle assembly mass, lumped at the hub. [kg]
    tower_mass : float
        Tower mass. [kg]
    tower_cm_height : float
        Height of the tower's centre of mass. [m]
    tower_cm_inertia : float
        Tower pitch inertia about its own centre of mass. [kg·m²]
    """

    tower_base_height: float = 0.0
    rna_mass: float = 0.0
    tower_mass: float = 0.0
    tower_cm_height: float = 0.0
    tower_cm_inertia: float = 0.0


def two_dof_plant(plant, wind_speed, *, pitch, rotor_speed, structure=Structure(),
                  wave_excitation=None) -> FullPlant:
    """The 2-DOF plant of docs/method.md §2 as a :class:`FullPlant` (a case without ``.lin``).

    States (omega, phi, phidot): generator speed [rad/s], platform pitch [rad] and its rate,
    the rows of eq. (3) without the PI integral (the controller's). Inputs
    :data:`INPUTS`: wind, pitch and generator torque as in eq. (3); ``pitch_moment`` [N·m]
    the platform pitch moment (1/J_t on phidot); ``wave``, ``surge_force`` and
    ``heave_force`` act on nothing (the model has no surge or heave). Outputs:
    ``gen_speed``, ``rotor_speed`` (= omega/N_g), ``nacelle_pitch_rate`` and
    ``platform_pitch_rate`` (= phidot, a rigid tower), ``platform_pitch`` and
    ``tower_base_moment``, the rigid tower's fore-aft moment about its base:
    M = (h_t − z_b)·dFa + Σ_i m_i·(z_i − z_b)·(g·phi − z_i·phi'') − I_t·phi'', dFa =
    dFa/dV·(v − h_t·phi') + dFa/dbeta·beta + dFa/dOmega·omega, with phi'' the plant's own
    (the 2-DOF simulator's moment linearised; without masses: thrust × (h_t − z_b) alone); with ``wave_excitation`` also ``platform_surge_rate`` and
    ``platform_heave_rate`` (zero) and :attr:`FullPlant.hydro`, so the sea acts through the
    pitch-moment input (no quadratic drag).

    Parameters
    ----------
    plant : fowt_tune.core.plant.Plant
        Shape (n,); speed derivatives per generator speed.
    wind_speed, pitch, rotor_speed : array_like, shape (n,)
        Operating points. [m/s], [rad], [rad/s]
    structure : Structure
    wave_excitation : tuple of numpy.ndarray, optional
        (omega [rad/s], complex first-order pitch moment per metre of wave amplitude
        [N·m/m]), e.g. ρ·g·ULEN³·X̄5 of a WAMIT ``.3`` file.

    Returns
    -------
    FullPlant
    """
    from .model import state_matrices

    A0, Bc, Bd = state_matrices(plant)
    n = len(np.atleast_1d(wind_speed))
    keep = [1, 2, 3]
    A = np.array(np.broadcast_to(A0[..., keep, :][..., :, keep], (n, 3, 3)))
    B = np.zeros((n, 3, len(INPUTS)))
    B[:, :, INPUTS.index("wind")] = Bd[..., keep, 0]
    B[:, :, INPUTS.index("pitch")] = Bc[..., keep, 0]
    B[:, :, INPUTS.index("gen_torque")] = Bc[..., keep, 1]
    B[:, 2, INPUTS.index("pitch_moment")] = 1.0 / plant.J_t
    outputs = ["gen_speed", "rotor_speed", "nacelle_pitch_rate", "platform_pitch",
               "platform_pitch_rate", "tower_base_moment"]
    if wave_excitation is not None:
        outputs += ["platform_surge_rate", "platform_heave_rate"]
    C = np.zeros((n, len(outputs), 3))
    D = np.zeros((n, len(outputs), len(INPUTS)))
    row = {name: i for i, name in enumerate(outputs)}
    C[:, row["gen_speed"], 0] = 1.0
    C[:, row["rotor_speed"], 0] = 1.0 / plant.N_g
    C[:, row["nacelle_pitch_rate"], 2] = C[:, row["platform_pitch_rate"], 2] = 1.0
    C[:, row["platform_pitch"], 1] = 1.0
    h = plant.h_t
    s = structure
    arm = h - s.tower_base_height
    m = row["tower_base_moment"]
    C[:, m, 0] = arm * plant.dFa_dOmega
    C[:, m, 2] = -arm * plant.dFa_dV * h
    D[:, m, INPUTS.index("wind")] = arm * plant.dFa_dV
    D[:, m, INPUTS.index("pitch")] = arm * plant.dFa_dbeta
    inertia = np.asarray(s.tower_cm_inertia, float)          # of every phi'' term
    for mass, z in ((s.rna_mass, h), (s.tower_mass, s.tower_cm_height)):
        if mass:
            lever = mass * (z - s.tower_base_height)              # (g·phi − z·phi'')
            C[:, m, 1] += lever * GRAVITY
            inertia = inertia + lever * z
    inertia = np.broadcast_to(inertia, (n,))[:, None]
    C[:, m, :] -= inertia * A[:, 2, :]
    D[:, m, :] -= inertia * B[:, 2, :]
    shares = np.zeros((n, 3, len(GROUPS)))
    shares[:, 0, GROUPS.index("rotor")] = 1.0
    shares[:, 1:, GROUPS.index("platform_pitch")] = 1.0
    rotor_speed = np.broadcast_to(np.asarray(rotor_speed, float), (n,))
    N_g = np.broadcast_to(plant.N_g, (n,))
    op = {"pitch": np.broadcast_to(np.asarray(pitch, float), (n,)).copy(),
          "rotor_speed": rotor_speed.copy(), "gen_speed": rotor_speed * N_g}
    hydro = {}
    if wave_excitation is not None:
        omega, moment = (np.asarray(x) for x in wave_excitation)
        excitation = np.zeros((3, len(omega)), complex)
        excitation[2] = moment
        hydro = {"omega": np.asarray(omega, float), "excitation": excitation,
                 "quadratic_drag": np.zeros((6, 6))}
        op["force_inputs"] = np.ones(n)
    gearbox = float(np.atleast_1d(N_g)[0])
    return FullPlant(wind_speed=np.asarray(wind_speed, float).reshape(n), A=A, B=B, C=C, D=D,
                     outputs=tuple(outputs), shares=shares, op=op, gearbox_ratio=gearbox,
                     source="2-DOF plant (docs/method.md §2)", hydro=hydro)
