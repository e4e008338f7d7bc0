"""OpenFAST linearizations of the model that is flown (``fowt-tune linearize``, issue 31 item 5).

One run folder per wind speed (a copy of the model, as :mod:`.openfast` builds for flights)::

    DIR/V<speed>/<model folder>/<model>.<k>.lin     k = 1..azimuths
    DIR/V<speed>/<model folder>/openfast.log

What each run changes in the model, and why:

- ``.fst``: ``Linearize``, ``CalcSteady`` (OpenFAST trims the blade pitch, ``TrimCase 3``,
  until the rotor speed holds at its initial value and the motion is periodic; or, with
  ``trim = "initial"``, no trim: linearizations over one revolution from a given steady
  state),
  ``NLinTimes`` = the azimuths, ``LinInputs 1``/``LinOutputs 1`` (the extended inputs: wind,
  collective pitch, wave elevation; the output channels below), ``TMax`` the longest the
  trim may take;
- InflowWind: steady wind at the hub-height speed;
- ServoDyn: no controller DLL (linearization cannot run one): ``PCMode 0`` with the pitch
  held at the initial one (OpenFAST 5 holds it at ``PitNeut``; the trim then moves it), the simple
  variable-speed law with its rated point just below the operating speed, so the trim sits
  in its constant-torque region 3 (rated torque, no speed dependence: ROSCO's
  ``VS_ConstPower 0``; fowt-tune adds ROSCO's own torque law when it closes the loop);
- SeaState still water and HydroDyn state-space radiation (``RdtnMod 2``), no wave
  excitation and no second-order loads in the linearization (the predictions apply the
  WAMIT excitation and drag themselves: :mod:`fowt_tune.inputs.plant_model`);
- AeroDyn, the aerodynamic setting of the linearization (``aero``): ``quasi-steady`` —
  BEM re-solved at every perturbation (``DBEMT_Mod 0``): the induction follows at once;
  ``frozen`` — frozen wake (``DBEMT_Mod -1``): the induction stays at its trimmed value;
  ``dynamic`` — continuous dynamic inflow (``DBEMT_Mod 3``, its induction states in the
  model: the flown model's DBEMT as a linear system). Unsteady airfoil aerodynamics off
  (``UA_Mod 0``: the platform and rotor modes are far below the airfoils' time scales) and
  the skew model reduced to its normal component (``Skew_Mod -1``), as linearization needs;
- every structural DOF as the model has it, and its mooring (MoorDyn as flown), or MAP++'s
  quasi-static lines in its place (``mooring``: MoorDyn's ~900 line states make one
  linearization take hours on a loaded machine);
- output channels: those of :data:`LIN_CHANNELS` (ROSCO's floating feedback signal
  NcIMURVys/NcIMURAys among them) and nothing else, so the files stay small.

The initial state is the steady state of another linearization at the same wind speed
(``init_lin``) where one is given, else the model's own.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..inputs.errors import InputError

#: Output channels of the linearization: module -> OpenFAST names.
LIN_CHANNELS = {
    "ElastoDyn": ("GenSpeed", "RotSpeed", "BldPitch1", "PtfmSurge", "PtfmHeave", "PtfmPitch",
                  "TTDspFA", "TwrBsMyt", "RotThrust", "RotTorq", "NcIMURVys", "NcIMURAys"),
    "AeroDyn": ("RtAeroFxh", "RtAeroMxh"),
}
#: Aerodynamic settings: name -> (AeroDyn DBEMT_Mod, what it means).
AERO_SETTINGS = {
    "quasi-steady": (0, "BEM re-solved at every perturbation: the induction follows at once"),
    "frozen": (-1, "frozen wake: the induction stays at its trimmed value"),
    "dynamic": (3, "continuous dynamic inflow: DBEMT's induction states in the model"),
}
#: Longest simulated time the trim may take by default. [s]
DEFAULT_TMAX = 3000.0
#: CalcSteady's pitch trim gain: ServoDyn adds TrimGain·Σ(error) + 1000·TrimGain·error to
#: the pitch every step, i.e. a PI of 0.1 rad/(rad/s) and 0.004 rad/(rad/s·s) at DT 0.025 s,
#: slower than ROSCO's speed loop (1e-3 made the trimmed rotor hunt). [rad/(rad/s)]
TRIM_GAIN = 1e-4


@dataclass(frozen=True)
class LinearizationSetup:
    """What every linearization of a set shares (picklable, for the workers).

    Attributes
    ----------
    model : str
        The OpenFAST ``.fst``.
    aero : str
        Key of :data:`AERO_SETTINGS`.
    azimuths : int
        Linearizations over one rotor revolution (NLinTimes). [-]
    tmax : float
        Longest simulated time of the trim. [s]
    trim_tol : float
        CalcSteady's rotor-speed tolerance. [-]
    openfast : str or None
        Executable (None: ``$FOWT_TUNE_OPENFAST`` or PATH).
    timeout : float or None
        Wall-clock limit per wind speed. [s]
    mooring : str
        ``model``: the model's own mooring module (MoorDyn for ROSCO's IEA-15: its line
        dynamics add hundreds of states and make each linearization slow); or the path of a
        MAP++ input file (quasi-static lines, no states) linearized in its place.
    trim : str
        ``steady``: OpenFAST's CalcSteady trim (exact, can take thousands of simulated
        seconds for a floater); ``initial``: the initial state is taken as the steady one
        (it must be: e.g. the trimmed state of another linearization or of a flight) and
        the model is linearized at ``azimuths`` times over one rotor revolution after
        ``settle`` seconds (tens of seconds of simulation instead of thousands).
    settle : float
        With ``trim = "initial"``: the time before the first linearization, for the
        blades' and tower's start-up transients to die out. [s]
    """

    model: str
    aero: str = "quasi-steady"
    azimuths: int = 12
    tmax: float = DEFAULT_TMAX
    trim_tol: float = 1e-4
    openfast: str | None = None
    timeout: float | None = None
    mooring: str = "model"
    trim: str = "steady"
    settle: float = 10.0


def check_radiation_model(hydro) -> None:
    """Check that a HydroDyn file's potential flow has the state-space radiation model that
    its linearization (``RdtnMod 2``) reads: ``<PotFile>.ss`` (SS_Fitting's output), which
    not every model ships (the IEA-22 semi's does not).

    Parameters
    ----------
    hydro : Path
        The HydroDyn input file (``PotFile`` is relative to its folder).

    Raises
    ------
    InputError
        ``PotMod 1`` and no ``.ss`` file beside the WAMIT files.
    """
    lines = Path(hydro).read_text().splitlines()

    def value(name):
        for text in lines:
            words = text.split()
            if len(words) > 1 and words[1] == name:
                return words[0].strip('"')
        return None

    root = value("PotFile")
    if value("PotMod") != "1" or root is None:
        return
    ss = Path(hydro).parent / (root + ".ss")
    if not ss.is_file():
        raise InputError(f"HydroDyn's state-space radiation model {root}.ss is not there: "
                         "OpenFAST's linearization needs it (RdtnMod 2; the convolution "
                         "cannot be linearized); fit one from the WAMIT .1 file with "
                         "OpenFAST's SS_Fitting", path=hydro, field="PotFile")


def set_values(path, values):
    """Replace the value of ``value  NAME  - description`` lines of an OpenFAST input file.

    Parameters
    ----------
    path : Path
    values : dict of str -> object
        NAME -> new value (written with ``str``).

    Raises
    ------
    InputError
        When a NAME is not in the file.
    """
    text = Path(path).read_text()
    for name, value in values.items():
        pattern = re.compile(rf"^(\s*)(\S+)(\s+{re.escape(name)}\b)", re.MULTILINE)
        text, n = pattern.subn(lambda m: f"{m.group(1)}{value}{m.group(3)}", text, count=1)
        if n != 1:
            raise InputError(f"no '{name}' line in the input file", path=path)
    Path(path).write_text(text)


def set_outlist(path, channels, *, nodal_off=True):
    """Replace a module's OutList (the lines between ``OutList`` and ``END``) by channels.

    Parameters
    ----------
    path : Path
    channels : iterable of str
    nodal_off : bool
        Also set ``BldNd_BladesOut`` to 0 where the file has it (no nodal outputs).

    Raises
    ------
    InputError
        When the file has no OutList section.
    """
    lines = Path(path).read_text().splitlines()
    start = next((i for i, line in enumerate(lines) if re.search(r"\bOutList\b", line)), None)
    if start is None:
        raise InputError("no OutList section in the input file", path=path)
    end = next((i for i in range(start + 1, len(lines))
                if lines[i].strip().upper().startswith("END")), None)
    if end is None:
        raise InputError("the OutList section has no END line", path=path)
    lines = lines[:start + 1] + [f'"{c}"' for c in channels] + lines[end:]
    Path(path).write_text("\n".join(lines) + "\n")
    if nodal_off and re.search(r"\bBldNd_BladesOut\b", Path(path).read_text()):
        set_values(path, {"BldNd_BladesOut": 0})


def _module_file(vt, model_dir, key):
    return (model_dir / str(vt["Fst"][key]).strip('"')).resolve()


def prepare_linearization(setup: LinearizationSetup, wind_speed, folder, *, initial=None):
    """A run folder whose OpenFAST run linearizes the model at one wind speed.

    Parameters
    ----------
    setup : LinearizationSetup
    wind_speed : float
        [m/s]
    folder : str or Path
        Run folder (created).
    initial : fowt_tune.simulate.openfast.InitialState, optional
        ElastoDyn initial conditions (default: the model's).

    Returns
    -------
    fowt_tune.simulate.openfast.RunFolder

    Raises
    ------
    InputError
        An unknown aerodynamic setting, a model without ElastoDyn/AeroDyn/ServoDyn, or an
        input file without the lines changed.
    """
    import copy

    from ..readers.openfast_model import read_model
    from .openfast_deck import RunFolder, _link_or_copy_model, write_deck

    if setup.aero not in AERO_SETTINGS:
        raise InputError(f"unknown aerodynamic setting '{setup.aero}' (expected "
                         f"{', '.join(AERO_SETTINGS)})")
    model_fst = Path(setup.model).resolve()
    vt = copy.deepcopy(read_model(model_fst))
    root = Path(folder).resolve()
    model_dir = _link_or_copy_model(model_fst.parent, root)
    fst = vt["Fst"]
    for key in ("CompAero", "CompServo", "CompInflow"):
        if int(fst.get(key, 0)) == 0:
            raise InputError(f"{key} = 0: linearizing the rotor needs it", path=model_fst)
    if setup.mooring != "model":
        mapfile = Path(setup.mooring).resolve()
        if not mapfile.is_file():
            raise InputError("MAP++ input file not found", path=mapfile)
        fst["CompMooring"] = 1
        fst["MooringFile"] = str(mapfile)
    fst.update(Linearize=True, CalcSteady=setup.trim == "steady", TrimCase=3,
               TrimTol=float(setup.trim_tol), TrimGain=TRIM_GAIN, Twr_Kdmp=0.0, Bld_Kdmp=0.0,
               NLinTimes=int(setup.azimuths), LinInputs=1, LinOutputs=1, LinOutJac=False,
               LinOutMod=False, TMax=float(setup.tmax), TStart=0.0, OutFileFmt=2, WrVTK=0)
    if setup.trim == "initial":
        omega = (initial.rotor_speed if initial is not None
                 else float(vt["ElastoDyn"]["RotSpeed"]) * math.pi / 30.0)
        period = 2.0 * math.pi / omega
        times = [float(setup.settle) + k * period / setup.azimuths
                 for k in range(int(setup.azimuths))]
        fst["LinTimes"] = times
        fst["TMax"] = times[-1] + 0.5
    elif setup.trim != "steady":
        raise InputError(f"unknown trim '{setup.trim}' (expected steady or initial)")
    ifw = vt["InflowWind"]
    ifw["WindType"] = 1
    ifw["HWindSpeed"] = float(wind_speed)
    ed = vt["ElastoDyn"]
    if initial is not None:
        initial.set_elastodyn(ed)
    rpm = float(ed["RotSpeed"]) * float(ed.get("GBRatio", 1.0))
    sd = vt["ServoDyn"]
    sd.update(PCMode=0, VSContrl=1, VS_RtGnSp=0.995 * rpm, GenTiStr=True, GenTiStp=True,
              TimGenOn=0.0)
    sd["VS_RtTq"] = _rated_torque(vt, rpm)
    for k in (1, 2, 3):                 # OpenFAST 5 holds PCMode-0 pitch at the neutral one
        sd[f"PitNeut({k})"] = float(ed[f"BlPitch{k}"])
    outlist = vt["outlist"]
    for module in ("ElastoDyn", "ServoDyn", "InflowWind", "SeaState"):
        for name in outlist.get(module, {}):
            if isinstance(outlist[module][name], bool):
                outlist[module][name] = False
    for name in LIN_CHANNELS["ElastoDyn"]:
        if name not in outlist["ElastoDyn"]:
            raise InputError(f"ElastoDyn has no output channel {name!r}", path=model_fst)
        outlist["ElastoDyn"][name] = True
    if vt["Fst"].get("CompSeaSt") == 1 and vt.get("SeaState"):
        vt["SeaState"].update(WaveMod=0, WvDiffQTF=False, WvSumQTF=False)
    write_deck(vt, model_dir, model_fst.stem)
    # AeroDyn and HydroDyn are edited line by line (their tables and paths stay as they are)
    aero = _local_copy(_module_file(vt, model_dir, "AeroFile"), model_dir)
    set_values(aero, {"DBEMT_Mod": AERO_SETTINGS[setup.aero][0], "UA_Mod": 0,
                      "Skew_Mod": -1})
    set_outlist(aero, LIN_CHANNELS["AeroDyn"])
    if int(fst.get("CompHydro", 0)) == 1:
        hydro = _local_copy(_module_file(vt, model_dir, "HydroFile"), model_dir)
        set_values(hydro, {"ExctnMod": 0, "RdtnMod": 2, "DiffQTF": 0, "SumQTF": 0,
                           "MnDrift": 0, "NewmanApp": 0})
        check_radiation_model(hydro)
    for stale in model_dir.glob(f"{model_fst.stem}.*.lin"):
        stale.unlink()
    settings = {"model": str(model_fst), "wind_speed": float(wind_speed), "aero": setup.aero,
                "TMax": float(setup.tmax), "azimuths": int(setup.azimuths)}
    return RunFolder(root, model_dir, model_dir / (model_fst.stem + ".fst"), None, settings)


def _rated_torque(vt, rpm):
    """Region-3 torque of the simple law: the power the rotor makes at its trimmed speed.

    The model's ServoDyn rated torque when it gives one, else ROSCO's DISCON.IN VS_RtTq
    beside it; the trim does not depend on it beyond the torque it balances."""
    sd = vt["ServoDyn"]
    value = sd.get("VS_RtTq")
    try:
        value = float(value)
    except (TypeError, ValueError):
        value = 0.0
    if value > 0:
        return value
    raise InputError("ServoDyn gives no VS_RtTq for the simple variable-speed law: set it "
                     "(the rated generator torque, N·m)")


def _local_copy(path, model_dir):
    """A module file inside the run's model folder (a symlink or a sibling is copied in)."""
    import shutil

    target = model_dir / path.name
    if path.parent != model_dir.resolve() or target.is_symlink():
        if target.is_symlink() or target.exists():
            target.unlink()
        shutil.copy2(path, target)
    return target


def lin_files(run) -> list:
    """The ``.lin`` files a finished linearization wrote, in azimuth order.

    Parameters
    ----------
    run : fowt_tune.simulate.openfast.RunFolder

    Returns
    -------
    list of Path
    """
    stem = Path(run.fst).stem
    files = list(Path(run.model_dir).glob(f"{stem}.*.lin"))
    return sorted(files, key=lambda p: int(p.name.split(".")[-2]))


def linearize_task(task):
    """Worker side of one wind speed: ``(setup, wind_speed, folder, initial)`` -> .lin paths.

    Parameters
    ----------
    task : tuple

    Returns
    -------
    list of str

    Raises
    ------
    fowt_tune.simulate.executables.OpenFastError
        OpenFAST failed, or wrote fewer ``.lin`` files than azimuths (folder kept).
    """
    from .executables import OpenFastError, log_tail
    from .openfast import find_openfast, run_openfast

    setup, wind_speed, folder, initial = task
    run = prepare_linearization(setup, wind_speed, folder, initial=initial)
    exe = find_openfast(setup.openfast)
    run_openfast(exe, run, timeout=setup.timeout)
    files = lin_files(run)
    if len(files) < setup.azimuths:
        raise OpenFastError(f"OpenFAST wrote {len(files)} of {setup.azimuths} .lin files at "
                            f"{wind_speed:g} m/s (the trim did not converge within TMax "
                            f"{setup.tmax:g} s?); run folder kept: {run.root}",
                            folder=run.root, log=log_tail(run.log))
    return [str(f) for f in files]


def initial_states(init_lin, wind_speeds):
    """Steady states of given linearizations at the wind speeds asked for (None elsewhere).

    Parameters
    ----------
    init_lin : iterable of str or Path
        ``.lin`` files of another linearization (any set of wind speeds).
    wind_speeds : iterable of float
        [m/s]

    Returns
    -------
    dict of float -> InitialState or None
    """
    from collections import defaultdict

    from ..readers.openfast_lin import read_lin_file
    from .openfast_deck import initial_state_from_lin

    by_speed = defaultdict(list)
    for path in init_lin or ():
        lin = read_lin_file(path)
        if lin.wind_speed is not None:
            by_speed[round(float(lin.wind_speed), 6)].append(path)
    out = {}
    for v in wind_speeds:
        files = by_speed.get(round(float(v), 6))
        out[float(v)] = (initial_state_from_lin(files, deflections=True) if files else None)
    return out
