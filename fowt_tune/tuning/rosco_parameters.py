"""Every DISCON.IN value of a tuning, decided once (issue 15 item 3, issue 11).

One mapping holds what the DISCON.IN will contain: ROSCO 2.10 defaults for features we switch
off (:data:`ROSCO_DEFAULTS`), the toolbox-style values derived from the turbine and the Cp file
(:func:`turbine_parameters`, the one call to swap for a fuller toolbox port), the
floating-feedback filters (:func:`choose_fl_filters`, or the filter designed by the ``coupled``
strategy) and our schedules (:func:`owned_parameters`, signs through
:mod:`fowt_tune.core.convention`). The analysis builds its loop from the same mapping
(:func:`loop_parameters` → :meth:`fowt_tune.core.rosco_loop.LoopSettings.from_discon`) before
any gain is computed, so the schedule, the report and ``check`` see the loop ROSCO will run.
The writer in :mod:`fowt_tune.rosco.writer` only formats and patches.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.convention import to_rosco
from ..core.plant import to_generator
from ..inputs.errors import InputError
from ..readers.discon import DEFAULTS

# --------------------------------------------------------------------------- filters
def fl_filter_response(nu, *, corner_freq, damping, highpass_freq, dt=None):
    """Phase and gain of ROSCO's floating-feedback filter chain on the platform pitch rate.

    ROSCO 2.10 (``Filters.f90``) filters the nacelle rotational acceleration with a
    second-order low-pass ``w^2/(s^2 + 2 zeta w s + w^2)`` (F_FlCornerFreq = [w, zeta]) and a
    first-order high-pass ``s/(s + w_hp)`` (F_FlHighPassFreq), then integrates it to a rate;
    the chain therefore acts on the rate as ``H(s) = LP(s)·HP(s)`` (tower notches, when
    F_TwrTopNotch_N > 0, come on top and are not included here): the floating chain of
    :class:`fowt_tune.core.rosco_loop.LoopSettings`, evaluated at s = jω (or at the Tustin
    map of z = exp(jωT)).

    Parameters
    ----------
    nu : float or array_like
        Frequency of evaluation, e.g. nu_plt. [rad/s]
    corner_freq : float
        Low-pass natural frequency. [rad/s]
    damping : float
        Low-pass damping ratio. [-]
    highpass_freq : float
        High-pass corner frequency. [rad/s]
    dt : float, optional
        Controller time step: evaluate ROSCO's Tustin-discretised filters instead. [s]

    Returns
    -------
    phase : float or numpy.ndarray
        Phase of H at nu (negative = lag). [deg]
    gain : float or numpy.ndarray
        |H| at nu. [-]
    """
    from ..core.rosco_loop import LoopSettings

    nu = np.asarray(nu, float)
    if dt is None:
        s = 1j * nu
    else:
        z = np.exp(1j * nu * dt)
        s = 2.0 / dt * (z - 1.0) / (z + 1.0)
    chain = LoopSettings(F_FlCornerFreq=(float(corner_freq), float(damping)),
                         F_FlHighPassFreq=float(highpass_freq)).floating_chain()
    h = chain.at(s)
    phase, gain = np.degrees(np.angle(h)), np.abs(h)
    if phase.ndim == 0:
        return float(phase), float(gain)
    return phase, gain


def choose_fl_filters(nu_plt, *, ratio=5.0, damping=0.7071):
    """Floating-feedback filters keeping the rate feedback's phase at nu_plt near zero.

    The paper assumes a pure rate feedback; ROSCO's default (low-pass at the platform
    frequency, damping 1) lags about 90° there. We put the low-pass ``ratio`` times above
    nu_plt (it still attenuates the tower and 3P frequencies) and choose the high-pass corner
    so its phase lead cancels the low-pass lag at nu_plt exactly:
    ``w_hp = nu_plt·tan(lag)``, ``lag = atan2(2 zeta r, 1 - r^2)``, ``r = 1/ratio``.

    Parameters
    ----------
    nu_plt : float
        Platform pitch natural frequency. [rad/s]
    ratio : float, optional
        Low-pass natural frequency over nu_plt. [-]
    damping : float, optional
        Low-pass damping ratio. [-]

    Returns
    -------
    dict
        ``F_FlCornerFreq`` ([w, zeta]) [rad/s, -] and ``F_FlHighPassFreq`` [rad/s].
    """
    nu_plt = float(nu_plt)
    if not (nu_plt > 0 and math.isfinite(nu_plt)):
        raise ValueError(f"nu_plt must be a positive frequency, got {nu_plt!r}")
    r = 1.0 / ratio
    lag = math.atan2(2.0 * damping * r, 1.0 - r * r)
    return {"F_FlCornerFreq": (ratio * nu_plt, damping),
            "F_FlHighPassFreq": nu_plt * math.tan(lag)}


# --------------------------------------------------------------------------- turbine defaults
def rosco_turbine_defaults(turbine, cp, options=None, toolbox_options=None) -> dict:
    """ROSCO values the case does not give, derived from the turbine data and the Cp file.

    The one port of ROSCO 2.10.6's toolbox (:mod:`fowt_tune.tuning.rosco_defaults`): with a
    ROSCO tuning YAML exactly the toolbox's values
    (:func:`~fowt_tune.tuning.rosco_defaults.toolbox_parameters`), otherwise the toolbox's
    laws on fowt-tune's rotor model with the rules listed in
    :func:`~fowt_tune.tuning.rosco_defaults.case_parameters`. Computed once per turbine and
    Cp file (cached): batches reuse it.

    Parameters
    ----------
    turbine : object
        ``result.case.turbine`` (SI; see :class:`fowt_tune.inputs.case.Turbine`).
    cp : object
        The rotor performance tables: ``path`` and ``table_size`` (ROSCO's PerfTableSize,
        (number of pitch angles, number of tip-speed ratios)), e.g. the
        :class:`fowt_tune.readers.cp_surface.CpSurface` read with ``strict=True``.
    toolbox_options : dict, optional
        The case's ``rosco_options`` (a ROSCO tuning YAML's controller_params and turbine
        extras): then the values are exactly ROSCO 2.10.6's toolbox's,
        :func:`fowt_tune.tuning.rosco_defaults.toolbox_parameters`.
    options : dict, optional
        The case's ``cp_surface_options`` (``tsr_operational`` [-], ``min_rotor_speed``
        [rad/s]).

    Returns
    -------
    dict
        ROSCO parameter name -> value.

    Raises
    ------
    InputError
        If the turbine lacks rotor_radius or rated power cannot be reached with the Cp table.
    """
    R = turbine.rotor_radius
    if not R:
        raise InputError("turbine.rotor_radius is needed to write DISCON.IN (ROSCO's wind "
                         "speed estimator)", field="turbine.rotor_radius")
    if toolbox_options is not None:
        from .rosco_defaults import toolbox_parameters

        surface = _surface(str(Path(cp.path).resolve()), Path(cp.path).stat().st_mtime_ns)
        try:
            return toolbox_parameters(turbine, surface, toolbox_options)
        except ValueError as exc:
            raise InputError(str(exc), path=cp.path) from None
    options = dict(options or {})
    extra = tuple((n, options.get(n)) for n in ("tsr_operational", "min_rotor_speed"))
    key = (str(Path(cp.path).resolve()), Path(cp.path).stat().st_mtime_ns, cp.table_size,
           float(R), float(turbine.air_density), float(turbine.gearbox_ratio),
           float(turbine.rotor_inertia), float(turbine.generator_efficiency),
           float(turbine.rated_rotor_speed), float(turbine.rated_power),
           float(turbine.min_pitch), turbine.max_pitch_rate, turbine.max_torque_rate,
           turbine.rated_wind_speed, extra)
    return dict(_turbine_defaults(key))


@functools.lru_cache(maxsize=64)
def _turbine_defaults(key) -> dict:
    from ..readers.cp_surface import read_cp_surface
    from .rosco_defaults import case_parameters

    (path, _, table_size, R, rho, Ng, J, eta, om_r, P, fine, max_pitch_rate, max_torque_rate,
     rated_wind_speed, extra) = key
    try:
        return case_parameters(read_cp_surface(path), table_size, rotor_radius=R,
                               air_density=rho, gearbox_ratio=Ng, rotor_inertia=J,
                               generator_efficiency=eta, rated_rotor_speed=om_r,
                               rated_power=P, min_pitch=fine, max_pitch_rate=max_pitch_rate,
                               max_torque_rate=max_torque_rate,
                               rated_wind_speed=rated_wind_speed, **dict(extra))
    except ValueError as exc:
        raise InputError(str(exc), path=path) from None


#: ROSCO 2.10 values for everything we neither tune nor derive (features switched off, or
#: ROSCO toolbox/schema defaults): the ``default`` column of the parameter table.
ROSCO_DEFAULTS = DEFAULTS


# --------------------------------------------------------------------------- our schedules
def result_columns(result) -> dict:
    """The per-point columns of a tuning result, name -> array.

    Parameters
    ----------
    result : TuningResult
        Its ``columns`` (a dict) or ``frame`` (a DataFrame).

    Returns
    -------
    mapping
    """
    columns = getattr(result, "columns", None)
    return columns if isinstance(columns, dict) else result.frame


def _column(frame, name):
    return np.asarray(frame[name], float)


def owned_parameters(result) -> dict:
    """The DISCON.IN values fowt-tune owns, computed from a tuning result.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        Uses ``result.frame`` columns wind_speed [m/s], pitch [rad], above_rated, k_P [s],
        k_I [-], k_beta [s], k_tau_g [N·m·s/rad, HSS], nu_plt [rad/s].

    Returns
    -------
    dict
        PC_GS_* (above-rated rows, by wind speed), Fl_Mode/Fl_n/Fl_Kp/Fl_U (all rows with a
        finite k_beta, sorted by wind speed), F_FlCornerFreq/F_FlHighPassFreq
        (:func:`choose_fl_filters` at the mean nu_plt) and FT_TauG_n/FT_TauG_U/FT_TauG_Kp.

    Raises
    ------
    InputError
        If there is no above-rated point, a gain is not finite, PC_GS_angles are not strictly
        increasing, or two points share a wind speed.
    """
    f = result_columns(result)
    above = np.asarray(f["above_rated"], bool)
    if not above.any():
        raise InputError("no above-rated operating point: ROSCO's pitch gain schedule "
                         "(PC_GS_*) needs at least one")
    u = _column(f, "wind_speed")
    from .below_rated import apply_below_rated_policy

    control = getattr(getattr(result, "case", None), "control", None)
    k_beta = apply_below_rated_policy(u, _column(f, "k_beta"), above,
                                      getattr(control, "below_rated_k_beta", "formula"),
                                      getattr(control, "below_rated_k_beta_zero_at", None))
    kP, kI, kb = to_rosco(_column(f, "k_P"), _column(f, "k_I"), k_beta)
    pitch = _column(f, "pitch")
    idx = np.where(above)[0]
    idx = idx[np.argsort(u[idx], kind="stable")]
    bad = [u[i] for i in idx if not (np.isfinite(kP[i]) and np.isfinite(kI[i])
                                     and np.isfinite(pitch[i]))]
    if bad:
        raise InputError(f"pitch gains or pitch not finite at above-rated wind speeds {bad} m/s")
    angles = pitch[idx]
    if np.any(np.diff(angles) <= 0):
        raise InputError("steady pitch is not strictly increasing with wind speed over the "
                         "above-rated points; ROSCO schedules its gains on pitch "
                         "(PC_GS_angles must be increasing)")
    fl = np.where(np.isfinite(kb))[0]
    fl = fl[np.argsort(u[fl], kind="stable")]
    if len(fl) == 0:
        raise InputError("k_beta is not finite at any operating point")
    if np.any(np.diff(u[fl]) <= 0):
        raise InputError("two operating points share a wind speed; ROSCO's Fl_U must be "
                         "strictly increasing")
    nu = _column(f, "nu_plt")
    nu_rows = nu[above] if np.isfinite(nu[above]).any() else nu
    nu_design = float(np.nanmean(nu_rows))
    ours = {"PC_GS_n": len(idx), "PC_GS_angles": tuple(angles), "PC_GS_KP": tuple(kP[idx]),
            "PC_GS_KI": tuple(kI[idx]), "PC_GS_KD": tuple(np.zeros(len(idx))),
            "PC_GS_TF": tuple(np.zeros(len(idx))),
            "Fl_Mode": 2, "Fl_n": len(fl), "Fl_Kp": tuple(kb[fl] + 0.0), "Fl_U": tuple(u[fl])}
    decided = getattr(result, "discon", None) or {}
    if "F_FlCornerFreq" in decided:
        ours.update({"F_FlCornerFreq": tuple(decided["F_FlCornerFreq"]),
                     "F_FlHighPassFreq": decided["F_FlHighPassFreq"]})
    else:
        ours.update(choose_fl_filters(nu_design))
    ktg = _column(f, "k_tau_g") if "k_tau_g" in f else np.zeros(len(u))
    tg = np.where(np.isfinite(ktg))[0]
    tg = tg[np.argsort(u[tg], kind="stable")]
    ours.update({"FT_TauG_n": len(tg), "FT_TauG_U": tuple(u[tg]),
                 "FT_TauG_Kp": tuple(ktg[tg])})
    return ours


# --------------------------------------------------------------------------- one mapping
@dataclass(frozen=True)
class _PerfTable:
    path: Path
    table_size: tuple


def turbine_parameters(case) -> dict:
    """The toolbox-style DISCON values the case does not give (the one call to swap).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        Uses ``turbine``, ``cp_surface_options`` and ``performance_file``.

    Returns
    -------
    dict
        ROSCO parameter name -> value (SI; :func:`rosco_turbine_defaults`). Without a
        performance file only the turbine-data rules that shape the loop (F_LPF*,
        PC_RefSpd, VS_RtPwr, VS_GenEff).
    """
    t = case.turbine
    perf = getattr(case, "performance_file", None)
    if perf is None or not Path(perf).is_file() or not t.rotor_radius:
        # (the writer reports what the full file lacks; the loop needs only these)
        om = to_generator(float(t.rated_rotor_speed), float(t.gearbox_ratio), "speed")
        return {"F_LPFType": 1, "F_LPFCornerFreq": 2.0 * float(t.rated_rotor_speed),
                "F_LPFDamping": 0.7, "PC_RefSpd": om, "VS_RefSpd": om,
                "VS_RtPwr": float(t.rated_power),
                "VS_GenEff": 100.0 * float(t.generator_efficiency)}
    surface = _surface(str(Path(perf).resolve()), Path(perf).stat().st_mtime_ns)
    table = _PerfTable(Path(perf), (len(surface.pitch), len(surface.tsr)))
    return {k: v for k, v in rosco_turbine_defaults(
        t, table, case.cp_surface_options, case.rosco_options).items()
        if not k.startswith("_")}


@functools.lru_cache(maxsize=16)
def _surface(path, mtime):
    from ..readers.cp_surface import read_cp_surface

    return read_cp_surface(path)


def design_nu_plt(nu_plt, above) -> float:
    """The platform frequency the default floating-feedback filter is placed at.

    Parameters
    ----------
    nu_plt : array_like
        sqrt(K_t/J_t) per operating point. [rad/s]
    above : array_like of bool
        Pitch-controlled rows.

    Returns
    -------
    float
        Mean over the above-rated rows (all rows when none is finite there). [rad/s]
    """
    nu = np.asarray(nu_plt, float)
    above = np.asarray(above, bool)
    rows = nu[above] if np.isfinite(nu[above]).any() else nu
    return float(np.nanmean(rows))


#: Parameters fowt-tune owns: the only ones replaced in a ``--template`` DISCON.IN.
OWNED_PARAMETERS = ("F_FlCornerFreq", "F_FlHighPassFreq", "PC_GS_n", "PC_GS_angles",
                    "PC_GS_KP", "PC_GS_KI", "PC_GS_KD", "PC_GS_TF", "Fl_Mode", "Fl_n", "Fl_Kp",
                    "Fl_U")


def loop_parameters(case, nu_plt, above, fl_filters=None, template=None) -> dict:
    """The DISCON values the analysis needs, decided before any gain is computed.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    nu_plt : array_like
        Platform frequency per operating point. [rad/s]
    above : array_like of bool
        Pitch-controlled rows.
    fl_filters : dict, optional
        ``F_FlCornerFreq`` ([w, zeta]) and ``F_FlHighPassFreq`` [rad/s] to use instead of
        :func:`choose_fl_filters` (the ``coupled`` design's filter).
    template : mapping, optional
        The values of a DISCON.IN our owned parameters will be patched into (ROSCO names):
        every parameter but :data:`OWNED_PARAMETERS` is the template's, so the loop analysed
        and designed for is the template's (its speed filter, notches, actuator, torque law).

    Returns
    -------
    dict
        :data:`ROSCO_DEFAULTS`, :func:`turbine_parameters` (or the template's) and the
        floating-feedback filters: everything but the gain schedules, as the written file
        will hold it.
    """
    values = dict(ROSCO_DEFAULTS)
    values.update(turbine_parameters(case))
    if template is not None:
        values.update({k: v for k, v in template.items()
                       if k not in OWNED_PARAMETERS and v is not None})
    values.update(fl_filters if fl_filters is not None
                  else choose_fl_filters(design_nu_plt(nu_plt, above)))
    return values


def loop_settings(values):
    """The loop model of a DISCON mapping (:meth:`LoopSettings.from_discon`).

    Parameters
    ----------
    values : mapping
        DISCON values by ROSCO name.

    Returns
    -------
    fowt_tune.core.rosco_loop.LoopSettings
    """
    from ..core.rosco_loop import LoopSettings

    return LoopSettings.from_discon(values)


def rosco_parameters(result, *, perf_file=None, perf_name=None, ours=None) -> dict:
    """EVERY DISCON.IN value of a tuning result, as one mapping (ROSCO names, ROSCO signs).

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        Its case (``turbine``, ``cp_surface_options``, ``rosco_options``,
        ``performance_file``), its ``discon`` (the values the analysis used) and its
        schedules.
    perf_file : str or Path, optional
        The rotor performance (Cp/Ct/Cq) file, read as ROSCO reads it (PerfTableSize and
        :func:`rosco_turbine_defaults`); default the case's ``performance_file``.
    perf_name : str, optional
        The PerfFileName to write (:func:`fowt_tune.rosco.writer.perf_file_name`); default
        ``perf_file`` as given.
    ours : dict, optional
        :func:`owned_parameters` of ``result`` when the caller has it already.

    Returns
    -------
    dict
        :data:`ROSCO_DEFAULTS`, updated with :func:`rosco_turbine_defaults`, the values the
        analysis used (``result.discon``: its filters, a template's values) and
        :func:`owned_parameters` (gain schedules, floating-feedback filters, FT_TauG_*), and
        PerfFileName.

    Raises
    ------
    InputError
        A missing or unsuitable Cp file, turbine data or schedules.
    """
    case = result.case
    perf_file = getattr(case, "performance_file", None) if perf_file is None else perf_file
    if perf_file is None:
        raise InputError("the case names no ROSCO performance file (performance_file)")
    cp = _strict_surface(str(Path(perf_file).resolve()), _mtime(perf_file))
    ours = owned_parameters(result) if ours is None else ours
    derived = rosco_turbine_defaults(case.turbine, cp, getattr(case, "cp_surface_options", None),
                                     getattr(case, "rosco_options", None))
    values = dict(ROSCO_DEFAULTS)
    values.update({k: v for k, v in derived.items() if not k.startswith("_")})
    values.update({k: v for k, v in (getattr(result, "discon", None) or {}).items()
                   if not k.startswith("_")})
    values.update(ours)
    values["PerfFileName"] = str(perf_file) if perf_name is None else perf_name
    return values


def _mtime(path):
    try:
        return Path(path).stat().st_mtime_ns
    except OSError:
        return None  # read_cp_surface reports the missing file


@functools.lru_cache(maxsize=16)
def _strict_surface(path, mtime):
    """The Cp file read as ROSCO reads it, once per file version (a batch writes many
    DISCON.IN from one Cp file)."""
    from ..readers.cp_surface import read_cp_surface

    return read_cp_surface(path, strict=True)
