"""Run one simulation: the time loop and ROSCO together in a child process.

ROSCO allows one instance per process and can end its host (Fortran runtime errors), so
:func:`simulate` starts ``python -m fowt_tune.simulate.run SETTINGS.json`` in a temporary
folder. The child loads libdiscon through
:class:`fowt_tune.rosco.runner.RoscoController` and at every controller step k
(t_k = k·dt):

1. evaluates the model at the state x_k (aerodynamics, platform acceleration phi'');
2. writes the measurements into avrSWAP (time, generator and rotor speed, blade pitch,
   measured torque, hub wind, nacelle pitch acceleration phi'' at 83, platform pitch, rate and
   acceleration at 1005/1011/1017, tower-top acceleration h_t·phi'' at 53) and calls DISCON;
3. records row k (state, inputs, commands) into a memory-mapped file;
4. integrates x_k → x_{k+1} by RK4 with ROSCO's commands held.

Rows go straight into a file mapping, so when ROSCO kills the child the rows written so far
survive; the parent then returns them with ``partial = True`` and ROSCO's output. The loop
also stops (partial) when ROSCO returns aviFAIL < 0 or the state leaves its physical range
(divergent integration or an unstable loop): non-finite values, |phi| > 0.6 rad, the rotor
speed outside (0.05, 3)·rated or a relative wind below 0.5 m/s.
"""

from __future__ import annotations

import json
import math
import mmap
import struct
import sys
import tempfile
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError

#: Recorded channels, in order, with units (rows of the memory-mapped output).
CHANNELS = {
    "time": "s", "wind": "m/s", "v_rel": "m/s", "phi": "rad", "phidot": "rad/s",
    "phiddot": "rad/s^2", "rotor_speed": "rad/s", "gen_speed": "rad/s", "pitch": "rad",
    "pitch_cmd": "rad", "gen_torque": "N.m", "power": "W", "thrust": "N",
    "aero_torque": "N.m", "wave_moment": "N.m", "tsr": "-",
}
#: Derived channels added by the parent.
DERIVED = {"tower_base_moment": "N.m", "wave_elevation": "m", "Fl_PitCom": "rad"}
_N = len(CHANNELS)


@dataclass
class SimulationResult:
    """A simulation's time series and what happened.

    Attributes
    ----------
    data : pandas.DataFrame
        One row per controller step, columns :data:`CHANNELS` + :data:`DERIVED` (SI).
    partial : bool
        True when the run stopped before the end (see ``error``).
    error : str or None
        Why it stopped early (ROSCO error message, divergence, crash).
    messages : list of str
        ROSCO's avcMSG texts.
    output : str
        Everything ROSCO and the child printed.
    returncode : int
        Child exit code.
    wall_time : float
        Wall-clock time of the child. [s]
    settings : dict
        The inputs (duration, dt, wind, waves, DISCON, initial state).
    clipped : int
        Aerodynamic evaluations outside the Cp surface (clipped to it).
    """

    data: object
    partial: bool
    error: str | None = None
    messages: list = field(default_factory=list)
    output: str = ""
    returncode: int = 0
    wall_time: float = 0.0
    settings: dict = field(default_factory=dict)
    clipped: int = 0

    @property
    def ok(self) -> bool:
        """True when the run reached the end without error."""
        return not self.partial and self.error is None


