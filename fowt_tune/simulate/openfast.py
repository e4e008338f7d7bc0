"""Fly ROSCO DISCON.IN files in a user's OpenFAST model (the ``--engine openfast`` engine):
find OpenFAST, build the run folder (:mod:`.openfast_deck`), generate a TurbSim field for a
Kaimal wind (:mod:`.turbsim`), run, read the outputs
(:func:`fowt_tune.readers.openfast_output.read_outb`, SI channels) and check them.

A run fails (:class:`OpenFastError`, the run folder kept, the last lines of the log quoted)
on a non-zero exit code, a time-out, an "aborting" message, a missing output file, or
non-finite outputs.
"""

from __future__ import annotations

import os
import subprocess
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..readers.openfast_output import read_outb
from .executables import OpenFastError, find_executable, log_tail
from .openfast_deck import RunFolder, model_geometry, prepare_run

#: Environment variable naming the OpenFAST executable.
OPENFAST_ENV = "FOWT_TUNE_OPENFAST"
#: The TurbSim grid reaches this far below the tower base (AeroDyn's tower nodes move with
#: the platform; ROSCO's UMaineSemi has TowerBsHt 15 m, its lowest node at 14.9 m). [m]
TOWER_MARGIN = 5.0


def find_openfast(path=None, *, required=True):
    """The OpenFAST executable: ``path``, else ``$FOWT_TUNE_OPENFAST``, else ``openfast``.

    Parameters
    ----------
    path : str or Path, optional
        Given by the user (``--openfast``).
    required : bool
        Raise when not found (else return None).

    Returns
    -------
    Path or None
    """
    return find_executable(path, OPENFAST_ENV, ("openfast",), "OpenFAST", "--openfast",
                           required=required)


def run_openfast(executable, run: RunFolder, *, timeout=None) -> float:
    """Run OpenFAST in the run's model folder; raise on any failure.

    Parameters
    ----------
    executable : str or Path
    run : RunFolder
    timeout : float, optional
        Seconds before OpenFAST is stopped (default 1800 + 30·TMax: generous, as a loaded
        machine runs the IEA-15 model at a tenth of real time). [s]

    Returns
    -------
    float
        Wall-clock time. [s]

    Raises
    ------
    OpenFastError
        Non-zero exit, time-out, an abort message or no output file (folder kept).
    """
    if timeout is None:
        timeout = 1800.0 + 30.0 * float(run.settings.get("TMax", 0.0))
    start = _time.perf_counter()
    with open(run.log, "w") as out:
        try:
            proc = subprocess.run([str(executable), run.fst.name], cwd=run.model_dir,
                                  stdout=out, stderr=subprocess.STDOUT, timeout=timeout)
            rc = proc.returncode
        except subprocess.TimeoutExpired:
            rc = None
        except OSError as exc:
            raise OpenFastError(f"cannot start OpenFAST ({executable}): {exc}",
                                folder=run.root) from None
    wall = _time.perf_counter() - start
    tail = log_tail(run.log)
    text = tail.lower()
    if rc is None:
        raise OpenFastError(f"OpenFAST timed out after {timeout:.0f} s; run folder kept: "
                            f"{run.root}", folder=run.root, log=tail)
    if rc != 0 or "aborting openfast" in text or "fatal error" in text:
        raise OpenFastError(f"OpenFAST failed (exit code {rc}); run folder kept: {run.root}",
                            folder=run.root, log=tail)
    if not run.outb.is_file():
        raise OpenFastError(f"OpenFAST wrote no {run.outb.name}; run folder kept: {run.root}",
                            folder=run.root, log=tail)
    return wall


@dataclass
class OpenFastResult:
    """One OpenFAST flight.

    Attributes
    ----------
    data : pandas.DataFrame
        :func:`read_outb` of the run.
    run : RunFolder
    wall_time : float
        OpenFAST's wall-clock time. [s]
    """

    data: object
    run: RunFolder
    wall_time: float

    @property
    def settings(self) -> dict:
        """The inputs of the run."""
        return self.run.settings


def check_outputs(data, run: RunFolder):
    """Raise OpenFastError when outputs are non-finite or stop before TMax.

    Parameters
    ----------
    data : pandas.DataFrame
    run : RunFolder
    """
    values = data.drop(columns=["time"]).to_numpy(float)
    if not np.all(np.isfinite(values)):
        bad = data.columns[1:][~np.all(np.isfinite(values), axis=0)]
        row = int(np.argmax(~np.all(np.isfinite(values), axis=1)))
        raise OpenFastError(f"OpenFAST output has non-finite values in {', '.join(bad[:5])} "
                            f"from t = {data['time'].iloc[row]:.3f} s; run folder kept: "
                            f"{run.root}", folder=run.root, log=log_tail(run.log))
    t_end = float(data["time"].iloc[-1]) if len(data) else 0.0
    t_max = float(run.settings.get("TMax", 0.0))
    if t_end < t_max - 1.5 * float(run.settings.get("DT_Out", 0.0)) - 1e-6:
        raise OpenFastError(f"OpenFAST stopped at t = {t_end:.3f} s before TMax = {t_max:g} s;"
                            f" run folder kept: {run.root}", folder=run.root,
                            log=log_tail(run.log))


