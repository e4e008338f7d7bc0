"""The one builder of analysis inputs: from a case (and its variants) to plant and control
arrays of shape (V, n), variants × operating points.

Operating points come from the case's sensitivity source: a table
(:mod:`fowt_tune.inputs.table`), a ROSCO ``Cp_Ct_Cq.*.txt`` rotor-performance file (steady
schedule and derivatives of :mod:`fowt_tune.aero.rotor`) or OpenFAST ``*.lin`` files
(:mod:`fowt_tune.inputs.lin_sensitivities`). :func:`analysis_inputs` then gives
:func:`fowt_tune.tuning.schedule.analyse` everything it needs; ``tune`` calls it with V = 1,
``batch`` with the variants of a study.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..inputs.errors import InputError
from ..inputs.ranges import parse_wind_speeds

#: Case fields the steady schedule of a Cp surface depends on (see :func:`cp_surface_kwargs`).
CP_SURFACE_FIELDS = tuple(f"turbine.{name}" for name in (
    "rotor_radius", "air_density", "rated_rotor_speed", "rated_power", "generator_efficiency",
    "gearbox_ratio", "min_pitch"))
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
    if turbine.rotor_radius is None:
        raise InputError("a Cp surface needs the rotor radius [m]", path=case.path,
                         field="turbine.rotor_radius")
    options = case.cp_surface_options  # validated by the schema
    if wind_speeds is not None:
        speeds = parse_wind_speeds(wind_speeds)
    elif options.get("wind_speeds") is not None:
        speeds = parse_wind_speeds(options["wind_speeds"], "cp_surface_options.wind_speeds",
                                   case.path)
    else:
        speeds = None
    return dict(
        rotor_radius=turbine.rotor_radius, air_density=turbine.air_density,
        rated_rotor_speed=turbine.rated_rotor_speed, rated_power=turbine.rated_power,
        generator_efficiency=turbine.generator_efficiency,
        gearbox_ratio=turbine.gearbox_ratio, min_pitch=turbine.min_pitch,
        min_rotor_speed=options.get("min_rotor_speed", 0.0),
        tsr_operational=options.get("tsr_operational"),
        wind_speeds=speeds,
    )


def points_from_case(case, *, cp_surface=None, openfast_lin=None, wind_speeds=None,
                     progress=None):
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
    progress : callable, optional
        .lin files only: ``progress(n)`` as files are read, one per file
        (:func:`fowt_tune.readers.openfast_lin.map_lin_files`).

    Returns
    -------
    OperatingPoints

    Raises
    ------
    InputError
        For both or no sources, wind speeds with .lin files, or any error of the readers.
    """
    from ..readers.cp_surface import read_cp_surface
    from ..inputs.lin_sensitivities import operating_points_from_lin
    from ..readers.openfast_lin import expand_lin_globs

    if cp_surface is not None and openfast_lin:
        raise InputError("give either --cp-surface or --openfast-lin, not both")
    if cp_surface is None and not openfast_lin:
        kind = case.source_kind
        if kind == "cp_surface":
            cp_surface = case.source
        elif kind == "openfast_lin":
            openfast_lin = case.source
        else:
            raise InputError("no Cp surface or linearization files: give --cp-surface FILE or "
                             "--openfast-lin GLOB (or name cp_surface/openfast_lin in the "
                             "case file)", path=case.path)
    if cp_surface is not None:
        surface = read_cp_surface(cp_surface)
        return operating_points_from_cp_surface(surface, **cp_surface_kwargs(case, wind_speeds))
    if wind_speeds is not None:
        raise InputError("--wind-speeds applies to --cp-surface only: the wind speeds of "
                         ".lin files are those of the linearization runs")
    return operating_points_from_lin(expand_lin_globs(openfast_lin),
                                     progress=progress)