def initial_state(model, discon, wind_speed, *, phi_offset=0.0, surface=None):
    """Steady state of the model at ``wind_speed`` for the controller in ``discon``.

    Uses ROSCO's own targets: rated generator speed PC_RefSpd, VS_RtPwr, VS_TSRopt,
    PC_MinPit / PC_FinePit, VS_MinOMSpd.

    Parameters
    ----------
    model : FowtModel
    discon : fowt_tune.readers.discon.DisconFile
    wind_speed : float
        [m/s]
    phi_offset : float
        Added to the steady platform pitch (free decay). [rad]
    surface : CpSurface, optional
        The rotor surface (read from the model's performance file if not given).

    Returns
    -------
    SteadyPoint
    """
    from dataclasses import replace

    from .model import steady_point

    ng = model.gearbox_ratio
    rated = float(discon.get("PC_RefSpd")) / ng
    point = steady_point(model, wind_speed, rated_rotor_speed=rated,
                         rated_power=float(discon.get("VS_RtPwr")),
                         min_pitch=float(discon.get("PC_FinePit", 0.0) or 0.0),
                         min_rotor_speed=float(discon.get("VS_MinOMSpd", 0.0) or 0.0) / ng,
                         tsr_operational=discon.get("VS_TSRopt"), surface=surface)
    return replace(point, phi=point.phi + phi_offset)


@dataclass(frozen=True)
class FlightInputs:
    """The wind and sea of one flight, sampled at half the controller step.

    Attributes
    ----------
    dt : float
        Controller step; samples are at t_j = j·dt/2, j = 0 .. 2·steps + 2. [s]
    steps : int
        Controller steps of the flight. [-]
    wind : numpy.ndarray
        Wind speed the rotor sees (rotor-effective for Kaimal winds). [m/s]
    elevation : numpy.ndarray
        Wave elevation at the origin (NaN for a moment file). [m]
    moment : numpy.ndarray
        Wave pitch moment, positive nose-down. [N·m]
    wind_text, waves_text : str
        The specifications they come from.
    """

    dt: float
    steps: int
    wind: np.ndarray
    elevation: np.ndarray
    moment: np.ndarray
    wind_text: str = ""
    waves_text: str = ""


def flight_inputs(model, wind, waves=None, *, duration=600.0, dt=0.01,
                  excitation=None) -> FlightInputs:
    """Wind and waves of a flight, computed once for every tuning flown on them.

    The grid's frequency step is 1/T with T = steps·dt, so a seed gives the same wind and sea
    for any dt.

    Parameters
    ----------
    model : FowtModel
        Hub height and rotor radius (rotor-effective wind).
    wind : WindSpec
    waves : WaveSpec, optional
        Default: still water.
    duration : float
        Simulated time T. [s]
    dt : float
        Controller step. [s]
    excitation : WaveExcitation, optional
        WAMIT pitch excitation (regular and JONSWAP waves).

    Returns
    -------
    FlightInputs

    Raises
    ------
    InputError
        For a non-positive duration or step, or a wind with non-positive speeds.
    """
    from .environment import WaveSpec, wave_series, wind_series

    if not (duration > 0 and dt > 0 and math.isfinite(duration) and dt < duration):
        raise InputError(f"need 0 < dt < duration, got dt = {dt!r} s, T = {duration!r} s")
    waves = waves or WaveSpec("none")
    n_steps = int(round(duration / dt))
    n_fine = 2 * n_steps + 3
    period = n_steps * dt    # same random wind and sea for any dt (frequency step 1/T)
    wind_fine = wind_series(wind, 0.5 * dt, n_fine, model.hub_height, period=period,
                            rotor_radius=model.rotor_radius)
    if not np.all(np.isfinite(wind_fine)) or wind_fine.min() <= 0:
        raise InputError(f"the wind '{wind.text}' has non-positive speeds (min "
                         f"{wind_fine.min():.3g} m/s)")
    elevation, moment = wave_series(waves, 0.5 * dt, n_fine, excitation, period=period)
    return FlightInputs(float(dt), n_steps, wind_fine, elevation, moment, wind.text,
                        waves.text)


def read_flight_discon(path):
    """A DISCON.IN to fly, with the values the flight starts from.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    fowt_tune.readers.discon.DisconFile

    Raises
    ------
    InputError
        Not found, not a DISCON.IN, or without PC_RefSpd / VS_RtPwr.
    """
    from ..readers.discon import read_discon

    path = Path(path)
    if not path.is_file():
        raise InputError("DISCON.IN not found", path=path)
    disc = read_discon(path)
    for name in ("PC_RefSpd", "VS_RtPwr"):
        if disc.get(name) is None:
            raise InputError(f"{name} missing or unusable: the flight starts from it",
                             path=path)
    return disc