def fly(model_fst, discon, folder, *, wind, waves=None, duration, dt=None, dt_out=None,
        initial=None, openfast=None, turbsim=None, bts=None, minimal_outputs=False,
        channels=(), timeout=None, grid_points=15) -> OpenFastResult:
    """Fly one DISCON.IN in an OpenFAST model: prepare, (TurbSim,) run, read, check.

    Parameters
    ----------
    model_fst : str or Path
    discon : str or Path
    folder : str or Path
        Run folder (kept).
    wind : WindSpec
        A ``kaimal`` wind without ``bts`` runs TurbSim (found like OpenFAST) in
        ``folder/wind``.
    waves : WaveSpec, optional
    duration : float
        [s]
    dt, dt_out : float, optional
        [s]
    initial : InitialState, optional
    openfast, turbsim : str or Path, optional
        Executables (else ``$FOWT_TUNE_OPENFAST`` / ``$FOWT_TUNE_TURBSIM`` / PATH).
    bts : str or Path, optional
        A ready TurbSim field for a ``kaimal`` wind.
    minimal_outputs : bool
    channels : iterable of (str, str)
        More output channels (:func:`prepare_run`).
    timeout : float, optional
        [s]
    grid_points : int
        TurbSim grid points per side. [-]

    Returns
    -------
    OpenFastResult

    Raises
    ------
    InputError
        Bad inputs or missing executables.
    OpenFastError
        OpenFAST or TurbSim failed (run folder kept).
    """
    exe = find_openfast(openfast)
    folder = Path(folder)
    if wind.kind == "kaimal" and bts is None:
        bts = make_turbulent_field(model_fst, wind, duration, folder / "wind", turbsim=turbsim,
                                   grid_points=grid_points)
    run = prepare_run(model_fst, folder, discon, wind=wind, waves=waves, duration=duration,
                      dt=dt, dt_out=dt_out, initial=initial, bts=bts,
                      minimal_outputs=minimal_outputs, channels=channels)
    wall = run_openfast(exe, run, timeout=timeout)
    data = read_outb(run.outb)
    check_outputs(data, run)
    return OpenFastResult(data, run, wall)


def make_turbulent_field(model_fst, wind, duration, folder, *, turbsim=None, grid_points=15,
                         time_step=0.1):
    """Write the TurbSim input for a ``kaimal`` wind and run TurbSim (reused when present).

    Parameters
    ----------
    model_fst : str or Path
        For the hub height (InflowWind RefHt) and rotor radius (ElastoDyn TipRad).
    wind : WindSpec
        ``kaimal:V,CATEGORY[,seed=N]`` or ``kaimal:V,ti=X[,seed=N]``.
    duration : float
        [s]
    folder : str or Path
    turbsim : str or Path, optional
    grid_points : int
    time_step : float
        [s]

    Returns
    -------
    Path
        The ``.bts``.
    """
    from .environment import TURBULENCE_CATEGORIES
    from .turbsim import TurbulentWind, find_turbsim, run_turbsim, turbsim_category, \
        write_turbsim_input

    category = next((c for c, i in TURBULENCE_CATEGORIES.items()
                     if wind.i_ref is not None and abs(i - wind.i_ref) < 1e-12), None)
    # TurbSim knows A, B, C; other categories (A+) go as the same sigma_u/U in percent
    turbc = (turbsim_category(category=category) if category in ("A", "B", "C") else
             turbsim_category(turbulence=wind.turbulence))
    geo = model_geometry(model_fst)
    spec = TurbulentWind(mean=float(wind.mean), category=turbc, seed=int(wind.seed),
                         hub_height=geo["hub_height"], rotor_radius=geo["rotor_radius"],
                         duration=float(duration), time_step=time_step,
                         grid_points=grid_points,
                         bottom=max(geo["tower_base_height"] - TOWER_MARGIN, 0.0))
    name = (f"kaimal_{wind.mean:g}_{turbc}_seed{int(wind.seed)}_T{duration:g}_n{grid_points}"
            f"_h{spec.grid_size:g}")
    inp = Path(folder) / f"{name}.inp"
    bts = inp.with_suffix(".bts")
    if bts.is_file() and bts.stat().st_size > 0:
        return bts
    exe = find_turbsim(turbsim)
    # TurbSim writes <input stem>.bts while it runs: run it on a private stem and move the
    # field into place once complete, so a killed or failed run never leaves a truncated
    # .bts that the next run would reuse (the private files stay for the log on failure)
    part = inp.with_name(f"{name}.part{os.getpid()}.inp")
    write_turbsim_input(spec, part)
    field_file = run_turbsim(exe, part)
    for suffix in (".inp", ".sum", ".log"):
        if part.with_suffix(suffix).is_file():
            os.replace(part.with_suffix(suffix), inp.with_suffix(suffix))
    os.replace(field_file, bts)
    return bts
