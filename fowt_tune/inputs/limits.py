"""Plausibility and resource limits: the ONE table of what fowt-tune accepts.

A value outside its range is physically meaningless for a wind turbine (or would exhaust
memory or time) and is refused with exit code 2; a value inside the range but outside its
``warn`` band is legal and unusual and gives a named warning. The case-file limits are
merged into :data:`fowt_tune.inputs.case.SCHEMA` (and printed in docs/case-file.md); the
command-line limits are applied by :func:`check_option`.
"""

from __future__ import annotations

import math

from .errors import InputError

#: Case fields: dotted field -> (lower, upper) inclusive plausibility bounds in the field's
#: SI unit (None: no bound beyond the schema's own). Sized to cover 1 kW research rotors
#: to 30 MW designs with margin.
CASE_LIMITS = {
    "turbine.rotor_inertia": (1e2, 1e11),  # kg·m², IEA-15MW ~ 3.2e8
    "turbine.gearbox_ratio": (1.0, 1e3),  # -, HSS/LSS; NREL-5MW 97
    "turbine.hub_height": (1.0, 500.0),  # m
    "turbine.rated_rotor_speed": (1e-2, 50.0),  # rad/s; IEA-15MW 0.79
    "turbine.rated_power": (1e2, 1e8),  # W
    "turbine.rotor_radius": (0.5, 300.0),  # m
    "turbine.air_density": (0.5, 2.0),  # kg/m³
    "turbine.generator_efficiency": (0.5, 1.0),  # -
    "turbine.max_pitch_rate": (1e-3, 2.0),  # rad/s
    "turbine.max_torque_rate": (1e-3, 1e10),  # N·m/s (HSS)
    "turbine.min_pitch": (-0.5, 1.0),  # rad
    "turbine.rated_wind_speed": (1.0, 50.0),  # m/s
    "platform.pitch_inertia": (1e2, 1e13),  # kg·m²; OC4 semi ~ 1.3e10 incl. added mass
    "platform.pitch_damping": (0.0, 1e13),  # N·m·s/rad
    "platform.pitch_stiffness": (1e2, 1e13),  # N·m/rad; OC3 spar ~ 1.4e9
    "control.zeta_rot": (1e-3, 10.0),  # -
    "control.nu_rot": (1e-3, 10.0),  # rad/s
    "control.zeta_plt": (0.0, 5.0),  # -
    "control.k_beta": (-1e3, 1e3),  # s
    "control.m_tau_g": (0.0, 1.0),  # -
    "cp_surface_options.tsr_operational": (0.1, 30.0),  # -
    "cp_surface_options.min_rotor_speed": (0.0, 50.0),  # rad/s
    "torque_compensation_limit.max_torque_fraction": (1e-6, 10.0),  # -
    "torque_compensation_limit.pitch_amplitude": (1e-6, 0.5),  # rad
}

#: Legal but unusual: dotted field -> (lower, upper) band outside which a warning is named.
CASE_WARNINGS = {
    "control.zeta_plt": (0.0, 1.0),  # an over-damped platform target is rarely reachable
    "control.zeta_rot": (0.0, 2.0),
}

#: Sensitivity-table columns: column -> (lower, upper) [SI]. Cp beyond Betz is impossible.
TABLE_LIMITS = {
    "wind_speed": (0.1, 100.0),  # m/s
    "rotor_speed": (0.0, 50.0),  # rad/s
    "pitch": (-0.5, 1.6),  # rad
    # the sensitivities: 10^4 times the largest of a 20-MW rotor (|dTa/dbeta| ~ 1e9 N·m/rad);
    # beyond, the loop's matrices overflow (1e308 gives a LinAlgError, not a design)
    **{name: (-1e13, 1e13) for name in ("dTa_dOmega", "dTa_dV", "dTa_dbeta", "dFa_dOmega",
                                         "dFa_dV", "dFa_dbeta")},
}
#: A Cp/Ct/Cq file's Cp above the Betz limit 16/27 is refused (readers.cp_surface.BETZ_LIMIT,
#: kept beside the reader because the aero layer sits below this module).

#: Command-line options: option -> (lower, upper, unit), bounds inclusive.
OPTION_LIMITS = {
    "--duration": (1e-3, 1e6, "s"),
    "--dt": (1e-4, 1.0, "s"),
    "--dt-out": (1e-4, 1e3, "s"),
    "--skip": (0.0, 1e6, "s"),
    "--phi0-deg": (-45.0, 45.0, "deg"),
    "--actuator-bandwidth": (1e-2, 1e3, "rad/s"),
    "--quadratic-damping": (0.0, 1e15, "N·m·s²/rad²"),
    "--tower-base-height": (-500.0, 500.0, "m"),
    "--rna-mass": (0.0, 1e7, "kg"),
    "--tower-mass": (0.0, 1e8, "kg"),
    "--tower-cm-height": (-500.0, 500.0, "m"),
    "--knee-range": (0.0, 1e12, "N·m"),
    "--wamit-ulen": (1e-3, 1e3, "m"),
    "--wind-speed": (0.1, 100.0, "m/s"),
    "--t-step": (0.0, 1e6, "s"),
    "--zeta-plt": CASE_LIMITS["control.zeta_plt"] + ("-",),
    "--zeta-rot": CASE_LIMITS["control.zeta_rot"] + ("-",),
    "--nu-rot": CASE_LIMITS["control.nu_rot"] + ("rad/s",),
    "--m-tau-g": CASE_LIMITS["control.m_tau_g"] + ("-",),
    "--k-beta": CASE_LIMITS["control.k_beta"] + ("s",),
}