def simulate(model, discon_path, wind, waves=None, *, duration=600.0, dt=0.01,
             excitation=None, phi_offset=0.0, library=None, timeout=None,
             workdir=None, inputs=None, rosco_log=True) -> SimulationResult:
    """Simulate the FOWT with ROSCO in the loop, in a child process.

    Parameters
    ----------
    model : FowtModel
    discon_path : str or Path
        ROSCO DISCON.IN.
    wind : WindSpec
    waves : WaveSpec, optional
        Default: still water.
    duration : float
        Simulated time T. [s]
    dt : float
        Controller and integration step. [s]
    excitation : WaveExcitation, optional
        WAMIT pitch excitation (regular and JONSWAP waves).
    phi_offset : float
        Initial platform pitch offset from the steady state. [rad]
    library : str or Path, optional
        libdiscon (default: the ``rosco`` package's).
    timeout : float, optional
        Seconds before the child is killed (default 300 + 10 ms per step). [s]
    workdir : Path, optional
        Keep the child's files (ROSCO's .dbg) in this folder instead of a temporary one.
    inputs : FlightInputs, optional
        :func:`flight_inputs` of these wind, waves, duration and dt, computed once for
        several tunings (default: computed here).
    rosco_log : bool
        False: ROSCO flies a copy of the file with ``LoggingLevel 0`` (its relative file
        names made absolute), the same control without the .dbg file it formats every
        step (about half its time), and the ``Fl_PitCom`` channel is NaN. For runs whose
        statistics alone are kept (sweeps).

    Returns
    -------
    SimulationResult

    Raises
    ------
    InputError
        For a missing DISCON.IN, non-positive duration or step, or inputs outside the model.
    """
    from ..rosco.runner import library_path, run_child
    from .environment import WaveSpec

    discon_path = Path(discon_path).resolve()
    disc = read_flight_discon(discon_path)
    waves = waves or WaveSpec("none")
    if inputs is None:
        inputs = flight_inputs(model, wind, waves, duration=duration, dt=dt,
                               excitation=excitation)
    elif inputs.steps != int(round(duration / dt)) or inputs.dt != float(dt):
        raise ValueError(f"inputs of {inputs.steps} steps of {inputs.dt} s given for a "
                         f"flight of {duration} s at dt = {dt} s")
    n_steps = inputs.steps
    wind_fine, elevation, moment = inputs.wind, inputs.elevation, inputs.moment
    surface = model.surface()
    point = initial_state(model, disc, float(wind_fine[0]), phi_offset=phi_offset,
                          surface=surface)
    settings = dict(model=model.to_dict(), discon=str(discon_path),
                    library=str(library or library_path()), dt=float(dt), steps=n_steps,
                    rated_rotor_speed=float(disc.get("PC_RefSpd")) / model.gearbox_ratio,
                    initial=dict(rotor_speed=point.rotor_speed, phi=point.phi, phidot=0.0,
                                 pitch=point.pitch, gen_torque=point.gen_torque))
    info = dict(duration=float(duration), dt=float(dt), wind=wind.text, waves=waves.text,
                discon=str(discon_path), phi_offset=float(phi_offset),
                initial=settings["initial"], steady_region=point.region,
                wamit=str(excitation.path) if excitation is not None else None)
    if timeout is None:  # a hang guard: 10 ms per step is ~10x the speed of a busy core
        timeout = 300.0 + 0.01 * n_steps
    with tempfile.TemporaryDirectory(prefix="fowt_tune_sim_") as tmp:
        folder = Path(workdir) if workdir is not None else Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        np.save(folder / "wind.npy", wind_fine)
        np.save(folder / "wave.npy", moment)
        if not rosco_log:
            settings["discon"] = str(_without_log(discon_path, folder))
        settings.update(outname=str(folder / "rosco_sim"), series=str(folder / "series.f64"),
                        result=str(folder / "result.json"))
        (folder / "settings.json").write_text(json.dumps(settings))
        start = _time.perf_counter()
        output, rc = run_child("fowt_tune.simulate.run", folder / "settings.json",
                               timeout=timeout, what="the simulation")
        wall = _time.perf_counter() - start
        result = (json.loads((folder / "result.json").read_text())
                  if (folder / "result.json").exists() else None)
        rows = _read_rows(folder / "series.f64", n_steps + 1)
        fl = _read_dbg_channel(folder, "Fl_PitCom", len(rows))
    data = _frame(model, rows, elevation, fl)
    if result is None:
        error = (f"the simulation process ended without reporting (exit code {rc}); "
                 f"{_last_lines(output)}")
        return SimulationResult(data, True, error, [], output, rc, wall, info)
    partial = len(data) < n_steps + 1 or result["status"] != "ok"
    return SimulationResult(data, partial, result.get("error"), result["messages"], output, rc,
                            wall, info, result.get("clipped", 0))