def operating_points_from_cp_surface(surface, *, rotor_radius: float,
                                     air_density: float, rated_rotor_speed: float,
                                     rated_power: float, generator_efficiency: float = 1.0,
                                     gearbox_ratio: float = 1.0, min_rotor_speed: float = 0.0,
                                     min_pitch: float = 0.0,
                                     tsr_operational: float | None = None, wind_speeds=None,
                                     source: str = ""):
    """Steady schedule and aerodynamic sensitivities from a Cp/Ct surface.

    The schedule is :func:`steady_schedule`; the derivatives :func:`aero_derivatives`
    (analytic partial derivatives of bicubic splines of Cp and Ct over (pitch, TSR), chain
    rule through lambda = Omega R / v; see the module docstring).

    Parameters
    ----------
    surface : CpSurface
        From :func:`read_cp_surface`.
    rotor_radius : float
        Rotor radius. [m]
    air_density : float
        Air density. [kg/m³]
    rated_rotor_speed : float
        Rated rotor (LSS) speed. [rad/s]
    rated_power : float
        Rated electrical power; the aerodynamic power held above rated is
        ``rated_power / generator_efficiency``. [W]
    generator_efficiency : float
        In (0, 1]. [-]
    gearbox_ratio : float
        N_g; only checked (> 0): the table is per rotor speed, so it does not enter. [-]
    min_rotor_speed : float
        Minimum rotor speed. [rad/s]
    min_pitch : float
        Fine pitch. [rad]
    tsr_operational : float, optional
        Region-2 TSR (default: max Cp at ``min_pitch``). [-]
    wind_speeds : array_like, optional
        Strictly increasing wind speeds (default 3 to 25 m/s by 1 m/s). [m/s]
    source : str
        Provenance text (default: the file name).

    Returns
    -------
    OperatingPoints
        SI, derivatives per rotor speed, with rotor speed and pitch of each point.

    Raises
    ------
    InputError
        See :func:`steady_schedule`; never extrapolates beyond the surface.
    """
    from ..aero.rotor import aero_derivatives, steady_schedule
    from ..inputs.table import OperatingPoints

    if not gearbox_ratio > 0:
        raise InputError(f"gearbox_ratio must be positive, got {gearbox_ratio!r}")
    sched = steady_schedule(surface, rotor_radius=rotor_radius, air_density=air_density,
                            rated_rotor_speed=rated_rotor_speed, rated_power=rated_power,
                            generator_efficiency=generator_efficiency,
                            min_rotor_speed=min_rotor_speed, min_pitch=min_pitch,
                            tsr_operational=tsr_operational, wind_speeds=wind_speeds)
    d = aero_derivatives(surface, sched.wind_speed, sched.rotor_speed, sched.pitch,
                         rotor_radius=rotor_radius, air_density=air_density)
    columns = {"wind_speed": sched.wind_speed, "pitch": sched.pitch,
               "rotor_speed": sched.rotor_speed}
    columns.update({k: d[k] for k in ("dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega",
                                      "dFa_dV", "dFa_dbeta")})
    if not source:
        name = str(surface.path) if surface.path is not None else "(in memory)"
        source = (f"Cp/Ct surface {name} (bicubic spline derivatives; TSR_op "
                  f"{sched.tsr_operational:.3f}, aero rated power {sched.aero_rated_power:.6g} W)")
    return OperatingPoints.from_columns(columns, source=source, path=surface.path)


#: Rotor speed within this fraction of rated counts as above rated (no rated_wind_speed).
RATED_SPEED_TOLERANCE = 0.02


@dataclass
class AnalysisInputs:
    """What :func:`fowt_tune.tuning.schedule.analyse` needs, for V variants of one case.

    Attributes
    ----------
    case : fowt_tune.inputs.case.Case
        The base case.
    variants : list of dict
        The V variants' overrides (``{}`` for the case itself).
    points : list of OperatingPoints
        Each variant's operating points (the same object where they are equal).
    turbine : fowt_tune.inputs.case.Turbine
        The turbine with every varied field an array of shape (V, 1).
    plant : fowt_tune.core.plant.Plant
        Shape (V, n).
    controls : dict
        Keyword arguments of ``analyse`` (without the plant), broadcasting to (V, n).
    above : numpy.ndarray of bool, shape (V, n)
        Pitch-controlled rows.
    """

    case: object
    variants: list
    points: list
    turbine: object
    plant: object
    controls: dict
    above: np.ndarray

    @property
    def shape(self):
        """(V, n): variants, operating points."""
        return self.plant.shape

    def row(self, name, index):
        """Control ``name`` (e.g. ``nu_rot``) of variant ``index``, one value per point."""
        return np.broadcast_to(self.controls[name], self.shape)[index]


