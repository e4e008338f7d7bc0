"""Findings as data: collected by the analysis, shown by the CLI and the report.

:class:`Diagnostic` is :class:`fowt_tune.findings.Finding` (one type, one catalogue of codes);
the name stays for the code that builds schedule diagnostics.
"""

from __future__ import annotations

import numpy as np

from ..findings import Finding

#: The one finding type (fowt_tune.findings); kept under its former name.
Diagnostic = Finding


def format_speeds(wind_speeds, grid=None) -> str:
    """'11, 12, 13 m/s' for a list of wind speeds; with ``grid``, '11–13, 15 m/s'.

    Parameters
    ----------
    wind_speeds : array_like
        The wind speeds to name, increasing. [m/s]
    grid : array_like, optional
        Every operating point they are taken from, increasing (e.g. the above-rated ones):
        a run of three or more consecutive grid points prints as its two ends, so 'a–b'
        always means every operating point from a to b. [m/s]

    Returns
    -------
    str
    """
    speeds = [float(w) for w in np.atleast_1d(wind_speeds)]
    if grid is None or len(speeds) < 3:
        return ", ".join(f"{w:g}" for w in speeds) + " m/s"
    position = {float(g): i for i, g in enumerate(np.atleast_1d(grid))}
    index = [position.get(w) for w in speeds]
    parts, start = [], 0
    for end in range(1, len(speeds) + 1):
        if (end < len(speeds) and index[end] is not None and index[end - 1] is not None
                and index[end] == index[end - 1] + 1):
            continue
        run = speeds[start:end]
        parts += ([f"{run[0]:g}\u2013{run[-1]:g}"] if len(run) >= 3
                  else [f"{w:g}" for w in run])
        start = end
    return ", ".join(parts) + " m/s"


#: Values within this of the extreme are named together by :func:`extreme` (round-off must
#: not pick one of two equal dampings). [-]
EXTREME_TIE = 1e-4


def extreme(values, wind_speeds, largest=False):
    """The smallest (or largest) finite value and every wind speed within
    :data:`EXTREME_TIE` of it.

    Parameters
    ----------
    values : array_like
        E.g. damping ratios. [-]
    wind_speeds : array_like
        [m/s]
    largest : bool
        The largest instead of the smallest.

    Returns
    -------
    value : float
        NaN where no value is finite.
    speeds : str
        ``'11, 12 m/s'``.
    """
    v = np.asarray(values, float)
    ws = np.asarray(wind_speeds, float)
    finite = np.isfinite(v)
    if not finite.any():
        return float("nan"), format_speeds(ws)
    best = float(np.max(v[finite]) if largest else np.min(v[finite]))
    near = finite & (np.abs(v - best) <= EXTREME_TIE)
    return best, format_speeds(ws[near])
