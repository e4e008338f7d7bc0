"""The YAML case file: turbine, platform, sensitivity source and control targets (SI).

Every field is declared once in :data:`SCHEMA` with its unit, default and description; the
loader rejects unknown keys (a typo must not be silently ignored), wrong types, NaN/inf and
out-of-range values, naming the file and the dotted field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputError
from .yaml_file import read_yaml

REQUIRED = object()
#: Longest turbine/platform name (it is written into DISCON.IN comment lines).
MAX_NAME_LENGTH = 200

#: Design platform pitch amplitude of the torque-compensation limit and of the reported
#: torque fraction. [rad]
DEFAULT_PITCH_AMPLITUDE = math.radians(2.0)

#: k_beta strategies: the paper's zeta_plt-fixed formula, the coupled-loop solve, ROSCO's
#: floating feedback, the k_beta = 0 reference, a user-given value.
STRATEGIES = ("zeta", "coupled", "recommended", "rosco", "none", "value")
#: Strategies that design Fl_Kp and the floating-feedback filter for ROSCO's loop.
REAL_LOOP_STRATEGIES = ("coupled", "recommended")
#: control.speed_pi: the paper's PI law, or its roots placed on ROSCO's filtered rotor loop.
SPEED_PI_LAWS = ("paper", "filtered")
#: Strategies that aim at control.zeta_plt.
TARGET_STRATEGIES = ("zeta", "coupled", "recommended")
#: Strategy 'recommended', its defaults (docs/recommended.md): floor on the coupled rotor
#: mode's damping ratio [-], on its natural frequency as a fraction of nu_rot [-], and the
#: margin below the best reachable platform damping where the target is out of reach [-].
RECOMMENDED_ZETA_ROT_MIN = 0.7
RECOMMENDED_NU_ROT_MIN_FRACTION = 0.4
RECOMMENDED_TARGET_MARGIN = 0.01
#: Coupled platform damping below which a tuning gets a finding (``damping_below_floor``):
#: a warning at this default, an error where the case or ``--zeta-plt-floor`` sets the
#: floor (control.zeta_plt_floor). The coupled and recommended designs respect it. [-]
DEFAULT_ZETA_PLT_FLOOR = 0.05

#: What Fl_Kp is below rated (control.below_rated_k_beta): see
#: :func:`fowt_tune.tuning.below_rated.apply_below_rated_policy`.
BELOW_RATED_POLICIES = ("hold", "taper", "zero", "formula")


@dataclass(frozen=True)
class Spec:
    """One case-file field: its kind, default, unit and meaning."""

    kind: str  # "str", "float", "schedule" (scalar or per-wind-speed), "choice", "path", "map"
    default: object
    unit: str
    doc: str
    minimum: float | None = None  # inclusive lower bound
    positive: bool = False  # strictly > 0
    maximum: float | None = None
    choices: tuple = ()


SCHEMA = {
    "turbine": {
        "name": Spec("str", REQUIRED, "", "Turbine name."),
        "rotor_inertia": Spec("float", REQUIRED, "kg·m²", "Drivetrain inertia about the LSS, "
                              "rotor + hub + generator (cast to LSS), J_r.", positive=True),
        "gearbox_ratio": Spec("float", REQUIRED, "-", "Gearbox ratio N_g (HSS/LSS speed), "
                              ">= 1 for geared, 1 for direct drive.", positive=True),
        "hub_height": Spec("float", REQUIRED, "m", "Height of the rotor above the platform "
                           "pitch axis, h_t.", positive=True),
        "rated_rotor_speed": Spec("float", REQUIRED, "rad/s", "Rated rotor (LSS) speed.",
                                  positive=True),
        "rated_power": Spec("float", REQUIRED, "W", "Rated electrical power.", positive=True),
        "rotor_radius": Spec("float", None, "m", "Rotor radius (Cp surface, ROSCO WE).",
                             positive=True),
        "air_density": Spec("float", 1.225, "kg/m³", "Air density.", positive=True),
        "generator_efficiency": Spec("float", 1.0, "-", "Generator efficiency, mechanical "
                                     "to electrical power, fraction in (0, 1].",
                                     positive=True, maximum=1.0),
        "max_pitch_rate": Spec("float", None, "rad/s", "Maximum blade pitch rate.",
                               positive=True),
        "max_torque_rate": Spec("float", None, "N·m/s", "Maximum generator torque rate (HSS).",
                                positive=True),
        "min_pitch": Spec("float", 0.0, "rad", "Minimum (fine) blade pitch."),
        "rated_wind_speed": Spec("float", None, "m/s", "Rated wind speed: rows at or above it "
                                 "are pitch-controlled. Default: rows whose rotor speed is "
                                 "within 2 % of rated, or all rows if the table has no "
                                 "rotor_speed.", positive=True),
    },
    "platform": {
        "name": Spec("str", REQUIRED, "", "Platform name."),
        "pitch_inertia": Spec("float", REQUIRED, "kg·m²", "Platform pitch inertia about the "
                              "pitch axis incl. added mass, J_t.", positive=True),
        "pitch_damping": Spec("float", REQUIRED, "N·m·s/rad", "Linear platform pitch damping "
                              "D_t (without aerodynamics).", minimum=0.0),
        "pitch_stiffness": Spec("float", REQUIRED, "N·m/rad", "Platform pitch restoring "
                                "stiffness K_t (hydrostatic + gravity + mooring).",
                                positive=True),
        "pitch_quadratic_damping": Spec("float", 0.0, "N·m·s²/rad²", "Quadratic (viscous "
                                        "drag) platform pitch damping D_q, moment "
                                        "−D_q·|dphi/dt|·dphi/dt, e.g. HydroDyn's "
                                        "AddBQuad(5,5). Used by `simulate` (2-DOF), not by "
                                        "the linear tuning.", minimum=0.0),
    },
    "control": {
        "zeta_rot": Spec("schedule", 1.0, "-", "Target damping ratio of the rotor-speed "
                         "loop (scalar, list per operating point, or {wind_speed, value}).",
                         positive=True),
        "nu_rot": Spec("schedule", 0.2, "rad/s", "Target natural frequency of the rotor-speed "
                       "loop (scalar, list or {wind_speed, value}).", positive=True),
        "zeta_plt": Spec("schedule", 0.25, "-", "Target platform pitch damping ratio for the "
                         "'zeta', 'coupled' and 'recommended' strategies."),
        "k_beta_strategy": Spec("choice", "recommended", "", "How k_beta is chosen: "
                                "recommended (Fl_Kp and the floating-feedback filter designed "
                                "for the loop ROSCO runs, docs/recommended.md), coupled (the "
                                "same without its floors and lowered targets), zeta (the "
                                "paper's zeta_plt-fixed formula on the rigid-rotor loop, kept "
                                "to reproduce the paper), rosco (ROSCO's floating gain), none "
                                "(k_beta = 0), value (control.k_beta).", choices=STRATEGIES),
        "speed_pi": Spec("choice", "paper", "", "Speed PI law for zeta_rot/nu_rot: paper = "
                         "the paper's (and ROSCO toolbox's) law on the rotor alone; filtered "
                         "= the same two roots placed on the rotor loop ROSCO runs, with the "
                         "file's generator-speed low-pass, notches and pitch-actuator filter "
                         "(fowt_tune.core.rosco_pi; docs/recommended.md).",
                         choices=SPEED_PI_LAWS),
        "k_beta": Spec("schedule", None, "s", "Blade-pitch gain on platform pitch rate for "
                       "strategy 'value' (our sign: > 0 feathers while moving downwind)."),
        "below_rated_k_beta": Spec("choice", "hold", "", "Floating feedback below rated "
                                   "(ROSCO adds Fl_PitCom before the minimum-pitch "
                                   "saturation, so region-2 Fl_Kp costs power): hold = the "
                                   "value of the lowest above-rated point at every "
                                   "below-rated point (what ROSCO's toolbox's single Fl_Kp "
                                   "does), taper = linear from that value to 0 at "
                                   "below_rated_k_beta_zero_at, zero, formula = the "
                                   "strategy's own value at each point.",
                                   choices=BELOW_RATED_POLICIES),
        "below_rated_k_beta_zero_at": Spec("float", None, "m/s", "Wind speed where the "
                                           "'taper' policy reaches k_beta = 0 (below the "
                                           "lowest above-rated point).", positive=True),
        "m_tau_g": Spec("schedule", 0.0, "-", "Fraction of the Stockhouse torque "
                        "compensation, k_tau_g = -m_tau_g·h_t/N_g·dTa/dV, in [0, 1].",
                        minimum=0.0, maximum=1.0),
        "torque_compensation_limit": Spec("map", None, "", "Optional limit on the "
                                          "compensation torque (see TorqueLimit)."),
        "zeta_rot_min": Spec("float", None, "-", "Strategies 'coupled' and 'recommended': "
                             "floor on the damping ratio of the coupled rotor-speed mode of "
                             "ROSCO's loop (bounds the cost in speed regulation). Default none "
                             "('coupled'), 0.7 ('recommended').", minimum=0.0),
        "nu_rot_min": Spec("float", None, "rad/s", "Strategies 'coupled' and 'recommended': "
                           "floor on the natural frequency of the coupled rotor-speed mode of "
                           "ROSCO's loop. Default none ('coupled'), 0.4 x the smallest "
                           "above-rated nu_rot ('recommended').", minimum=0.0),
        "zeta_plt_floor": Spec("float", None, "-", "Floor on the coupled platform damping "
                               "of ROSCO's loop at every above-rated point, whatever the "
                               "strategy and target: below it the gate reports "
                               "damping_below_floor, an error when this field (or "
                               "--zeta-plt-floor) sets it, a warning at the default 0.05. "
                               "The 'coupled' and 'recommended' designs respect it.",
                               minimum=0.0),
        "overspeed_limit": Spec("float", None, "-", "Limit of the predicted maximum rotor "
                                "speed over 600 s at every above-rated point, a fraction of "
                                "turbine.rated_rotor_speed (default 1.2): above it the gate "
                                "reports overspeed, an error (cases with plant_model:, whose "
                                "full-order loop predicts it).", minimum=1.0),
    },
    "cp_surface_options": {
        "wind_speeds": Spec("speeds", None, "m/s", "Operating wind speeds of a Cp surface: "
                            "'start:stop:step' (stop included), '3,4,5' or a list. Default "
                            "3 to 25 m/s by 1 m/s."),
        "tsr_operational": Spec("float", None, "-", "Region-2 tip-speed ratio. Default: the "
                                "Cp maximum at fine pitch.", positive=True),
        "min_rotor_speed": Spec("float", None, "rad/s", "Minimum rotor speed (ROSCO "
                                "VS_MinOMSpd / N_g). Default 0.", minimum=0.0),
    },
    "site": {
        "turbulence": Spec("choice", "B", "", "IEC 61400-1 turbulence category of the normal "
                           "turbulence model (I_ref 0.18/0.16/0.14/0.12) for the spectral "
                           "predictions.", choices=("A+", "A", "B", "C")),
        "turbulence_intensity": Spec("float", None, "-", "sigma_u/V at every wind speed "
                                     "instead of the category's NTM.", positive=True),
        "iec_class": Spec("choice", "I", "", "IEC wind class (annual mean 10/8.5/7.5 m/s, "
                          "Rayleigh distribution) for lifetime-weighted results.",
                          choices=("I", "II", "III")),
        "wave_height": Spec("schedule", {"wind_speed": [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0,
                                                        18.0, 20.0, 22.0, 24.0],
                                         "value": [1.10, 1.18, 1.32, 1.54, 1.84, 2.19, 2.60,
                                                   3.06, 3.62, 4.03, 4.52]},
                            "m", "Significant wave height of the JONSWAP sea per wind speed "
                            "(default: WEIS 2.0's normal sea state table).", minimum=0.0),
        "wave_period": Spec("schedule", {"wind_speed": [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0,
                                                        18.0, 20.0, 22.0, 24.0],
                                         "value": [8.52, 8.31, 8.01, 7.65, 7.44, 7.46, 7.64,
                                                   8.05, 8.52, 8.99, 9.45]},
                            "s", "JONSWAP peak period per wind speed (default: WEIS 2.0's).",
                            positive=True),
        "wave_gamma": Spec("float", 3.3, "-", "JONSWAP peak enhancement factor.",
                           minimum=1.0),
    },
    "torque_compensation_limit": {
        "max_torque_fraction": Spec("float", REQUIRED, "-", "Largest compensation torque "
                                    "amplitude as a fraction of rated generator torque.",
                                    positive=True),
        "pitch_amplitude": Spec("float", DEFAULT_PITCH_AMPLITUDE, "rad", "Design platform pitch "
                                "amplitude at nu_plt for which the limit holds (2 deg).",
                                positive=True),
    },
}



def _with_limits(schema):
    """Merge the plausibility limits (:data:`fowt_tune.inputs.limits.CASE_LIMITS`, the one
    table of them) into the schema's bounds."""
    from dataclasses import replace

    from .limits import CASE_LIMITS

    for dotted, (lo, hi) in CASE_LIMITS.items():
        section, key = dotted.split(".", 1)
        spec = schema[section][key]
        minimum = lo if spec.minimum is None or lo > spec.minimum else spec.minimum
        maximum = hi if spec.maximum is None or hi < spec.maximum else spec.maximum
        schema[section][key] = replace(spec, minimum=minimum, maximum=maximum)
    return schema


