"""The input deck of an OpenFAST flight: a run folder holding a copy of the user's model with
the run's inputs set (the ``--engine openfast`` engine; :mod:`.openfast` runs it).

One run = one folder::

    RUN/                        symlinks to the model folder's siblings (../X paths resolve)
    RUN/<model folder>/         copy of the model folder (sub-folders such as HydroData and
                                files over 2 MB symlinked); the .fst, ElastoDyn, InflowWind,
                                ServoDyn and SeaState files rewritten with openfast-io
    RUN/<model folder>/DISCON.IN       the tuning, PerfFileName pointing at the local copy
    RUN/<model folder>/<Cp file>       its rotor performance file
    RUN/<model folder>/openfast.log    OpenFAST's screen output

Changed inputs (the model read by :func:`fowt_tune.readers.openfast_model.read_model`, written
with openfast-io's FAST_writer):

- .fst: ``TMax``, ``DT``, ``OutFileFmt`` 2 (binary), ``DT_Out``;
- InflowWind: steady ``WindType 1`` with ``HWindSpeed``, or ``WindType 3`` with a TurbSim
  ``.bts`` (generated, see :mod:`.turbsim`, or the user's);
- SeaState: still water ``WaveMod 0``, regular ``WaveMod 1`` (H, T) or JONSWAP ``WaveMod 2``
  (Hs, Tp, peak shape gamma, ``WaveSeed1``);
- ServoDyn: ``DLL_FileName`` the installed rosco package's libdiscon, ``DLL_InFile`` the copy;
- ElastoDyn initial conditions ``BlPitch(1..3)`` [deg], ``RotSpeed`` [rpm], ``PtfmPitch``
  [deg], and the output channels the statistics need switched on.
"""

from __future__ import annotations

import copy
import math
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError
from ..readers.openfast_model import read_model
from ..readers.openfast_output import CHANNELS

#: ROSCO 2.10.6's IEA-15 UMaineSemi example, inside the rosco wheel's installed files.
ROSCO_MODEL = ("Examples/Test_Cases/IEA-15-240-RWT/IEA-15-240-RWT-UMaineSemi/"
               "IEA-15-240-RWT-UMaineSemi.fst")
#: The modules whose input files (and so output lists) a run folder rewrites.
WRITTEN_OUTLISTS = ("ElastoDyn", "ServoDyn", "InflowWind", "SeaState")
#: Files larger than this are symlinked into the run folder instead of copied. [bytes]
COPY_LIMIT = 2_000_000


def rosco_example_model() -> Path:
    """ROSCO 2.10.6's IEA-15 UMaineSemi ``.fst``, as installed by the ``rosco`` wheel.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        When rosco is not installed or its wheel carries no example model.
    """
    import importlib.metadata

    try:
        dist = importlib.metadata.distribution("rosco")
    except importlib.metadata.PackageNotFoundError:
        raise InputError("the 'rosco' package is not installed (pip install rosco)") from None
    path = Path(dist.locate_file(ROSCO_MODEL))
    if not path.is_file():
        raise InputError(f"ROSCO's IEA-15 UMaineSemi example not found at {path}")
    return path


def parse_openfast_wind(text: str, base=None):
    """``--wind`` for the OpenFAST engine: as :func:`~.environment.parse_wind`, plus
    ``file:FIELD.bts`` (a TurbSim full field, passed to InflowWind unread).

    Parameters
    ----------
    text : str
    base : Path, optional
        Folder relative file names are resolved against.

    Returns
    -------
    WindSpec
    """
    from .environment import WindSpec, parse_wind

    body = str(text).strip()
    if body.lower().startswith("file:") and body.lower().endswith(".bts"):
        path = Path(body[5:].strip())
        if base is not None and not path.is_absolute():
            path = Path(base) / path
        if not path.is_file():
            raise InputError("TurbSim wind field not found", path=path)
        return WindSpec("file", path=path, text=body)
    return parse_wind(text, base)


# --------------------------------------------------------------------------- model


