"""The full-order closed loop of a DISCON.IN on its case, the analysis of record.

``schedule``, ``check --case`` and ``batch`` gate a file on the 2-DOF loop
(:func:`fowt_tune.tuning.schedule.diagnose`, the ``*_coupled`` columns) and, where the case
names a converted plant model (``plant_model:``, issue 31 item 4), also on ROSCO's loop
closed around it: the predictor of ``fowt-tune predict`` (:func:`fowt_tune.tuning.predict.predict_plant`, the one model of ROSCO's
controller), in the case's wind and sea, at every above-rated operating point the plant has.
Its columns (:data:`FULL_ORDER_COLUMNS`) say per wind speed whether the loop is stable, the
closed-loop platform-pitch and rotor-speed modes, and the expected maximum rotor speed over
600 s; :func:`full_order_findings` turns them into the gate's ``unstable_full_order`` and
``overspeed`` errors.

The plant model, the environment and the plant's frequency response are the same for every
file gated on one case: they are kept (:func:`_context`, a few entries) so that a batch or a
``check`` of many files pays them once.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from pathlib import Path

import numpy as np

#: The columns of the full-order analysis (schedule.csv, check --case), with their units.
FULL_ORDER_COLUMNS = {
    "stable_full_order": "bool (full-order plant in the case's sea)",
    "zeta_plt_full_order": "- (full-order plant)",
    "nu_plt_full_order": "rad/s (full-order plant)",
    "zeta_rot_full_order": "- (full-order plant)",
    "nu_rot_full_order": "rad/s (full-order plant)",
    "rotor_speed_max_full_order": "rad/s (expected maximum over 600 s, full-order plant)",
}
#: Default limit of ``rotor_speed_max_full_order`` as a fraction of rated rotor speed
#: (``control.overspeed_limit``, ``--overspeed-limit``). [-]
DEFAULT_OVERSPEED_LIMIT = 1.2
#: Plant contexts kept (:func:`_context`). [-]
CONTEXTS_KEPT = 4

_CONTEXTS: OrderedDict = OrderedDict()


def has_full_order(case) -> bool:
    """True when the case names a converted full-order plant model (``plant_model:``).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case

    Returns
    -------
    bool
    """
    return getattr(case, "plant_model", None) is not None


def _kept(key, build):
    """The kept value of ``key``, built on first use (the last :data:`CONTEXTS_KEPT`)."""
    if key in _CONTEXTS:
        _CONTEXTS.move_to_end(key)
    else:
        _CONTEXTS[key] = build()
        while len(_CONTEXTS) > CONTEXTS_KEPT:
            _CONTEXTS.popitem(last=False)
    return _CONTEXTS[key]


def _plant_key(case):
    from ..inputs.errors import InputError

    path = Path(case.plant_model)
    try:
        stat = path.stat()
    except OSError:
        raise InputError("full-order plant model file not found", path=path,
                         field="plant_model") from None
    return str(path.resolve()), stat.st_size, stat.st_mtime_ns


def _plant(case):
    """The case's plant model, read once per file version."""
    from ..inputs.plant_model import read_plant_model

    return _kept(("plant",) + _plant_key(case), lambda: read_plant_model(case.plant_model))


def _context(case, wind_speed):
    """(plant at ``wind_speed``, environment, plant response) of a case, kept per model file
    (its size and modification time), site and wind speeds."""
    from ..core.full_loop import plant_response
    from .predict import environment, frequency_grid

    turbine = case.turbine
    key = ("context",) + _plant_key(case) + (
        repr(case.site), turbine.hub_height, turbine.rotor_radius,
        tuple(np.round(np.asarray(wind_speed, float), 9)))

    def build():
        plant = _plant(case)
        index = [int(np.flatnonzero(np.abs(plant.wind_speed - v) < 1e-6)[0])
                 for v in wind_speed]
        sub = plant.take(np.asarray(index, int))
        return sub, environment(case, sub.wind_speed), plant_response(sub, frequency_grid())

    return _kept(key, build)


def plant_wind_speeds(case, wind_speed):
    """The case's wind speeds that its plant model has an operating point at.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        With a ``plant_model``.
    wind_speed : array_like
        [m/s]

    Returns
    -------
    numpy.ndarray of bool
        Per wind speed: the plant has it (within 1e-6 m/s).
    """
    have = _plant(case).wind_speed
    v = np.asarray(wind_speed, float)
    return np.abs(v[:, None] - have[None, :]).min(axis=1, initial=np.inf) < 1e-6