#: DISCON.IN file names ROSCO 2.10 resolves from the file's folder.
_RELATIVE_TO_FILE = ("PerfFileName", "OL_Filename")
#: Longest path written into a copy (ROSCO's reader fails on long strings). [characters]
_MAX_PATH = 180


def _without_log(discon_path: Path, folder: Path) -> Path:
    """A copy of the DISCON.IN in ``folder`` with LoggingLevel 0 (or the file itself when
    a relative file name it holds cannot be made absolute within :data:`_MAX_PATH`)."""
    lines = discon_path.read_text(errors="replace").splitlines(keepends=True)
    for i, line in enumerate(lines):
        value, bang, comment = line.partition("!")
        name = comment.split()[0] if bang and comment.split() else ""
        if name == "LoggingLevel" and value.split():
            lines[i] = line.replace(value.split()[0], "0", 1)
        elif name in _RELATIVE_TO_FILE and value.strip():
            text = value.strip().strip('"').strip("'")
            if text and not Path(text).is_absolute():
                full = str((discon_path.parent / text).resolve())
                if len(full) > _MAX_PATH or '"' in full:
                    return discon_path
                lines[i] = f'"{full}"' + " " + bang + comment
    copy = folder / "DISCON_no_log.IN"
    copy.write_text("".join(lines))
    return copy


def _last_lines(output, n=3):
    lines = [ln.strip() for ln in output.strip().splitlines() if ln.strip()]
    tail = [ln for ln in lines if "error" in ln.lower()] or lines
    return " | ".join(tail[-n:]) if tail else "no output"