def model_geometry(fst) -> dict:
    """Hub height and rotor radius of an OpenFAST model (for TurbSim grids).

    Parameters
    ----------
    fst : str or Path

    Returns
    -------
    dict
        ``hub_height`` [m] (InflowWind RefHt), ``rotor_radius`` [m] (ElastoDyn TipRad),
        ``tower_base_height`` [m] (ElastoDyn TowerBsHt).
    """
    vt = read_model(fst)
    return {"hub_height": float(vt["InflowWind"]["RefHt"]),
            "rotor_radius": float(vt["ElastoDyn"]["TipRad"]),
            "tower_base_height": float(vt["ElastoDyn"].get("TowerBsHt", 0.0))}


@dataclass(frozen=True)
class InitialState:
    """ElastoDyn initial conditions (SI).

    Attributes
    ----------
    rotor_speed : float
        [rad/s]
    pitch : float
        Blade pitch (all blades). [rad]
    phi : float
        Platform pitch. [rad]
    surge, heave : float or None
        Platform surge and heave (None: the model's). [m]
    tower_fa, tower_ss : float or None
        Tower-top fore-aft and side-to-side deflection (ElastoDyn TTDspFA, TTDspSS; None:
        the model's). [m]
    oop_defl, ip_defl : float or None
        Blade-tip out-of-plane and in-plane deflection (ElastoDyn OoPDefl, IPDefl; None:
        the model's). [m]
    """

    rotor_speed: float
    pitch: float
    phi: float
    surge: float | None = None
    heave: float | None = None
    tower_fa: float | None = None
    tower_ss: float | None = None
    oop_defl: float | None = None
    ip_defl: float | None = None

    def set_elastodyn(self, ed):
        """Write this state into an openfast-io ElastoDyn dict: BlPitch1-3 [deg], RotSpeed
        [rpm], PtfmPitch [deg], and each of PtfmSurge, PtfmHeave, TTDspFA, TTDspSS, OoPDefl,
        IPDefl [m] that is given.

        Parameters
        ----------
        ed : dict
            ``vt["ElastoDyn"]``, edited in place.
        """
        for k in (1, 2, 3):
            ed[f"BlPitch{k}"] = math.degrees(self.pitch)
        ed["RotSpeed"] = self.rotor_speed * 30.0 / math.pi
        ed["PtfmPitch"] = math.degrees(self.phi)
        for name, value in (("PtfmSurge", self.surge), ("PtfmHeave", self.heave),
                            ("TTDspFA", self.tower_fa), ("TTDspSS", self.tower_ss),
                            ("OoPDefl", self.oop_defl), ("IPDefl", self.ip_defl)):
            if value is not None:
                ed[name] = float(value)


@dataclass
class RunFolder:
    """A prepared run.

    Attributes
    ----------
    root : Path
        The run folder.
    model_dir : Path
        The copied model folder inside it (OpenFAST runs here).
    fst : Path
        The written ``.fst``.
    discon : Path
        The DISCON.IN copy.
    settings : dict
        What was set (for the record).
    """

    root: Path
    model_dir: Path
    fst: Path
    discon: Path
    settings: dict = field(default_factory=dict)

    @property
    def outb(self) -> Path:
        """The binary output OpenFAST writes."""
        return self.fst.with_suffix(".outb")

    @property
    def log(self) -> Path:
        """OpenFAST's screen output."""
        return self.model_dir / "openfast.log"


def _link_or_copy_model(model_dir: Path, root: Path) -> Path:
    """Copy the model folder into ``root`` and symlink its siblings beside it."""
    root.mkdir(parents=True, exist_ok=True)
    for sibling in model_dir.parent.iterdir():
        target = root / sibling.name
        if sibling.name == model_dir.name or target.exists() or target.is_symlink():
            continue
        target.symlink_to(sibling.resolve(), target_is_directory=sibling.is_dir())
    dest = root / model_dir.name
    dest.mkdir(exist_ok=True)
    for item in model_dir.iterdir():
        target = dest / item.name
        if target.exists() or target.is_symlink():
            continue
        if item.is_dir() or item.stat().st_size > COPY_LIMIT:
            target.symlink_to(item.resolve(), target_is_directory=item.is_dir())
        else:
            shutil.copy2(item, target)
    return dest


