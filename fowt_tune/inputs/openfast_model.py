"""Turbine and platform-pitch data derived from an OpenFAST model (.fst).

From the model (:func:`read_openfast_model`; the files are read by
:mod:`fowt_tune.readers.openfast_model` and :mod:`fowt_tune.readers.wamit`):

* Rotor (blades + hub) inertia about the shaft: ElastoDyn ``HubIner`` plus the blade mass
  distribution (``BMassDen`` x ``AdjBlMs``) integrated as ``(s cos(PreCone))^2`` along the
  coned blade axis, s = HubRad + BlFract (TipRad - HubRad) from the apex. ROSCO's drivetrain
  inertia adds the generator: J_r = rotor + ``GenIner`` N_g^2 (its ``WE_Jtot``).
* Hub height above the platform pitch axis: ``TowerHt + Twr2Shft + OverHang sin(ShftTilt)
  - PtfmRefzt`` (ElastoDyn's hub height above the platform reference point) less the height
  of the point the platform-pitch mode rotates about (below).
* The platform-pitch mode (:func:`pitch_mode`): the surge-pitch mass matrix (every ElastoDyn
  mass -- platform with ``PtfmPIner``, tower ``TMassDen``, yaw bearing, nacelle, hub, three
  blades -- plus HydroDyn's potential-flow added mass A11, A15, A55 from the WAMIT ``.1``
  file at the mode's own frequency, interpolated between WAMIT's zero- and
  infinite-frequency limits) and stiffness matrix (WAMIT ``.hst`` x rho g L^k + HydroDyn
  ``AddCLin`` + gravity of the whole floating system ``-g sum(m z)`` + the 6x6 coupled
  stiffness of the MoorDyn lines at equilibrium, from MoorPy), about the platform reference
  point. A moored platform is free to surge at the pitch frequency, so it pitches about a
  point below the reference point (tens of metres for a spar, metres for a semi); J_t,
  K_t and D_t (HydroDyn ``AddBLin`` + WAMIT radiation damping) are the mode's
  ``phi' M phi``, ``phi' K phi``, ``phi' B phi``.
* Quadratic pitch damping (``M = -B phidot |phidot|``, the 2-DOF simulator's): HydroDyn
  ``AddBQuad(5,5)`` + the viscous drag of the Morison members and member ends
  (:mod:`fowt_tune.inputs.morison`).

Every derived mass and inertia is checked: a blade table whose columns are not the ones
openfast-io reads by position (an OpenFAST v4 table with PitchAxis,
:mod:`fowt_tune.inputs.openfast_upgrade`), a non-positive mass per length, rotor inertia,
system mass or pitch inertia is an error naming the file.

The ``openfast`` extra (``pip install "fowt-tune[openfast]"``) provides openfast-io and
MoorPy; both are imported only when a model is read.
"""

from __future__ import annotations

import contextlib
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.plant import to_rotor
from ..readers.openfast_lin import LinFile, map_lin_files, run_key
from ..readers.openfast_model import read_model, resolve
from ..readers.wamit import read_wamit_1_matrix, read_wamit_hst_matrix
from .errors import InputError, require_extra
from .morison import pitch_quadratic_drag

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy >= 2 / < 2


@dataclass(frozen=True)
class Derived:
    """One value derived from the model, with its unit and where it came from.

    Attributes
    ----------
    value : float
        The value (SI).
    unit : str
    source : str
        The files and fields it was computed from, in words.
    """

    value: float
    unit: str
    source: str


@dataclass
class OpenFASTModel:
    """What fowt-tune needs from an OpenFAST model.

    Attributes
    ----------
    fst : Path
        The main input file.
    turbine : dict
        Case ``turbine`` field -> :class:`Derived`.
    platform : dict
        Case ``platform`` field -> :class:`Derived`.
    details : dict
        Intermediate values (str -> :class:`Derived`): rotor inertia without the generator,
        the parts of J_t and K_t, added mass at zero and infinite frequency, ...
    notes : list of str
        What was assumed or not modelled.
    """

    fst: Path
    turbine: dict = field(default_factory=dict)
    platform: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def pitch_frequency(self) -> float:
        """Platform pitch natural frequency sqrt(K_t/J_t). [rad/s]"""
        return math.sqrt(self.platform["pitch_stiffness"].value
                         / self.platform["pitch_inertia"].value)


# --------------------------------------------------------------------------- reading


def _read_fast(fst: Path):
    """The model's input files (:func:`fowt_tune.readers.openfast_model.read_model`), checked
    for what the derivation relies on: an OpenFAST v5 deck, ElastoDyn, and blade and tower
    tables openfast-io reads correctly."""
    from .openfast_upgrade import require_v5

    if not fst.is_file():
        raise InputError("OpenFAST input file (.fst) not found", path=fst)
    require_v5(fst)
    vt = read_model(fst)
    main = vt["Fst"]
    if main["CompElast"] != 1:
        raise InputError(f"CompElast = {main['CompElast']}: fowt-tune reads the structure "
                         "from ElastoDyn (CompElast = 1)", path=fst)
    ed = resolve(fst.parent, main["EDFile"])
    blade = resolve(ed.parent, vt["ElastoDyn"]["BldFile1"])
    tower = resolve(ed.parent, vt["ElastoDyn"]["TwrFile"])
    _check_blade_columns(blade)
    _check_distribution(vt["ElastoDynBlade"], "BMassDen", blade, "blade")
    _check_distribution(vt["ElastoDynTower"], "TMassDen", tower, "tower")
    _check_numbers(vt["Fst"], _NUMBERS["Fst"], fst)
    _check_numbers(vt["ElastoDyn"], _NUMBERS["ElastoDyn"], ed)
    if main.get("CompServo") == 1 and isinstance(vt.get("ServoDyn"), dict):
        _check_numbers(vt["ServoDyn"], _NUMBERS["ServoDyn"],
                       resolve(fst.parent, main["ServoFile"]))
    return vt