def full_order_columns(discs, case, wind_speed, above) -> list:
    """The full-order closed loop of several DISCON files on one case.

    Parameters
    ----------
    discs : sequence of mapping
        DISCON values (ROSCO's names), e.g. :class:`fowt_tune.readers.discon.DisconFile`.
    case : fowt_tune.inputs.case.Case
        With a ``plant_model`` (:func:`has_full_order`).
    wind_speed : array_like, shape (n,)
        The case's operating points. [m/s]
    above : array_like of bool, shape (n,)
        Above rated (the points analysed, where the plant has them).

    Returns
    -------
    list of dict
        Per file, :data:`FULL_ORDER_COLUMNS` as arrays of shape (n,) (SI; NaN, or False for
        ``stable_full_order``, where not analysed), and ``analysed_full_order`` (bool).
    """
    from .predict import predict_plant

    v = np.asarray(wind_speed, float)
    rows = np.asarray(above, bool) & plant_wind_speeds(case, v)
    n = len(v)
    out = []
    for _ in discs:
        cols = {name: np.full(n, np.nan) for name in FULL_ORDER_COLUMNS}
        cols["stable_full_order"] = np.zeros(n, bool)
        cols["analysed_full_order"] = rows.copy()
        out.append(cols)
    if not rows.any() or not len(discs):
        return out
    plant, env, response = _context(case, v[rows])
    table = predict_plant(plant, list(discs), env, response=response, still_water=False)
    zeta_plt, nu_plt = table.modes["platform_pitch"][1], table.modes["platform_pitch"][0]
    nu_rot, zeta_rot = table.modes["rotor"]
    for d, cols in enumerate(out):
        cols["stable_full_order"][rows] = table.stable[d]
        cols["zeta_plt_full_order"][rows] = zeta_plt[d]
        cols["nu_plt_full_order"][rows] = nu_plt[d]
        cols["zeta_rot_full_order"][rows] = zeta_rot[d]
        cols["nu_rot_full_order"][rows] = nu_rot[d]
        cols["rotor_speed_max_full_order"][rows] = table.values["rotor_speed_max"][d]
    return out


def overspeed_limit(case) -> float:
    """The case's limit on the predicted maximum rotor speed, a fraction of rated.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case

    Returns
    -------
    float
        ``control.overspeed_limit`` or :data:`DEFAULT_OVERSPEED_LIMIT`. [-]
    """
    value = getattr(case.control, "overspeed_limit", None)
    return DEFAULT_OVERSPEED_LIMIT if value is None else float(value)


def full_order_findings(columns, case, wind_speed) -> list:
    """The gate's findings of one file's full-order columns.

    - ``unstable_full_order`` (error): the full-order closed loop, in the case's sea, has an
      eigenvalue with a positive real part at an analysed point;
    - ``overspeed`` (error): the expected maximum rotor speed over 600 s exceeds
      :func:`overspeed_limit` × the rated rotor speed at an analysed point.

    Parameters
    ----------
    columns : dict
        One file's :func:`full_order_columns`.
    case : fowt_tune.inputs.case.Case
    wind_speed : array_like, shape (n,)
        [m/s]

    Returns
    -------
    list of fowt_tune.findings.Finding
    """
    from ..findings import finding
    from .diagnostics import format_speeds

    v = np.asarray(wind_speed, float)
    rows = np.asarray(columns["analysed_full_order"], bool)
    out = []
    unstable = rows & ~np.asarray(columns["stable_full_order"], bool)
    if unstable.any():
        out.append(finding(
            "unstable_full_order",
            f"the full-order closed loop (ROSCO's loop on the case's plant model, in its sea) "
            f"is unstable at {format_speeds(v[unstable], v[rows])}",
            wind_speeds=v[unstable]))
    rated = float(case.turbine.rated_rotor_speed)
    limit = overspeed_limit(case)
    top = np.asarray(columns["rotor_speed_max_full_order"], float)
    over = rows & ~unstable & (top > limit * rated)
    if over.any():
        worst = float(np.max(top[over]))
        out.append(finding(
            "overspeed",
            f"predicted maximum rotor speed over 600 s (full-order plant, the case's wind and "
            f"sea) above {100.0 * limit:g} % of rated ({limit * rated:.4g} rad/s) at "
            f"{format_speeds(v[over], v[rows])}: up to {worst:.4g} rad/s "
            f"({100.0 * worst / rated:.1f} % of rated, {worst * 30.0 / math.pi:.3g} rpm)",
            wind_speeds=v[over]))
    return out