def copy_discon(discon, folder) -> Path:
    """Copy a DISCON.IN and its rotor performance file into ``folder``.

    PerfFileName is rewritten (that one line, by the project's DISCON reader/formatter) to
    the copy's file name, so ROSCO finds it relative to the DISCON.IN copy.

    Parameters
    ----------
    discon : str or Path
    folder : str or Path

    Returns
    -------
    Path
        The copy (``folder/DISCON.IN``).

    Raises
    ------
    InputError
        Missing DISCON.IN or a PerfFileName that does not resolve.
    """
    from ..readers.discon import read_discon
    from ..rosco.writer import format_line

    discon = Path(discon).resolve()
    disc = read_discon(discon)
    folder = Path(folder)
    lines = list(disc.lines)
    par = disc.parameters.get("PerfFileName")
    if par is not None and par.ok and par.line is not None:
        perf = Path(par.value)
        perf = perf if perf.is_absolute() else discon.parent / perf
        if not perf.is_file():
            raise InputError(f"PerfFileName {par.value} not found (resolved relative to the "
                             f"DISCON.IN: {perf})", path=discon, line=par.line)
        local = "Cp_Ct_Cq.txt" if perf.name.upper() == "DISCON.IN" else perf.name
        shutil.copy2(perf, folder / local)
        old = lines[par.line - 1]
        comment = old.split("PerfFileName", 1)[1].strip() if "PerfFileName" in old else ""
        comment = comment.lstrip("-").strip()
        lines[par.line - 1] = format_line("PerfFileName", local, "str", comment)
    out = folder / "DISCON.IN"
    out.write_text("\n".join(lines) + "\n")
    return out


def write_deck(vt, model_dir, stem):
    """Write the modules a run rewrites (:data:`WRITTEN_OUTLISTS`) and the main input.

    ElastoDyn, InflowWind, ServoDyn, SeaState (when the model has it) and ``<stem>.fst``
    into ``model_dir`` with openfast-io's writer.

    Parameters
    ----------
    vt : dict
        The model as read by :func:`~fowt_tune.readers.openfast_model.read_model`, edited.
    model_dir : Path
    stem : str
        The main input's name without ``.fst``.
    """
    from openfast_io.FAST_writer import InputWriter_OpenFAST

    writer = InputWriter_OpenFAST()
    writer.fst_vt = vt
    writer.FAST_runDirectory = str(model_dir)
    writer.FAST_namingOut = stem
    writer.write_ElastoDyn()
    writer.write_InflowWind()
    writer.write_ServoDyn()
    if vt["Fst"].get("CompSeaSt") == 1 and vt.get("SeaState"):
        writer.write_SeaState()
    writer.write_MainInput()


