"""The closed loop that a DISCON.IN really flies: its gains read back and analysed on a case.

ROSCO interpolates PC_GS_KP/KI linearly in blade pitch and Fl_Kp linearly in its wind-speed
estimate, holding the end values outside the tables; the same is done here at each of the
case's above-rated operating points, then the gains (converted back to our convention by
:func:`fowt_tune.core.convention.from_rosco`) go through the same analysis as
``fowt-tune schedule``.
"""

from __future__ import annotations

import re

import numpy as np

from ..inputs.case import TARGET_STRATEGIES
from ..inputs.errors import InputError
from .header import parse_header_schedule, target_per_point, unwrap_comments


def _array(disc, name, path):
    value = disc.get(name)
    if value is None:
        raise InputError(f"{name} is missing or unreadable", path=path, field=name)
    return np.atleast_1d(np.asarray(value, float))


def file_gains(disc, points, hub_height, path=None):
    """Our gains at each operating point as ROSCO applies the file's schedules.

    :func:`fowt_tune.core.rosco_loop.gains_from_discon` (Fl_Mode as ROSCO 2.10 runs it)
    after checking that the schedules can be read; k_tau_g is the file's FT_TauG schedule
    (the paper's torque compensation, which ROSCO does not run: for the ``*_ideal`` loop).

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
    points : fowt_tune.inputs.table.OperatingPoints
    hub_height : array_like
        h_t, the rotor height above the platform pitch axis (Fl_Mode 1). [m]
    path : Path, optional
        The DISCON file, for messages.

    Returns
    -------
    fowt_tune.core.model.Gains
        k_P [s], k_I [-], k_beta [s], k_tau_g [N·m·s/rad] per point.
    """
    from ..core.model import Gains
    from ..core.rosco_loop import floating_mode, gains_from_discon

    for name in ("PC_GS_angles", "PC_GS_KP", "PC_GS_KI"):
        _array(disc, name, path)
    if floating_mode(disc) in (1, 2):
        _array(disc, "Fl_Kp", path)
    k_P, k_I, k_beta = gains_from_discon(disc, points.pitch, points.wind_speed, hub_height)
    if disc.get("FT_TauG_Kp") is not None and disc.get("FT_TauG_U") is not None:
        k_tau_g = np.interp(points.wind_speed, _array(disc, "FT_TauG_U", path),
                            _array(disc, "FT_TauG_Kp", path))
    else:
        k_tau_g = np.zeros(len(points))
    return Gains(k_P=k_P, k_I=k_I, k_beta=k_beta, k_tau_g=k_tau_g)


_STRATEGY = re.compile(r"^!\s+-\s+strategy:.*?k_beta_strategy=(\S+)\s+zeta_plt=(\S+)")


def declared_target(disc):
    """The zeta_plt target a fowt-tune DISCON.IN declares in its header, if any.

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile

    Returns
    -------
    float, list, dict or None
        The header's ``zeta_plt=`` (:mod:`fowt_tune.rosco.header`) when its
        ``k_beta_strategy=`` aims at it (zeta, coupled, recommended); None otherwise (no check against a
        target). [-]
    """
    m = _strategy_line(disc)
    if m is None or m.group(1) not in TARGET_STRATEGIES:
        return None
    return parse_header_schedule(m.group(2))


def _strategy_line(disc):
    """The match of the header's ``k_beta_strategy=`` line (strategy, zeta_plt), or None."""
    for text in unwrap_comments(disc.lines):
        m = _STRATEGY.match(text)
        if m:
            return m
    return None


def verify_discon(disc, case, points=None, path=None, *, inputs=None, index=0,
                  as_frame=True):
    """Closed-loop stability and NMPZ of a DISCON file's gains on a case.

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
    case : fowt_tune.inputs.case.Case
    points : OperatingPoints, optional
        Defaults to the case's sensitivity source.
    path : Path, optional
        The DISCON file, for messages.
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
        Already built inputs of the case (batch passes its chunk's).
    index : int
        Variant of ``inputs``.
    as_frame : bool
        Return the table as a pandas DataFrame; False gives a dict of numpy arrays (same
        columns and rows) and keeps pandas out of the command.

    Returns
    -------
    frame : pandas.DataFrame or dict of str -> numpy.ndarray
        One row per above-rated operating point: wind_speed, pitch, gains, stable,
        zeta_plt_coupled, zeta_plt_target (the file's declared target or NaN),
        zeta_rot_coupled, phi_nmpz, omega_nmpz, ...
    findings : list of fowt_tune.findings.Finding
        :func:`fowt_tune.tuning.schedule.diagnose` of the loop the file flies: the same
        codes ``fowt-tune schedule`` reports.
        The loop is the one the file makes ROSCO run
        (:meth:`~fowt_tune.core.rosco_loop.LoopSettings.from_discon` of its values); the
        paper's unfiltered loop is in the ``*_ideal`` columns.
    """
    from ..tuning.inputs import analysis_inputs

    if inputs is None:
        inputs = analysis_inputs(case, points=points)
        index = 0
    out = verify_discons([disc], [case], inputs, [index], paths=[path], as_frame=as_frame)[0]
    if isinstance(out, InputError):
        raise out
    return out


