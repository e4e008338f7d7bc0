"""Sources of aerodynamic sensitivities from real turbine data.

Each source returns :class:`fowt_tune.inputs.table.OperatingPoints` (SI, derivatives per rotor
speed): :mod:`.cp_surface` from a ROSCO ``Cp_Ct_Cq.*.txt`` rotor-performance file,
:mod:`.openfast_lin` from OpenFAST ``*.lin`` linearization files. :func:`points_from_case`
picks the one a case file names (or the one given on the command line).
"""

from __future__ import annotations

import glob
import math
from pathlib import Path

from ..inputs.errors import InputError

#: Keys accepted in the case file's ``cp_surface_options`` mapping.
CP_SURFACE_OPTIONS = ("wind_speeds", "tsr_operational", "min_rotor_speed")

def parse_wind_speeds(value, where: str = "--wind-speeds"):
    """Wind speeds from ``"start:stop:step"`` (stop included), ``"3,4,5"`` or a list.

    Parameters
    ----------
    value : str or list of float
        The specification. [m/s]
    where : str
        Option or field name, for error messages.

    Returns
    -------
    numpy.ndarray
        Strictly increasing positive wind speeds. [m/s]

    Raises
    ------
    InputError
        For an unparsable, empty, non-positive or non-increasing specification.
    """
    import numpy as np

    if isinstance(value, (int, float)):
        values = [float(value)]
    elif isinstance(value, str) and ":" in value:
        parts = value.split(":")
        try:
            start, stop, step = (float(p) for p in parts) if len(parts) == 3 else (None,) * 3
        except ValueError:
            start = None
        if start is None:
            raise InputError(f"{where}: expected start:stop:step (e.g. 3:25:1), got '{value}'")
        if not step > 0 or stop < start:
            raise InputError(f"{where}: need step > 0 and stop >= start, got '{value}'")
        count = (stop - start) / step
        if abs(count - round(count)) > 1e-9 * max(1.0, count):
            raise InputError(f"{where}: (stop - start) must be a whole number of steps, got "
                             f"'{value}'")
        values = list(np.linspace(start, stop, int(round(count)) + 1))
    elif isinstance(value, str):
        tokens = [t for t in value.replace(",", " ").split() if t]
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            raise InputError(f"{where}: expected numbers separated by commas, got "
                             f"'{value}'") from None
    else:
        try:
            values = [float(t) for t in value]
        except (TypeError, ValueError):
            raise InputError(f"{where}: expected a list of wind speeds [m/s]") from None
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        raise InputError(f"{where}: no wind speeds given")
    if not np.isfinite(v).all() or (v <= 0).any():
        raise InputError(f"{where}: wind speeds must be positive numbers [m/s]")
    if (np.diff(v) <= 0).any():
        raise InputError(f"{where}: wind speeds must be strictly increasing")
    return v


def expand_lin_globs(patterns):
    """Expand shell-style patterns into a sorted list of existing .lin files.

    Parameters
    ----------
    patterns : iterable of str or Path

    Returns
    -------
    list of Path

    Raises
    ------
    InputError
        When a pattern matches nothing or a plain path does not exist.
    """
    files = []
    for pattern in patterns:
        text = str(pattern)
        if glob.has_magic(text):
            matches = sorted(glob.glob(text))
            if not matches:
                raise InputError(f"no files match '{text}'")
            files.extend(Path(m) for m in matches)
        else:
            if not Path(text).is_file():
                raise InputError("linearization file not found", path=text)
            files.append(Path(text))
    # the same file given twice (two overlapping globs) counts once
    return list(dict.fromkeys(files))


def _cp_options(case):
    options = dict(getattr(case, "cp_surface_options", None) or {})
    for key in options:
        if key not in CP_SURFACE_OPTIONS:
            raise InputError(f"unknown key '{key}' (allowed: {', '.join(CP_SURFACE_OPTIONS)})",
                             path=getattr(case, "path", None),
                             field=f"cp_surface_options.{key}")
    return options