SCHEMA = _with_limits(SCHEMA)

SOURCE_KEYS = ("sensitivities", "cp_surface", "openfast_lin")
TOP_LEVEL = ("turbine", "platform", "control") + SOURCE_KEYS + (
    "name", "description", "cp_surface_options", "performance_file", "rosco_tuning", "site",
    "plant_model", "rosco_toolbox")


@dataclass(frozen=True)
class Turbine:
    """Turbine data (SI). See :data:`SCHEMA` ``turbine`` for each field's unit."""

    name: str
    rotor_inertia: float
    gearbox_ratio: float
    hub_height: float
    rated_rotor_speed: float
    rated_power: float
    rotor_radius: float | None = None
    air_density: float = 1.225
    generator_efficiency: float = 1.0
    max_pitch_rate: float | None = None
    max_torque_rate: float | None = None
    min_pitch: float = 0.0
    rated_wind_speed: float | None = None

    @property
    def rated_generator_speed(self) -> float:
        """Rated generator (HSS) speed. [rad/s]"""
        from ..core.plant import to_generator

        return to_generator(self.rated_rotor_speed, self.gearbox_ratio, "speed")

    @property
    def rated_generator_torque(self) -> float:
        """Rated generator torque (HSS), ROSCO's VS_RtTq = P/(eta·Omega_g). [N·m]"""
        return self.rated_power / (self.generator_efficiency * self.rated_generator_speed)


