"""What the figures of a tuning show, computed without matplotlib: :class:`FigureData` from
a folder's own files (schedule.csv and DISCON.IN as written, ``fowt-tune plot OUTDIR`` never
re-tunes), the case's plant at the same operating points, ROSCO's shipped tuning when the case
is that turbine (:mod:`fowt_tune.outputs.reference`), and the root loci and Bodes the figures
draw (:func:`compute_responses`). :mod:`fowt_tune.outputs.plots` draws them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core import responses as R
from ..inputs.errors import InputError

#: k_beta grid size of the root locus.
LOCUS_POINTS = 161


@dataclass
class FigureData:
    """What the five figures of a tuning are drawn from: the folder's own files.

    Attributes
    ----------
    name : str
        The case's name (figure titles).
    columns : dict of str -> numpy.ndarray
        schedule.csv as written (SI columns; :func:`read_schedule_csv`).
    discon : fowt_tune.readers.discon.DisconFile or None
        DISCON.IN as written (None when the folder has none).
    plant : fowt_tune.core.plant.Plant or None
        The case's plant at schedule.csv's operating points (None without a case: the Bode,
        pole-zero and root-locus figures are then skipped).
    gains : fowt_tune.core.model.Gains or None
        The gains ROSCO applies with ``discon`` at each row (our convention), from
        :func:`fowt_tune.rosco.verify.file_gains`; schedule.csv's without DISCON.IN.
    settings : fowt_tune.core.rosco_loop.LoopSettings or None
        The loop ``discon`` makes ROSCO run (filters, actuator); None: the paper's loop.
    reference : fowt_tune.outputs.reference.Reference or None
        ROSCO's own tuning of the same turbine on the same plant.
    responses : dict
        What the Bode and root-locus figures show, already computed by
        :func:`compute_responses` (keyed by figure and rows); drawn from when present.
    """

    name: str
    columns: dict
    discon: object = None
    plant: object = None
    gains: object = None
    settings: object = None
    reference: object = None
    responses: dict = field(default_factory=dict)

    @property
    def above(self):
        """Rows of the pitch-controlled (above-rated) points (int array)."""
        return np.flatnonzero(self.columns["above_rated"])

    @property
    def drawn(self):
        """Rows the figures draw: the above-rated ones, every row when none is (int array)."""
        above = self.above
        return above if above.size else np.arange(len(self))

    def col(self, name, rows=None):
        """One schedule.csv column as floats (optionally at ``rows``)."""
        values = np.asarray(self.columns[name], float)
        return values if rows is None else values[rows]

    def flag(self, name, rows=None):
        """One schedule.csv flag column as bools (optionally at ``rows``)."""
        values = np.asarray(self.columns[name], bool)
        return values if rows is None else values[rows]

    def __len__(self):
        return len(self.columns["wind_speed"])


#: schedule.csv columns the figures read as flags (also without the file's unit line).
FLAG_COLUMNS = ("above_rated", "stable", "phi_nmpz", "omega_nmpz")
#: schedule.csv columns the figures cannot do without.
REQUIRED_COLUMNS = ("wind_speed", "above_rated", "stable", "k_P", "k_I", "k_beta", "k_tau_g",
                    "PC_GS_KP", "PC_GS_KI", "Fl_Kp")


def read_schedule_csv(source, path=None):
    """schedule.csv as numpy columns (``#`` comment lines, e.g. units, skipped; no pandas).

    Parameters
    ----------
    source : str or Path
        A path, or the file's text when it contains a newline.
    path : str or Path, optional
        The file named in messages when ``source`` is text.

    Returns
    -------
    dict of str -> numpy.ndarray
        Column -> values (floats; bools for :data:`FLAG_COLUMNS`).

    Raises
    ------
    InputError
        A malformed table, or a column of :data:`REQUIRED_COLUMNS` missing.
    """
    from .tables import read_csv_columns

    if path is None and not (isinstance(source, str) and "\n" in source):
        path = source
    columns = read_csv_columns(source, path, flags=FLAG_COLUMNS)
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise InputError(f"column(s) {', '.join(missing)} missing: expected the schedule.csv "
                         "of `fowt-tune schedule`", path=path)
    return columns


def figure_data(columns, discon=None, case=None, *, plant=None, points=None, inputs=None,
                reference=None, name=None, settings=None) -> FigureData:
    """Assemble :class:`FigureData` from a folder's schedule.csv and DISCON.IN.

    Nothing is re-tuned: the gains are the file's (as ROSCO interpolates them at each
    operating point); the case only provides the plant at the same operating points.

    Parameters
    ----------
    columns : dict of str -> numpy.ndarray
        schedule.csv (:func:`read_schedule_csv`).
    discon : fowt_tune.readers.discon.DisconFile, optional
    case : fowt_tune.inputs.case.Case, optional
        For the plant (and the reference tuning of the same turbine).
    plant, points : optional
        The plant and operating points when the caller has them (``schedule --plots``).
    inputs : fowt_tune.tuning.inputs.AnalysisInputs, optional
    reference : Reference, False or None
        None: ROSCO's shipped tuning when the case is that turbine; False: none.
    name : str, optional
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop to analyse when there is no ``discon`` (default: the paper's loop).

    Returns
    -------
    FigureData

    Raises
    ------
    InputError
        schedule.csv's operating points are not the case's.
    """
    from ..core.model import Gains

    if plant is None and case is not None:
        from ..tuning.inputs import analysis_inputs

        inputs = inputs if inputs is not None else analysis_inputs(case)
        plant, points = inputs.plant.take(0), inputs.points[0]
    ws = np.asarray(columns["wind_speed"], float)
    if points is not None:
        theirs = np.asarray(points.wind_speed, float)
        if theirs.shape != ws.shape or not np.allclose(theirs, ws, rtol=0, atol=1e-9):
            raise InputError(f"schedule.csv's wind speeds {ws.tolist()} are not the case's "
                             f"operating points {theirs.tolist()} m/s: give the case the folder "
                             "was made from", path=getattr(case, "path", None))
    gains = None
    if discon is not None and points is not None:
        from ..core.rosco_loop import LoopSettings
        from ..rosco.verify import file_gains

        gains = file_gains(discon, points, plant.h_t, getattr(discon, "path", None))
        settings = LoopSettings.from_discon(discon)
    elif plant is not None:
        gains = Gains(**{k: np.asarray(columns[k], float)
                         for k in ("k_P", "k_I", "k_beta", "k_tau_g")})
    if reference is None and case is not None:
        from .reference import load_reference

        reference = load_reference(case, inputs=inputs)
    return FigureData(name=name or getattr(case, "name", None) or "tuning", columns=columns,
                      discon=discon, plant=plant, gains=gains, settings=settings,
                      reference=reference or None)


def result_figure_data(result, files=None, outdir=None, reference=None) -> FigureData:
    """:class:`FigureData` of a tuning about to be written (``schedule --plots``).

    Drawn from the rendered schedule.csv and DISCON.IN texts (what lands in the folder),
    with the result's plant.

    Parameters
    ----------
    result : TuningResult
    files : dict of Path -> str, optional
        :func:`fowt_tune.outputs.files.tuning_files`; without it schedule.csv is rendered
        here and the gains are the result's.
    outdir : Path, optional
        The folder of ``files``.
    reference : Reference, False or None
        As :func:`figure_data`.

    Returns
    -------
    FigureData
    """
    from .tables import render_schedule_csv

    files = files or {}
    outdir = Path(outdir) if outdir is not None else None
    text = files.get(outdir / "schedule.csv") if outdir is not None else None
    columns = read_schedule_csv(text if text is not None else render_schedule_csv(result),
                                path="schedule.csv")
    discon = None
    if outdir is not None and outdir / "DISCON.IN" in files:
        from ..readers.discon import parse_discon

        discon = parse_discon(files[outdir / "DISCON.IN"], outdir / "DISCON.IN")
    if reference is None and hasattr(result, "reference"):
        reference = result.reference or False  # analysed already for report.md
    settings = None
    if discon is None and getattr(result, "discon", None):
        from ..core.rosco_loop import LoopSettings

        settings = LoopSettings.from_discon(result.discon)  # the loop the result was analysed on
    return figure_data(columns, discon, result.case, plant=result.plant, points=result.points,
                       reference=reference, name=result.case.name, settings=settings)


def tracked_locus(locus):
    """The root locus with its modes followed by continuity (not by modal label).

    Parameters
    ----------
    locus : responses.RootLocus

    Returns
    -------
    branches : numpy.ndarray, complex, shape (nk, m)
        :func:`responses.track_branches` of the eigenvalues. [rad/s]
    platform, rotor : int
        Columns of the platform and rotor branches, identified once at the tuned k_beta.
    k_index : int
        Row of the tuned k_beta.
    """
    branches = R.track_branches(locus.eigenvalues)
    k_index = int(np.argmin(np.abs(locus.k_beta - locus.k_beta_tuned)))
    platform = R.branch_of(branches, k_index, locus.platform_eigenvalue[k_index])
    rotor = R.branch_of(branches, k_index, locus.rotor_eigenvalue[k_index])
    return branches, platform, rotor, k_index


def locus_points(data, count=3):
    """Rows of the Bode and root-locus panels: first, middle and last above rated.

    Parameters
    ----------
    data : FigureData
    count : int
        How many rows at most.

    Returns
    -------
    list of int
    """
    rows = data.drawn
    if rows.size <= count:
        return [int(i) for i in rows]
    pick = np.unique(np.round(np.linspace(0, rows.size - 1, count)).astype(int))
    return [int(rows[i]) for i in pick]


def _gains_at(data, i):
    g = data.gains
    return type(g)(**{k: float(np.asarray(getattr(g, k), float)[i])
                      for k in ("k_P", "k_I", "k_beta", "k_tau_g")})


def root_loci(data, points):
    """:func:`responses.root_locus` at each row of ``points``, its grid holding the file's
    k_beta exactly.

    Parameters
    ----------
    data : FigureData
        Needs ``plant``, ``gains`` (and ``settings`` for ROSCO's loop).
    points : list of int
        Rows of ``data.columns``.

    Returns
    -------
    list of responses.RootLocus
    """
    loci = []
    for i in points:
        plant, gains = data.plant.take(i), _gains_at(data, i)
        loci.append(R.root_locus(plant, gains, settings=data.settings, n=LOCUS_POINTS,
                                 include_tuned=True))
    return loci


def figure_responses(data, kind, points):
    """What figure ``kind`` shows at the rows ``points``, computed once per FigureData.

    Parameters
    ----------
    data : FigureData
    kind : {"root_locus", "bode"}
    points : sequence of int
        Rows of ``data.columns``.

    Returns
    -------
    list
        "root_locus": (RootLocus, :func:`tracked_locus`) pairs; "bode":
        :func:`responses.wave_bode` results (both kept in ``data.responses``).
    """
    key = (kind, tuple(points))
    if key not in data.responses:
        if kind == "root_locus":
            value = [(rl, tracked_locus(rl)) for rl in root_loci(data, list(points))]
        else:
            value = [R.wave_bode(data.plant.take(i), _gains_at(data, i),
                                 settings=data.settings) for i in points]
        data.responses[key] = value
    return data.responses[key]


def compute_responses(data, points=None):
    """Compute what the Bode and root-locus figures show and keep it in ``data.responses``.

    Drawing then only draws. Without a plant there is nothing to compute.

    Parameters
    ----------
    data : FigureData
    points : list of int, optional
        Rows (default :func:`locus_points`, the rows the figures draw).

    Returns
    -------
    FigureData
        ``data``.
    """
    if data.plant is None:
        return data
    points = locus_points(data) if points is None else points
    for kind in ("root_locus", "bode"):
        figure_responses(data, kind, points)
    return data
