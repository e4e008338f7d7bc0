"""ROSCO's own tuning of the same turbine, flown on the case's loop (for figures and report).

ROSCO ships a DISCON.IN for the IEA-15-240-RWT on the UMaine VolturnUS-S
(``examples/iea15_volturnus/ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN``). When a case is that
turbine, or the user names a reference DISCON.IN, its gains are analysed on the case's plant
with the loop the file makes ROSCO run (:func:`fowt_tune.rosco.verify.verify_discon`) so that
our tuning can be compared with it point by point. Otherwise there is no reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: File name of ROSCO's shipped IEA-15/VolturnUS-S DISCON.IN (bundled with the example).
SHIPPED_NAME = "ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN"
#: (turbine name, text in the platform name) of the turbine ROSCO's file was tuned for.
SHIPPED_TURBINE = ("IEA-15-240-RWT", "VolturnUS")


@dataclass
class Reference:
    """A reference DISCON.IN analysed on a case.

    Attributes
    ----------
    path : Path
        The reference file.
    columns : dict of str -> numpy.ndarray
        :func:`fowt_tune.rosco.verify.verify_discon`'s table: one row per above-rated point
        (wind_speed [m/s], k_P [s], k_I [-], k_beta [s], zeta_plt_coupled [-], stable, ...).
    values : fowt_tune.readers.discon.DisconFile
        The file as read (PC_GS_KP, Fl_Kp, filters as written).
    """

    path: Path
    columns: dict
    values: object

    @property
    def frame(self):
        """``columns`` as a pandas DataFrame."""
        import pandas as pd

        return pd.DataFrame(self.columns)

    def at(self, wind_speed, name):
        """Column ``name`` at the row of ``wind_speed`` [m/s] (None when there is none)."""
        rows = np.flatnonzero(np.asarray(self.columns["wind_speed"], float) == wind_speed)
        return self.columns[name][rows[0]] if rows.size else None


def shipped_reference_path(case):
    """ROSCO's shipped DISCON.IN of the case's turbine, if the case is that turbine.

    Looked for beside the case file, then in the repository's example folder.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case

    Returns
    -------
    Path or None
    """
    name = str(getattr(case.turbine, "name", "") or "")
    platform = str(getattr(case.platform, "name", "") or "")
    if name != SHIPPED_TURBINE[0] or SHIPPED_TURBINE[1].lower() not in platform.lower():
        return None
    places = []
    if getattr(case, "path", None):
        places.append(Path(case.path).resolve().parent)
    places.append(Path(__file__).resolve().parents[2] / "examples" / "iea15_volturnus")
    for folder in places:
        candidate = folder / SHIPPED_NAME
        if candidate.is_file():
            return candidate
    return None


def load_reference(case, path=None, inputs=None, index=0):
    """The reference tuning analysed on ``case`` (None when there is none).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    path : str or Path, optional
        A reference DISCON.IN given by the user; default :func:`shipped_reference_path`.
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
        Already built inputs of the case.
    index : int
        The case's variant of ``inputs``.

    Returns
    -------
    Reference or None
    """
    from ..readers.discon import read_discon
    from ..rosco.verify import verify_discon

    path = Path(path) if path is not None else shipped_reference_path(case)
    if path is None:
        return None
    disc = read_discon(path)
    columns, _ = verify_discon(disc, case, path=path, inputs=inputs, index=index,
                               as_frame=False)
    return Reference(path=path, columns=columns, values=disc)