def verify_discons(discs, cases, inputs, indices, *, paths=None, as_frame=False) -> list:
    """:func:`verify_discon` of many files, each on its variant of one analysis: the loops
    of the files that fly the same loop are analysed in one batched call (variants ×
    operating points), the findings per file.

    Parameters
    ----------
    discs : list of fowt_tune.readers.discon.DisconFile
    cases : list of fowt_tune.inputs.case.Case
        Each file's case.
    inputs : fowt_tune.tuning.inputs.AnalysisInputs
        The analysis the cases are variants of.
    indices : list of int
        Each file's variant of ``inputs``.
    paths : list of Path, optional
        The files, for messages.
    as_frame : bool
        As :func:`verify_discon`.

    Returns
    -------
    list
        Per file, :func:`verify_discon`'s (table, findings), or the InputError its gains
        raised (unreadable schedules).
    """
    from ..core import laws
    from ..core.model import Gains
    from ..core.rosco_loop import LoopSettings
    from ..tuning.schedule import closed_loop_analysis, diagnose

    paths = list(paths) if paths is not None else [None] * len(discs)
    out = [None] * len(discs)
    read, groups = {}, {}
    for k, (disc, case, index, path) in enumerate(zip(discs, cases, indices, paths)):
        points = inputs.points[index]
        try:
            gains = file_gains(disc, points, inputs.plant.take(index).h_t, path)
        except InputError as exc:
            out[k] = exc
            continue
        gen_speed = np.asarray(points.rotor_speed, float) * float(case.turbine.gearbox_ratio)
        read[k] = (gains, gen_speed)
        # the loop the file makes ROSCO run: its own filters, actuator and torque law
        groups.setdefault(LoopSettings.from_discon(disc), []).append(k)
    analysed = {}
    for settings, members in groups.items():
        plant = inputs.plant.take(np.asarray([indices[k] for k in members]))
        gains = Gains(**{name: np.stack([np.asarray(getattr(read[k][0], name), float)
                                         for k in members])
                         for name in ("k_P", "k_I", "k_beta", "k_tau_g")})
        columns = closed_loop_analysis(plant, gains, intervals=False, settings=settings,
                                       gen_speed=np.stack([read[k][1] for k in members]))
        for row, k in enumerate(members):
            analysed[k] = {name: np.broadcast_to(v, plant.shape)[row]
                           for name, v in columns.items()}
    full_order = _full_order(discs, cases, inputs, indices, analysed)
    for k, columns in analysed.items():
        disc, case, index, gains = discs[k], cases[k], indices[k], read[k][0]
        points, above, plant = inputs.points[index], inputs.above[index], inputs.plant.take(index)
        target = declared_target(disc)
        columns["zeta_plt_target"] = target_per_point(target, points.wind_speed)
        rated = _of_variant(inputs.controls["rated_generator_torque"], inputs.shape, index)
        amplitude = _of_variant(inputs.controls["pitch_amplitude"], inputs.shape, index)
        columns["torque_comp_fraction"] = laws.torque_compensation_fraction(
            gains.k_tau_g, plant, rated, amplitude)
        full = {"wind_speed": points.wind_speed, "pitch": points.pitch,
                "above_rated": np.asarray(above, bool), **columns}
        declared = _strategy_line(disc)
        findings = diagnose(full, case, points, inputs.row("nu_rot", index),
                            designed_by="" if declared is None else declared.group(1))
        if k in full_order:
            # the analysis of record where the case has a full-order plant model
            from ..tuning.full_order import FULL_ORDER_COLUMNS, full_order_findings

            findings += full_order_findings(full_order[k], case, points.wind_speed)
            full.update((name, full_order[k][name]) for name in FULL_ORDER_COLUMNS)
        rows = np.asarray(above, bool)
        table = {name: np.broadcast_to(np.asarray(v), rows.shape)[rows]
                 for name, v in full.items()}
        if as_frame:
            import pandas as pd

            table = pd.DataFrame(table)
        out[k] = (table, findings)
    return out


def _full_order(discs, cases, inputs, indices, analysed) -> dict:
    """{file: its :func:`fowt_tune.tuning.full_order.full_order_columns`} of the analysed
    files whose case has a full-order plant model, the files of one plant, site and
    operating points in one batched call."""
    from ..tuning.full_order import full_order_columns, has_full_order

    groups = {}
    for k in analysed:
        case = cases[k]
        if not has_full_order(case):
            continue
        points, above = inputs.points[indices[k]], np.asarray(inputs.above[indices[k]], bool)
        key = (str(case.plant_model), repr(case.site), case.turbine.hub_height,
               case.turbine.rotor_radius, np.asarray(points.wind_speed, float).tobytes(),
               above.tobytes())
        groups.setdefault(key, []).append(k)
    out = {}
    for members in groups.values():
        k0 = members[0]
        columns = full_order_columns([discs[k] for k in members], cases[k0],
                                     inputs.points[indices[k0]].wind_speed,
                                     inputs.above[indices[k0]])
        out.update(zip(members, columns))
    return out