def prepare_run(model_fst, folder, discon, *, wind, waves=None, duration, dt=None,
                dt_out=None, initial: InitialState | None = None, bts=None,
                minimal_outputs=False, channels=(), library=None, vt=None,
                output_format=2) -> RunFolder:
    """Build a run folder: a copy of the model with the run's inputs set (module docstring).

    Parameters
    ----------
    model_fst : str or Path
        The user's OpenFAST model (``.fst``).
    folder : str or Path
        The run folder (created; must not hold a previous run unless empty).
    discon : str or Path
        The DISCON.IN to fly.
    wind : WindSpec
        ``constant`` (steady), ``kaimal`` (needs ``bts``) or ``file`` naming a ``.bts``.
    waves : WaveSpec, optional
        ``none`` (default), ``regular`` or ``jonswap``.
    duration : float
        TMax. [s]
    dt : float, optional
        OpenFAST time step (default: the model's). [s]
    dt_out : float, optional
        Output step (default: ``dt``). [s]
    initial : InitialState, optional
        ElastoDyn initial conditions (default: the model's).
    bts : str or Path, optional
        TurbSim full field for a ``kaimal`` wind.
    minimal_outputs : bool
        Keep only the channels of :data:`CHANNELS` and ``channels`` (small output files).
    channels : iterable of (str, str)
        More output channels to switch on, as (module outlist, OpenFAST name), e.g.
        ``("ElastoDyn", "NcIMURAys")``, in a module this function rewrites
        (:data:`WRITTEN_OUTLISTS`); another module or a name it does not list is an error.
    library : str or Path, optional
        libdiscon (default: the rosco package's).
    vt : dict, optional
        The model as read by :func:`~fowt_tune.readers.openfast_model.read_model` (read if
        not given).
    output_format : int
        OpenFAST OutFileFmt: 2 binary ``.outb`` (read here), 3 text and binary.

    Returns
    -------
    RunFolder
    """
    from ..rosco.runner import library_path
    from .environment import WaveSpec

    model_fst = Path(model_fst).resolve()
    vt = copy.deepcopy(vt) if vt is not None else read_model(model_fst)
    for name in ("ElastoDyn", "InflowWind", "ServoDyn"):
        if not vt.get(name):
            raise InputError(f"the model has no {name} input (needed to fly a DISCON.IN)",
                             path=model_fst)
    waves = waves or WaveSpec("none")
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"the duration must be positive, got {duration!r} s")
    dt = float(dt) if dt is not None else float(vt["Fst"]["DT"])
    if not (dt > 0 and dt < duration):
        raise InputError(f"need 0 < dt < duration, got dt = {dt!r} s, T = {duration!r} s")
    discon = Path(discon)
    if not discon.is_file():
        raise InputError("DISCON.IN not found", path=discon)
    root = Path(folder).resolve()
    model_dir = _link_or_copy_model(model_fst.parent, root)
    disc_copy = copy_discon(discon, model_dir)

    fst = vt["Fst"]
    fst["TMax"] = float(duration)
    fst["DT"] = dt
    fst["OutFileFmt"] = int(output_format)
    fst["DT_Out"] = float(dt_out) if dt_out is not None else dt
    fst["TStart"] = 0.0
    settings = {"model": str(model_fst), "discon": str(discon.resolve()), "TMax": duration,
                "DT": dt, "DT_Out": fst["DT_Out"], "wind": wind.text, "waves": waves.text}

    ifw = vt["InflowWind"]
    if wind.kind == "constant":
        ifw["WindType"] = 1
        ifw["HWindSpeed"] = float(wind.mean)
    elif wind.kind in ("kaimal", "file"):
        src = Path(bts if wind.kind == "kaimal" else wind.path) if (
            bts is not None or wind.kind == "file") else None
        if src is None:
            raise InputError(f"the wind '{wind.text}' needs a TurbSim .bts field")
        if src.suffix.lower() != ".bts" or not src.is_file():
            raise InputError("the OpenFAST engine reads wind files as TurbSim full fields "
                             "(.bts)", path=src)
        ifw["WindType"] = 3
        ifw["FileName_BTS"] = str(src.resolve())
        settings["bts"] = str(src.resolve())
    else:
        raise InputError(f"the OpenFAST engine takes a constant wind, kaimal:... (TurbSim) "
                         f"or file:FIELD.bts, not '{wind.text}'")

    if vt["Fst"].get("CompSeaSt") == 1 and vt.get("SeaState"):
        ss = vt["SeaState"]
        if waves.kind == "none":
            ss["WaveMod"] = 0
        elif waves.kind in ("regular", "jonswap"):
            ss["WaveMod"] = 1 if waves.kind == "regular" else 2
            ss["WaveHs"] = float(waves.height)
            ss["WaveTp"] = float(waves.period)
            if waves.kind == "jonswap":
                ss["WavePkShp"] = float(waves.gamma) if waves.gamma else "DEFAULT"
                ss["WaveSeed1"] = int(waves.seed)
            ss["WaveTMax"] = max(float(ss.get("WaveTMax", 0.0) or 0.0), float(duration))
        else:
            raise InputError(f"the OpenFAST engine takes waves none, regular:H,T or "
                             f"jonswap:Hs,Tp[,gamma][,seed=N], not '{waves.text}'")
    elif waves.kind != "none":
        raise InputError("the OpenFAST model has no SeaState module for --waves", path=model_fst)

    sd = vt["ServoDyn"]
    sd["DLL_FileName"] = str(Path(library or library_path()).resolve())
    sd["DLL_InFile"] = str(disc_copy)
    settings["library"] = sd["DLL_FileName"]

    if initial is not None:
        initial.set_elastodyn(vt["ElastoDyn"])
        settings["initial"] = asdict(initial)

    outlist = vt["outlist"]
    if minimal_outputs:
        for module in ("ElastoDyn", "ServoDyn", "InflowWind", "AeroDyn", "HydroDyn", "SeaState",
                       "MoorDyn"):
            for name in outlist.get(module, {}):
                if isinstance(outlist[module][name], bool):
                    outlist[module][name] = False
    for name, (module, _, _) in CHANNELS.items():
        if name in outlist.get(module, {}):
            outlist[module][name] = True
    for module, name in channels:
        if module not in WRITTEN_OUTLISTS or name not in outlist.get(module, {}):
            raise InputError(f"no output channel {name!r} in the {module} outlist",
                             path=model_fst)
        outlist[module][name] = True

    write_deck(vt, model_dir, model_fst.stem)
    for stale in (model_dir / (model_fst.stem + ext) for ext in (".outb", ".out")):
        if stale.exists():
            stale.unlink()
    return RunFolder(root, model_dir, model_dir / (model_fst.stem + ".fst"), disc_copy,
                     settings)


