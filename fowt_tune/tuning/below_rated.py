"""The floating-feedback gain below rated: a decision (control.below_rated_k_beta), not an
accident of the formula.

ROSCO 2.10 adds Fl_PitCom to the pitch command *before* the minimum-pitch saturation, so below
rated (pitch at its minimum) the part of the feedback that feathers gets through and the part
that would pitch to stall is clipped: a region-2 Fl_Kp costs mean power. The formula's k_beta
grows steeply as the wind drops (dTa/dV over dTa/dbeta), so ``hold`` — the value of the lowest
above-rated point — is the default: it is what ROSCO's toolbox's single Fl_Kp (Fl_n = 1, held
constant outside Fl_U by ROSCO's interpolation) does below rated.
"""

from __future__ import annotations

import numpy as np

from ..inputs.errors import InputError


def apply_below_rated_policy(wind_speed, k_beta, above_rated, policy="hold", zero_at=None):
    """k_beta at every operating point with the below-rated policy applied.

    Parameters
    ----------
    wind_speed : array_like
        Operating wind speeds. [m/s]
    k_beta : array_like
        The strategy's k_beta at each point (our sign; NaN where undefined). [s]
    above_rated : array_like of bool
        Pitch-controlled points.
    policy : {"hold", "taper", "zero", "formula"}
        ``hold``: below-rated points get k_beta of the lowest above-rated point; ``taper``:
        linear in wind speed from that value (at that point's wind speed) to 0 at ``zero_at``
        and 0 below it; ``zero``: 0; ``formula``: unchanged.
    zero_at : float, optional
        Wind speed where ``taper`` reaches 0, below the lowest above-rated point. [m/s]

    Returns
    -------
    numpy.ndarray
        k_beta per point (above-rated points unchanged). [s]

    Raises
    ------
    InputError
        Unknown policy, ``taper`` without a ``zero_at`` below the lowest above-rated point, or
        no above-rated point with a finite k_beta for ``hold``/``taper``.
    """
    u = np.asarray(wind_speed, float)
    kb = np.array(k_beta, float)
    above = np.asarray(above_rated, bool)
    below = ~above
    if policy == "formula" or not below.any():
        return kb
    if policy == "zero":
        kb[below] = 0.0
        return kb
    if policy not in ("hold", "taper"):
        raise InputError(f"got {policy!r}, expected one of: hold, taper, zero, formula",
                         field="control.below_rated_k_beta")
    ref = np.flatnonzero(above & np.isfinite(kb))
    if len(ref) == 0:
        raise InputError(f"below_rated_k_beta '{policy}' needs a finite k_beta at an "
                         "above-rated point", field="control.below_rated_k_beta")
    i = ref[np.argmin(u[ref])]
    k_rated, u_rated = kb[i], u[i]
    if policy == "hold":
        kb[below] = k_rated
        return kb
    if zero_at is None or not zero_at < u_rated:
        raise InputError(f"below_rated_k_beta 'taper' needs below_rated_k_beta_zero_at below "
                         f"the lowest above-rated wind speed {u_rated:g} m/s, got {zero_at!r}",
                         field="control.below_rated_k_beta_zero_at")
    kb[below] = k_rated * np.clip((u[below] - zero_at) / (u_rated - zero_at), 0.0, 1.0)
    return kb
