"""TurbSim inputs for IEC Kaimal turbulent wind, written with openfast-io, and running TurbSim.

The full field (``.bts``, read by InflowWind with WindType 3) uses TurbSim's IEC Kaimal model
(``TurbModel IECKAI``, IEC 61400-1 ed. 3, normal turbulence model ``NTM``) with the turbulence
category A, B or C (or a turbulence intensity in percent), a seed, and a square grid centred
on the hub that covers the rotor with a 10 % margin::

    GridWidth = GridHeight = 2·1.1·R       (R the rotor tip radius)   [m]
        or 2·(HubHt − bottom) when larger: the grid reaches below the model's tower base
        (AeroDyn's tower nodes need wind; OpenFAST stops at t = 0 on a rotor-sized grid)

TurbSim lengthens the field by GridWidth/U so the last plane reaches the rotor at TMax.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

from ..inputs.errors import InputError

#: Environment variable naming the TurbSim executable.
TURBSIM_ENV = "FOWT_TUNE_TURBSIM"


def find_turbsim(path=None, *, required=True):
    """The TurbSim executable: ``path``, else ``$FOWT_TUNE_TURBSIM``, else ``turbsim`` on PATH.

    Parameters
    ----------
    path : str or Path, optional
        Given by the user (``--turbsim``).
    required : bool
        Raise when not found (else return None).

    Returns
    -------
    Path or None

    Raises
    ------
    InputError
        When ``required`` and no executable is found.
    """
    from .executables import find_executable

    return find_executable(path, TURBSIM_ENV, ("turbsim", "TurbSim"), "TurbSim", "--turbsim",
                           required=required)


@dataclass(frozen=True)
class TurbulentWind:
    """A TurbSim full field request.

    Attributes
    ----------
    mean : float
        Mean hub-height wind speed U. [m/s]
    category : str
        IEC turbulence category ``A``, ``B``, ``C``, or a turbulence intensity in percent
        (e.g. ``"10"``).
    seed : int
        TurbSim RandSeed1.
    hub_height : float
        [m]
    rotor_radius : float
        [m]
    duration : float
        Usable time of the field. [s]
    time_step : float
        [s]
    grid_points : int
        Points per side of the square grid. [-]
    bottom : float
        Lowest height the grid must reach, e.g. below AeroDyn's lowest tower node (0: the
        rotor grid only). [m]
    """

    mean: float
    category: str
    seed: int
    hub_height: float
    rotor_radius: float
    duration: float
    time_step: float = 0.1
    grid_points: int = 15
    bottom: float = 0.0

    @property
    def grid_size(self) -> float:
        """Width and height of the grid: the rotor diameter + 10 %, or down to ``bottom``. [m]"""
        size = 2.0 * 1.1 * self.rotor_radius
        if self.bottom > 0.0:
            size = max(size, 2.0 * (self.hub_height - self.bottom))
        return round(size, 1)


def turbsim_category(i_ref=None, turbulence=None, category=None) -> str:
    """TurbSim's IECturbc from an IEC category or a turbulence intensity.

    Parameters
    ----------
    i_ref : float, optional
        Unused; kept for symmetry with :class:`~.environment.WindSpec`. [-]
    turbulence : float, optional
        sigma_u / U when given as ``ti=`` (written in percent). [-]
    category : str, optional
        ``A``, ``B`` or ``C``.

    Returns
    -------
    str
    """
    if category is not None:
        c = category.strip().upper()
        if c not in ("A", "B", "C"):
            raise InputError(f"TurbSim takes the IEC turbulence categories A, B, C or ti=VALUE, "
                             f"got '{category}'")
        return c
    if turbulence is None or not turbulence > 0:
        raise InputError("a turbulent wind needs a category (A, B, C) or ti=VALUE > 0")
    return f"{100.0 * turbulence:.6g}"


def write_turbsim_input(wind: TurbulentWind, path) -> Path:
    """Write a TurbSim input file (openfast-io's TurbsimWriter) for ``wind``.

    Parameters
    ----------
    wind : TurbulentWind
    path : str or Path
        The ``.inp`` file to write; TurbSim writes ``<stem>.bts`` beside it.

    Returns
    -------
    Path
        The ``.bts`` TurbSim will write.
    """
    from openfast_io.turbsim_util import TurbsimWriter

    if wind.hub_height <= 0.5 * wind.grid_size:
        raise InputError(f"the TurbSim grid ({wind.grid_size:g} m) reaches below the sea "
                         f"surface for a hub height of {wind.hub_height:g} m")
    n = int(wind.grid_points)
    inputs = SimpleNamespace(
        Echo=False, RandSeed1=int(wind.seed), RandSeed2="RANLUX", WrBHHTP=False, WrFHHTP=False,
        WrADHH=False, WrADFF=True, WrBLFF=False, WrADTWR=False, WrFMTFF=False, WrACT=False,
        Clockwise=True, ScaleIEC=0,
        NumGrid_Z=n, NumGrid_Y=n, TimeStep=float(wind.time_step),
        AnalysisTime=float(wind.duration), UsableTime=float(wind.duration),
        HubHt=float(wind.hub_height), GridHeight=wind.grid_size, GridWidth=wind.grid_size,
        VFlowAng=0.0, HFlowAng=0.0,
        TurbModel='"IECKAI"', UserFile='"unused"', IECstandard='"1-ED3"',
        IECturbc=f'"{wind.category}"', IEC_WindType='"NTM"', ETMc="default",
        WindProfileType='"PL"', ProfileFile='"unused"', RefHt=float(wind.hub_height),
        URef=float(wind.mean), ZJetMax="default", PLExp="default", Z0="default",
        Latitude="default", RICH_NO=0.05, UStar="default", ZI="default", PC_UW="default",
        PC_UV="default", PC_VW="default",
        SCMod1="default", SCMod2="default", SCMod3="default", InCDec1="default",
        InCDec2="default", InCDec3="default", CohExp="default",
        CTEventPath='"unused"', CTEventFile="random", Randomize=True, DistScl=1.0, CTLy=0.5,
        CTLz=0.5, CTStartTime=30,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    TurbsimWriter(inputs).execute(str(path))
    return path.with_suffix(".bts")


def run_turbsim(executable, input_file, *, timeout=600.0) -> Path:
    """Run TurbSim on ``input_file`` in its folder.

    Parameters
    ----------
    executable : str or Path
    input_file : str or Path
    timeout : float
        [s]

    Returns
    -------
    Path
        The ``.bts`` written.

    Raises
    ------
    fowt_tune.simulate.openfast.OpenFastError
        When TurbSim fails or writes no field (with the last lines of its log).
    """
    from .executables import OpenFastError, log_tail

    input_file = Path(input_file)
    log = input_file.with_suffix(".log")
    bts = input_file.with_suffix(".bts")
    with open(log, "w") as out:
        try:
            proc = subprocess.run([str(executable), input_file.name], cwd=input_file.parent,
                                  stdout=out, stderr=subprocess.STDOUT, timeout=timeout,
                                  env=os.environ.copy())
            rc = proc.returncode
        except subprocess.TimeoutExpired:
            rc = None
    if rc != 0 or not bts.is_file():
        what = "timed out" if rc is None else f"exit code {rc}"
        raise OpenFastError(f"TurbSim failed ({what}); run folder kept: {input_file.parent}",
                            folder=input_file.parent, log=log_tail(log))
    return bts