def _read_rows(path: Path, n_max: int) -> np.ndarray:
    """The rows the child completed (its counter is the first float of the file)."""
    if not path.exists():
        return np.zeros((0, _N))
    raw = np.fromfile(path, dtype=np.float64)
    if raw.size < 1:
        return np.zeros((0, _N))
    count = int(raw[0]) if np.isfinite(raw[0]) else 0
    count = max(0, min(count, n_max, (raw.size - 1) // _N))
    return raw[1:1 + count * _N].reshape(count, _N)


def _read_dbg_channel(folder: Path, name: str, n: int):
    """A channel of ROSCO's ``.RO.dbg`` file (LoggingLevel >= 1), or None.

    The table has a names line starting with ``Time``, a units line and one line per call;
    a last line cut short (ROSCO died while writing it) is left out. ROSCO writes the table
    in fixed-width columns, so the channel is cut out of every line at the place it has in
    the first one (checked: lines of one length, nothing but blanks beside the column);
    another layout is read line by line.
    """
    files = sorted(folder.glob("*.RO.dbg"))
    if not files or n == 0:
        return None
    try:
        raw = files[0].read_bytes()
        values = _fixed_width_column(raw, name)
        if values is None:
            values = _column_by_words(raw, name)
    except (StopIteration, ValueError, OSError, IndexError):
        return None
    if values is None:
        return None
    out = np.full(n, np.nan)
    m = min(n, len(values))
    out[:m] = values[:m]
    return out


def _dbg_table(raw: bytes):
    """(channel names, offset of the first data line) of a .RO.dbg file's bytes."""
    pos = 0
    while True:
        end = raw.index(b"\n", pos)
        if raw[pos:end].split()[:1] == [b"Time"]:
            names = raw[pos:end].decode("ascii", "replace").split()
            return names, raw.index(b"\n", end + 1) + 1     # skip the units line
        pos = end + 1


def _fixed_width_column(raw: bytes, name: str):
    """The channel from fixed-width lines, or None when the lines are not laid out so."""
    import re

    names, start = _dbg_table(raw)
    if name not in names:
        return None
    col = names.index(name)
    first = raw.index(b"\n", start)
    width = first + 1 - start
    words = [m.span() for m in re.finditer(rb"\S+", raw[start:first])]
    if len(words) != len(names):
        return None
    a, b = (words[col - 1][1] if col else 0), words[col][1]
    rows = (len(raw) - start) // width
    block = np.frombuffer(raw, np.uint8, rows * width, start).reshape(rows, width)
    if not ((block[:, -1] == ord("\n")).all()
            and (b == width - 1 or (block[:, b] == ord(" ")).all())):
        return None
    return np.ascontiguousarray(block[:, a:b]).view(f"S{b - a}").ravel().astype(float)


def _column_by_words(raw: bytes, name: str):
    """The channel from whitespace-separated lines (a last short line left out), or None."""
    names, start = _dbg_table(raw)
    if name not in names:
        return None
    col = names.index(name)
    rows = raw[start:].splitlines()
    while rows and len(rows[-1].split()) != len(names):
        rows.pop()
    return [float(ln.split(None, col + 1)[col]) for ln in rows]


def _frame(model, rows, elevation, fl):
    import pandas as pd

    data = pd.DataFrame(rows, columns=list(CHANNELS))
    data["tower_base_moment"] = model.tower_base_moment(data["thrust"], data["phi"],
                                                        data["phiddot"])
    data["wave_elevation"] = elevation[0:2 * len(data):2][:len(data)]
    data["Fl_PitCom"] = fl if fl is not None else np.nan
    return data


# --------------------------------------------------------------------------- child
def _child(settings_file: str) -> int:  # pragma: no cover - runs in the child process
    """Child-process side: the time loop with ROSCO (see the module docstring)."""
    from ..rosco.runner import RoscoController
    from .model import Dynamics, FowtModel

    s = json.loads(Path(settings_file).read_text())
    result = dict(status="error", error=None, messages=[], clipped=0)

    def report():
        Path(s["result"]).write_text(json.dumps(result))

    n = s["steps"] + 1
    with open(s["series"], "w+b") as handle:     # zeros: no row written yet
        handle.truncate(8 * (1 + n * _N))
        series = mmap.mmap(handle.fileno(), 8 * (1 + n * _N))
    try:
        model = FowtModel.from_dict(s["model"])
        dyn = Dynamics(model)
        wind = np.load(Path(s["series"]).with_name("wind.npy")).tolist()
        wave = np.load(Path(s["series"]).with_name("wave.npy")).tolist()
        ctl = RoscoController(s["library"], s["discon"], s["outname"], s["dt"])
    except Exception as exc:  # noqa: BLE001 - reported to the parent
        result["error"] = f"{type(exc).__name__}: {exc}"
        report()
        return 1
    try:
        status = _loop(s, model, dyn, ctl, wind, wave, series, result)
    except Exception as exc:  # noqa: BLE001 - reported to the parent
        result["status"] = "error"
        result["error"] = f"{type(exc).__name__}: {exc}"
        status = 1
    result["clipped"] = dyn.clipped
    series.flush()
    sys.stdout.flush()
    report()
    return status


def _out_of_range(t, om, phi, dphi, beta, v, v_rel, rated):
    """Which limit of the model the state crossed, in words."""
    why = []
    if not math.isfinite(om + phi + dphi + beta):
        why.append("non-finite state")
    if abs(phi) >= 0.6:
        why.append(f"|phi| = {math.degrees(abs(phi)):.3g} deg >= {math.degrees(0.6):.3g} deg")
    if not om > 0.05 * rated:
        why.append(f"rotor speed {om:.4g} rad/s <= 5 % of rated")
    if not om < 3.0 * rated:
        why.append(f"rotor speed {om:.4g} rad/s >= 3 x rated")
    if not v_rel > 0.5:
        why.append(f"relative wind {v_rel:.4g} m/s <= 0.5 m/s (free wind {v:.4g} m/s)")
    cause = ("the wind itself drops below 0.5 m/s" if v <= 0.5 else
             "an unstable closed loop or too large a time step")
    return (f"the simulation left the model's range at t = {t:.3f} s ({'; '.join(why)}; "
            f"phi = {math.degrees(phi):.3g} deg, rotor speed {om:.4g} rad/s): likely "
            f"{cause}")


def _loop(s, model, dyn, ctl, wind, wave, series, result):  # pragma: no cover - child
    dt, n = s["dt"], s["steps"] + 1
    ini = s["initial"]
    x = (ini["rotor_speed"], ini["phi"], ini["phidot"], ini["pitch"])
    ng, eff, h = model.gearbox_ratio, model.generator_efficiency, model.hub_height
    radius = model.rotor_radius
    rated = s["rated_rotor_speed"]
    om_low, om_high = 0.05 * rated, 3.0 * rated
    tg, beta_cmd = ini["gen_torque"], ini["pitch"]
    azimuth = 0.0
    messages = result["messages"]
    two_pi = 2.0 * math.pi
    isfinite = math.isfinite
    rhs, step, measure, call = dyn.rhs, dyn.step, ctl.measure, ctl.call
    swap = ctl.view
    row = struct.Struct(f"{_N}d").pack_into
    count = struct.Struct("d").pack_into
    for k in range(n):
        t = k * dt
        om, phi, dphi, beta = x
        v, w = wind[2 * k], wave[2 * k]
        v_rel = v - h * dphi
        if not (isfinite(om + phi + dphi + beta) and abs(phi) < 0.6
                and om_low < om < om_high and v_rel > 0.5):
            result["status"] = "diverged"
            result["error"] = _out_of_range(t, om, phi, dphi, beta, v, v_rel, rated)
            return 1
        d_om, _, phi_dd, _, ta, fa = rhs(om, phi, dphi, beta, v, w, beta_cmd, tg)
        measure(t, om * ng, om, tg, eff, v, azimuth, phi_dd, beta, phi, dphi, phi_dd,
                h * phi_dd)
        fail, text = call(0 if k == 0 else 1)
        if text and text not in messages:
            messages.append(text)
        if fail < 0:
            result["status"] = "controller_error"
            result["error"] = f"ROSCO returned aviFAIL = {fail} at t = {t:.3f} s: {text}"
            return 1
        beta_cmd, tg = swap[44], swap[46]
        row(series, 8 * (1 + k * _N), t, v, v_rel, phi, dphi, phi_dd, om, om * ng, beta,
            beta_cmd, tg, eff * tg * ng * om, fa, ta, w, om * radius / v_rel)
        count(series, 0, k + 1)
        if k == n - 1:
            break
        x = step(x, dt, v, wind[2 * k + 1], wind[2 * k + 2], w, wave[2 * k + 1],
                 wave[2 * k + 2], beta_cmd, tg, aero0=(ta, fa))
        azimuth = (azimuth + om * dt) % two_pi
    call(-1)
    result["status"] = "ok"
    return 0


if __name__ == "__main__":  # pragma: no cover - runs in the child process
    sys.exit(_child(sys.argv[1]))


def sweep(model, tunings: dict, wind_speeds, seeds, *, turbulence="B", waves_text="none",
          excitation=None, duration=600.0, dt=0.01, skip=0.0, jobs=None, knee_range=None,
          progress=None, scheduler=None, result_dir=None):
    """A DLC-1.2-like sweep: wind speeds × seeds × tunings, child processes in parallel.

    Each run flies ``kaimal:V,<turbulence>,seed=S`` and the waves ``waves_text`` with the
    same seed S (so all tunings see identical wind and sea for a (V, S) pair).

    Parameters
    ----------
    model : FowtModel
    tunings : dict of str -> Path
        Label -> DISCON.IN.
    wind_speeds : iterable of float
        Mean hub-height wind speeds. [m/s]
    seeds : iterable of int
    turbulence : str
        IEC category (A+, A, B, C) or ``ti=0.1``.
    waves_text : str
        Wave specification (:func:`~.environment.parse_waves`); its seed is replaced by S.
    excitation : WaveExcitation, optional
    duration, dt, skip : float
        [s]
    jobs : int, optional
        Parallel simulations (default: the number of CPUs).
    knee_range : float, optional
        Bilinear S-N knee range for all runs (default: each run's own DEL). [N·m]
    progress : callable, optional
        Called with 1 after each finished run (e.g. a progress bar's ``update``).
    scheduler : str, optional
        Dask scheduler address (default ``$DASK_SCHEDULER_ADDRESS``, else an embedded
        LocalCluster, else a process pool; see :func:`fowt_tune.parallel.map_tasks`).
    result_dir : str or Path, optional
        Per-run result files: a rerun with the same folder skips finished runs.

    Returns
    -------
    pandas.DataFrame
        One row per run: tuning, wind_speed, seed, status, error, wall_time and
        :func:`~.stats.run_summary` columns (NaN for runs that stopped early).
    """
    import pandas as pd

    from ..parallel import map_tasks

    runs = [(label, path, float(v), int(s)) for v in wind_speeds for s in seeds
            for label, path in tunings.items()]
    wave_base = ",".join(p for p in str(waves_text).split(",") if not p.strip().startswith(
        "seed="))
    tasks = [(model, str(path), v, s, turbulence, wave_base, excitation, duration, dt, skip,
              knee_range) for label, path, v, s in runs]
    done = map_tasks(_sweep_task, tasks, scheduler=scheduler, workers=jobs, processes=False,
                     progress=None if progress is None else (lambda r: progress(1)),
                     result_dir=result_dir,
                     keys=[f"{label}_V{v:g}_s{s}" for label, _, v, s in runs])
    rows = []
    for (label, path, v, s), r in zip(runs, done):
        row = dict(tuning=label, wind_speed=v, seed=s)
        if r.ok:
            row.update(r.value)
        else:
            row.update(status="partial", error=r.error, wall_time=r.wall_time, clipped=0)
        rows.append(row)
    return pd.DataFrame(rows)


def _sweep_task(task):
    """One sweep run (worker side): its status and :func:`~.stats.run_summary` row.

    Parameters
    ----------
    task : tuple
        ``(model, DISCON path, V [m/s], seed, turbulence, waves text, excitation,
        duration [s], dt [s], skip [s], knee_range [N·m] or None)``.

    Returns
    -------
    dict
    """
    from .environment import parse_waves, parse_wind
    from .stats import run_summary

    (model, path, v, s, turbulence, wave_base, excitation, duration, dt, skip,
     knee_range) = task
    wind = parse_wind(f"kaimal:{v:g},{turbulence},seed={s}")
    waves = parse_waves(wave_base if wave_base.strip().lower() in ("none", "") or
                        wave_base.startswith("file:") else f"{wave_base},seed={s}")
    res = simulate(model, path, wind, waves, duration=duration, dt=dt, excitation=excitation,
                   rosco_log=False)
    row = dict(status="ok" if res.ok else "partial", error=res.error or "",
               wall_time=res.wall_time, clipped=res.clipped)
    if res.ok and len(res.data) > 1:
        row.update(run_summary(res.data, skip=skip, knee_range=knee_range))
    return row