def steady_initial_state(case, discon, wind_speed, *, phi_offset=0.0) -> InitialState:
    """ElastoDyn initial conditions from the case's steady operating point for a tuning.

    Parameters
    ----------
    case : fowt_tune case
        Loaded with :func:`fowt_tune.case.load_case`.
    discon : str or Path
        The DISCON.IN (its rated speed, power and fine pitch set the operating point).
    wind_speed : float
        [m/s]
    phi_offset : float
        Added platform pitch (free decay). [rad]

    Returns
    -------
    InitialState
    """
    from ..readers.discon import read_discon
    from .model import FowtModel
    from .run import initial_state

    model = FowtModel.from_case(case)
    point = initial_state(model, read_discon(discon), float(wind_speed), phi_offset=phi_offset)
    return InitialState(rotor_speed=float(point.rotor_speed), pitch=float(point.pitch),
                        phi=float(point.phi))


def initial_state_from_lin(paths, *, phi_offset=0.0, deflections=False) -> InitialState:
    """ElastoDyn initial conditions from OpenFAST linearization operating points.

    The states "ED Platform horizontal surge / vertical heave translation DOF" [m] and
    "ED Platform pitch tilt rotation DOF" [rad], the header rotor speed [rad/s] and the
    output "ED BldPitch1" [deg], averaged over the files (e.g. the azimuths of one wind
    speed): OpenFAST's own steady state, so a flight starts without the slow surge transient.
    With ``deflections`` also the outputs "ED TTDspFA", "ED TTDspSS", "ED OoPDefl1" and
    "ED IPDefl1" [m] (those the files have), so the tower and blades start deflected as in
    the steady state instead of springing back from zero.

    Parameters
    ----------
    paths : iterable of str or Path
        ``.lin`` files of one operating point.
    phi_offset : float
        Added platform pitch. [rad]
    deflections : bool
        Also start the tower and blades deflected (above).

    Returns
    -------
    InitialState

    Raises
    ------
    InputError
        When a file lacks one of these variables.
    """
    from ..readers.openfast_lin import read_lin_file

    def pick(variables, pattern, path):
        for desc, value in zip(variables.description if variables else [],
                               variables.op if variables else []):
            if pattern in desc.lower():
                return float(value)
        raise InputError(f"no '{pattern}' in the linearization file", path=path)

    def maybe(variables, pattern):
        for desc, value in zip(variables.description if variables else [],
                               variables.op if variables else []):
            if desc.lower().startswith(pattern):
                return float(value)
        return math.nan

    shapes = ("ed ttdspfa,", "ed ttdspss,", "ed oopdefl1,", "ed ipdefl1,")
    rows = []
    for path in paths:
        lin = read_lin_file(path)
        if lin.rotor_speed is None:
            raise InputError("no Rotor Speed in the linearization file header", path=path)
        rows.append((lin.rotor_speed,
                     math.radians(pick(lin.y, "ed bldpitch1", path)),
                     pick(lin.x, "platform pitch tilt rotation dof", path),
                     pick(lin.x, "platform horizontal surge translation dof", path),
                     pick(lin.x, "platform vertical heave translation dof", path))
                    + tuple(maybe(lin.y, p) for p in shapes))
    if not rows:
        raise InputError("no linearization file given")
    om, beta, phi, surge, heave, *defl = np.mean(np.array(rows), axis=0)
    defl = [float(d) if deflections and np.isfinite(d) else None for d in defl]
    return InitialState(rotor_speed=float(om), pitch=float(beta), phi=float(phi) + phi_offset,
                        surge=float(surge), heave=float(heave), tower_fa=defl[0],
                        tower_ss=defl[1], oop_defl=defl[2], ip_defl=defl[3])