def _of_variant(value, shape, index):
    value = np.asarray(value, float)
    if value.ndim == 0:
        return value
    if value.shape[0] == shape[0] and value.ndim == 1:
        return value[index]
    return np.broadcast_to(value, shape)[index]


def gate(disc, case, *, cp_file=None, inputs=None, index=0, path=None, staged=None,
         as_frame=True):
    """All findings about a DISCON file flown on a case: the one gate of schedule, check
    --case and batch.

    Parameters
    ----------
    disc : fowt_tune.readers.discon.DisconFile
        The file (read or parsed from the text about to be written).
    case : fowt_tune.inputs.case.Case
    cp_file : Path, optional
        A rotor performance file PerfTableSize must also agree with.
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
        Already built inputs of the case.
    index : int
        Variant of ``inputs``.
    path : Path, optional
        The file, for messages.
    staged : dict of Path -> Path, optional
        Files the same command is about to write (see :func:`fowt_tune.rosco.check.check_disc`).
    as_frame : bool
        As :func:`verify_discon`.

    Returns
    -------
    frame : pandas.DataFrame or dict of str -> numpy.ndarray
        :func:`verify_discon`'s table (None if the gains cannot be read).
    findings : list of fowt_tune.findings.Finding
        The file's findings (:func:`fowt_tune.rosco.check.check_disc`) and, when its gains
        are readable, the loop's; a loop code the file check already gave is not repeated.
    """
    if inputs is None:
        from ..tuning.inputs import analysis_inputs

        try:
            inputs, index = analysis_inputs(case), 0
        except InputError:
            from .check import check_disc

            from ..inputs.plausibility import platform_findings

            findings = check_disc(disc, cp_file=cp_file, staged=staged) + platform_findings(
                case.platform)
            if any(f.severity == "error" and f.name in _GAIN_NAMES for f in findings):
                return None, findings  # unreadable gains: the file's errors say why
            raise
    out = gates([disc], [case], inputs=inputs, indices=[index], paths=[path], staged=[staged],
                cp_file=cp_file, as_frame=as_frame)[0]
    if isinstance(out, InputError):
        raise out
    return out


def gates(discs, cases, *, inputs, indices, paths=None, staged=None, cp_file=None,
          as_frame=False) -> list:
    """:func:`gate` of many files, each on its variant of one analysis (a batch's), their
    loops analysed together (:func:`verify_discons`).

    Parameters
    ----------
    discs : list of fowt_tune.readers.discon.DisconFile
    cases : list of fowt_tune.inputs.case.Case
    inputs : fowt_tune.tuning.inputs.AnalysisInputs
    indices : list of int
        Each file's variant of ``inputs``.
    paths : list of Path, optional
    staged : list of dict, optional
        Per file, as :func:`gate`'s ``staged``.
    cp_file : Path, optional
        As :func:`gate`, for every file.
    as_frame : bool

    Returns
    -------
    list
        Per file, :func:`gate`'s (frame, findings), or the InputError it raises.
    """
    from ..findings import sort_findings
    from .check import check_disc, locate_in_table

    from ..inputs.plausibility import platform_findings

    staged = list(staged) if staged is not None else [None] * len(discs)
    checked = [check_disc(d, cp_file=cp_file, staged=s) + platform_findings(c.platform)
               for d, c, s in zip(discs, cases, staged)]
    out = []
    # the loop ROSCO flies with the gains as read (even sign-flipped ones)
    for disc, findings, verified in zip(discs, checked, verify_discons(
            discs, cases, inputs, indices, paths=paths, as_frame=as_frame)):
        if isinstance(verified, InputError):
            # unreadable gains: the file's errors say why
            out.append((None, findings) if any(
                f.severity == "error" and f.name in _GAIN_NAMES for f in findings)
                else verified)
            continue
        frame, loop = verified
        seen = {f.code for f in findings}
        loop = locate_in_table(disc, [f for f in loop if f.code not in seen])
        out.append((frame, sort_findings(findings + loop)))
    return out


#: The parameters the loop is rebuilt from (an error on one of them explains a failed rebuild).
_GAIN_NAMES = {"PC_GS_n", "PC_GS_angles", "PC_GS_KP", "PC_GS_KI", "Fl_Mode", "Fl_n", "Fl_Kp",
               "Fl_U", "FT_TauG_n", "FT_TauG_U", "FT_TauG_Kp"}
