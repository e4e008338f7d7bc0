"""The closed loop that a DISCON.IN really flies: its gains read back and analysed on a case.

ROSCO interpolates PC_GS_KP/KI linearly in blade pitch and Fl_Kp linearly in its wind-speed
estimate, holding the end values outside the tables; the same is done here at each of the
case's above-rated operating points, then the gains (converted back to our convention by
:func:`fowt_tune.core.convention.from_rosco`) go through the same analysis as
``fowt-tune schedule``.
"""

from __future__ import annotations

import numpy as np

from ..inputs.errors import InputError
from ..core.convention import from_rosco


def _array(disc, name, path):
    value = disc.get(name)
    if value is None:
        raise InputError(f"{name} is missing or unreadable", path=path, field=name)
    return np.atleast_1d(np.asarray(value, float))


def gains_from_discon(disc, points, path=None):
    """Our gains at each operating point as ROSCO would apply the file's schedules.

    Parameters
    ----------
    disc : fowt_tune.rosco.reader.DisconFile
    points : fowt_tune.inputs.table.OperatingPoints
    path : Path, optional
        The DISCON file, for messages.

    Returns
    -------
    fowt_tune.core.model.Gains
        k_P [s], k_I [-], k_beta [s], k_tau_g [N·m·s/rad] per point.
    """
    from ..core.model import Gains

    angles = _array(disc, "PC_GS_angles", path)
    kp = np.interp(points.pitch, angles, _array(disc, "PC_GS_KP", path))
    ki = np.interp(points.pitch, angles, _array(disc, "PC_GS_KI", path))
    fl_mode = disc.get("Fl_Mode") or 0
    if int(np.atleast_1d(fl_mode)[0]) == 2:
        fl_u = _array(disc, "Fl_U", path) if disc.get("Fl_U") is not None else None
        fl_kp = _array(disc, "Fl_Kp", path)
        fl = (np.interp(points.wind_speed, fl_u, fl_kp) if fl_u is not None and fl_kp.size > 1
              else np.full(len(points), fl_kp[0]))
    else:
        fl = np.zeros(len(points))
    if disc.get("FT_TauG_Kp") is not None and disc.get("FT_TauG_U") is not None:
        k_tau_g = np.interp(points.wind_speed, _array(disc, "FT_TauG_U", path),
                            _array(disc, "FT_TauG_Kp", path))
    else:
        k_tau_g = np.zeros(len(points))
    k_P, k_I, k_beta = from_rosco(kp, ki, fl)
    return Gains(k_P=k_P, k_I=k_I, k_beta=k_beta, k_tau_g=k_tau_g)


def verify_discon(disc, case, points=None, path=None):
    """Closed-loop stability and NMPZ of a DISCON file's gains on a case.

    Parameters
    ----------
    disc : fowt_tune.rosco.reader.DisconFile
    case : fowt_tune.inputs.case.Case
    points : OperatingPoints, optional
        Defaults to the case's sensitivity source.
    path : Path, optional
        The DISCON file, for messages.

    Returns
    -------
    frame : pandas.DataFrame
        One row per above-rated operating point: wind_speed, pitch, gains, stable,
        zeta_plt_coupled, zeta_rot_coupled, phi_nmpz, omega_nmpz, ...
    findings : list of fowt_tune.rosco.check.Finding
        ``warning`` per unstable point or NMPZ. The loop is the one the file makes ROSCO
        run (:meth:`~fowt_tune.core.rosco_loop.LoopSettings.from_discon` of its values);
        the paper's unfiltered loop is in the ``*_ideal`` columns.
    """
    import pandas as pd

    from ..tuning.inputs import analysis_inputs
    from ..tuning.schedule import closed_loop_analysis
    from .check import Finding

    from ..core.rosco_loop import LoopSettings

    inputs = analysis_inputs(case, points=points)
    points, above, plant = inputs.points[0], inputs.above[0], inputs.plant.take(0)
    # the loop the file makes ROSCO run: its own filters, actuator and torque law
    settings = LoopSettings.from_discon(disc)
    gen_speed = np.asarray(points.rotor_speed, float) * float(case.turbine.gearbox_ratio)
    columns = closed_loop_analysis(plant, gains_from_discon(disc, points, path),
                                   settings=settings, gen_speed=gen_speed)
    frame = pd.DataFrame({"wind_speed": points.wind_speed, "pitch": points.pitch, **columns})
    frame = frame[above].reset_index(drop=True)
    findings = []
    for _, row in frame.iterrows():
        at = f"at {row.wind_speed:g} m/s"
        if not row.stable:
            findings.append(Finding("warning", "closed-loop-unstable",
                                    f"closed loop with the file's gains is UNSTABLE {at} "
                                    f"(platform zeta {row.zeta_plt_coupled:.3f}, largest "
                                    f"eigenvalue real part {row.max_real_eig:.3g} 1/s)"))
        if row.phi_nmpz:
            findings.append(Finding("note", "phi-nmpz", f"phi-NMPZ {at} (zero at "
                                    f"{row.phi_nmpz_zero:.4g} rad/s)"))
        if row.omega_nmpz:
            findings.append(Finding("note", "omega-nmpz", f"omega-NMPZ {at} (m_tau_g >= "
                                    f"{row.m_tau_g_min:.3g} removes it)"))
    return frame, findings