def per_point(value, wind_speed, name, case_path):
    """A control field (scalar, list per point, or {wind_speed, value}) as an array.

    A ``{wind_speed, value}`` schedule is linear between its wind speeds and held at its
    first and last values outside them (ROSCO's interpolation).

    Parameters
    ----------
    value : float, list or dict
        The field's value (validated by the schema).
    wind_speed : numpy.ndarray
        Operating-point wind speeds. [m/s]
    name : str
        Dotted field name for errors.
    case_path : Path
        Case file, for errors.

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    n = len(wind_speed)
    if isinstance(value, dict):
        # linear between the schedule's wind speeds and held at its end values outside
        # them, as ROSCO's toolbox interpolates omega_pc/zeta_pc over U_pc and ROSCO its
        # gain schedules
        ws, vals = np.asarray(value["wind_speed"]), np.asarray(value["value"])
        return np.interp(wind_speed, ws, vals)
    if isinstance(value, list):
        if len(value) != n:
            raise InputError(f"has {len(value)} values, the sensitivity table has {n} "
                             f"operating points", path=case_path, field=name)
        return np.asarray(value, float)
    return np.full(n, float(value))


def above_rated_rows(points, turbine):
    """Rows where pitch control is active.

    At or above ``turbine.rated_wind_speed`` if given; else rows whose rotor speed is within
    :data:`RATED_SPEED_TOLERANCE` of rated; else (no rotor speed in the table) all rows.
    Vectorised: ``turbine`` fields may be arrays of shape (V, 1) (NaN rated wind speed for
    a variant without one) and ``points`` arrays of shape (V, n).

    Parameters
    ----------
    points : OperatingPoints
        Uses wind_speed [m/s] and rotor_speed [rad/s].
    turbine : fowt_tune.inputs.case.Turbine
        Uses rated_wind_speed [m/s] and rated_rotor_speed [rad/s].

    Returns
    -------
    numpy.ndarray of bool
    """
    speed = np.asarray(points.rotor_speed, float)
    unknown = np.isnan(speed).all(axis=-1, keepdims=True)
    by_speed = unknown | (speed >= (1.0 - RATED_SPEED_TOLERANCE) * np.asarray(
        turbine.rated_rotor_speed, float))
    if turbine.rated_wind_speed is None:
        return by_speed
    rated = np.asarray(turbine.rated_wind_speed, float)
    by_wind = np.asarray(points.wind_speed) >= np.where(np.isnan(rated), np.inf, rated)
    return np.where(np.isnan(rated), by_speed, by_wind)


def load_operating_points(case):
    """The operating points named by the case's sensitivity source.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case

    Returns
    -------
    fowt_tune.inputs.table.OperatingPoints
    """
    if case.source_kind == "sensitivities":
        from ..inputs.table import read_sensitivity_table

        return read_sensitivity_table(case.source)
    return points_from_case(case)


class _Varied(list):
    """The V values of a field that some variant sets (a plain value is the case's own)."""


def _field_values(case, variants, key):
    """The value of dotted field ``key`` in every variant: the base value where not varied.

    Returns the base value itself when no variant sets it, else a :class:`_Varied` list of V
    values.
    """
    section, _, name = key.partition(".")
    obj = getattr(case, section)
    if name.startswith("torque_compensation_limit."):
        limit = obj.torque_compensation_limit
        name = name.split(".", 1)[1]
        base = getattr(limit, name) if limit is not None else None
    else:
        base = getattr(obj, name)
    if not any(key in v for v in variants):
        return base
    return _Varied(v.get(key, base) for v in variants)


def _numbers(values, count):
    """Field values as an array of shape (V, 1) (None -> NaN), or the scalar itself."""
    if not isinstance(values, _Varied):
        return values
    return np.array([np.nan if v is None else float(v) for v in values]).reshape(count, 1)


def _per_point_rows(values, wind_speed, key, path, count):
    """A schedule field over variants: (1, n) when not varied, else (V, n); one
    :func:`per_point` per distinct value."""
    if not isinstance(values, _Varied):
        return None if values is None else per_point(values, wind_speed, key, path)[None, :]
    import json

    rows, pick = {}, []
    for value in values:
        token = json.dumps(value, sort_keys=True, default=repr)
        if token not in rows:
            rows[token] = per_point(value, wind_speed, key, path)
        pick.append(token)
    return np.stack([rows[t] for t in pick]).reshape(count, -1)


def _variant_points(case, variants, points, where):
    """Each variant's operating points: those of ``points`` (the base case's) unless the
    variant changes a field its source depends on (a Cp surface depends on the turbine)."""
    if case.source_kind != "cp_surface":
        return [points] * len(variants)
    import json

    from ..inputs.case import with_overrides

    cache, out = {}, []
    for v in variants:
        own = {k: val for k, val in v.items() if k in CP_SURFACE_FIELDS}
        if not own:
            out.append(points)
            continue
        token = json.dumps(own, sort_keys=True, default=repr)
        if token not in cache:
            cache[token] = load_operating_points(with_overrides(case, own, where=where))
        out.append(cache[token])
    return out


def _stacked(points):
    """One OperatingPoints of arrays (V, n) from V tables (views where all are the same)."""
    from ..inputs.table import DERIVATIVES, OperatingPoints

    first = points[0]
    names = ("wind_speed", "pitch", "rotor_speed") + DERIVATIVES
    if all(p is first for p in points):
        arrays = {k: np.broadcast_to(getattr(first, k), (len(points), len(first)))
                  for k in names}
    else:
        if len({len(p) for p in points}) > 1:
            raise InputError("the variants' operating points differ in number; vary fields "
                             "that keep the wind speeds")
        arrays = {k: np.stack([getattr(p, k) for p in points]) for k in names}
    return OperatingPoints(**arrays, labels=first.labels, source=first.source)


def analysis_inputs(case, variants=None, *, points=None, where=""):
    """The analysis inputs of a case and its variants, shape (V, n).

    The one builder of plant and control arrays: ``tune`` calls it with V = 1, ``batch``
    with the variants of a study. A varied field is an array over variants, every other
    field the case's value; schedule fields are expanded once per distinct value. Each
    variant gets its own operating points where its source depends on a varied field (the
    steady schedule of a Cp surface is re-derived from the variant's turbine).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        The base case.
    variants : list of dict, optional
        Overrides per variant, ``{"control.zeta_plt": 0.1, ...}``, each value validated
        (:func:`fowt_tune.inputs.study.load_study` does it once per distinct value); the
        variants share one k_beta strategy. Default: the case itself (V = 1).
    points : OperatingPoints, optional
        The base case's operating points (loaded from its source if not given).
    where : str
        Name of the overriding source (a study file) for error messages.

    Returns
    -------
    AnalysisInputs

    Raises
    ------
    InputError
        For a schedule field that does not fit the operating points, or any error of the
        variant's operating-point source.
    """
    from dataclasses import replace

    from ..core.plant import plant_from_inputs
    from ..inputs.case import DEFAULT_PITCH_AMPLITUDE, SCHEMA

    variants = [dict(v) for v in (variants if variants is not None else [{}])]
    count = len(variants)
    if points is None:
        points = load_operating_points(case)
    per_variant = _variant_points(case, variants, points, where)
    stacked = _stacked(per_variant)
    wind_speed = points.wind_speed
    path = where or case.path

    def section(name):
        obj = getattr(case, name)
        arrays = {f: _numbers(_field_values(case, variants, f"{name}.{f}"), count)
                  for f, spec in SCHEMA[name].items() if spec.kind == "float"}
        return replace(obj, **arrays)

    turbine, platform = section("turbine"), section("platform")
    plant = plant_from_inputs(stacked, turbine, platform)

    def shared(key, what):
        # choice fields hold one value per call: batch groups its variants by them
        values = _field_values(case, variants, key)
        if isinstance(values, _Varied):
            if len(set(values)) > 1:
                raise ValueError(f"analysis_inputs: the variants must share one {what}")
            values = values[0]
        return values

    strategies = shared("control.k_beta_strategy", "k_beta strategy")
    speed_pi_law = shared("control.speed_pi", "speed PI law")

    def schedule(name):
        key = f"control.{name}"
        return _per_point_rows(_field_values(case, variants, key), wind_speed, key, path,
                               count)

    limit = "control.torque_compensation_limit."
    fraction = _numbers(_field_values(case, variants, limit + "max_torque_fraction"), count)
    amplitude = _numbers(_field_values(case, variants, limit + "pitch_amplitude"), count)
    if amplitude is None:  # no limit: the reported fraction is for the default amplitude
        amplitude = DEFAULT_PITCH_AMPLITUDE
    elif isinstance(amplitude, np.ndarray):
        amplitude = np.where(np.isnan(amplitude), DEFAULT_PITCH_AMPLITUDE, amplitude)
    controls = dict(
        zeta_rot=schedule("zeta_rot"), nu_rot=schedule("nu_rot"),
        zeta_plt=schedule("zeta_plt"), m_tau_g=schedule("m_tau_g"),
        strategy=strategies, speed_pi_law=speed_pi_law,
        k_beta_value=schedule("k_beta") if strategies == "value" else None,
        rated_generator_torque=turbine.rated_generator_torque,
        max_torque_fraction=np.nan if fraction is None else fraction,
        pitch_amplitude=amplitude,
    )
    above = np.broadcast_to(above_rated_rows(stacked, turbine), (count, len(points)))
    return AnalysisInputs(case=case, variants=variants, points=per_variant, turbine=turbine,
                          plant=plant, controls=controls, above=above)