#: Derived quantities (fowt_tune.inputs.plausibility; docs/limits.md gives the sources).
#: Platform pitch frequency nu_plt = sqrt(K_t / J_t): refused outside, [rad/s] (periods of
#: 1.3 to 126 s: no floating wind platform pitches outside them).
PLATFORM_FREQUENCY_LIMITS = (0.05, 5.0)
#: The band of semi-submersibles and spars, [rad/s] (pitch periods 10 to 63 s): a warning
#: outside it (a tension-leg platform pitches much stiffer).
PLATFORM_FREQUENCY_BAND = (0.1, 0.6)
#: Rated tip-speed ratio Omega_rated * R / V_rated: refused outside. [-]
RATED_TSR_LIMITS = (3.0, 15.0)
#: Inertia constant of a wind turbine rotor, H = J_r * Omega^2 / (2 P_rated), with Omega the
#: rotor speed at a rated tip speed of REFERENCE_TIP_SPEED. [s]
INERTIA_CONSTANT = 6.0
#: Rated tip speed of the inertia check (rotor speed v_tip / R when R is given). [m/s]
REFERENCE_TIP_SPEED = 85.0
#: The rotor inertia is refused beyond this factor of 2 H P / Omega^2 (either way). [-]
INERTIA_FACTOR = 10.0
#: Rotor coefficients at rated (actuator-disc values of a modern rotor) used to estimate the
#: rated wind speed (when the case gives none) and the rated thrust. [-]
RATED_POWER_COEFFICIENT = 0.45
RATED_THRUST_COEFFICIENT = 0.8

#: Resource limits (checked before anything is allocated).
MAX_RANGE_VALUES = 10_000  # values in one start:stop:step range or value list
MAX_WIND_SPEEDS = 1_000  # operating wind speeds of a Cp surface or sweep
MAX_VARIANTS = 200_000  # variants of one study (about 1 kB of bookkeeping each)
MAX_TIME_STEPS = 5_000_000  # simulate: duration / dt (about 0.2 kB per step)
MAX_TABLE_CELL = 1_000  # characters in one sensitivity-table cell
MAX_YAML_BYTES = 10_000_000  # size of a case, study or ROSCO tuning YAML file
MAX_YAML_NODES = 1_000_000  # values of a YAML file once its aliases are expanded


def check_option(name: str, value, unit: str | None = None):
    """Check one numeric command-line option against :data:`OPTION_LIMITS`.

    Parameters
    ----------
    name : str
        The option as typed (``"--dt"``).
    value : float or None
        Its value in the unit of the table (None: not given, accepted).
    unit : str, optional
        Unused; the table's unit is used in the message.

    Returns
    -------
    float or None
        ``value``.

    Raises
    ------
    InputError
        ``--dt: expected a finite number in [1e-4, 1] s, got 1e-9``.
    """
    if value is None:
        return None
    lo, hi, unit = OPTION_LIMITS[name]
    if not (isinstance(value, (int, float)) and math.isfinite(value) and lo <= value <= hi):
        raise InputError(f"{name}: expected a finite number in [{lo:g}, {hi:g}] {unit}, got "
                         f"{value!r}")
    return value


def check_count(count, limit: int, what: str, where: str = "", path=None) -> int:
    """Refuse a size before anything of that size is allocated.

    Parameters
    ----------
    count : int or float
        The size the input asks for.
    limit : int
        The documented limit.
    what : str
        What is counted (``"wind speeds"``).
    where : str
        The field or option.
    path : Path, optional

    Returns
    -------
    int

    Raises
    ------
    InputError
        ``... would need 20000000001 wind speeds, more than the limit of 1000``.
    """
    if not count <= limit:  # also catches nan
        shown = f"{count:.4g}" if isinstance(count, float) else str(count)
        raise InputError(f"{where + ': ' if where else ''}would need {shown} {what}, more "
                         f"than the limit of {limit} (docs/limits.md)", path=path)
    return int(count)