#: The scalar inputs the derivation reads, by module: each must be a finite number (openfast-io
#: keeps a word it cannot read as a number, e.g. ``GBRatio abc``, as text).
_NUMBERS = {
    "Fst": ("Gravity", "WtrDens", "CompElast", "CompServo", "CompHydro", "CompMooring"),
    "ElastoDyn": ("GBRatio", "GBoxEff", "GenIner", "HubIner", "HubMass", "HubRad", "HubCM",
                  "TipRad", "NumBl", "TowerHt", "TowerBsHt", "Twr2Shft", "OverHang",
                  "ShftTilt", "NacMass", "NacCMxn", "NacCMzn", "YawBrMass", "PtfmMass",
                  "PtfmPIner", "PtfmRefzt", "PtfmCMzt", "PtfmCMxt", "PreCone(1)",
                  "PreCone(2)", "PreCone(3)", "PreCone1", "PreCone2", "PreCone3"),
    "ServoDyn": ("GenEff",),
}


_LENGTH, _MASS = (-1e4, 1e4, "m"), (0.0, 1e13, "kg or kg·m²")
#: Plausible ranges of the scalars the derivation reads (inclusive), with their unit: wide
#: enough for any wind turbine, narrow enough that no derived number overflows.
_RANGES = {
    **{key: _LENGTH for key in ("HubRad", "HubCM", "TowerBsHt", "Twr2Shft", "OverHang",
                                "NacCMxn", "NacCMzn", "PtfmRefzt", "PtfmCMzt", "PtfmCMxt")},
    "TipRad": (0.1, 1e4, "m"), "TowerHt": _LENGTH,
    **{key: _MASS for key in ("GenIner", "HubIner", "HubMass", "NacMass", "YawBrMass",
                              "PtfmMass", "PtfmPIner")},
    "NumBl": (1, 3, "blades"), "GBRatio": (1e-3, 1e4, "-"), "GBoxEff": (1e-3, 100.0, "%"),
    "GenEff": (1e-3, 100.0, "%"), "ShftTilt": (-90.0, 90.0, "deg"),
    **{key: (-90.0, 90.0, "deg") for key in ("PreCone(1)", "PreCone(2)", "PreCone(3)",
                                             "PreCone1", "PreCone2", "PreCone3")},
    "Gravity": (0.0, 100.0, "m/s²"), "WtrDens": (0.0, 1e5, "kg/m³"),
}


def _check_numbers(values: dict, keys, path: Path) -> None:
    """Refuse a scalar input that is not a finite number in its plausible range
    (:data:`_RANGES`), naming the file, line and key."""
    for key in keys:
        if key not in values:
            continue
        value = values[key]
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                             np.floating)) \
                or not math.isfinite(float(value)):
            raise InputError(f"{key} = {str(value)[:80]!r}: expected a finite number",
                             path=path, line=_line_of(path, key))
        lo, hi, unit = _RANGES.get(key, (-math.inf, math.inf, ""))
        if not lo <= float(value) <= hi or (key == "NumBl" and float(value) != int(value)):
            kind = "an integer" if key == "NumBl" else "a number"
            raise InputError(f"{key} = {value!r}: expected {kind} in [{lo:g}, {hi:g}] {unit}",
                             path=path, line=_line_of(path, key))


def _line_of(path: Path, key: str):
    """1-based line of an OpenFAST input that sets ``key`` (value first, then the name), or
    None."""
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            for number, line in enumerate(handle, 1):
                words = line.split()
                if len(words) >= 2 and words[1] == key:
                    return number
    except OSError:
        return None
    return None


def _check_blade_columns(path: Path) -> None:
    """Refuse an ElastoDyn blade table whose columns are not the ones openfast-io reads.

    openfast-io reads the table by position (BlFract, StrcTwst, BMassDen, FlpStff,
    EdgStff); the v4 table with a PitchAxis column would give the twist as mass.
    """
    from .errors import read_user_text
    from .openfast_upgrade import BLADE_COLUMNS

    for lineno, line in enumerate(read_user_text(path, "ElastoDyn blade file").splitlines(),
                                  1):
        words = line.split()
        if words and words[0].lower() == "blfract":
            names = [w.lower() for w in words[:len(BLADE_COLUMNS)]]
            if names != [c.lower() for c in BLADE_COLUMNS]:
                raise InputError(f"blade table columns {' '.join(words)}: OpenFAST v5 and "
                                 f"openfast-io read {' '.join(BLADE_COLUMNS)} by position "
                                 "(an OpenFAST v4 table; convert the model with "
                                 "'fowt-tune upgrade-model')", path=path, line=lineno)
            return


