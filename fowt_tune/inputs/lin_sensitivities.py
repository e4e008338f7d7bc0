"""Aerodynamic sensitivities of the operating points of OpenFAST linearization files.

:func:`operating_points_from_lin` groups the files of a run (``<root>.<k>.lin``, one file per
rotor azimuth), averages the rotor-level entries over azimuth and reads:

- ``dFa/dV``, ``dTa/dV``: D[RtAeroFxh, HWindSpeed], D[RtAeroMxh, HWindSpeed] (the
  InflowWind extended input "horizontal wind speed (steady/uniform wind)");
- ``dFa/dbeta``, ``dTa/dbeta``: D[., collective blade-pitch command] (ElastoDyn extended
  input);
- ``dFa/dOmega``, ``dTa/dOmega``: C[., first time derivative of the variable-speed
  generator DOF (DOF_GeAz)].

The ElastoDyn generator DOF is the generator azimuth referred to the **low-speed** shaft:
ElastoDyn computes the rotor power as ``(QD(DOF_GeAz) + QD(DOF_DrTr)) * LSShftMxa`` and the
HSS power as ``HSShftTq * GBRatio * QD(DOF_GeAz)``, so its rate is the rotor (LSS) speed
(plus the drivetrain-torsion rate, which is a separate state), and C[., QD_GeAz] is already a
derivative per rotor speed: no gearbox conversion is applied. (The state's operating point
equals the header's rotor speed, e.g. 0.3516 rad/s in the IEA-15 files.)

Rows and columns are found by their descriptions, never by position. Outputs in kN or kN-m
are converted to N, N-m. The files are read by :mod:`fowt_tune.readers.openfast_lin`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..readers.openfast_lin import LinFile, map_lin_files, run_key
from .errors import InputError
from .table import OperatingPoints

#: Descriptions (lower case, substring match) of the columns we need.
WIND_INPUT = ("extended input: horizontal wind speed", "hwindspeed")
PITCH_INPUT = ("extended input: collective blade-pitch command",)
GENERATOR_SPEED_STATE = ("first time derivative of variable speed generator dof",)
THRUST_OUTPUT = "RtAeroFxh"
TORQUE_OUTPUT = "RtAeroMxh"

_UNIT_SCALE = {"n": 1.0, "kn": 1e3, "mn": 1e6, "n-m": 1.0, "n*m": 1.0, "nm": 1.0,
               "n.m": 1.0, "kn-m": 1e3, "kn*m": 1e3, "knm": 1e3, "kn.m": 1e3, "mn-m": 1e6}


def _find(descriptions, patterns, what, path, hint):
    for i, desc in enumerate(descriptions):
        low = desc.lower()
        if any(p in low for p in patterns):
            return i
    raise InputError(f"no {what} whose description contains '{patterns[0]}' ({hint})",
                     path=path)


def _find_output(lin: LinFile, name: str):
    """Row index of output ``name`` (e.g. RtAeroFxh) and its scale to N or N-m."""
    if lin.y is None:
        raise InputError(f"the file has no outputs; '{name}' is needed (set LinOutputs = 1 "
                         f"and add it to AeroDyn's OutList)", path=lin.path)
    for i, desc in enumerate(lin.y.description):
        label, _, unit = desc.partition(",")
        if label.split() and label.split()[-1].lower() == name.lower():
            unit = unit.strip().strip("()").strip().lower().replace(" ", "")
            if unit not in _UNIT_SCALE:
                raise InputError(f"output '{desc}': unknown unit '{unit}' (expected N, kN, "
                                 f"N-m or kN-m)", path=lin.path)
            return i, _UNIT_SCALE[unit]
    raise InputError(f"no output '{name}' (add {name} to AeroDyn's OutList and "
                     f"relinearize with LinOutputs = 1)", path=lin.path)


def _input_scale(desc: str, path):
    unit = desc.rsplit(",", 1)[-1].strip().lower() if "," in desc else ""
    if unit in ("rad", "m/s"):
        return 1.0
    if unit == "deg":
        return 180.0 / np.pi  # d(out)/d(deg) -> d(out)/d(rad)
    raise InputError(f"input '{desc}': unexpected unit '{unit}'", path=path)


@dataclass
class _Point:
    wind_speed: float
    rotor_speed: float
    pitch: float
    values: dict
    path: Path


def _point_of(lin: LinFile) -> _Point:
    """The six derivatives of one file (SI, per rotor speed)."""
    path = lin.path
    if lin.u is None or lin.D is None:
        raise InputError("the file has no inputs / D matrix (linearize with LinInputs = 1)",
                         path=path)
    if lin.x is None or lin.C is None:
        raise InputError("the file has no continuous states / C matrix", path=path)
    iv = _find(lin.u.description, WIND_INPUT, "input", path,
               "InflowWind's extended input HWindSpeed; linearize with LinInputs = 1")
    ib = _find(lin.u.description, PITCH_INPUT, "input", path,
               "ElastoDyn's extended collective-pitch input; linearize with LinInputs = 1")
    iw = _find(lin.x.description, GENERATOR_SPEED_STATE, "state", path,
               "ElastoDyn's generator DOF must be enabled: GenDOF = True")
    fx, fx_scale = _find_output(lin, THRUST_OUTPUT)
    mx, mx_scale = _find_output(lin, TORQUE_OUTPUT)
    v_scale = _input_scale(lin.u.description[iv], path)
    b_scale = _input_scale(lin.u.description[ib], path)
    pitch = lin.u.op[ib] / b_scale if b_scale != 1.0 else lin.u.op[ib]
    wind = lin.wind_speed if lin.wind_speed is not None else lin.u.op[iv]
    rotor = lin.rotor_speed if lin.rotor_speed is not None else lin.x.op[iw]
    values = {
        "dTa_dOmega": lin.C[mx, iw] * mx_scale,
        "dTa_dV": lin.D[mx, iv] * mx_scale * v_scale,
        "dTa_dbeta": lin.D[mx, ib] * mx_scale * b_scale,
        "dFa_dOmega": lin.C[fx, iw] * fx_scale,
        "dFa_dV": lin.D[fx, iv] * fx_scale * v_scale,
        "dFa_dbeta": lin.D[fx, ib] * fx_scale * b_scale,
    }
    return _Point(float(wind), float(rotor), float(pitch), values, path)


def operating_points_from_lin(paths, source: str = "", *,
                              progress=None) -> OperatingPoints:
    """Aerodynamic sensitivities from OpenFAST linearization files.

    Files named ``<root>.<k>.lin`` with the same ``<root>`` (one OpenFAST run, k = azimuth
    index) form one operating point; its entries are averaged over the files (azimuths).
    Points are sorted by wind speed.

    Parameters
    ----------
    paths : iterable of str or Path
        The ``*.lin`` files (globs already expanded).
    source : str
        Provenance text (default: a summary of the files).
    progress : callable, optional
        ``progress(n)`` as files are read (:func:`map_lin_files`).

    Returns
    -------
    OperatingPoints
        Wind speed [m/s] (header), rotor speed [rad/s] (header, averaged), pitch [rad]
        (collective-pitch input operating point, averaged) and the six derivatives in SI,
        per rotor (LSS) speed (see the module docstring for the rows and columns used).

    Raises
    ------
    InputError
        For no files, an unreadable file or another format, a missing description (named),
        files of one run at different wind speeds, or two runs at the same wind speed.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no OpenFAST linearization files given")
    groups = {}
    ordered = sorted(paths, key=str)
    for path, point in zip(ordered, map_lin_files(_point_of, ordered,
                                                 progress=progress)):
        groups.setdefault(run_key(path), []).append(point)
    points = [_average(group) for group in groups.values()]
    points.sort(key=lambda p: p.wind_speed)
    for a, b in zip(points, points[1:]):
        if abs(a.wind_speed - b.wind_speed) < 1e-6:
            raise InputError(f"two runs at the same wind speed {a.wind_speed:g} m/s: {a.path} "
                             f"and {b.path}; give one run per operating point", path=b.path)
    columns = {
        "wind_speed": [p.wind_speed for p in points],
        "rotor_speed": [p.rotor_speed for p in points],
        "pitch": [p.pitch for p in points],
    }
    for name in points[0].values:
        columns[name] = [p.values[name] for p in points]
    if not source:
        n_files = len(paths)
        source = (f"OpenFAST linearization: {n_files} files, {len(points)} operating points "
                  f"(azimuth-averaged), e.g. {paths[0]}")
    return OperatingPoints.from_columns(columns, source=source,
                                        row_paths=[p.path for p in points])


def _average(group) -> _Point:
    winds = np.array([p.wind_speed for p in group])
    if np.ptp(winds) > 1e-3:
        i = int(np.argmax(np.abs(winds - winds[0])))
        raise InputError(f"files of one run disagree on the wind speed: {winds[0]:g} m/s in "
                         f"{group[0].path}, {winds[i]:g} m/s here", path=group[i].path)
    values = {k: float(np.mean([p.values[k] for p in group])) for k in group[0].values}
    return _Point(float(winds.mean()), float(np.mean([p.rotor_speed for p in group])),
                  float(np.mean([p.pitch for p in group])), values, group[0].path)
