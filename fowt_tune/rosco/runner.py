"""Run ROSCO's compiled controller (``libdiscon.so``) on a DISCON.IN, in a child process.

ROSCO can end its host process (a Fortran runtime error on a missing Cp file or a string over
200 characters), so :func:`run_rosco` never loads the library itself: it starts
``python -m fowt_tune.rosco.runner`` in a temporary folder, which calls
``DISCON(avrSWAP, aviFAIL, accINFILE, avcOUTNAME, avcMSG)`` through ctypes for a few hundred
steps of a steady above-rated state and writes its results as JSON.

The swap array (``avrSWAP``, float32, 1-based indices as in the Bladed/ROSCO documentation and
ROSCO 2.10.6 ``ReadSetParameters.f90::ReadAvrSWAP``) is filled with:

====  ==========================================  ====  ==========================================
 1    status (0 first call, 1 running, -1 last)    27   hub-height wind speed [m/s]
 2    time [s]                                     28   pitch control: 0 collective
 3    time step [s]                                33   blade 2 pitch [rad]
 4    blade 1 pitch [rad]                          34   blade 3 pitch [rad]
 10   pitch actuator type: 0 = position            49   size of avcMSG [chars]
 14   shaft (mechanical) power [W]                 50   length of accINFILE [chars]
 15   electrical power [W]                         51   length of avcOUTNAME [chars]
 20   generator speed [rad/s]                      60   rotor azimuth [rad]
 21   rotor speed [rad/s]                          61   number of blades
 23   measured generator torque [N·m]              83   nacelle fore-aft rotational acceleration
 24   nacelle vane angle [rad]                          [rad/s², positive nose-down]
====  ==========================================  ====  ==========================================

ROSCO returns the pitch commands in 42-45 (45 = collective) and the generator torque in 47.
With ``Ext_Interface = 1`` ROSCO also reads 1001-1018 (platform motions), so the array has
:data:`SWAP_SIZE` > 1018 entries (left at zero). The plant is not simulated: speeds, torque
and wind stay at the given steady state and each blade pitch follows the last command, which
is enough to check that ROSCO accepts the file and how its pitch command reacts to a nacelle
pitch acceleration.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

#: Length of the float32 swap array passed to ROSCO (> 1018, see module docstring).
SWAP_SIZE = 3000
#: Size of the message buffer avcMSG. [characters]
MSG_SIZE = 1024
_RESULT_ENV = "FOWT_TUNE_ROSCO_RESULT"
_WARNING = re.compile(r"warning", re.IGNORECASE)


@dataclass
class RoscoRun:
    """What ROSCO did with a DISCON.IN.

    Attributes
    ----------
    ok : bool
        True when the child finished and every call returned aviFAIL >= 0.
    avi_fail : int or None
        The first non-zero aviFAIL ROSCO returned (0 if all calls returned 0; None if the
        child crashed before reporting).
    messages : list of str
        avcMSG texts ROSCO returned (non-empty ones, in call order, deduplicated).
    output : str
        Everything ROSCO and the child printed (stdout + stderr).
    warnings : list of str
        Lines of ``output`` containing "warning" (case-insensitive).
    time : list of float
        Time of each completed step. [s]
    pitch : list of float
        Collective pitch command ROSCO returned at each step (avrSWAP 45). [rad]
    torque : list of float
        Generator torque command (avrSWAP 47). [N·m]
    returncode : int
        Exit code of the child process (non-zero: ROSCO or the child crashed).
    crashed : bool
        True when the child process died without reporting (e.g. Fortran runtime error).
    """

    ok: bool
    avi_fail: int | None
    messages: list = field(default_factory=list)
    output: str = ""
    warnings: list = field(default_factory=list)
    time: list = field(default_factory=list)
    pitch: list = field(default_factory=list)
    torque: list = field(default_factory=list)
    returncode: int = 0
    crashed: bool = False


def library_path() -> Path:
    """Path of ROSCO's compiled controller shipped with the ``rosco`` package.

    Returns
    -------
    Path
        ``rosco/lib/libdiscon.so`` (``.dylib`` / ``.dll`` on other systems).

    Raises
    ------
    InputError
        If the ``rosco`` extra or its compiled library is not installed (one ``pip install``
        line, CLI exit code 2).
    """
    from ..inputs.errors import InputError, require_extra

    rosco = require_extra("rosco", "rosco", "running ROSCO's compiled controller")
    lib_dir = Path(list(rosco.__path__)[0]) / "lib"
    for name in ("libdiscon.so", "libdiscon.dylib", "libdiscon.dll"):
        if (lib_dir / name).exists():
            return lib_dir / name
    raise InputError(f"ROSCO's compiled controller (libdiscon) is missing from {lib_dir}: "
                     "reinstall it with pip install --force-reinstall \"fowt-tune[rosco]\"")


def run_child(module, settings_file, *, timeout, env=None, what="the child process"):
    """Run ``python -m module settings_file`` in the settings file's folder, where ROSCO
    (one instance per process, and able to crash its host) cannot harm the caller.

    Parameters
    ----------
    module : str
        Module whose ``__main__`` reads the settings file.
    settings_file : Path
    timeout : float
        Seconds before the child is killed. [s]
    env : dict, optional
        Environment of the child.
    what : str
        Name for the timeout message.

    Returns
    -------
    output : str
        The child's stdout and stderr.
    returncode : int
        -9 when it was killed at the timeout.
    """
    settings_file = Path(settings_file)
    try:
        proc = subprocess.run([sys.executable, "-m", module, str(settings_file)],
                              cwd=settings_file.parent, env=env, capture_output=True, text=True,
                              errors="replace", timeout=timeout)
        return proc.stdout + proc.stderr, proc.returncode
    except subprocess.TimeoutExpired as exc:
        out = (exc.stdout or b"") + (exc.stderr or b"")
        output = out.decode("utf-8", "replace") if isinstance(out, bytes) else str(out)
        return output + f"\n(fowt-tune: {what} did not finish within {timeout:.0f} s; killed)", -9


def run_rosco(discon_path, *, steps=400, dt=0.025, wind_speed=16.0, gen_speed=None,
              rotor_speed=None, gen_torque=None, pitch=None, nacelle_pitch_accel=0.0,
              accel_start=0.0, library=None, timeout=120.0) -> RoscoRun:
    """Run ROSCO's libdiscon on a DISCON.IN for a steady above-rated state, in a child process.

    Parameters
    ----------
    discon_path : str or Path
        The DISCON.IN to load (relative file names inside it resolve from its folder).
    steps : int, optional
        Number of controller calls after the first (initialising) one. [-]
    dt : float, optional
        Time step. [s]
    wind_speed : float, optional
        Hub-height wind speed fed to ROSCO (avrSWAP 27), also its estimator's start. [m/s]
    gen_speed : float, optional
        Generator speed (avrSWAP 20); default PC_RefSpd read from the file. [rad/s]
    rotor_speed : float, optional
        Rotor speed (avrSWAP 21); default gen_speed / WE_GearboxRatio. [rad/s]
    gen_torque : float, optional
        Measured generator torque (avrSWAP 23); default VS_RtTq. [N·m]
    pitch : float, optional
        Initial blade pitch (avrSWAP 4, 33, 34); default the first PC_GS_angles value.
        The blades then follow ROSCO's command. [rad]
    nacelle_pitch_accel : float, optional
        Nacelle fore-aft rotational acceleration fed from ``accel_start`` on (avrSWAP 83,
        positive nose-down). [rad/s²]
    accel_start : float, optional
        Time from which ``nacelle_pitch_accel`` is applied. [s]
    library : str or Path, optional
        The controller library; default :func:`library_path`.
    timeout : float, optional
        Seconds before the child is killed. [s]

    Returns
    -------
    RoscoRun
        aviFAIL, ROSCO's messages and warnings, and the pitch commands.
    """
    from ..readers.discon import read_discon

    discon_path = Path(discon_path).resolve()
    disc = read_discon(discon_path)
    if gen_speed is None:
        gen_speed = float(disc.get("PC_RefSpd", 1.0))
    if rotor_speed is None:
        rotor_speed = gen_speed / float(disc.get("WE_GearboxRatio", 1.0) or 1.0)
    if gen_torque is None:
        gen_torque = float(disc.get("VS_RtTq", 0.0))
    if pitch is None:
        angles = disc.get("PC_GS_angles") or (0.0,)
        pitch = float(angles[0])
    eff = float(disc.get("VS_GenEff", 100.0)) / 100.0
    settings = dict(discon=str(discon_path), library=str(library or library_path()),
                    steps=int(steps), dt=float(dt), wind_speed=float(wind_speed),
                    gen_speed=float(gen_speed), rotor_speed=float(rotor_speed),
                    gen_torque=float(gen_torque), gen_eff=eff, pitch=float(pitch),
                    accel=float(nacelle_pitch_accel), accel_start=float(accel_start))
    with tempfile.TemporaryDirectory(prefix="fowt_tune_rosco_") as tmp:
        result_file = Path(tmp) / "result.json"
        settings["outname"] = str(Path(tmp) / "rosco_run")
        (Path(tmp) / "settings.json").write_text(json.dumps(settings))
        env = dict(os.environ, **{_RESULT_ENV: str(result_file)})
        output, rc = run_child("fowt_tune.rosco.runner", Path(tmp) / "settings.json",
                               timeout=timeout, env=env, what="ROSCO")
        data = json.loads(result_file.read_text()) if result_file.exists() else None
    warnings = [ln.strip() for ln in output.splitlines() if _WARNING.search(ln)]
    if data is None:
        return RoscoRun(False, None, [], output, warnings, returncode=rc, crashed=True)
    return RoscoRun(rc == 0 and data["avi_fail"] >= 0, data["avi_fail"], data["messages"],
                    output, warnings, data["time"], data["pitch"], data["torque"], rc, False)


class RoscoController:
    """ROSCO's libdiscon loaded through ctypes, with its swap array (child-process side).

    Load it only in a process that may die: ROSCO allows one instance per process and a
    Fortran runtime error ends the host. Fills the avrSWAP entries of the module docstring;
    the caller sets the measurements with :meth:`measure` and calls :meth:`call`.

    Parameters
    ----------
    library : str or Path
        ``libdiscon.so``.
    discon : str or Path
        The DISCON.IN (absolute path).
    outname : str or Path
        Root name of ROSCO's debug files (avcOUTNAME).
    dt : float
        Controller time step (avrSWAP 3). [s]
    """

    def __init__(self, library, discon, outname, dt):
        import ctypes

        import numpy as np

        self._lib = ctypes.CDLL(str(library))
        self._lib.DISCON.argtypes = [ctypes.POINTER(ctypes.c_float),
                                     ctypes.POINTER(ctypes.c_int32), ctypes.c_char_p,
                                     ctypes.c_char_p, ctypes.c_char_p]
        self._lib.DISCON.restype = None
        # Lengths without the C NUL (as ROSCO's own ctypes interface passes them): with the
        # NUL counted, ROSCO's debug-file names get cut at it and collide.
        self._infile = str(discon).encode()
        self._outname = str(outname).encode()
        self._msg = ctypes.create_string_buffer(MSG_SIZE)
        self._fail = ctypes.c_int32(0)
        self._byref_fail = ctypes.byref(self._fail)
        swap = np.zeros(SWAP_SIZE, dtype=np.float32)
        swap[49 - 1] = MSG_SIZE
        swap[50 - 1] = len(self._infile)
        swap[51 - 1] = len(self._outname)
        swap[3 - 1] = dt
        swap[10 - 1] = 0.0          # pitch position actuator
        swap[28 - 1] = 0.0          # collective pitch
        swap[61 - 1] = 3.0
        self.swap = swap
        #: The swap array as a memoryview: Python floats in and out, without numpy scalars.
        self.view = memoryview(swap)
        self._pswap = swap.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
        self._discon = self._lib.DISCON
        self._args = (self._pswap, self._byref_fail, ctypes.c_char_p(self._infile),
                      ctypes.c_char_p(self._outname), self._msg)
        self._message = (b"", "")       # the last avcMSG, raw and decoded

    def measure(self, time, gen_speed, rotor_speed, gen_torque, gen_eff, wind_speed,
                azimuth, nacelle_accel=0.0, pitch=None, platform_pitch=None,
                platform_pitch_rate=None, platform_pitch_accel=None, tower_top_accel=None):
        """Write the measurements of one step into the swap array (SI, see module docstring).

        ``pitch`` (avrSWAP 4, 33, 34) defaults to the last commands (42-44); the platform
        pitch, rate and acceleration go to 1005, 1011 and 1017 (Ext_Interface), the tower-top
        fore-aft acceleration to 53. [s, rad/s, N·m, -, m/s, rad, rad/s², rad, m/s²]
        """
        swap = self.view
        swap[1] = time
        swap[19] = gen_speed
        swap[20] = rotor_speed
        swap[22] = gen_torque
        swap[13] = gen_torque * gen_speed
        swap[14] = gen_torque * gen_speed * gen_eff
        swap[26] = wind_speed
        swap[59] = azimuth
        swap[82] = nacelle_accel
        if pitch is None:
            swap[3], swap[32], swap[33] = swap[41], swap[42], swap[43]
        else:
            swap[3] = swap[32] = swap[33] = pitch
        if platform_pitch is not None:
            swap[1004] = platform_pitch
        if platform_pitch_rate is not None:
            swap[1010] = platform_pitch_rate
        if platform_pitch_accel is not None:
            swap[1016] = platform_pitch_accel
        if tower_top_accel is not None:
            swap[52] = tower_top_accel

    def call(self, status):
        """Call DISCON once.

        Parameters
        ----------
        status : int
            avrSWAP 1: 0 first call, 1 running, -1 last call.

        Returns
        -------
        fail : int
            aviFAIL (< 0 error, > 0 warning).
        message : str
            avcMSG, stripped.
        """
        self.view[0] = status
        self._discon(*self._args)
        fail = self._fail.value
        raw = self._msg.value
        if raw != self._message[0]:
            self._message = (raw, raw.decode("utf-8", "replace").strip())
        return fail, (self._message[1] if fail or raw else "")

    @property
    def pitch_command(self):
        """Collective pitch command (avrSWAP 45). [rad]"""
        return float(self.swap[44])

    @property
    def torque_command(self):
        """Generator torque command (avrSWAP 47). [N·m]"""
        return float(self.swap[46])


def _child(settings_file: str) -> int:
    """Child-process side: load libdiscon, run the steps, write the JSON result."""
    import numpy as np

    s = json.loads(Path(settings_file).read_text())
    ctl = RoscoController(s["library"], s["discon"], s["outname"], s["dt"])
    messages, times, pitch, torque, first_fail = [], [], [], [], 0
    azimuth = 0.0
    for k in range(s["steps"] + 1):
        t = k * s["dt"]
        accel = s["accel"] if t >= s["accel_start"] and k > 0 else 0.0
        ctl.measure(time=t, gen_speed=s["gen_speed"], rotor_speed=s["rotor_speed"],
                    gen_torque=s["gen_torque"], gen_eff=s["gen_eff"],
                    wind_speed=s["wind_speed"], azimuth=azimuth % (2 * np.pi),
                    nacelle_accel=accel, pitch=s["pitch"] if k == 0 else None)
        fail, text = ctl.call(0 if k == 0 else 1)
        if text and text not in messages:
            messages.append(text)
        if fail != 0 and first_fail == 0:
            first_fail = int(fail)
        if fail < 0:
            break
        times.append(t)
        pitch.append(ctl.pitch_command)
        torque.append(ctl.torque_command)
        azimuth += s["rotor_speed"] * s["dt"]
    sys.stdout.flush()
    Path(os.environ.get(_RESULT_ENV, "result.json")).write_text(json.dumps(
        dict(avi_fail=first_fail, messages=messages, time=times, pitch=pitch, torque=torque)))
    return 0


if __name__ == "__main__":  # pragma: no cover - runs in the child process
    sys.exit(_child(sys.argv[1]))