def _check_distribution(table: dict, column: str, path: Path, what: str) -> None:
    """Every station's mass per length is finite and positive (else an error naming the
    file, the column and the first bad station)."""
    values = np.asarray(table.get(column) or [], float)
    if values.size == 0:
        raise InputError(f"no {column} column in the {what} table", path=path)
    bad = ~np.isfinite(values) | (values <= 0.0)
    if bad.any():
        k = int(np.argmax(bad))
        raise InputError(f"{column} (column of the {what} table) is {values[k]:g} kg/m at "
                         f"station {k + 1} of {values.size}: a {what} mass per length must "
                         "be positive", path=path)


# --------------------------------------------------------------------------- turbine


def _blade_stations(ed, blade):
    """Distance from the apex along the coned axis [m] and mass per length [kg/m]."""
    s = ed["HubRad"] + np.asarray(blade["BlFract"], float) * (ed["TipRad"] - ed["HubRad"])
    mu = np.asarray(blade["BMassDen"], float) * float(blade.get("AdjBlMs", 1.0))
    return s, mu


def _precone(ed, k=1) -> float:
    for key in (f"PreCone({k})", f"PreCone{k}"):
        if key in ed:
            return math.radians(ed[key])
    return 0.0


def rotor_inertia(ed, blade) -> float:
    """Blades + hub inertia about the shaft axis from ElastoDyn.

    Parameters
    ----------
    ed : dict
        openfast-io's ``fst_vt['ElastoDyn']`` (HubIner [kg m^2], HubRad, TipRad [m],
        NumBl, PreCone(k) [deg]).
    blade : dict
        ``fst_vt['ElastoDynBlade']`` (BlFract [-], BMassDen [kg/m], AdjBlMs [-]).

    Returns
    -------
    float
        HubIner + sum over blades of the integral of mu (s cos(precone))^2 ds. [kg m^2]
    """
    s, mu = _blade_stations(ed, blade)
    total = float(ed["HubIner"])
    for k in range(1, int(ed["NumBl"]) + 1):
        total += float(_trapezoid(mu * (s * math.cos(_precone(ed, k))) ** 2, s))
    return total


def hub_height(ed) -> float:
    """Hub height above the platform reference point (ElastoDyn geometry). [m]

    Parameters
    ----------
    ed : dict
        ``fst_vt['ElastoDyn']``: TowerHt, Twr2Shft, OverHang, PtfmRefzt [m], ShftTilt [deg].

    Returns
    -------
    float
        TowerHt + Twr2Shft + OverHang sin(ShftTilt) - PtfmRefzt. [m]
    """
    return (ed["TowerHt"] + ed["Twr2Shft"] + ed["OverHang"] * math.sin(math.radians(
        ed["ShftTilt"])) - ed["PtfmRefzt"])


# --------------------------------------------------------------------------- platform


def point_masses(ed, blade, tower) -> tuple:
    """Every ElastoDyn mass of the floating system as points (x downwind, z up, about the
    platform reference point), plus their own pitch inertias.

    Parameters
    ----------
    ed, blade, tower : dict
        openfast-io's ElastoDyn, ElastoDynBlade and ElastoDynTower dictionaries.

    Returns
    -------
    names : list of str
        Component of each point.
    m : numpy.ndarray
        Masses. [kg]
    x, z : numpy.ndarray
        Positions relative to the platform reference point. [m]
    own : dict
        Component -> its own pitch inertia about its centre of mass. [kg m^2]
    """
    zref = ed["PtfmRefzt"]
    names, m, x, z = [], [], [], []

    def add(name, mass, xp, zp):
        names.append(name), m.append(mass), x.append(xp), z.append(zp - zref)

    add("platform", ed["PtfmMass"], ed.get("PtfmCMxt", 0.0), ed["PtfmCMzt"])
    h = ed["TowerBsHt"] + np.asarray(tower["HtFract"], float) * (ed["TowerHt"] - ed["TowerBsHt"])
    mu = np.asarray(tower["TMassDen"], float) * float(tower.get("AdjTwMa", 1.0))
    # the tower as one point per segment (midpoint rule on the tabulated stations)
    seg_m = 0.5 * (mu[1:] + mu[:-1]) * np.diff(h)
    seg_z = 0.5 * (h[1:] + h[:-1])
    for mass, zz in zip(seg_m, seg_z):
        add("tower", float(mass), 0.0, float(zz))
    top = ed["TowerHt"]
    add("yaw bearing", ed["YawBrMass"], 0.0, top)
    add("nacelle", ed["NacMass"], ed["NacCMxn"], top + ed["NacCMzn"])
    tilt = math.radians(ed["ShftTilt"])
    apex_x = ed["OverHang"] * math.cos(tilt)
    apex_z = top + ed["Twr2Shft"] + ed["OverHang"] * math.sin(tilt)
    hub_cm = ed.get("HubCM", 0.0)
    add("hub", ed["HubMass"], apex_x + hub_cm * math.cos(tilt), apex_z + hub_cm * math.sin(tilt))
    s, mu_b = _blade_stations(ed, blade)
    ds_m = 0.5 * (mu_b[1:] + mu_b[:-1]) * np.diff(s)
    s_mid = 0.5 * (s[1:] + s[:-1])
    n_blades = int(ed["NumBl"])
    for k in range(n_blades):
        psi = 2.0 * math.pi * k / n_blades
        cone = _precone(ed, k + 1)
        axial = s_mid * math.sin(cone)  # along the shaft, downwind
        radial = s_mid * math.cos(cone) * math.cos(psi)  # in the rotor plane, vertical part
        # shaft axis (cos tilt, sin tilt); rotor-plane vertical (-sin tilt, cos tilt)
        for mass, a, r in zip(ds_m, axial, radial):
            add("blades", float(mass), apex_x + a * math.cos(tilt) - r * math.sin(tilt),
                apex_z + a * math.sin(tilt) + r * math.cos(tilt))
    own = {"platform": float(ed["PtfmPIner"])}
    return names, np.array(m, float), np.array(x, float), np.array(z, float), own


