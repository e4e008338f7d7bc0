"""A ROSCO tuning YAML (``*_ROSCO.yaml``: path_params, turbine_params, controller_params) as
the sections of a fowt-tune case.

:data:`MAPPING` is the one table that says which ROSCO key becomes which case field (it is
printed into docs/rosco-yaml.md by :func:`describe_mapping`). The OpenFAST model named by
``path_params`` gives the rest of the turbine and the platform pitch data
(:mod:`fowt_tune.inputs.openfast_model`). A key of the YAML that fowt-tune does not use is
reported as a note, never silently dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputError


@dataclass(frozen=True)
class Rule:
    """One row of the ROSCO-key -> case-field table.

    Attributes
    ----------
    key : str
        Dotted ROSCO YAML key (``controller_params.omega_pc``).
    target : str or None
        Dotted case field it sets (None: not used by fowt-tune).
    how : str
        The conversion, or why the key is not used.
    """

    key: str
    target: str | None
    how: str


#: ROSCO tuning YAML key -> fowt-tune case field. Keys absent here are reported as unknown.
MAPPING = (
    Rule("path_params.FAST_InputFile", "(OpenFAST model)",
         "the .fst; turbine.* and platform.* not given below come from it "
         "(fowt_tune.inputs.openfast_model)"),
    Rule("path_params.FAST_directory", "(OpenFAST model)",
         "folder of FAST_InputFile, relative to the YAML's folder"),
    Rule("path_params.rotor_performance_filename", "cp_surface, performance_file",
         "the Cp/Ct/Cq file (relative to the YAML's folder): sensitivity source and PerfFileName"),
    Rule("turbine_params.rotor_inertia", "turbine.rotor_inertia",
         "rotor_inertia + ElastoDyn GenIner·GBRatio² (ROSCO's WE_Jtot = J_r)"),
    Rule("turbine_params.rated_rotor_speed", "turbine.rated_rotor_speed", "same [rad/s]"),
    Rule("turbine_params.rated_power", "turbine.rated_power", "same [W]"),
    Rule("turbine_params.max_pitch_rate", "turbine.max_pitch_rate", "same [rad/s]"),
    Rule("turbine_params.max_torque_rate", "turbine.max_torque_rate", "same [N·m/s]"),
    Rule("turbine_params.v_rated", "turbine.rated_wind_speed", "same [m/s]"),
    Rule("turbine_params.TSR_operational", "cp_surface_options.tsr_operational", "same [-]"),
    Rule("turbine_params.v_min", "cp_surface_options.wind_speeds",
         "operating points every 1 m/s from v_min to v_max; DISCON.IN's tables are the "
         "toolbox's (WS_GS_n points from v_min)"),
    Rule("turbine_params.v_max", "cp_surface_options.wind_speeds",
         "last operating point; DISCON.IN's tables are the toolbox's (up to v_max)"),
    Rule("turbine_params.bld_edgewise_freq", "(ROSCO toolbox values)",
         "F_LPFCornerFreq = bld_edgewise_freq/4 (fowt_tune.tuning.rosco_defaults)"),
    Rule("turbine_params.bld_flapwise_freq", "(ROSCO toolbox values)",
         "F_FlpCornerFreq = [3·bld_flapwise_freq, 1]"),
    Rule("turbine_params.reynolds_ref", None, "ROSCO's CCBlade option"),
    Rule("controller_params.omega_pc", "control.nu_rot",
         "same [rad/s]; a list with U_pc becomes {wind_speed: U_pc, value: omega_pc}"),
    Rule("controller_params.zeta_pc", "control.zeta_rot",
         "same [-]; a list with U_pc becomes {wind_speed: U_pc, value: zeta_pc}"),
    Rule("controller_params.U_pc", "control.nu_rot, control.zeta_rot",
         "wind speeds of the omega_pc/zeta_pc schedules [m/s]"),
    Rule("controller_params.min_pitch", "turbine.min_pitch", "same [rad]"),
    Rule("controller_params.vs_minspd", "cp_surface_options.min_rotor_speed",
         "same [rad/s]; the operating points start at the first whole wind speed where this "
         "speed's TSR is inside the Cp table (ROSCO's toolbox holds TSR_operational there)"),
    Rule("controller_params.Fl_Mode", "control.k_beta_strategy",
         "0 -> none (no floating feedback); 1, 2 -> fowt-tune tunes k_beta (its default "
         "strategy, recommended) unless Kp_float is given"),
    Rule("controller_params.Kp_float", "control.k_beta",
         "strategy value, k_beta = -Kp_float (Fl_Mode 2, pitch rate) or -Kp_float·TowerHt "
         "(Fl_Mode 1, nacelle velocity); with U_Fl a {wind_speed, value} schedule"),
    Rule("controller_params.U_Fl", "control.k_beta", "wind speeds of Kp_float [m/s]"),
    Rule("controller_params.ptfm_freq", None,
         "not used: fowt-tune derives nu_plt = sqrt(K_t/J_t) from the OpenFAST model"),
    Rule("controller_params.twr_freq", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.PS_Mode", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.ps_percent", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.F_LPFType", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.F_NotchType", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.PA_Mode", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.PA_CornerFreq", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.PA_Damping", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.zeta_vs", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.omega_vs", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.rgn2k_factor", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.VS_ControlMode", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.PC_ControlMode", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.PC_GS_n", "(ROSCO toolbox values)",
         "fowt-tune owns PC_GS_*: one row per above-rated operating point"),
    Rule("controller_params.WS_GS_n", "(ROSCO toolbox values)",
         "as ROSCO 2.10.6's toolbox uses it (fowt_tune.tuning.rosco_defaults)"),
    Rule("controller_params.tune_Fl", None, "fowt-tune tunes k_beta itself"),
)

#: The modes, filters and options of controller_params not listed above: not used by
#: fowt-tune (DISCON.IN writes its own values) but recognised, so the note says so.
ROSCO_ONLY = ("LoggingLevel", "IPC_ControlMode", "VS_ConstPower", "VS_FBP", "Y_ControlMode",
              "SS_Mode", "WE_Mode", "SU_Mode", "SD_Mode", "TD_Mode", "TRA_Mode", "Flp_Mode",
              "PRC_Mode", "ZMQ_Mode", "ZMQ_UpdatePeriod", "PF_Mode", "OL_Mode", "AWC_Mode",
              "Ext_Mode", "CC_Mode", "StC_Mode", "interp_type", "max_pitch", "ss_vsgain",
              "ss_pcgain", "ss_separation", "flp_maxpit", "zeta_flp", "omega_flp",
              "flp_kp_norm", "flp_tau", "max_torque_factor", "IPC_Kp1p", "IPC_Kp2p",
              "IPC_Ki1p", "IPC_Ki2p", "IPC_Vramp", "VS_FBP_power_mode", "VS_FBP_speed_mode",
              "VS_FBP_U", "VS_FBP_P", "filter_params", "open_loop", "DISCON")

#: MAPPING target of the keys passed to ROSCO's toolbox rules (rosco_options).
TOOLBOX = "(ROSCO toolbox values)"

#: turbine_params keys, and values of the OpenFAST model (ElastoDyn TowerHt [m], GBoxEff
#: [-]), that ROSCO's toolbox rules read beside controller_params.
TOOLBOX_EXTRAS = ("v_min", "v_max", "bld_edgewise_freq", "bld_flapwise_freq",
                  "TSR_operational", "tower_height", "gearbox_efficiency")
#: controller_params keys that feed only what fowt-tune tunes itself (PC_GS_*, Fl_*, F_Fl*):
#: a case's ``rosco_toolbox`` section does not need them (``init`` leaves them out).
TUNED_KEYS = ("omega_pc", "zeta_pc", "U_pc", "ptfm_freq", "Kp_float", "U_Fl", "tune_Fl")

SECTIONS = ("path_params", "turbine_params", "controller_params", "linmodel_tuning")


@dataclass
class RoscoCase:
    """The case sections a ROSCO tuning YAML and its OpenFAST model give.

    Attributes
    ----------
    path : Path
        The ROSCO YAML.
    fst : Path
        The OpenFAST model it names.
    data : dict
        Case mapping: ``turbine``, ``platform``, ``control``, ``cp_surface``,
        ``performance_file``, ``cp_surface_options`` (plain values, SI).
    sources : dict
        Dotted case field -> where its value came from (text).
    notes : list of str
        YAML keys fowt-tune does not use, and what the model reading assumed.
    model : OpenFASTModel
        The model data (with intermediate values for the report).
    """

    path: Path
    fst: Path
    data: dict
    sources: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    model: object = None


def is_rosco_tuning(data) -> bool:
    """True for a parsed YAML that looks like a ROSCO tuning file (has its sections).

    Parameters
    ----------
    data : object
        A parsed YAML document.

    Returns
    -------
    bool
    """
    return (isinstance(data, dict) and "path_params" in data and "turbine" not in data
            and ("controller_params" in data or "turbine_params" in data))


def _section(data, name, path):
    value = data.get(name) or {}
    if not isinstance(value, dict):
        raise InputError("expected a mapping", path=path, field=name)
    return value


def _number(value, key, path, unit):
    import math

    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"expected a number [{unit}], got {value!r}", path=path, field=key)
    if not math.isfinite(value):
        raise InputError(f"expected a finite number [{unit}], got {value!r}", path=path,
                         field=key)
    return float(value)


def _file_name(value, key, path) -> str:
    """A path_params file name: a non-empty string without NUL bytes, of a sane length."""
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"expected a file name, got {value!r}", path=path, field=key)
    if "\x00" in value or len(value) > 4096:
        raise InputError(f"expected a file name, got {value[:80]!r} (a NUL byte or more than "
                         "4096 characters)", path=path, field=key)
    return value


def _schedule(values, speeds, key, speeds_key, path, unit):
    """A scalar, or with wind speeds a {wind_speed, value} mapping."""
    if isinstance(values, list):
        from .limits import MAX_RANGE_VALUES, check_count

        check_count(len(values), MAX_RANGE_VALUES, "values", key, path)
        if isinstance(speeds, list):
            check_count(len(speeds), MAX_RANGE_VALUES, "values", speeds_key, path)
        numbers = [_number(v, f"{key}[{i}]", path, unit) for i, v in enumerate(values)]
        if speeds is None:
            if len(numbers) == 1:
                return numbers[0]
            raise InputError(f"a list of {len(numbers)} values needs {speeds_key}",
                             path=path, field=key)
        speeds = speeds if isinstance(speeds, list) else [speeds]
        ws = [_number(v, f"{speeds_key}[{i}]", path, "m/s") for i, v in enumerate(speeds)]
        if len(ws) != len(numbers):
            raise InputError(f"{len(numbers)} values but {len(ws)} wind speeds in "
                             f"{speeds_key}", path=path, field=key)
        if len(ws) == 1:
            return numbers[0]
        return {"wind_speed": ws, "value": numbers}
    return _number(values, key, path, unit)


def read_rosco_tuning(path) -> RoscoCase:
    """Read a ROSCO tuning YAML and its OpenFAST model into fowt-tune case sections.

    Parameters
    ----------
    path : str or Path
        The ``*_ROSCO.yaml`` file. Paths inside are relative to its folder (as ROSCO's
        toolbox reads them).

    Returns
    -------
    RoscoCase
        Case data (SI) with each field's source and the notes on unused keys.

    Raises
    ------
    InputError
        For an unreadable YAML, a missing path_params entry, wrong types, or a model that
        cannot be read (see :func:`fowt_tune.inputs.openfast_model.read_openfast_model`).
        What the case's validation refuses is :func:`fowt_tune.inputs.case.read_rosco_case`'s.
    """
    from .yaml_file import read_yaml
    from .openfast_model import read_openfast_model

    path = Path(path)
    data = read_yaml(path, "ROSCO tuning file")
    if not isinstance(data, dict) or "path_params" not in data:
        raise InputError("not a ROSCO tuning file: no 'path_params' section", path=path)
    notes = []
    for key in data:
        if key not in SECTIONS:
            notes.append(f"{path.name}: '{key}' is not a ROSCO tuning section; not used")
    pp = _section(data, "path_params", path)
    tp = _section(data, "turbine_params", path)
    cp = _section(data, "controller_params", path)
    base = path.parent
    for key in ("FAST_InputFile", "rotor_performance_filename"):
        _file_name(pp.get(key), f"path_params.{key}", path)
    if pp.get("FAST_directory") is not None:
        _file_name(str(pp["FAST_directory"]), "path_params.FAST_directory", path)
    fast_dir = base / str(pp.get("FAST_directory") or ".")
    fst = (fast_dir / pp["FAST_InputFile"]).resolve()
    perf = (base / pp["rotor_performance_filename"]).resolve()
    model = read_openfast_model(fst)

    turbine = {"name": fst.stem}
    sources = {"turbine.name": f"{path.name}: path_params.FAST_InputFile (stem)"}
    for name, derived in model.turbine.items():
        turbine[name] = derived.value
        sources[f"turbine.{name}"] = derived.source
    platform = {"name": f"{fst.stem} platform"}
    sources["platform.name"] = f"{path.name}: path_params.FAST_InputFile (stem)"
    for name, derived in model.platform.items():
        platform[name] = derived.value
        sources[f"platform.{name}"] = derived.source
    control, options = {}, {}
    out = {"turbine": turbine, "platform": platform, "control": control,
           "cp_surface": str(perf), "performance_file": str(perf),
           "cp_surface_options": options}
    sources["cp_surface"] = f"{path.name}: path_params.rotor_performance_filename"
    sources["performance_file"] = sources["cp_surface"]

    def yaml_source(key):
        return f"{path.name}: {key}"

    simple = {"turbine_params.rated_rotor_speed": (turbine, "rated_rotor_speed", "rad/s"),
              "turbine_params.rated_power": (turbine, "rated_power", "W"),
              "turbine_params.max_pitch_rate": (turbine, "max_pitch_rate", "rad/s"),
              "turbine_params.max_torque_rate": (turbine, "max_torque_rate", "N·m/s"),
              "turbine_params.v_rated": (turbine, "rated_wind_speed", "m/s"),
              "turbine_params.TSR_operational": (options, "tsr_operational", "-"),
              "controller_params.min_pitch": (turbine, "min_pitch", "rad")}
    sections = {"turbine_params": tp, "controller_params": cp}
    used = {"turbine_params.v_min", "turbine_params.v_max"}
    for key, (target, name, unit) in simple.items():
        section, sub = key.split(".")
        if sections[section].get(sub) is not None:
            target[name] = _number(sections[section][sub], key, path, unit)
            prefix = "cp_surface_options" if target is options else "turbine"
            sources[f"{prefix}.{name}"] = yaml_source(key)
            used.add(key)
    if tp.get("rotor_inertia") is not None:
        j_rotor = _number(tp["rotor_inertia"], "turbine_params.rotor_inertia", path, "kg·m²")
        gen = model.details["generator_inertia"].value
        turbine["rotor_inertia"] = j_rotor + gen * turbine["gearbox_ratio"] ** 2
        sources["turbine.rotor_inertia"] = (f"{path.name}: turbine_params.rotor_inertia + "
                                            "ElastoDyn GenIner·GBRatio² (ROSCO's WE_Jtot)")
        used.add("turbine_params.rotor_inertia")
    for ours, theirs in (("nu_rot", "omega_pc"), ("zeta_rot", "zeta_pc")):
        if cp.get(theirs) is not None:
            control[ours] = _schedule(cp[theirs], cp.get("U_pc"), f"controller_params.{theirs}",
                                      "controller_params.U_pc", path,
                                      "rad/s" if ours == "nu_rot" else "-")
            sources[f"control.{ours}"] = yaml_source(f"controller_params.{theirs}")
            used.update({f"controller_params.{theirs}", "controller_params.U_pc"})
    _operating_wind_speeds(options, sources, tp, path)
    fl_mode = cp.get("Fl_Mode")
    if fl_mode is not None:
        used.add("controller_params.Fl_Mode")
        if fl_mode not in (0, 1, 2):
            raise InputError(f"expected 0, 1 or 2, got {fl_mode!r}", path=path,
                             field="controller_params.Fl_Mode")
        if fl_mode == 0:
            control["k_beta_strategy"] = "none"
            sources["control.k_beta_strategy"] = yaml_source("controller_params.Fl_Mode = 0")
        elif cp.get("Kp_float") is not None:
            from ..core.convention import from_rosco

            kp = _schedule(cp["Kp_float"], cp.get("U_Fl"), "controller_params.Kp_float",
                           "controller_params.U_Fl", path, "s")
            arm = 1.0 if fl_mode == 2 else model.details["tower_height"].value

            def k_beta(value):
                return float(from_rosco(0.0, 0.0, value * arm)[2])

            control["k_beta_strategy"] = "value"
            control["k_beta"] = ({"wind_speed": kp["wind_speed"],
                                  "value": [k_beta(v) for v in kp["value"]]}
                                 if isinstance(kp, dict) else k_beta(kp))
            sources["control.k_beta"] = yaml_source(f"controller_params.Kp_float (Fl_Mode "
                                                    f"{fl_mode}, sign via discon.convention)")
            used.update({"controller_params.Kp_float", "controller_params.U_Fl"})
        else:
            sources["control.k_beta_strategy"] = (
                f"{path.name}: controller_params.Fl_Mode = {fl_mode}: k_beta tuned by "
                "fowt-tune (ROSCO's own floating gain would be strategy 'rosco')")
    out["rosco_options"] = _toolbox_options(tp, cp, model, sources, path.name)
    if cp.get("vs_minspd"):
        options["min_rotor_speed"] = _number(cp["vs_minspd"], "controller_params.vs_minspd",
                                             path, "rad/s")
        sources["cp_surface_options.min_rotor_speed"] = yaml_source("controller_params.vs_minspd")
        _start_inside_surface(options, sources, perf, turbine, path)
    used.add("controller_params.vs_minspd")
    known = {rule.key: rule for rule in MAPPING}
    used.update(rule.key for rule in MAPPING if rule.target == TOOLBOX)
    for section_name in ("path_params", "turbine_params", "controller_params"):
        for sub, value in _section(data, section_name, path).items():
            key = f"{section_name}.{sub}"
            if key.startswith("path_params.") or key in used:
                continue
            rule = known.get(key)
            if rule is not None:
                reason = rule.how if rule.target is None else "not used with these settings"
            elif section_name == "controller_params" and sub in ROSCO_ONLY:
                if sub == "DISCON" and isinstance(value, dict):
                    notes.append(f"{path.name}: {key}: {len(value)} values passed through to "
                                 "DISCON.IN after the toolbox's, as ROSCO's toolbox does "
                                 f"({_short(', '.join(map(str, value)))}); fowt-tune's own "
                                 "PC_GS_*, Fl_* and F_Fl* values replace any given there, "
                                 "and names ROSCO 2.10 does not read are not written")
                    continue
                if sub != "open_loop":
                    continue  # used by the toolbox rules (rosco_options)
                reason = "pass-through not applied (open-loop control is not fowt-tune's)"
            else:
                reason = "not known to fowt-tune; not used"
            notes.append(f"{path.name}: {key} = {_short(value)}: {reason}")
    if data.get("linmodel_tuning"):
        notes.append(f"{path.name}: linmodel_tuning: not used (fowt-tune tunes from its own "
                     "2-DOF model)")
    notes += model.notes
    return RoscoCase(path=path, fst=fst, data=out, sources=sources, notes=notes, model=model)


def _operating_wind_speeds(options, sources, tp, path):
    """Operating points every 1 m/s from v_min (default 3) to v_max (default 25)."""
    import math

    v_min = _number(tp.get("v_min", 3.0), "turbine_params.v_min", path, "m/s")
    v_max = _number(tp.get("v_max", 25.0), "turbine_params.v_max", path, "m/s")
    start, stop = math.ceil(v_min), math.floor(v_max)
    if stop <= start:
        raise InputError(f"no whole wind speed between v_min = {v_min:g} and v_max = "
                         f"{v_max:g} m/s", path=path, field="turbine_params.v_max")
    options["wind_speeds"] = f"{start}:{stop}:1"
    sources["cp_surface_options.wind_speeds"] = (f"{path.name}: every 1 m/s from "
                                                 "turbine_params.v_min to v_max")


def toolbox_keys() -> tuple:
    """Every key a case's ``rosco_toolbox`` section may hold: ROSCO's controller_params
    (those of :data:`MAPPING` and :data:`ROSCO_ONLY`) and :data:`TOOLBOX_EXTRAS`.

    Returns
    -------
    tuple of str
    """
    keys = [rule.key.split(".", 1)[1] for rule in MAPPING
            if rule.key.startswith("controller_params.")]
    keys += [k for k in ROSCO_ONLY if k != "open_loop"]
    return tuple(dict.fromkeys(keys + list(TOOLBOX_EXTRAS)))


def _toolbox_value(value, name, path):
    """A number, a text, or a list / mapping of them (ROSCO's own YAML types)."""
    import math

    if isinstance(value, bool):
        return int(value)
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise InputError(f"expected a finite number, got {value!r}", path=path, field=name)
        return value
    if isinstance(value, str) and value.isprintable() and len(value) <= 200:
        return value
    if isinstance(value, list):
        return [_toolbox_value(v, f"{name}[{i}]", path) for i, v in enumerate(value)]
    if isinstance(value, dict):
        return {str(k): _toolbox_value(v, f"{name}.{k}", path) for k, v in value.items()}
    raise InputError(f"expected a number, a text or a list of them (as in ROSCO's tuning "
                     f"YAML), got {str(value)[:80]!r}", path=path, field=name)


def parse_toolbox_section(value, path) -> dict:
    """Validate a case's ``rosco_toolbox`` section: ROSCO's controller_params and the
    turbine values its toolbox rules read, for every DISCON.IN parameter fowt-tune does not
    tune (:func:`fowt_tune.tuning.rosco_defaults.toolbox_parameters`).

    Parameters
    ----------
    value : object
        The parsed section (a mapping of ROSCO key -> value, ROSCO's units: SI).
    path : Path
        The case file (for error messages).

    Returns
    -------
    dict
        The section's keys and values.

    Raises
    ------
    InputError
        For a section that is not a mapping, an unknown key or a value of another type.
    """
    if not isinstance(value, dict):
        raise InputError("expected a mapping of ROSCO controller_params keys", path=path,
                         field="rosco_toolbox")
    allowed = toolbox_keys()
    out = {}
    for key, item in value.items():
        if key not in allowed:
            raise InputError(f"unknown key '{key}' (ROSCO tuning-YAML controller_params, or "
                             f"{', '.join(TOOLBOX_EXTRAS)}; docs/rosco-yaml.md)", path=path,
                             field=f"rosco_toolbox.{key}")
        if item is not None:
            out[key] = _toolbox_value(item, f"rosco_toolbox.{key}", path)
    return out


def _toolbox_options(tp, cp, model, sources, name) -> dict:
    """The controller_params and turbine_params that ROSCO's toolbox rules
    (:func:`fowt_tune.tuning.rosco_defaults.toolbox_parameters`) read, plus the model's
    tower height [m] and gearbox efficiency [-]; each one's source goes into ``sources``
    (``rosco_toolbox.KEY``)."""
    options = {k: v for k, v in cp.items() if k not in ("DISCON", "open_loop")}
    for key in options:
        sources[f"rosco_toolbox.{key}"] = f"{name}: controller_params.{key}"
    if isinstance(cp.get("DISCON"), dict) and cp["DISCON"]:
        options["DISCON"] = dict(cp["DISCON"])
        sources["rosco_toolbox.DISCON"] = (f"{name}: controller_params.DISCON (pass-through, "
                                           "written after the toolbox's values)")
    for key in ("v_min", "v_max", "bld_edgewise_freq", "bld_flapwise_freq", "TSR_operational"):
        if tp.get(key) is not None:
            options[key] = tp[key]
            sources[f"rosco_toolbox.{key}"] = f"{name}: turbine_params.{key}"
    for key in ("tower_height", "gearbox_efficiency"):
        if key in model.details:
            options[key] = model.details[key].value
            sources[f"rosco_toolbox.{key}"] = model.details[key].source
    return options


def _start_inside_surface(options, sources, perf, turbine, path):
    """Move the first operating point up to where the minimum rotor speed's TSR is inside the
    Cp table (below that, the steady point would need an extrapolated Cp)."""
    from ..readers.cp_surface import read_cp_surface
    from .ranges import parse_wind_speeds

    radius = turbine.get("rotor_radius")
    if not radius:
        return
    tsr_max = float(read_cp_surface(perf).tsr[-1])
    speeds = parse_wind_speeds(options["wind_speeds"], "cp_surface_options.wind_speeds", path)
    v_low = options["min_rotor_speed"] * radius / tsr_max
    kept = [float(v) for v in speeds if v >= v_low]
    if len(kept) == len(speeds) or not kept:
        return
    options["wind_speeds"] = kept
    sources["cp_surface_options.wind_speeds"] += (
        f", from {kept[0]:g} m/s: below {v_low:.3g} m/s the minimum rotor speed "
        f"(vs_minspd) puts the TSR above the Cp table's {tsr_max:g}")


def _short(value) -> str:
    text = str(value)
    return text if len(text) <= 40 else text[:37] + "..."


def describe_mapping() -> str:
    """The ROSCO-key -> case-field table as Markdown (for docs/rosco-yaml.md).

    Returns
    -------
    str
    """
    lines = ["| ROSCO tuning YAML key | fowt-tune case field | conversion / why not used |",
             "|---|---|---|"]
    for rule in MAPPING:
        target = f"`{rule.target}`" if rule.target else "— (note)"
        lines.append(f"| `{rule.key}` | {target} | {rule.how} |")
    lines.append(f"| `controller_params.`{{{', '.join(ROSCO_ONLY)}}} | `{TOOLBOX}` | ROSCO "
                 "modes and options fowt-tune does not tune: DISCON.IN gets the values ROSCO "
                 "2.10.6's toolbox derives from them (fowt_tune.tuning.rosco_defaults); the "
                 "DISCON pass-through is applied after them, as the toolbox does (but "
                 "fowt-tune's tuned PC_GS_*, Fl_*, F_Fl* replace it); open_loop is not "
                 "applied |")
    return "\n".join(lines)