def describe_limits() -> str:
    """The limits as Markdown tables (docs/limits.md)."""
    from ..readers.cp_surface import BETZ_LIMIT, MAX_SURFACE_POINTS
    from .errors import MAX_TEXT_BYTES

    lines = ["| case field | min | max | warning outside |", "|---|---|---|---|"]
    for key, (lo, hi) in CASE_LIMITS.items():
        warn = CASE_WARNINGS.get(key)
        lines.append(f"| `{key}` | {lo:g} | {hi:g} | "
                     + (f"[{warn[0]:g}, {warn[1]:g}]" if warn else "") + " |")
    f_lo, f_hi = PLATFORM_FREQUENCY_LIMITS
    b_lo, b_hi = PLATFORM_FREQUENCY_BAND
    t_lo, t_hi = RATED_TSR_LIMITS
    two_pi = 2 * math.pi
    lines += [
        "", "Derived quantities (`fowt_tune.inputs.plausibility`): what the case's fields "
        "imply together. Outside the limits the case is refused with one line naming the "
        "field most likely at fault (and the unit slip that explains the value: rpm for "
        "rad/s, t·m² for kg·m², kN·m/rad for N·m/rad, a diameter for a radius). The limits "
        "scale with the turbine's rated power, rotor radius and hub height.", "",
        "| quantity | refused outside | warning outside | source |", "|---|---|---|---|",
        f"| platform pitch frequency nu_plt = sqrt(K_t / J_t) | {f_lo:g}-{f_hi:g} rad/s "
        f"(periods {two_pi / f_hi:.3g}-{two_pi / f_lo:.3g} s) | {b_lo:g}-{b_hi:g} rad/s "
        f"(periods {two_pi / b_hi:.3g}-{two_pi / b_lo:.3g} s; finding "
        "`unusual_platform_frequency`) | the band: pitch periods of semi-submersibles "
        "(OC4-DeepCwind about 27 s, VolturnUS-S 28 s) and spars (OC3-Hywind about 30 s) "
        "(Robertson et al. 2014, NREL/TP-5000-60601; Allen et al. 2020, "
        "NREL/TP-5000-76773; Jonkman 2010, NREL/TP-500-47535; OC3-Hywind 0.034 Hz); "
        "tension-leg platforms, whose tendons make pitch much stiffer, pitch at a few "
        "seconds. The limits lie 2x (slow) and 8x (fast) beyond that band |",
        f"| rated tip-speed ratio Omega_rated R / V_rated (with a rotor radius) | "
        f"{t_lo:g}-{t_hi:g} | — | the design tip-speed ratios of three-bladed rotors are "
        "7-11 (NREL 5-MW 7.55, DTU 10-MW 7.5, IEA 15-MW 9.0), two-bladed rotors to about "
        "13 (Burton et al., Wind Energy Handbook); 3 and 15 leave a margin either way. "
        "V_rated is `turbine.rated_wind_speed`, or the speed at which a rotor of power "
        f"coefficient {RATED_POWER_COEFFICIENT:g} makes the rated power |",
        f"| rotor inertia J_r against 2 H P_rated / Omega_ref^2 | beyond a factor "
        f"{INERTIA_FACTOR:g} either way | — | the inertia constant H = J_r Omega^2 / (2 P) of "
        f"utility rotors is about {INERTIA_CONSTANT:g} s (NREL 5-MW 6.5 s, DTU 10-MW 8 s, "
        "IEA 15-MW 6.5 s from their reports; 2-9 s in the power-system literature); Omega_ref "
        f"= {REFERENCE_TIP_SPEED:g} m/s / R (rated tip speeds are 75-100 m/s), the rated "
        "rotor speed when the case gives no rotor radius |",
    ]
    lines += ["", "| sensitivity-table column | min | max |", "|---|---|---|"]
    lines += [f"| `{k}` | {lo:g} | {hi:.6g} |" for k, (lo, hi) in TABLE_LIMITS.items()]
    lines += ["", "| option | min | max | unit |", "|---|---|---|---|"]
    lines += [f"| `{k}` | {lo:g} | {hi:g} | {u} |" for k, (lo, hi, u) in OPTION_LIMITS.items()]
    lines += ["", "| resource | limit |", "|---|---|",
              f"| values in one range or list | {MAX_RANGE_VALUES} |",
              f"| operating wind speeds | {MAX_WIND_SPEEDS} |",
              f"| variants of one study | {MAX_VARIANTS} |",
              f"| simulate time steps (duration / dt) | {MAX_TIME_STEPS} |",
              f"| characters in one table cell | {MAX_TABLE_CELL} |",
              f"| bytes of a YAML file (case, study, ROSCO tuning) | {MAX_YAML_BYTES} |",
              f"| bytes read of another input file (DISCON.IN, template; read at most this, "
              f"so /dev/zero or a FIFO is refused) | {MAX_TEXT_BYTES} |",
              f"| values of a YAML file, aliases expanded | {MAX_YAML_NODES} |",
              f"| Cp of a Cp/Ct/Cq file (Betz) | <= {BETZ_LIMIT:.6f} |",
              f"| points of a Cp surface | {MAX_SURFACE_POINTS} |"]
    return "\n".join(lines)