#: Rows/columns of surge and pitch in OpenFAST's 6-DOF platform matrices.
SURGE_PITCH = (0, 4)
@dataclass(frozen=True)
class PitchMode:
    """The platform-pitch mode of the surge-pitch system, reduced to one rotation.

    Attributes
    ----------
    frequency : float
        Undamped natural frequency. [rad/s]
    rotation_point : float
        Height above the platform reference point of the point the mode rotates about
        (mode shape: surge = -rotation_point x pitch). [m]
    inertia, stiffness, damping : float
        phi' M phi [kg·m²], phi' K phi [N·m/rad], phi' B phi [N·m·s/rad] with
        phi = (-rotation_point, 1).
    added_mass : numpy.ndarray, shape (2, 2)
        WAMIT added mass at ``frequency``. [kg, kg·m, kg·m²]
    """

    frequency: float
    rotation_point: float
    inertia: float
    stiffness: float
    damping: float
    added_mass: np.ndarray


def pitch_mode(mass, stiffness, omega, added_mass, damping, extra_damping=None) -> PitchMode:
    """The platform-pitch mode of the surge-pitch system, with frequency-dependent added mass.

    A moored floater's surge is soft (its mooring surge period is minutes), so at the pitch
    frequency the platform is free to surge and rotates about a point below the reference
    point: for a spar, whose mass and added mass lie far below the water line, that point
    is tens of metres deep, and its pitch inertia about the water line is several times its
    inertia in the mode. The pitch mode is the eigenvector of (M + A(ν))⁻¹K whose potential
    energy is mostly pitch restoring; A(ν) is interpolated at the mode's own frequency
    (fixed point).

    Parameters
    ----------
    mass : numpy.ndarray, shape (2, 2)
        Structural surge-pitch mass matrix about the reference point. [kg, kg·m, kg·m²]
    stiffness : numpy.ndarray, shape (2, 2)
        Surge-pitch stiffness (hydrostatics, gravity, mooring). [N/m, N, N·m/rad]
    omega, added_mass, damping : numpy.ndarray
        From :func:`fowt_tune.readers.wamit.read_wamit_1_matrix`. [rad/s], ..., ...
    extra_damping : numpy.ndarray, shape (2, 2), optional
        HydroDyn AddBLin (surge-pitch). [N·s/m, N·s, N·m·s/rad]

    Returns
    -------
    PitchMode

    Raises
    ------
    InputError
        When no oscillating pitch mode exists.
    """
    finite = np.isfinite(omega)
    w_tab = omega[finite]

    def at(table, nu):
        return np.array([[np.interp(nu, w_tab, table[finite, i, j]) for j in (0, 1)]
                         for i in (0, 1)])

    extra = np.zeros((2, 2)) if extra_damping is None else np.asarray(extra_damping, float)
    k = np.asarray(stiffness, float)
    nu = math.sqrt(max(k[1, 1], 0.0) / (mass[1, 1] + added_mass[0, 1, 1]))
    for _ in range(100):
        a = at(added_mass, nu)
        m = np.asarray(mass, float) + a
        values, vectors = np.linalg.eig(np.linalg.solve(m, k))
        share = []
        for n in range(2):
            v = np.real(vectors[:, n])
            energy = float(v @ k @ v)
            share.append(v[1] ** 2 * k[1, 1] / energy if energy > 0 and v[1] != 0 else -1.0)
        n = int(np.argmax(share))
        lam = float(np.real(values[n]))
        if not (lam > 0 and share[n] > 0):
            raise InputError("no oscillating platform-pitch mode in the surge-pitch system "
                             f"(eigenvalues {np.real(values)})")
        new = math.sqrt(lam)
        if abs(new - nu) < 1e-12 * max(nu, 1.0):
            nu = new
            break
        nu = new
    v = np.real(vectors[:, n])
    phi = v / v[1]
    a = at(added_mass, nu)
    b = at(damping, nu) + extra
    m = np.asarray(mass, float) + a
    return PitchMode(frequency=nu, rotation_point=float(-phi[0]),
                     inertia=float(phi @ m @ phi), stiffness=float(phi @ k @ phi),
                     damping=float(phi @ b @ phi), added_mass=a)