def _option_float(options, turbine, name, default, case):
    value = options.get(name, getattr(turbine, name, None))
    if value is None:
        return default
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a number, got {value!r}", path=getattr(case, "path", None),
                         field=f"cp_surface_options.{name}") from None
    if not math.isfinite(value):
        raise InputError("expected a finite number", path=getattr(case, "path", None),
                         field=f"cp_surface_options.{name}")
    return value


def cp_surface_kwargs(case, wind_speeds=None) -> dict:
    """Keyword arguments of ``operating_points_from_cp_surface`` from a loaded case.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        Its ``turbine`` gives rotor_radius [m], air_density [kg/m³], rated_rotor_speed
        [rad/s], rated_power [W], generator_efficiency [-], gearbox_ratio [-], min_pitch
        [rad]; ``cp_surface_options`` (or the turbine) may give tsr_operational [-],
        min_rotor_speed [rad/s] and wind_speeds.
    wind_speeds : str or list, optional
        Overrides ``cp_surface_options.wind_speeds`` (see :func:`parse_wind_speeds`). [m/s]

    Returns
    -------
    dict

    Raises
    ------
    InputError
        When the rotor radius is missing or an option is invalid.
    """
    turbine = case.turbine
    path = getattr(case, "path", None)
    if getattr(turbine, "rotor_radius", None) is None:
        raise InputError("a Cp surface needs the rotor radius [m]", path=path,
                         field="turbine.rotor_radius")
    options = _cp_options(case)
    if wind_speeds is not None:
        speeds = parse_wind_speeds(wind_speeds)
    elif options.get("wind_speeds") is not None:
        speeds = parse_wind_speeds(options["wind_speeds"], "cp_surface_options.wind_speeds")
    else:
        speeds = None
    return dict(
        rotor_radius=float(turbine.rotor_radius),
        air_density=float(getattr(turbine, "air_density", 1.225)),
        rated_rotor_speed=float(turbine.rated_rotor_speed),
        rated_power=float(turbine.rated_power),
        generator_efficiency=float(getattr(turbine, "generator_efficiency", 1.0)),
        gearbox_ratio=float(getattr(turbine, "gearbox_ratio", 1.0)),
        min_pitch=float(getattr(turbine, "min_pitch", 0.0) or 0.0),
        min_rotor_speed=_option_float(options, turbine, "min_rotor_speed", 0.0, case),
        tsr_operational=_option_float(options, turbine, "tsr_operational", None, case),
        wind_speeds=speeds,
    )


def points_from_case(case, *, cp_surface=None, openfast_lin=None, wind_speeds=None):
    """Sensitivities for a case from a Cp surface or .lin files.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        Loaded case (turbine parameters; its own ``cp_surface``/``openfast_lin`` source is
        used when neither argument is given).
    cp_surface : str or Path, optional
        ROSCO ``Cp_Ct_Cq.*.txt`` file.
    openfast_lin : list of str or Path, optional
        ``*.lin`` files or glob patterns.
    wind_speeds : str or list, optional
        Cp surface only: the operating wind speeds. [m/s]

    Returns
    -------
    OperatingPoints

    Raises
    ------
    InputError
        For both or no sources, wind speeds with .lin files, or any error of the readers.
    """
    from ..aero.cp_file import operating_points_from_cp_surface, read_cp_surface
    from ..inputs.openfast_lin import operating_points_from_lin

    if cp_surface is not None and openfast_lin:
        raise InputError("give either --cp-surface or --openfast-lin, not both")
    if cp_surface is None and not openfast_lin:
        kind = getattr(case, "source_kind", None)
        if kind == "cp_surface":
            cp_surface = case.source
        elif kind == "openfast_lin":
            openfast_lin = case.source
        else:
            raise InputError("no Cp surface or linearization files: give --cp-surface FILE or "
                             "--openfast-lin GLOB (or name cp_surface/openfast_lin in the "
                             "case file)", path=getattr(case, "path", None))
    if cp_surface is not None:
        surface = read_cp_surface(cp_surface)
        return operating_points_from_cp_surface(surface, **cp_surface_kwargs(case, wind_speeds))
    if wind_speeds is not None:
        raise InputError("--wind-speeds applies to --cp-surface only: the wind speeds of "
                         ".lin files are those of the linearization runs")
    return operating_points_from_lin(expand_lin_globs(openfast_lin))
