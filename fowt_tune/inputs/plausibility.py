"""Plausibility of what a case's fields imply together (docs/limits.md, "Derived quantities").

Each field of a case can be inside its own range while the turbine they describe together
is impossible: a platform pitch inertia in t·m² gives a 1-s pitch period, a rated rotor
speed in rpm a tip-speed ratio of 85. :func:`check_derived` refuses such a case with one
line that names the field most likely at fault and, where a unit slip explains the value, the
slip. The limits scale with the turbine (its rated power, rotor radius and hub height), so
they hold from research rotors to 20-MW designs; their values are in
:mod:`fowt_tune.inputs.limits`.

:func:`platform_frequency_warning` names a platform outside the band of semi-submersibles
and spars (a tension-leg platform, or an input slip that is still inside the limits).
"""

from __future__ import annotations

import math

from ..findings import finding
from .errors import InputError
from .limits import (INERTIA_CONSTANT, INERTIA_FACTOR, PLATFORM_FREQUENCY_BAND,
                     PLATFORM_FREQUENCY_LIMITS, RATED_POWER_COEFFICIENT, RATED_THRUST_COEFFICIENT,
                     RATED_TSR_LIMITS, REFERENCE_TIP_SPEED)

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
#: Mean platform pitch at rated thrust of the reference stiffness (blame heuristic only). [rad]
_REFERENCE_MEAN_PITCH = 0.1


def rated_wind(turbine) -> tuple:
    """The rated wind speed and where it comes from.

    Parameters
    ----------
    turbine : fowt_tune.inputs.case.Turbine

    Returns
    -------
    speed : float or None
        ``turbine.rated_wind_speed`` if given, else the speed at which a rotor of radius R
        with power coefficient :data:`~fowt_tune.inputs.limits.RATED_POWER_COEFFICIENT`
        makes the rated power, ``(2 P / (eta rho pi R^2 C_P))^(1/3)``; None without a rotor
        radius. [m/s]
    source : str
        For messages: ``"rated_wind_speed"`` or ``"estimated from rated_power and
        rotor_radius"``.
    """
    if turbine.rated_wind_speed is not None:
        return float(turbine.rated_wind_speed), "turbine.rated_wind_speed"
    if turbine.rotor_radius is None:
        return None, ""
    area = math.pi * turbine.rotor_radius ** 2
    power = turbine.rated_power / turbine.generator_efficiency
    speed = (2.0 * power / (turbine.air_density * area * RATED_POWER_COEFFICIENT)) ** (1 / 3)
    return speed, "estimated from rated_power and rotor_radius"


def _reference_speed(turbine) -> tuple:
    """Rotor speed of the inertia check: v_tip / R with a rotor radius, else rated. [rad/s]"""
    if turbine.rotor_radius is not None:
        return REFERENCE_TIP_SPEED / turbine.rotor_radius, (
            f"rotor_radius = {turbine.rotor_radius:g} m and rated_power = "
            f"{turbine.rated_power:g} W")
    return turbine.rated_rotor_speed, (f"rated_rotor_speed = {turbine.rated_rotor_speed:g} "
                                       f"rad/s and rated_power = {turbine.rated_power:g} W")


def expected_rotor_inertia(turbine) -> float:
    """The rotor inertia a turbine of this size has: ``2 H P / Omega^2`` [kg·m²].

    H is :data:`~fowt_tune.inputs.limits.INERTIA_CONSTANT` and Omega the rotor speed at a
    tip speed of :data:`~fowt_tune.inputs.limits.REFERENCE_TIP_SPEED` (the rated rotor
    speed without a rotor radius).

    Parameters
    ----------
    turbine : fowt_tune.inputs.case.Turbine

    Returns
    -------
    float
    """
    omega, _ = _reference_speed(turbine)
    return 2.0 * INERTIA_CONSTANT * turbine.rated_power / omega ** 2