def moored_body(moordyn_file: Path, depth: float):
    """A MoorPy system of the MoorDyn lines, their ``Vessel`` (v1) / coupled points attached
    to one coupled body at the platform reference point (the origin).

    Parameters
    ----------
    moordyn_file : Path
        The MoorDyn input file.
    depth : float
        Water depth. [m]

    Returns
    -------
    system : moorpy.System
        Initialized, not yet in equilibrium.
    body : moorpy.Body
        The coupled body (its position: surge, sway, heave [m], roll, pitch, yaw [rad]).

    Raises
    ------
    InputError
        If MoorPy is missing.
    """
    mp = require_extra("moorpy", "openfast", "the mooring stiffness from MoorDyn")
    with contextlib.redirect_stdout(io.StringIO()):
        system = mp.System(file=str(moordyn_file), depth=float(depth))
        body = system.addBody(-1, [0, 0, 0, 0, 0, 0])
        for point in system.pointList:
            if point.type == -1:
                point.type = 1
                body.attachPoint(point.number, np.array(point.r, float))
        system.initialize()
    return system, body


def mooring_stiffness(moordyn_file: Path, depth: float) -> np.ndarray:
    """6x6 stiffness of the MoorDyn lines about the platform reference point, at equilibrium.

    The MoorDyn ``Vessel`` (v1) / coupled points are attached to one coupled MoorPy body at
    the origin; MoorPy solves the line equilibrium and linearises the line forces.

    Parameters
    ----------
    moordyn_file : Path
        The MoorDyn input file.
    depth : float
        Water depth. [m]

    Returns
    -------
    numpy.ndarray
        Stiffness, DOF order surge, sway, heave, roll, pitch, yaw. [N/m, N/rad, N m/rad]

    Raises
    ------
    InputError
        If MoorPy is missing or cannot read or solve the mooring.
    """
    try:
        system, _ = moored_body(moordyn_file, depth)
        with contextlib.redirect_stdout(io.StringIO()):
            system.solveEquilibrium()
            return np.array(system.getCoupledStiffness(lines_only=True), float)
    except InputError:
        raise
    except Exception as exc:  # MoorPy raises bare exceptions
        raise InputError(f"MoorPy could not read or solve this mooring: "
                         f"{type(exc).__name__}: {exc}", path=moordyn_file) from None


# --------------------------------------------------------------------------- the model