@dataclass(frozen=True)
class Platform:
    """Platform pitch data (SI). See :data:`SCHEMA` ``platform``."""

    name: str
    pitch_inertia: float
    pitch_damping: float
    pitch_stiffness: float
    pitch_quadratic_damping: float = 0.0


@dataclass(frozen=True)
class Site:
    """Wind and sea of the spectral predictions (SI). See :data:`SCHEMA` ``site``."""

    turbulence: str = "B"
    turbulence_intensity: float | None = None
    iec_class: str = "I"
    wave_height: object = None
    wave_period: object = None
    wave_gamma: float = 3.3


@dataclass(frozen=True)
class TorqueLimit:
    """Limit on the torque compensation: |k_tau_g|·pitch_amplitude·nu_plt <= fraction·T_rated.

    Attributes
    ----------
    max_torque_fraction : float
        Allowed compensation torque amplitude over rated generator torque. [-]
    pitch_amplitude : float
        Design platform pitch amplitude, oscillating at nu_plt. [rad]
    """

    max_torque_fraction: float
    pitch_amplitude: float = DEFAULT_PITCH_AMPLITUDE


@dataclass(frozen=True)
class Control:
    """Control targets. Schedule fields hold a float, a list (one per operating point) or
    a ``{"wind_speed": [...], "value": [...]}`` mapping interpolated linearly."""

    zeta_rot: object = 1.0
    nu_rot: object = 0.2
    zeta_plt: object = 0.25
    k_beta_strategy: str = "recommended"
    speed_pi: str = "paper"
    k_beta: object = None
    below_rated_k_beta: str = "hold"
    below_rated_k_beta_zero_at: float | None = None
    m_tau_g: object = 0.0
    torque_compensation_limit: TorqueLimit | None = None
    zeta_rot_min: float | None = None
    nu_rot_min: float | None = None
    zeta_plt_floor: float | None = None
    overspeed_limit: float | None = None