def _check_tip_speed_ratio(turbine, path):
    speed, source = rated_wind(turbine)
    if speed is None:
        return
    lo, hi = RATED_TSR_LIMITS
    tsr = turbine.rated_rotor_speed * turbine.rotor_radius / speed
    if lo <= tsr <= hi:
        return
    omega = turbine.rated_rotor_speed
    given = (f"turbine.rated_rotor_speed = {omega:g} rad/s, rotor_radius = "
             f"{turbine.rotor_radius:g} m, rated wind {speed:.4g} m/s ({source})")
    if lo <= tsr * RPM <= hi:
        raise InputError(f"rated_rotor_speed = {omega:g} looks like rpm, not rad/s: it gives "
                         f"a rated tip-speed ratio of {tsr:.3g} ({given}), outside "
                         f"{lo:g}-{hi:g}; {omega:g} rpm = {omega * RPM:.5g} rad/s",
                         path=path, field="turbine.rated_rotor_speed")
    # a diameter: half the tip-speed ratio is plausible and the rotor inertia fits R / 2
    # better than R (the inertia check scales with R^2)
    if lo <= tsr / 2 <= hi and abs(math.log(4 * _inertia_ratio(turbine))) < abs(
            math.log(_inertia_ratio(turbine))):
        hint = (f"; rotor_radius = {turbine.rotor_radius:g} m looks like the diameter "
                "(R = D / 2)")
        field = "turbine.rotor_radius"
    else:
        hint = "; rated_rotor_speed is in rad/s (LSS), rotor_radius in m"
        field = "turbine.rated_rotor_speed"
    raise InputError(f"the rated tip-speed ratio Omega R / V = {tsr:.3g} ({given}) is outside "
                     f"{lo:g}-{hi:g}{hint}", path=path, field=field)


def _inertia_ratio(turbine) -> float:
    """The rotor inertia over :func:`expected_rotor_inertia`. [-]"""
    return turbine.rotor_inertia / expected_rotor_inertia(turbine)


def _check_rotor_inertia(turbine, path):
    expected = expected_rotor_inertia(turbine)
    ratio = turbine.rotor_inertia / expected
    if 1.0 / INERTIA_FACTOR <= ratio <= INERTIA_FACTOR:
        return
    _, basis = _reference_speed(turbine)
    hints = []
    if turbine.rotor_radius is None and (1.0 / INERTIA_FACTOR <= ratio * RPM ** 2
                                         <= INERTIA_FACTOR):
        raise InputError(
            f"rated_rotor_speed = {turbine.rated_rotor_speed:g} looks like rpm, not rad/s: "
            f"with it the rotor inertia {turbine.rotor_inertia:g} kg·m² is {ratio:.3g} times "
            f"what a rotor of rated_power = {turbine.rated_power:g} W has; "
            f"{turbine.rated_rotor_speed:g} rpm = {turbine.rated_rotor_speed * RPM:.5g} rad/s",
            path=path, field="turbine.rated_rotor_speed")
    if 1.0 / INERTIA_FACTOR <= ratio * 1e3 <= INERTIA_FACTOR:
        hints.append("1000 times too small: t·m² given as kg·m²?")
    elif 1.0 / INERTIA_FACTOR <= ratio / 1e3 <= INERTIA_FACTOR:
        hints.append("1000 times too large")
    n_g = turbine.gearbox_ratio
    if n_g > 1 and 1.0 / INERTIA_FACTOR <= ratio * n_g ** 2 <= INERTIA_FACTOR:
        hints.append(f"gearbox_ratio^2 = {n_g ** 2:g} times too small: an inertia referred to "
                     "the generator (HSS) shaft? rotor_inertia is about the rotor (LSS) shaft")
    hint = f" ({'; '.join(hints)})" if hints else ""
    raise InputError(
        f"rotor_inertia = {turbine.rotor_inertia:g} kg·m² is {ratio:.3g} times the "
        f"{expected:.3g} kg·m² a rotor of {basis} has (2 H P / Omega^2 with an inertia "
        f"constant H = {INERTIA_CONSTANT:g} s); accepted within a factor {INERTIA_FACTOR:g}"
        f"{hint}", path=path, field="turbine.rotor_inertia")


def _blamed_platform_field(turbine, platform, nu):
    """The platform field most likely at fault for an impossible nu_plt: the one farther
    (in ratio) from what this turbine's rated thrust implies, or, without a rotor radius,
    the inertia for a fast platform and the stiffness for a slow one."""
    speed, _ = rated_wind(turbine)
    if speed is None:
        return "pitch_inertia" if nu > PLATFORM_FREQUENCY_LIMITS[1] else "pitch_stiffness"
    thrust = (0.5 * turbine.air_density * math.pi * turbine.rotor_radius ** 2 * speed ** 2
              * RATED_THRUST_COEFFICIENT)
    stiffness = thrust * turbine.hub_height / _REFERENCE_MEAN_PITCH
    inertia = stiffness / (PLATFORM_FREQUENCY_BAND[0] * PLATFORM_FREQUENCY_BAND[1])
    off_k = abs(math.log(platform.pitch_stiffness / stiffness))
    off_j = abs(math.log(platform.pitch_inertia / inertia))
    return "pitch_inertia" if off_j >= off_k else "pitch_stiffness"