def read_openfast_model(fst) -> OpenFASTModel:
    """Turbine and platform-pitch parameters of an OpenFAST model.

    Parameters
    ----------
    fst : str or Path
        The OpenFAST main input file (``*.fst``).

    Returns
    -------
    OpenFASTModel
        ``turbine``: rotor_inertia_rotor (blades + hub), gearbox_ratio, hub_height,
        rotor_radius, air_density, generator_efficiency; ``platform``: pitch_inertia,
        pitch_stiffness, pitch_damping (see the module docstring), each with its source.

    Raises
    ------
    InputError
        If openfast-io or MoorPy is missing, a file is missing or malformed, or the model has
        no ElastoDyn / floating platform.
    """
    fst = Path(fst)
    vt = _read_fast(fst)
    main, ed = vt["Fst"], vt["ElastoDyn"]
    blade, tower = vt["ElastoDynBlade"], vt["ElastoDynTower"]
    out = OpenFASTModel(fst=fst)
    ed_name = Path(str(main["EDFile"]).strip('"')).name
    rho_air = vt["AeroDyn"].get("AirDens") if isinstance(vt.get("AeroDyn"), dict) else None
    rho_air = main.get("AirDens") if rho_air in (None, "default", '"default"') else rho_air
    gravity, rho_w = float(main["Gravity"]), float(main["WtrDens"])

    j_rot = rotor_inertia(ed, blade)
    n_g = float(ed["GBRatio"])
    ed_path = resolve(fst.parent, main["EDFile"])
    _require_positive(j_rot, "rotor inertia (HubIner + blades)", "kg·m²", ed_path)
    out.details["rotor_inertia_blades_hub"] = Derived(
        j_rot, "kg·m²", f"{ed_name}: HubIner + blade BMassDen integrated (s·cos PreCone)²")
    out.details["generator_inertia"] = Derived(float(ed["GenIner"]), "kg·m²",
                                               f"{ed_name}: GenIner (HSS)")
    out.turbine["rotor_inertia"] = Derived(
        j_rot + to_rotor(float(ed["GenIner"]), n_g, "inertia"), "kg·m²",
        f"{ed_name}: rotor (HubIner + blades) + GenIner·GBRatio²")
    out.turbine["gearbox_ratio"] = Derived(n_g, "-", f"{ed_name}: GBRatio")
    out.turbine["hub_height"] = Derived(
        hub_height(ed), "m", f"{ed_name}: TowerHt + Twr2Shft + OverHang·sin(ShftTilt) - "
        "PtfmRefzt")  # keeps the field order; the platform's rotation point refines it
    out.details["tower_height"] = Derived(float(ed["TowerHt"]), "m", f"{ed_name}: TowerHt")
    out.details["gearbox_efficiency"] = Derived(float(ed.get("GBoxEff", 100.0)) / 100.0, "-",
                                                f"{ed_name}: GBoxEff/100")
    out.turbine["rotor_radius"] = Derived(float(ed["TipRad"]), "m", f"{ed_name}: TipRad")
    if rho_air is not None:
        out.turbine["air_density"] = Derived(float(rho_air), "kg/m³",
                                             f"{fst.name}: AirDens")
    if main["CompServo"] == 1:
        srv = Path(str(main["ServoFile"]).strip('"')).name
        out.turbine["generator_efficiency"] = Derived(
            float(vt["ServoDyn"]["GenEff"]) / 100.0, "-", f"{srv}: GenEff/100")
        if float(ed.get("GBoxEff", 100.0)) != 100.0:
            out.notes.append(f"{ed_name}: GBoxEff = {ed['GBoxEff']} % is not in "
                             "generator_efficiency (ROSCO uses GenEff only)")

    names, m, x, z, own = point_masses(ed, blade, tower)
    j_struct = float(np.sum(m * (x ** 2 + z ** 2)) + sum(own.values()))
    _require_positive(float(m.sum()), "floating-system mass", "kg", ed_path)
    _require_positive(j_struct, "structural pitch inertia", "kg·m²", ed_path)
    k_grav = float(-gravity * np.sum(m * z))
    out.details["structure_mass"] = Derived(float(m.sum()), "kg", f"{ed_name}: all masses")
    out.details["structure_pitch_inertia"] = Derived(
        j_struct, "kg·m²", f"{ed_name}: platform (PtfmPIner + m·r²), tower, yaw bearing, "
        "nacelle, hub, blades about the platform reference point")
    out.details["gravity_stiffness"] = Derived(
        k_grav, "N·m/rad", f"{ed_name}: -g·Σ m·z of the whole floating system")

    if main["CompHydro"] != 1:
        raise InputError("the model has no HydroDyn (CompHydro = 0): not a floating "
                         "platform; give platform.* in the case", path=fst)
    hd = vt["HydroDyn"]
    hd_name = Path(str(main["HydroFile"]).strip('"')).name
    if int(hd.get("PotMod", 0)) != 1:
        raise InputError(f"PotMod = {hd.get('PotMod')}: fowt-tune reads the added mass and "
                         "hydrostatics from WAMIT files (PotMod = 1)", path=fst)
    pot = hd["PotFile"]
    pot = Path(pot[0] if isinstance(pot, (list, tuple)) else pot)
    pot = pot if pot.is_absolute() else resolve(fst.parent, pot)
    ulen = hd["WAMITULEN"]
    ulen = float(ulen[0] if isinstance(ulen, (list, tuple, np.ndarray)) else ulen)
    c_hst = read_wamit_hst_matrix(pot.with_name(pot.name + ".hst"), rho_w, gravity, ulen)
    add_c = np.asarray(hd["AddCLin"], float)[np.ix_(SURGE_PITCH, SURGE_PITCH)]
    add_b = np.asarray(hd["AddBLin"], float)[np.ix_(SURGE_PITCH, SURGE_PITCH)]
    omega, a_sp, b_sp = read_wamit_1_matrix(pot.with_name(pot.name + ".1"), rho_w, ulen)
    out.details["hydrostatic_stiffness"] = Derived(
        float(c_hst[1, 1]), "N·m/rad", f"{pot.name}.hst: C55·ρ·g·ULEN⁴ (waterplane + "
        "buoyancy)")
    out.details["added_mass_zero_frequency"] = Derived(
        float(a_sp[0, 1, 1]), "kg·m²", f"{pot.name}.1: A55 at PER = -1")
    out.details["added_mass_infinite_frequency"] = Derived(
        float(a_sp[-1, 1, 1]), "kg·m²", f"{pot.name}.1: A55 at PER = 0")

    if main["CompMooring"] == 3:
        md_file = resolve(fst.parent, main["MooringFile"])
        depth = _water_depth(vt, main, fst)
        k_moor = mooring_stiffness(md_file, depth)[np.ix_(SURGE_PITCH, SURGE_PITCH)]
        moor_src = f"{md_file.name}: MoorPy coupled stiffness at equilibrium"
    elif main["CompMooring"] == 0:
        k_moor, moor_src = np.zeros((2, 2)), f"{fst.name}: CompMooring = 0 (no mooring)"
    else:
        raise InputError(f"CompMooring = {main['CompMooring']}: fowt-tune linearises MoorDyn "
                         "moorings (CompMooring = 3); give platform.pitch_stiffness in the "
                         "case", path=fst)
    out.details["mooring_stiffness"] = Derived(float(k_moor[1, 1]), "N·m/rad",
                                               moor_src + " (pitch, pitch)")
    out.details["mooring_surge_stiffness"] = Derived(float(k_moor[0, 0]), "N/m",
                                                     moor_src + " (surge, surge)")

    # surge (1) and pitch (5) about the platform reference point, SI
    stiffness = c_hst + add_c + k_moor
    stiffness[1, 1] += k_grav
    mass = np.array([[m.sum(), np.sum(m * z)], [np.sum(m * z), j_struct]])
    k55 = float(stiffness[1, 1])
    if not k55 > 0:
        raise InputError(f"the platform is unstable in pitch: K55 = {k55:.4g} N·m/rad",
                         path=fst)
    mode = pitch_mode(mass, stiffness, omega, a_sp, b_sp, add_b)
    ref = f"{mode.rotation_point:+.4g} m from the platform reference point"
    out.details["stiffness_about_reference"] = Derived(
        k55, "N·m/rad", "WAMIT .hst + HydroDyn AddCLin + gravity -g·Σm·z + MoorDyn mooring "
        "(MoorPy), pitch about the platform reference point")
    out.details["pitch_inertia_about_reference"] = Derived(
        float(mass[1, 1] + mode.added_mass[1, 1]), "kg·m²", "ElastoDyn masses + WAMIT A55 "
        f"at {mode.frequency:.4g} rad/s, about the platform reference point")
    out.details["pitch_rotation_point"] = Derived(
        mode.rotation_point, "m", "height above the platform reference point of the point "
        "the platform-pitch mode rotates about (surge/pitch = -this), from the surge-pitch "
        "mass and stiffness matrices")
    out.details["added_mass_at_pitch_frequency"] = Derived(
        float(mode.added_mass[1, 1]), "kg·m²",
        f"{pot.name}.1: A55 interpolated at ν_plt = {mode.frequency:.4g} rad/s")
    out.turbine["hub_height"] = Derived(
        hub_height(ed) - mode.rotation_point, "m", f"{ed_name}: TowerHt + Twr2Shft + "
        "OverHang·sin(ShftTilt) - PtfmRefzt, above the pitch rotation point "
        f"({ref})")
    out.platform["pitch_inertia"] = Derived(
        mode.inertia, "kg·m²", "surge-pitch mass matrix (ElastoDyn masses + WAMIT added "
        f"mass at the pitch frequency {mode.frequency:.4g} rad/s) reduced to the pitch mode, "
        f"about its rotation point ({ref})")
    out.platform["pitch_stiffness"] = Derived(
        mode.stiffness, "N·m/rad", "WAMIT .hst + HydroDyn AddCLin + gravity -g·Σm·z + "
        f"MoorDyn mooring (MoorPy), surge-pitch reduced to the pitch mode ({ref})")
    out.platform["pitch_damping"] = Derived(
        mode.damping, "N·m·s/rad", f"{hd_name}: AddBLin + WAMIT radiation damping at "
        f"{mode.frequency:.4g} rad/s, surge-pitch reduced to the pitch mode (quadratic "
        "drag not linearised)")
    rho_point = float(ed["PtfmRefzt"]) + mode.rotation_point
    quad = float(np.asarray(hd["AddBQuad"], float)[4, 4])
    drag = pitch_quadratic_drag(hd, rho_w, reference_z=rho_point,
                                path=resolve(fst.parent, main["HydroFile"]))
    out.details["morison_member_drag"] = Derived(
        drag.members, "N·m·s²/rad²", f"{hd_name}: Morison members, ½ρ∫Cd·D·|w_n|³ dl over "
        "the wetted length (w = velocity per unit pitch rate about the rotation point)")
    out.details["morison_joint_drag"] = Derived(
        drag.joints, "N·m·s²/rad²", f"{hd_name}: member-end axial drag at the joints, "
        "½ρ·AxCd·|A_n|·|w·n|³")
    out.notes += [f"{hd_name}: {note}" for note in drag.notes]
    out.platform["pitch_quadratic_damping"] = Derived(
        quad + drag.total, "N·m·s²/rad²", f"{hd_name}: AddBQuad(5,5) + Morison drag of the "
        f"members ({drag.members:.4g}) and member ends ({drag.joints:.4g}) for a pitch "
        "rotation (quadratic drag; the 2-DOF simulator's, not linearised into "
        "pitch_damping)")
    return out


