"""The full-order plant from OpenFAST linearizations, and its compact model file.

Conversion (:func:`plant_from_lin`), once per set of ``.lin`` files:

1. The files of one operating point (``<root>.<k>.lin``, the azimuths of one wind speed) go
   through ROSCO's multi-blade coordinate transform and azimuth average,
   ``rosco.toolbox.linear.mbc3.fx_mbc3`` (the ``rosco`` extra: the field's own MBC3, which
   ROSCO's linear models and robust scheduling use). For files without rotating states
   (ROSCO's shipped IEA-15 files) it is the plain azimuth average of the fixed-frame
   matrices.
2. The generator azimuth (ElastoDyn's DOF_GeAz position) is removed: nothing physical depends
   on it, and its azimuth-averaged column is not zero (round-off of the 12-point average;
   ROSCO's ``trim_system`` removes it too).
3. Inputs, outputs and states are found by their descriptions, never by position
   (:data:`INPUT_PATTERNS`, :data:`OUTPUT_CHANNELS`), and converted to SI: rpm, deg, kN and
   kN-m outputs are scaled.
4. The signal ROSCO 2.10 feeds back for ``Fl_Mode 2`` is the nacelle IMU's rotational
   acceleration NcIMURAys (ServoDyn's avrSWAP 83), filtered and integrated: the output
   ``nacelle_pitch_rate`` is its rate, NcIMURVys when the linearization has it, otherwise
   platform pitch rate + Σ (tower-top slope of fore-aft mode k) × (mode k rate), with the
   slopes of the ElastoDyn tower mode shapes (:func:`tower_top_slopes`).
5. The generalized platform loads (inputs ``surge_force``, ``heave_force``,
   ``pitch_moment``): OpenFAST's standard linearization inputs hold none, but HydroDyn's
   radiation states do: each drives the ElastoDyn accelerations through the platform load
   it makes, so their columns of A are M⁻¹·(the radiation state-space's output matrix C_r,
   read from the model's WAMIT ``.ss`` file). Solving A[accelerations, radiation] = X·C_r
   for X (least squares; the residual, ~1e-4 for ROSCO's IEA-15 files, is checked) gives
   the accelerations per unit surge force, heave force and pitch moment: the input
   columns. With them the predictions apply the WAMIT ``.3`` first-order excitation that
   the flown model uses (HydroDyn ExctnMod 1) and HydroDyn's quadratic drag ``AddBQuad``,
   linearized at the response (:mod:`fowt_tune.tuning.predict`); both are kept in the
   model file (:class:`Hydro`).
6. :func:`fowt_tune.core.full_plant.modal_truncation` reduces each point; the points are
   stacked (:func:`fowt_tune.core.full_plant.stack`).

Model file (:func:`write_plant_model`, :func:`read_plant_model`): a numpy ``.npz`` with the
stacked arrays and a JSON header (format version, outputs, groups, operating point, source,
provenance); reading it takes milliseconds and needs neither openfast-io nor rosco.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.full_plant import GROUPS, INPUTS, FullPlant, modal_truncation, stack
from ..readers.cp_surface import fortran_real
from .errors import InputError, require_extra

#: Version of the model-file layout.
FORMAT_VERSION = 2
#: Input columns by description (lower case, substring), in the order of ``INPUTS``.
INPUT_PATTERNS = {
    "wind": ("extended input: horizontal wind speed",),
    "pitch": ("extended input: collective blade-pitch command",),
    "gen_torque": ("ed generator torque",),
    "wave": ("extended input: wave elevation",),
}
#: Output channel (OpenFAST name, lower case) -> (our output, preference): the first channel
#: found for an output is used.
OUTPUT_CHANNELS = (
    ("genspeed", "gen_speed"), ("rotspeed", "rotor_speed"),
    ("ncimurvys", "nacelle_pitch_rate"), ("ptfmpitch", "platform_pitch"),
    ("ptfmsurge", "platform_surge"), ("ptfmheave", "platform_heave"),
    ("ttdspfa", "tower_top_fa"), ("yawbrtdxt", "tower_top_fa"),
    ("twrbsmyt", "tower_base_moment"), ("rotthrust", "rotor_thrust"),
    ("rtaerofxh", "rotor_thrust"), ("rotTorq".lower(), "rotor_torque"),
    ("rtaeromxh", "rotor_torque"),
)
#: Units of OpenFAST outputs -> factor to SI.
UNIT_SCALE = {"rpm": math.pi / 30.0, "deg": math.pi / 180.0, "deg/s": math.pi / 180.0,
              "deg/s^2": math.pi / 180.0, "rad": 1.0, "rad/s": 1.0, "rad/s^2": 1.0,
              "m": 1.0, "m/s": 1.0, "m/s^2": 1.0, "n": 1.0, "kn": 1e3, "n-m": 1.0,
              "kn-m": 1e3, "nm": 1.0, "knm": 1e3, "kw": 1e3, "w": 1.0, "-": 1.0}
#: Default modal-truncation tolerance: a mode is kept when it reaches 1 % of an input-output
#: pair's peak response (tests: the main closed-loop modes move by < 0.005 in damping). [-]
TOLERANCE = 1e-2
#: Platform DOFs of the force inputs: (input, ElastoDyn DOF description, WAMIT mode 1-6).
PLATFORM_LOADS = (("surge_force", "platform horizontal surge translation dof", 1),
                  ("heave_force", "platform vertical heave translation dof", 3),
                  ("pitch_moment", "platform pitch tilt rotation dof", 5))
#: Largest relative residual of the radiation-coupling fit that gives the force columns. [-]
FORCE_FIT_RESIDUAL = 1e-3
#: The velocity output of each platform load's DOF.
VELOCITY_OUTPUTS = {"surge_force": "platform_surge_rate", "heave_force": "platform_heave_rate",
                    "pitch_moment": "platform_pitch_rate"}
#: Free-decay initial states kept in the model: name -> ElastoDyn DOF description (a unit
#: displacement of it, everything else at rest).
RELEASES = {"platform_pitch": "platform pitch tilt rotation dof",
            "platform_surge": "platform horizontal surge translation dof",
            "platform_heave": "platform vertical heave translation dof",
            "tower_fa": "1st tower fore-aft bending mode dof"}


def _channel(description):
    """(OpenFAST name, unit) of an output description such as ``ED GenSpeed, (rpm)``."""
    label, _, unit = description.partition(",")
    name = label.split()[-1] if label.split() else ""
    return name, unit.strip().strip("()").strip().lower().replace(" ", "")


def tower_top_slopes(fst):
    """Tower-top rotation per unit tower-top displacement of each fore-aft mode.

    ElastoDyn's tower mode shape k is φ_k(x) = Σ_{i=2..6} c_ki·x^i of the height fraction
    x = h/L (L = TowerHt − TowerBsHt, the flexible length), normalised to φ_k(1) = 1, and the
    DOF is the tower-top displacement; the tower top rotates by φ_k'(1)/L = Σ i·c_ki / L per
    metre of it (nose-down for a downwind displacement, as platform pitch).

    Parameters
    ----------
    fst : str or Path
        The OpenFAST model (its ElastoDyn tower file).

    Returns
    -------
    dict
        ``{1: slope_1, 2: slope_2}`` [rad/m].
    """
    from ..readers.openfast_model import read_model

    vt = read_model(Path(fst))
    ed, tower = vt["ElastoDyn"], vt["ElastoDynTower"]
    length = float(ed["TowerHt"]) - float(ed["TowerBsHt"])
    out = {}
    for k in (1, 2):
        c = np.asarray(tower[f"TwFAM{k}Sh"], float)
        out[k] = float(np.dot(np.arange(2, 2 + len(c)), c) / length)
    return out


@dataclass
class Hydro:
    """The hydrodynamic data of the flown model that the linearization does not carry.

    Attributes
    ----------
    ss_c : numpy.ndarray, shape (6, n_r)
        Output matrix of HydroDyn's radiation state-space (WAMIT ``.ss``): platform loads
        per radiation state, dimensional (N, N·m).
    ss_a : numpy.ndarray, shape (n_r, n_r)
        Its state matrix (to check that the linearization used the same file). [1/s]
    omega : numpy.ndarray, shape (nw,)
        WAMIT frequencies of the first-order excitation. [rad/s]
    excitation : numpy.ndarray (complex), shape (3, nw)
        Surge force, heave force and pitch moment per metre of wave amplitude, heading 0
        (ρ·g·ULEN^m·X̄_i of the ``.3`` file). [N/m, N/m, N·m/m]
    quadratic_drag : numpy.ndarray, shape (6, 6)
        HydroDyn ``AddBQuad``: F_i = −Σ_j B_ij·|v_j|·v_j. [N·s²/m², ...]
    source : str
    """

    ss_c: np.ndarray
    ss_a: np.ndarray
    omega: np.ndarray
    excitation: np.ndarray
    quadratic_drag: np.ndarray
    source: str = ""


def hydro_data(fst) -> Hydro:
    """The WAMIT radiation state-space, first-order excitation and quadratic drag of a model.

    Parameters
    ----------
    fst : str or Path
        The OpenFAST model (its HydroDyn file names the WAMIT root ``PotFile``).

    Returns
    -------
    Hydro

    Raises
    ------
    InputError
        A model without HydroDyn's potential-flow data (PotMod 1) or a missing file.
    """
    from ..readers.openfast_model import read_model
    from ..readers.wamit import read_wamit_excitation, read_wamit_ss

    vt = read_model(Path(fst))
    hd = vt.get("HydroDyn") or {}
    if int(hd.get("PotMod", 0) or 0) != 1:
        raise InputError("the model has no WAMIT potential-flow HydroDyn (PotMod 1)",
                         path=fst)
    root = hd["PotFile"][0] if isinstance(hd["PotFile"], list) else hd["PotFile"]
    root = Path(str(root).strip('"'))
    if not root.is_absolute():
        root = (Path(fst).parent / root).resolve()
    ulen = float(np.atleast_1d(hd.get("WAMITULEN", 1.0))[0])
    rho = vt.get("SeaState", {}).get("WtrDens")
    if fortran_real(str(rho)) is None:
        rho = vt["Fst"].get("WtrDens", 1025.0)
    rho = float(rho)
    g = float(vt["Fst"].get("Gravity", 9.80665))
    ss_a, _, ss_c = read_wamit_ss(root.with_suffix(".ss"))
    rows = []
    omega = None
    for _, _, mode in PLATFORM_LOADS:
        exc = read_wamit_excitation(root.with_suffix(".3"), heading=0.0, dof=mode, ulen=ulen)
        power = 2 if mode <= 3 else 3
        if omega is None:
            omega = exc.omega
        rows.append(np.interp(omega, exc.omega, exc.x.real) + 1j * np.interp(
            omega, exc.omega, exc.x.imag))
        rows[-1] = rows[-1] * rho * g * ulen ** power
    drag = np.asarray(hd.get("AddBQuad", np.zeros((6, 6))), float).reshape(6, 6)
    return Hydro(ss_c=ss_c, ss_a=ss_a, omega=np.asarray(omega, float),
                 excitation=np.array(rows), quadratic_drag=drag, source=str(root))


def _force_columns(A, xd, hydro, path):
    """The state-derivative columns of unit platform loads (module docstring, step 5)."""
    rad = [i for i, d in enumerate(xd) if d.lower().startswith("hd rdtn")]
    acc = [i for i, d in enumerate(xd) if d.lower().startswith("ed first time derivative")]
    out = np.zeros((len(xd), len(PLATFORM_LOADS)))
    if not rad or hydro is None:
        return out, False
    if len(rad) != hydro.ss_c.shape[1] or not np.allclose(
            A[np.ix_(rad, rad)], hydro.ss_a, rtol=1e-3, atol=1e-3 * np.abs(hydro.ss_a).max()):
        raise InputError(f"the linearization's {len(rad)} HydroDyn radiation states are not "
                         f"those of {hydro.source}.ss (another WAMIT model?)", path=path)
    modes = [m - 1 for _, _, m in PLATFORM_LOADS]
    block = A[np.ix_(acc, rad)]
    X, *_ = np.linalg.lstsq(hydro.ss_c[modes].T, block.T, rcond=None)
    residual = np.linalg.norm(X.T @ hydro.ss_c[modes] - block) / max(np.linalg.norm(block),
                                                                      1e-300)
    if residual > FORCE_FIT_RESIDUAL:
        raise InputError(f"the radiation coupling does not factor through the platform loads "
                         f"(residual {residual:.1e}); the force inputs cannot be formed",
                         path=path)
    out[acc] = X.T
    return out, True


def _find(descriptions, patterns):
    for i, d in enumerate(descriptions):
        if any(p in d.lower() for p in patterns):
            return i
    return None


def _mbc3(files):
    """ROSCO's MBC3 and azimuth average of one operating point's files."""
    mbc3 = require_extra("rosco.toolbox.linear.mbc3", "rosco",
                         "the full-order plant from OpenFAST linearizations (MBC3)")
    import contextlib
    import io

    try:
        with contextlib.redirect_stdout(io.StringIO()):
            mbc, mat, _ = mbc3.fx_mbc3(files, verbose=False)
    except Exception as exc:  # the toolbox raises bare exceptions on malformed files
        raise InputError(f"ROSCO's MBC3 could not read the linearization: "
                         f"{type(exc).__name__}: {exc}", path=files[0]) from None
    return mbc, mat


def _check_complete(path):
    """Raise unless the file holds the state matrices (OpenFAST writes them last)."""
    text = Path(path).read_text(errors="replace")
    if not re.search(r"^\s*A:\s*\d+\s*x\s*\d+", text, re.MULTILINE):
        raise InputError("the linearization file has no state matrix A (OpenFAST stopped "
                         "while writing it?)", path=path)


def point_model(files, *, tower_slopes=None, tolerance=TOLERANCE, hydro=None):
    """The reduced full-order model of one operating point (module docstring).

    Parameters
    ----------
    files : list of str
        The ``.lin`` files of the point (its azimuths).
    tower_slopes : dict, optional
        :func:`tower_top_slopes`; needed when the files have no NcIMURVys output.
    tolerance : float
        :func:`fowt_tune.core.full_plant.modal_truncation`. [-]
    hydro : Hydro, optional
        The model's WAMIT data (:func:`hydro_data`): gives the force inputs.

    Returns
    -------
    dict
        ``model`` (A, B, C, D, shares), ``outputs``, ``op`` (SI operating point),
        ``wind_speed`` [m/s], ``kept`` (eigenvalue, group) and ``n_states`` (before
        reduction).

    Raises
    ------
    InputError
        A missing input, output or state the loop needs, with the file and what to add.
    """
    for path in files:
        _check_complete(path)
    mbc, mat = _mbc3(files)
    xd = list(mat["DescStates"])
    ud = list(mat["DescCntrlInpt"])
    yd = list(mat["DescOutput"])
    A, B, C, D = (np.asarray(mbc[k], float) for k in ("AvgA", "AvgB", "AvgC", "AvgD"))
    order = list(mat["StateDerivOrder"])
    az = [i for i, d in enumerate(xd) if "variable speed generator dof" in d.lower()
          and "first time derivative" not in d.lower() and order[i] == 2]
    keep = [i for i in range(len(xd)) if i not in az]
    A, B, C = A[np.ix_(keep, keep)], B[keep], C[:, keep]
    xd = [xd[i] for i in keep]
    xop = np.mean(np.asarray(mat["xop"], float), axis=1)[keep]
    uop = np.mean(np.asarray(mat["u_op"], float), axis=1)
    yop = np.mean(np.asarray(mat["y_op"], float), axis=1)
    cols = []
    for name in INPUTS[:4]:
        j = _find(ud, INPUT_PATTERNS[name])
        if j is None and name != "wave":
            raise InputError(f"no input '{INPUT_PATTERNS[name][0]}' in the linearization "
                             f"(linearize with LinInputs = 1)", path=files[0])
        cols.append(j)
    forces, has_forces = _force_columns(A, xd, hydro, files[0])
    Bu = np.column_stack([B[:, j] if j is not None else np.zeros(len(xd)) for j in cols]
                         + [forces])
    Du = np.column_stack([D[:, j] if j is not None else np.zeros(len(yd)) for j in cols]
                         + [np.zeros((len(yd), forces.shape[1]))])
    rows, names, scales, op = [], [], [], {}
    for channel, out in OUTPUT_CHANNELS:
        if out in names:
            continue
        for i, d in enumerate(yd):
            ch, unit = _channel(d)
            if ch.lower() == channel:
                if unit not in UNIT_SCALE:
                    raise InputError(f"output '{d}': unknown unit '{unit}'", path=files[0])
                rows.append(i)
                names.append(out)
                scales.append(UNIT_SCALE[unit])
                op[out] = float(yop[i] * UNIT_SCALE[unit])
                break
    Cy = C[rows] * np.asarray(scales)[:, None]
    Dy = Du[rows] * np.asarray(scales)[:, None]
    if "nacelle_pitch_rate" not in names:
        row = _nacelle_rate_row(xd, tower_slopes, files[0])
        Cy = np.vstack([Cy, row])
        Dy = np.vstack([Dy, np.zeros(len(INPUTS))])
        names.append("nacelle_pitch_rate")
        op["nacelle_pitch_rate"] = 0.0
    for name, pattern, _ in PLATFORM_LOADS:       # platform velocities (the drag's)
        i = _find(xd, (f"first time derivative of {pattern}",))
        if i is not None:
            Cy = np.vstack([Cy, np.eye(len(xd))[i]])
            Dy = np.vstack([Dy, np.zeros(len(INPUTS))])
            names.append(VELOCITY_OUTPUTS[name])
            op[VELOCITY_OUTPUTS[name]] = 0.0
    if "gen_speed" not in names:
        raise InputError("no generator speed output (add GenSpeed to ElastoDyn's OutList and "
                         "relinearize with LinOutputs = 1)", path=files[0])
    i_pitch = cols[INPUTS.index("pitch")]
    op["pitch"] = float(uop[i_pitch])
    op["rotor_speed"] = float(np.mean(mat["Omega"]))
    op.setdefault("gen_speed", op["rotor_speed"])
    wind = float(np.mean(mat["WindSpeed"])) if np.all(np.isfinite(mat["WindSpeed"])) \
        else float(uop[cols[0]])
    releases = {}
    for name, pattern in RELEASES.items():
        i = next((k for k, d in enumerate(xd) if pattern in d.lower()
                  and "first time derivative" not in d.lower()), None)
        if i is not None:
            releases[name] = np.eye(len(xd))[i]
    Ar, Br, Cr, Dr, shares, kept, releases = modal_truncation(
        A, Bu, Cy, Dy, xd, tolerance=tolerance, releases=releases)
    return {"model": (Ar, Br, Cr, Dr, shares), "outputs": tuple(names), "op": op,
            "wind_speed": wind, "kept": kept, "n_states": len(xd), "releases": releases,
            "forces": has_forces,
            "platform_op": {"surge": _state_op(xd, xop, "platform horizontal surge"),
                            "heave": _state_op(xd, xop, "platform vertical heave"),
                            "pitch": _state_op(xd, xop, "platform pitch tilt")}}


def _state_op(xd, xop, pattern):
    i = next((k for k, d in enumerate(xd) if pattern in d.lower()
              and "first time derivative" not in d.lower()), None)
    return float(xop[i]) if i is not None else float("nan")


def _nacelle_rate_row(xd, slopes, path):
    """C row of the nacelle pitch rate from the platform-pitch and tower fore-aft rates."""
    row = np.zeros(len(xd))
    ip = _find(xd, ("first time derivative of platform pitch",))
    if ip is None:
        raise InputError("no platform pitch DOF in the linearization (PtfmPDOF)", path=path)
    row[ip] = 1.0
    for k, ordinal in ((1, "1st"), (2, "2nd")):
        it = _find(xd, (f"first time derivative of {ordinal} tower fore-aft",))
        if it is None:
            continue
        if not slopes or k not in slopes:
            raise InputError(f"the linearization has the {ordinal} tower fore-aft mode but no "
                             f"NcIMURVys output: give the OpenFAST model (its tower mode "
                             f"shapes) or relinearize with NcIMURVys in ElastoDyn's OutList",
                             path=path)
        row[it] = slopes[k]
    return row


def plant_from_lin(paths, *, tower_slopes=None, tolerance=TOLERANCE, source="",
                   hydro=None) -> FullPlant:
    """The full-order plant of every operating point in a set of ``.lin`` files.

    Parameters
    ----------
    paths : iterable of str or Path
        ``.lin`` files; the files ``<root>.<k>.lin`` of one root are one operating point.
    tower_slopes : dict, optional
        :func:`tower_top_slopes` (for files without NcIMURVys).
    tolerance : float
        Modal-truncation tolerance. [-]
    source : str
        Recorded in the model.
    hydro : Hydro, optional
        The model's WAMIT data (:func:`hydro_data`): the force inputs, the first-order
        excitation and the quadratic drag.

    Returns
    -------
    FullPlant
        Points sorted by wind speed.

    Raises
    ------
    InputError
        No files, or a file the conversion cannot use.
    """
    from ..readers.openfast_lin import run_groups   # only a conversion reads .lin files

    groups = run_groups(paths)
    if not groups:
        raise InputError("no OpenFAST linearization files given")
    points = [point_model(g, tower_slopes=tower_slopes, tolerance=tolerance, hydro=hydro)
              for g in groups]
    points = sorted(points, key=lambda p: p["wind_speed"])
    outputs = points[0]["outputs"]
    for p, g in zip(points, groups):
        if p["outputs"] != outputs:
            raise InputError(f"the linearizations differ in their outputs ({p['outputs']} "
                             f"against {outputs})", path=g[0])
    op = {k: np.array([p["op"].get(k, np.nan) for p in points]) for k in points[0]["op"]}
    for k in ("surge", "heave", "pitch"):
        op[f"platform_{k}_state"] = np.array([p["platform_op"][k] for p in points])
    names = [k for k in RELEASES if all(k in p["releases"] for p in points)]
    plant = stack([p["model"] for p in points], [p["wind_speed"] for p in points], outputs,
                  op=op, source=source,
                  releases=[{k: p["releases"][k] for k in names} for p in points])
    plant.op["n_states_full"] = np.array([p["n_states"] for p in points], float)
    plant.op["force_inputs"] = np.array([float(p["forces"]) for p in points])
    if hydro is not None:
        plant.hydro = {"omega": hydro.omega, "excitation": hydro.excitation,
                       "quadratic_drag": hydro.quadratic_drag}
    return plant


# --------------------------------------------------------------------------- model file

def plant_model_bytes(plant: FullPlant, *, provenance=None) -> bytes:
    """The model file's bytes (module docstring), for an atomic write.

    Parameters
    ----------
    plant : FullPlant
    provenance : dict, optional
        Recorded in the header (e.g. :func:`fowt_tune.provenance.provenance`).

    Returns
    -------
    bytes
    """
    import io

    buffer = io.BytesIO()
    _save(plant, buffer, provenance)
    return buffer.getvalue()


def write_plant_model(plant: FullPlant, path, *, provenance=None):
    """Write the compact model file (module docstring).

    Parameters
    ----------
    plant : FullPlant
    path : str or Path
        ``.npz`` file (written as given).
    provenance : dict, optional
        Recorded in the header (e.g. :func:`fowt_tune.provenance.provenance`).
    """
    with open(path, "wb") as fh:
        _save(plant, fh, provenance)


def _save(plant, fh, provenance):
    header = {"format": "fowt-tune full-order plant", "version": FORMAT_VERSION,
              "inputs": list(INPUTS), "outputs": list(plant.outputs), "groups": list(GROUPS),
              "gearbox_ratio": plant.gearbox_ratio, "source": plant.source,
              "op": sorted(plant.op), "releases": sorted(plant.releases),
              "provenance": provenance or {}}
    arrays = {"wind_speed": plant.wind_speed, "A": plant.A, "B": plant.B, "C": plant.C,
              "D": plant.D, "shares": plant.shares}
    arrays.update({f"op_{k}": np.asarray(v, float) for k, v in plant.op.items()})
    arrays.update({f"release_{k}": np.asarray(v, float) for k, v in plant.releases.items()})
    if plant.hydro:
        arrays.update(hydro_omega=plant.hydro["omega"],
                      hydro_excitation_re=plant.hydro["excitation"].real,
                      hydro_excitation_im=plant.hydro["excitation"].imag,
                      hydro_quadratic_drag=plant.hydro["quadratic_drag"])
    np.savez_compressed(fh, header=np.array(json.dumps(header)), **arrays)


def read_plant_model(path) -> FullPlant:
    """Read a model file written by :func:`write_plant_model`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    FullPlant

    Raises
    ------
    InputError
        A missing file, not a fowt-tune plant model, or another format version.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("full-order plant model file not found", path=path)
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            arrays = {k: data[k] for k in data.files if k != "header"}
    except Exception as exc:  # noqa: BLE001 - any unreadable file is the user's
        raise InputError(f"not a fowt-tune plant model (.npz): {type(exc).__name__}: {exc}",
                         path=path) from None
    if not isinstance(header, dict) or header.get("format") != "fowt-tune full-order plant":
        raise InputError("not a fowt-tune full-order plant model", path=path)
    if header.get("version") != FORMAT_VERSION:
        raise InputError(f"plant model format version {header.get('version')}, this "
                         f"fowt-tune reads version {FORMAT_VERSION}: convert the .lin files "
                         f"again", path=path)
    if tuple(header["groups"]) != GROUPS or tuple(header["inputs"]) != INPUTS:
        raise InputError("the plant model's groups or inputs differ from this fowt-tune's",
                         path=path)
    return FullPlant(wind_speed=arrays["wind_speed"], A=arrays["A"], B=arrays["B"],
                     C=arrays["C"], D=arrays["D"], outputs=tuple(header["outputs"]),
                     shares=arrays["shares"],
                     op={k: arrays[f"op_{k}"] for k in header["op"]},
                     gearbox_ratio=float(header["gearbox_ratio"]), source=header["source"],
                     releases={k: arrays[f"release_{k}"] for k in header.get("releases", [])},
                     hydro=({"omega": arrays["hydro_omega"],
                             "excitation": arrays["hydro_excitation_re"]
                             + 1j * arrays["hydro_excitation_im"],
                             "quadratic_drag": arrays["hydro_quadratic_drag"]}
                            if "hydro_omega" in arrays else {}))