def _check_platform_frequency(turbine, platform, path):
    lo, hi = PLATFORM_FREQUENCY_LIMITS
    nu = math.sqrt(platform.pitch_stiffness / platform.pitch_inertia)
    if lo <= nu <= hi:
        return
    field = _blamed_platform_field(turbine, platform, nu)
    value = getattr(platform, field)
    unit = "kg·m²" if field == "pitch_inertia" else "N·m/rad"
    band_lo, band_hi = PLATFORM_FREQUENCY_BAND
    slips = {"pitch_inertia": ((1e3, "1000 times too small (t·m² given as kg·m²?)"),
                               (1e-3, "1000 times too large")),
             "pitch_stiffness": ((1e3, "1000 times too small (kN·m/rad given as N·m/rad?)"),
                                 (1e-3, "1000 times too large"),
                                 (180 / math.pi, "like N·m/deg, not N·m/rad"))}
    hint = ""
    for factor, text in slips[field]:
        # the value times factor: nu_plt scales with sqrt(K) and 1 / sqrt(J)
        fixed = nu * math.sqrt(factor) ** (1 if field == "pitch_stiffness" else -1)
        if band_lo <= fixed <= band_hi:
            hint = f"; {value:g} {unit} looks {text}: fixed, nu_plt = {fixed:.3g} rad/s"
            break
    raise InputError(
        f"nu_plt = sqrt(pitch_stiffness / pitch_inertia) = {nu:.3g} rad/s (pitch period "
        f"{2 * math.pi / nu:.3g} s) from pitch_inertia = {platform.pitch_inertia:g} kg·m² and "
        f"pitch_stiffness = {platform.pitch_stiffness:g} N·m/rad is outside {lo:g}-{hi:g} "
        f"rad/s{hint}", path=path, field=f"platform.{field}")


def check_derived(turbine, platform, path=None):
    """Refuse a turbine and platform whose fields are each in range but impossible together.

    In this order (a rated rotor speed in rpm is named before the inertia it makes look
    wrong): the rated tip-speed ratio (with a rotor radius), the rotor inertia against the
    rotor radius (or rated rotor speed) and rated power, the platform pitch frequency.

    Parameters
    ----------
    turbine : fowt_tune.inputs.case.Turbine
    platform : fowt_tune.inputs.case.Platform
    path : Path, optional
        The case file, for the message.

    Raises
    ------
    InputError
        One line naming the field most likely at fault, the value it implies and the limit.
    """
    if turbine.rotor_radius is not None:
        _check_tip_speed_ratio(turbine, path)
    _check_rotor_inertia(turbine, path)
    _check_platform_frequency(turbine, platform, path)


def platform_frequency_warning(platform) -> str | None:
    """The warning for a platform pitch frequency outside the band of semi-submersibles and
    spars, or None inside it.

    Parameters
    ----------
    platform : fowt_tune.inputs.case.Platform

    Returns
    -------
    str or None
    """
    lo, hi = PLATFORM_FREQUENCY_BAND
    nu = math.sqrt(platform.pitch_stiffness / platform.pitch_inertia)
    if lo <= nu <= hi:
        return None
    return (f"nu_plt = {nu:.3g} rad/s (pitch period {2 * math.pi / nu:.3g} s) is outside the "
            f"{lo:g}-{hi:g} rad/s ({2 * math.pi / hi:.3g}-{2 * math.pi / lo:.3g} s) of "
            "semi-submersibles and spars, the platforms fowt-tune's floating feedback is "
            "designed for; a tension-leg platform pitches much stiffer (periods of a few "
            "seconds). Unless this is one, check platform.pitch_inertia [kg·m²] and "
            "pitch_stiffness [N·m/rad]")


def platform_findings(platform) -> list:
    """The ``unusual_platform_frequency`` warning of :func:`platform_frequency_warning` as a
    finding (the gate of schedule, check --case and batch reports it), or nothing.

    Parameters
    ----------
    platform : fowt_tune.inputs.case.Platform

    Returns
    -------
    list of fowt_tune.findings.Finding
    """
    text = platform_frequency_warning(platform)
    return [] if text is None else [finding("unusual_platform_frequency", text)]