def _require_positive(value, what, unit, path):
    if not (math.isfinite(value) and value > 0.0):
        raise InputError(f"the {what} derived from this file is {value:.4g} {unit}; it must "
                         "be positive (check the mass and inertia inputs)", path=path)


def _water_depth(vt, main, fst) -> float:
    for key in ("WtrDpth",):
        for section in ("Fst", "SeaState", "HydroDyn"):
            value = (vt.get(section) or {}).get(key)
            if value not in (None, "default", '"default"'):
                return float(value)
    raise InputError("no water depth (WtrDpth) in the model", path=fst)


@dataclass(frozen=True)
class LinearizationCheck:
    """The platform pitch mode of OpenFAST's own linearization vs the derived J_t, K_t.

    Attributes
    ----------
    wind_speed : numpy.ndarray
        Wind speed of each linearization run. [m/s]
    frequency : numpy.ndarray
        Platform-pitch mode natural frequency of each run (A-matrix eigenvalue). [rad/s]
    derived_frequency : float
        sqrt(K_t/J_t) of the derived parameters. [rad/s]
    pitch_inertia, pitch_stiffness : float
        The derived J_t [kg m^2] and K_t [N m/rad].
    files : int
        Number of .lin files used (one azimuth per run).
    """

    wind_speed: np.ndarray
    frequency: np.ndarray
    derived_frequency: float
    pitch_inertia: float
    pitch_stiffness: float
    files: int

    @property
    def median_frequency(self) -> float:
        """Median over the runs of the linearized pitch frequency. [rad/s]"""
        return float(np.median(self.frequency))

    @property
    def stiffness_at_linearized_frequency(self) -> float:
        """K_t that the derived J_t needs for the median linearized frequency. [N m/rad]"""
        return self.pitch_inertia * self.median_frequency ** 2

    @property
    def inertia_at_linearized_frequency(self) -> float:
        """J_t that the derived K_t needs for the median linearized frequency. [kg m^2]"""
        return self.pitch_stiffness / self.median_frequency ** 2

    def lines(self) -> list:
        """The comparison in words, one line each (for comments and reports).

        Returns
        -------
        list of str
        """
        nu, med = self.derived_frequency, self.median_frequency
        return [
            f"OpenFAST linearization ({self.files} files, {self.wind_speed.min():g}-"
            f"{self.wind_speed.max():g} m/s): platform-pitch mode {self.frequency.min():.4g}-"
            f"{self.frequency.max():.4g} rad/s, median {med:.4g} rad/s",
            f"derived nu_plt = sqrt(K_t/J_t) = {nu:.4g} rad/s: {100 * (nu / med - 1):+.1f} % "
            "vs the median",
            f"J_t = {self.pitch_inertia:.4g} kg·m² needs K_t = "
            f"{self.stiffness_at_linearized_frequency:.4g} N·m/rad for the median "
            f"(derived {self.pitch_stiffness:.4g}, "
            f"{100 * (self.pitch_stiffness / self.stiffness_at_linearized_frequency - 1):+.1f} %)",
            f"K_t = {self.pitch_stiffness:.4g} N·m/rad needs J_t = "
            f"{self.inertia_at_linearized_frequency:.4g} kg·m² for the median (derived "
            f"{self.pitch_inertia:.4g}, "
            f"{100 * (self.pitch_inertia / self.inertia_at_linearized_frequency - 1):+.1f} %)",
            "(the .lin files hold M⁻¹K only, so J_t and K_t are checked through their ratio; "
            "the linearized mode includes aerodynamics and the mooring model of that run)",
        ]