@dataclass(frozen=True)
class Case:
    """A whole case file.

    Attributes
    ----------
    path : Path
        The YAML file (relative paths inside it are relative to its folder).
    name : str
        Case name (default: the file stem).
    turbine, platform, control
        See :class:`Turbine`, :class:`Platform`, :class:`Control`.
    source_kind : str
        ``sensitivities`` (a table), ``cp_surface`` or ``openfast_lin``.
    source : object
        Resolved path (or list of paths) of the source.
    cp_surface_options : dict
        The given keys of :data:`SCHEMA` ``cp_surface_options`` (wind speeds, TSR, minimum
        rotor speed), validated.
    performance_file : Path or None
        ROSCO rotor-performance file (Cp_Ct_Cq) named in DISCON.IN as PerfFileName for
        ROSCO's wind-speed estimator; defaults to the ``cp_surface`` source.
    notes : tuple of str
        What a ``rosco_tuning`` file gave that fowt-tune does not use (printed by commands).
    rosco_options : dict or None
        For a ``rosco_tuning`` case or one with a ``rosco_toolbox`` section (which wins key
        by key): the ROSCO YAML's controller_params (with turbine_params v_min, v_max,
        bld_*_freq, TSR_operational and the model's tower_height, gearbox_efficiency) that
        ROSCO's toolbox rules read (:func:`fowt_tune.tuning.rosco_defaults.toolbox_parameters`);
        None otherwise.
    site : Site
        Wind and sea of the spectral predictions.
    plant_model : Path or None
        The full-order plant model file (``fowt-tune plant``), or None.
    """

    path: Path
    name: str
    turbine: Turbine
    platform: Platform
    control: Control
    source_kind: str
    source: object
    cp_surface_options: dict = field(default_factory=dict)
    performance_file: Path | None = None
    notes: tuple = ()
    rosco_options: dict | None = None
    site: Site = field(default_factory=lambda: Site(**_parse_section({}, "site", None)))
    plant_model: Path | None = None