#: Description (lower case, substring) of ElastoDyn's platform pitch state.
PLATFORM_PITCH_STATE = "platform pitch tilt rotation dof"


def platform_pitch_mode(lin: LinFile):
    """Frequency and damping ratio of the platform-pitch mode of a linearized model.

    The mode is the oscillatory eigenvalue of A whose eigenvector has the largest platform
    pitch share among the ElastoDyn position states (``ED ... DOF``, not their derivatives);
    A includes everything OpenFAST linearized (structure, hydrodynamic radiation states,
    mooring, aerodynamics).

    Parameters
    ----------
    lin : LinFile
        A linearization with its A matrix and state descriptions.

    Returns
    -------
    tuple of float
        (natural frequency |lambda| [rad/s], damping ratio -Re(lambda)/|lambda| [-]).

    Raises
    ------
    InputError
        If the file has no A matrix or no platform pitch state.
    """
    if lin.A is None or lin.x is None:
        raise InputError("the file has no A matrix / continuous states", path=lin.path)
    ip = next((i for i, d in enumerate(lin.x.description)
               if PLATFORM_PITCH_STATE in d.lower() and "derivative" not in d.lower()), None)
    if ip is None:
        raise InputError(f"no state whose description contains '{PLATFORM_PITCH_STATE}' "
                         "(enable ElastoDyn's PtfmPDOF)", path=lin.path)
    positions = [i for i, d in enumerate(lin.x.description)
                 if d.startswith("ED ") and "derivative" not in d.lower()]
    values, vectors = np.linalg.eig(lin.A)
    oscillatory = np.flatnonzero(values.imag > 1e-9)
    share = (np.abs(vectors[ip, oscillatory])
             / np.linalg.norm(vectors[np.ix_(positions, oscillatory)], axis=0))
    k = oscillatory[int(np.argmax(share))]
    return float(abs(values[k])), float(-values[k].real / abs(values[k]))


def _pitch_frequency(lin):
    """(header wind speed [m/s] or NaN, platform-pitch frequency [rad/s]) of one file."""
    wind = lin.wind_speed if lin.wind_speed is not None else math.nan
    return wind, platform_pitch_mode(lin)[0]


def linearization_check(model: OpenFASTModel, lin_files, *,
                        progress=None) -> LinearizationCheck:
    """Compare the derived platform parameters with OpenFAST's linearization of the model.

    Parameters
    ----------
    model : OpenFASTModel
        From :func:`read_openfast_model`.
    lin_files : iterable of Path
        ``<root>.<k>.lin`` files; the first azimuth of each run is used.
    progress : callable, optional
        ``progress(n)`` as files are read, ``len(lin_files)`` in all (the first azimuth's
        file of a run counts for the run's files).

    Returns
    -------
    LinearizationCheck

    Raises
    ------
    InputError
        If no file is given, or a file cannot be read or has no platform pitch state.
    """
    runs, files = {}, sorted(Path(p) for p in lin_files)
    for path in files:
        runs.setdefault(run_key(path), path)
    if not runs:
        raise InputError("no OpenFAST linearization files to compare with")
    done = [0.0, 0]

    def read(n):
        done[0] += n * len(files) / len(runs)
        step = min(int(done[0]), len(files)) - done[1]
        if step > 0:
            done[1] += step
            progress(step)

    winds, freqs = np.array(map_lin_files(_pitch_frequency, list(runs.values()),
                                           progress=read if progress else None)).T
    if progress is not None and done[1] < len(files):
        progress(len(files) - done[1])
    order = np.argsort(winds)
    return LinearizationCheck(
        wind_speed=np.asarray(winds)[order], frequency=np.asarray(freqs)[order],
        derived_frequency=model.pitch_frequency,
        pitch_inertia=model.platform["pitch_inertia"].value,
        pitch_stiffness=model.platform["pitch_stiffness"].value, files=len(runs))