def _check_keys(mapping, allowed, where, path):
    if not isinstance(mapping, dict):
        raise InputError(f"expected a mapping of fields, got {type(mapping).__name__}",
                         path=path, field=where or None)
    for key in mapping:
        if key not in allowed:
            full = f"{where}.{key}" if where else str(key)
            raise InputError(f"unknown key '{key}' (allowed: {', '.join(allowed)})",
                             path=path, field=full)


def _as_float(value, spec: Spec, name, path):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"expected a number [{spec.unit or '-'}], got {value!r}",
                         path=path, field=name)
    try:
        value = float(value)
    except OverflowError:
        value = math.inf  # an integer of hundreds of digits
    if not math.isfinite(value):
        raise InputError(f"expected a finite number, got {value!r}", path=path, field=name)
    if spec.positive and value <= 0:
        raise InputError(f"must be > 0 [{spec.unit or '-'}], got {value!r}", path=path,
                         field=name)
    if spec.minimum is not None and value < spec.minimum:
        raise InputError(f"must be >= {spec.minimum:g} [{spec.unit or '-'}] (plausibility "
                         f"limit, docs/limits.md), got {value!r}", path=path, field=name)
    if spec.maximum is not None and value > spec.maximum:
        raise InputError(f"must be <= {spec.maximum:g} [{spec.unit or '-'}] (plausibility "
                         f"limit, docs/limits.md), got {value!r}", path=path, field=name)
    return value


def _as_schedule(value, spec: Spec, name, path):
    """A scalar, a list of scalars, or {wind_speed: [...], value: [...]}."""
    if isinstance(value, list):
        if not value:
            raise InputError("empty list", path=path, field=name)
        return [_as_float(v, spec, f"{name}[{i}]", path) for i, v in enumerate(value)]
    if isinstance(value, dict):
        _check_keys(value, ("wind_speed", "value"), name, path)
        for key in ("wind_speed", "value"):
            if key not in value or not isinstance(value[key], list) or not value[key]:
                raise InputError(f"expected a non-empty list '{key}'", path=path,
                                 field=f"{name}.{key}")
        ws = [_as_float(v, Spec("float", None, "m/s", "", positive=True),
                        f"{name}.wind_speed[{i}]", path) for i, v in enumerate(value["wind_speed"])]
        vals = [_as_float(v, spec, f"{name}.value[{i}]", path) for i, v in enumerate(value["value"])]
        if len(ws) != len(vals):
            raise InputError(f"wind_speed has {len(ws)} entries, value has {len(vals)}",
                             path=path, field=name)
        if any(b <= a for a, b in zip(ws, ws[1:])):
            raise InputError("wind_speed must be strictly increasing", path=path,
                             field=f"{name}.wind_speed")
        return {"wind_speed": ws, "value": vals}
    return _as_float(value, spec, name, path)


def _parse_section(data, section, path, prefix=None):
    schema = SCHEMA[section]
    where = prefix or section
    _check_keys(data, tuple(schema), where, path)
    out = {}
    for key, spec in schema.items():
        name = f"{where}.{key}"
        if key not in data or data[key] is None:
            if spec.default is REQUIRED:
                raise InputError(f"missing required field [{spec.unit or '-'}]: {spec.doc}",
                                 path=path, field=name)
            out[key] = spec.default
            continue
        value = data[key]
        if spec.kind == "str":
            if not isinstance(value, (str, int, float)) or isinstance(value, bool):
                raise InputError(f"expected a text, got {value!r}", path=path, field=name)
            if not str(value).isprintable() or len(str(value)) > MAX_NAME_LENGTH:
                raise InputError(f"expected one line of at most {MAX_NAME_LENGTH} printable "
                                 f"characters, got {str(value)[:80]!r}", path=path, field=name)
            out[key] = str(value)
        elif spec.kind == "float":
            out[key] = _as_float(value, spec, name, path)
        elif spec.kind == "schedule":
            out[key] = _as_schedule(value, spec, name, path)
        elif spec.kind == "choice":
            if value not in spec.choices:
                raise InputError(f"got {value!r}, expected one of: {', '.join(spec.choices)}",
                                 path=path, field=name)
            out[key] = value
        elif spec.kind == "speeds":
            from .ranges import parse_wind_speeds

            parse_wind_speeds(value, name, path)
            out[key] = value
        elif spec.kind == "map":
            out[key] = TorqueLimit(**_parse_section(value, key, path, prefix=name))
    return out


def _build_sections(turbine, platform, control, path):
    """Validated Turbine, Platform and Control from their mappings."""
    from .plausibility import check_derived

    turbine = Turbine(**_parse_section(turbine, "turbine", path))
    platform = Platform(**_parse_section(platform, "platform", path))
    check_derived(turbine, platform, path)
    control = Control(**_parse_section(control, "control", path))
    if control.k_beta_strategy == "value" and control.k_beta is None:
        raise InputError("k_beta_strategy 'value' needs control.k_beta [s]", path=path,
                         field="control.k_beta")
    if control.below_rated_k_beta == "taper" and control.below_rated_k_beta_zero_at is None:
        raise InputError("below_rated_k_beta 'taper' needs control.below_rated_k_beta_zero_at "
                         "[m/s]", path=path, field="control.below_rated_k_beta_zero_at")
    return turbine, platform, control


def _resolve(base: Path, value, name, path):
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"expected a file path, got {value!r}", path=path, field=name)
    if "\x00" in value or len(value) > 4096:
        raise InputError(f"expected a file path, got {value[:80]!r} (a NUL byte or more "
                         "than 4096 characters)", path=path, field=name)
    resolved = (base / value).resolve() if not Path(value).is_absolute() else Path(value)
    return resolved


def load_case(path, overrides: dict | None = None) -> Case:
    """Read and validate a YAML case file.

    Parameters
    ----------
    path : str or Path
        The case file.
    overrides : dict, optional
        ``{"control.zeta_plt": 0.1, ...}``: values that replace the file's (command-line
        options), validated like the file's own.

    Returns
    -------
    Case

    Raises
    ------
    InputError
        For a missing or unreadable file, YAML syntax errors (with line and column), unknown
        keys, missing fields, wrong types or values out of range.
    """
    path = Path(path)
    data = read_yaml(path, "case file")
    if data is None:
        raise InputError("the case file is empty", path=path)
    data, notes = _with_rosco_tuning(data, path)
    rosco_options = data.pop("_rosco_options", None) if isinstance(data, dict) else None
    _check_keys(data, TOP_LEVEL, "", path)
    if data.get("rosco_toolbox") is not None:
        from .rosco_yaml import parse_toolbox_section

        rosco_options = {**(rosco_options or {}),
                         **parse_toolbox_section(data["rosco_toolbox"], path)}
    for section in ("turbine", "platform", "control"):
        data.setdefault(section, {} if section == "control" else None)
        if data[section] is None:
            raise InputError(f"missing section '{section}'", path=path, field=section)
    for dotted, value in (overrides or {}).items():
        section, key = dotted.split(".", 1)
        _check_keys(data[section], tuple(SCHEMA[section]), section, path)
        data[section] = dict(data[section])
        data[section][key] = value

    turbine, platform, control = _build_sections(data["turbine"], data["platform"],
                                                 data["control"] or {}, path)

    given = [k for k in SOURCE_KEYS if data.get(k) is not None]
    if len(given) != 1:
        raise InputError("give exactly one sensitivity source: " + " | ".join(SOURCE_KEYS)
                         + (f" (got {', '.join(given)})" if given else ""), path=path)
    kind = given[0]
    base = path.parent
    if kind == "openfast_lin":
        value = data[kind]
        items = value if isinstance(value, list) else [value]
        source = [_resolve(base, v, f"{kind}[{i}]", path) for i, v in enumerate(items)]
    else:
        source = _resolve(base, data[kind], kind, path)
    options = data.get("cp_surface_options") or {}
    parsed = _parse_section(options, "cp_surface_options", path)
    options = {key: parsed[key] for key in options}
    if data.get("performance_file") is not None:
        performance_file = _resolve(base, data["performance_file"], "performance_file", path)
    else:
        performance_file = source if kind == "cp_surface" else None
    name = data.get("name") or path.stem
    notes = list(notes) + _unusual(control)
    site = Site(**_parse_section(data.get("site") or {}, "site", path))
    plant_model = (_resolve(base, data["plant_model"], "plant_model", path)
                   if data.get("plant_model") is not None else None)
    return Case(path=path, name=str(name), turbine=turbine, platform=platform,
                control=control, source_kind=kind, source=source,
                cp_surface_options=options, performance_file=performance_file,
                notes=tuple(notes), rosco_options=rosco_options, site=site,
                plant_model=plant_model)


def read_rosco_case(path, given=None):
    """A ROSCO tuning YAML and its OpenFAST model (:func:`~.rosco_yaml.read_rosco_tuning`),
    checked by the case's own validation (:func:`validate_rosco_tuning`): what ``init`` writes
    and ``rosco_tuning:`` reads.

    Parameters
    ----------
    path : str or Path
        The ``*_ROSCO.yaml`` file.
    given : dict, optional
        As for :func:`validate_rosco_tuning`.

    Returns
    -------
    fowt_tune.inputs.rosco_yaml.RoscoCase

    Raises
    ------
    InputError
    """
    from .rosco_yaml import read_rosco_tuning

    rosco = read_rosco_tuning(path)
    validate_rosco_tuning(rosco, given)
    return rosco


def validate_rosco_tuning(rosco, given=None) -> None:
    """Run what a ROSCO tuning YAML and its model give through the case's own validation
    (the schema, its limits and the plausibility of what they imply together), before any
    case is written or tuned from it.

    Parameters
    ----------
    rosco : fowt_tune.inputs.rosco_yaml.RoscoCase
    given : dict, optional
        Sections of a case that names this file by ``rosco_tuning:``: their fields win, and
        an error in one of them is the case's (not reported here).

    Raises
    ------
    InputError
        Naming the ROSCO YAML key or the model file the value came from, the case field it
        became and what was expected.
    """
    given = given or {}
    data = {section: {**rosco.data[section], **(given.get(section) or {})}
            for section in ("turbine", "platform", "control", "cp_surface_options")}
    try:
        _build_sections(data["turbine"], data["platform"], data["control"], rosco.path)
        _parse_section(data["cp_surface_options"], "cp_surface_options", rosco.path)
    except InputError as exc:
        section, _, key = (exc.field or "").partition(".")
        if key.split(".")[0] in (given.get(section) or {}):
            raise  # the case's own value: load_case names it in the case file
        source = rosco.sources.get(exc.field or "", "")
        yaml_key = source.split(": ", 1)[1] if source.startswith(f"{rosco.path.name}: ") \
            else None
        origin = (f" (the case's {exc.field}, from {source})" if exc.field and source
                  else f" (the case's {exc.field})" if exc.field else "")
        field = yaml_key.split()[0] if yaml_key else None
        raise InputError(f"{exc.message}{origin}", path=rosco.path, field=field) from None



def _with_rosco_tuning(data, path):
    """The case data with what ``rosco_tuning`` (a ROSCO tuning YAML and its OpenFAST model)
    gives; values written in the case win. A ROSCO tuning YAML given as the case file itself
    counts as ``rosco_tuning: <that file>``. Returns (data, notes)."""
    from .rosco_yaml import is_rosco_tuning

    if is_rosco_tuning(data):
        data = {"rosco_tuning": path.name, "name": path.stem}
    if not isinstance(data, dict) or data.get("rosco_tuning") is None:
        return data, []
    given = {section: data.get(section) for section in
             ("turbine", "platform", "control", "cp_surface_options")
             if isinstance(data.get(section), dict)}
    rosco = read_rosco_case(_resolve(path.parent, data["rosco_tuning"], "rosco_tuning", path),
                            given=given)
    merged = {k: v for k, v in data.items() if k != "rosco_tuning"}
    for section in ("turbine", "platform", "control", "cp_surface_options"):
        given = data.get(section) or {}
        if not isinstance(given, dict):
            raise InputError("expected a mapping of fields", path=path, field=section)
        merged[section] = {**rosco.data[section], **given}
    if not any(data.get(k) is not None for k in SOURCE_KEYS):
        merged["cp_surface"] = rosco.data["cp_surface"]
    merged.setdefault("performance_file", rosco.data["performance_file"])
    merged["_rosco_options"] = rosco.data["rosco_options"]
    return merged, rosco.notes


def _unusual(control) -> list:
    """Named warnings for legal but unusual control targets (CASE_WARNINGS)."""
    from .limits import CASE_WARNINGS

    out = []
    for dotted, (lo, hi) in CASE_WARNINGS.items():
        value = getattr(control, dotted.split(".", 1)[1], None)
        if isinstance(value, dict):
            value = value.get("value")
        values = value if isinstance(value, list) else [value]
        if any(v is not None and not lo <= v <= hi for v in values):
            out.append(f"warning [unusual_{dotted.split('.')[-1]}]: {dotted} = {value!r} is "
                       f"outside the usual [{lo:g}, {hi:g}]")
    return out


def describe_schema() -> str:
    """The case-file reference as Markdown (fields, units, defaults), for docs and --help."""
    lines = []
    for section, fields in SCHEMA.items():
        title = (f"control.{section}" if section == "torque_compensation_limit" else section)
        lines += [f"### `{title}`", "", "| field | unit | default | range | meaning |",
                  "|---|---|---|---|---|"]
        for key, spec in fields.items():
            default = ("required" if spec.default is REQUIRED else
                       "—" if spec.default is None else f"{spec.default:g}"
                       if isinstance(spec.default, float) else
                       "per wind speed, " + ", ".join(
                           f"{v:g}: {x:g}" for v, x in zip(spec.default["wind_speed"],
                                                          spec.default["value"]))
                       if isinstance(spec.default, dict) else str(spec.default))
            lo = ("> 0" if spec.positive and not spec.minimum else
                  f">= {spec.minimum:g}" if spec.minimum is not None else "")
            hi = f"<= {spec.maximum:g}" if spec.maximum is not None else ""
            bounds = ", ".join(b for b in (lo, hi) if b)
            lines.append(f"| `{key}` | {spec.unit or '-'} | {default} | {bounds} | "
                         f"{spec.doc} |")
        lines.append("")
    return "\n".join(lines)


def _section_dict(obj) -> dict:
    from dataclasses import asdict

    return {k: v for k, v in asdict(obj).items() if v is not None}


def field_paths() -> list:
    """Every dotted case field a study may vary (e.g. ``control.zeta_plt``)."""
    paths = [f"{s}.{k}" for s in ("turbine", "platform", "control") for k in SCHEMA[s]]
    paths.remove("control.torque_compensation_limit")
    paths += [f"control.torque_compensation_limit.{k}" for k in
              SCHEMA["torque_compensation_limit"]]
    return paths


def with_overrides(case: Case, overrides: dict, where: str = "") -> Case:
    """A copy of a loaded case with some fields replaced, validated like the file's own.

    Parameters
    ----------
    case : Case
    overrides : dict
        ``{"control.zeta_plt": 0.1, "platform.pitch_stiffness": 3e9, ...}``; for the torque
        limit, ``control.torque_compensation_limit.max_torque_fraction``.
    where : str
        Name of the overriding source (e.g. a study file and variant) for error messages.

    Returns
    -------
    Case

    Raises
    ------
    InputError
        For an unknown path or an invalid value.
    """
    from dataclasses import replace

    sections = {"turbine": _section_dict(case.turbine), "platform": _section_dict(case.platform),
                "control": _section_dict(case.control)}
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        if dotted not in field_paths():
            raise InputError(f"unknown case field '{dotted}' (e.g. control.zeta_plt, "
                             f"platform.pitch_stiffness)", path=where or case.path, field=dotted)
        if len(parts) == 3:
            limit = dict(sections["control"].get("torque_compensation_limit") or {})
            limit[parts[2]] = value
            sections["control"]["torque_compensation_limit"] = limit
        else:
            sections[parts[0]][parts[1]] = value
    path = where or case.path
    turbine, platform, control = _build_sections(sections["turbine"], sections["platform"],
                                                 sections["control"], path)
    return replace(case, turbine=turbine, platform=platform, control=control)
