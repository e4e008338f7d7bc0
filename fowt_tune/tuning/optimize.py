"""``fowt-tune optimize``: the search for a DISCON.IN that beats a baseline file.

docs/optimize.md is the method: the design space (:mod:`fowt_tune.tuning.design_space`),
the objectives (:data:`OBJECTIVES`) and constraints (:data:`CONSTRAINTS`, each ``g <= 0``,
the worst point counts) from the one spectral predictor
(:func:`fowt_tune.tuning.predict.predict_plant`) weighted by the IEC class's Rayleigh bins
(:func:`rayleigh_bin_probabilities`), the quasi-steady mean power (:func:`mean_power`), and
pymoo's NSGA-II evaluated on the project's task pool (:class:`fowt_tune.parallel.TaskPool`):
the same seed gives the same designs whatever the number of workers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Objectives: name -> (prediction key, how the points are combined).
OBJECTIVES = {
    "del": ("tower_del_m4", "del4"),
    "platform_pitch": ("platform_pitch_std", "rms"),
    "pitch_travel": ("pitch_travel_rate", "mean"),
}
#: Constraint names, in the order of :func:`constraints`.
CONSTRAINTS = ("stable", "ms", "overspeed_baseline", "overspeed_rated", "platform_pitch",
               "mean_power", "pitch_travel", "del_each", "speed_bandwidth")
#: Sensitivity-peak limit of the speed loop. [-]
MS_LIMIT = 2.0
#: Limits relative to the baseline file's predictions and to rated. [-]
OVERSPEED_MARGIN = 0.02
OVERSPEED_OF_RATED = 1.2
POWER_TOLERANCE = 0.005
PITCH_TRAVEL_MARGIN = 0.2
#: Smallest speed-loop bandwidth relative to the baseline file's at the same point: the
#: 2-DOF-chosen file that flew into region 2 at 14 m/s had 0.54 of ROSCO's there on the
#: full-order plant (docs/optimize.md). [-]
BANDWIDTH_OF_BASELINE = 0.7
#: A constraint value for statistics that do not exist (an unstable loop). [-]
INFEASIBLE = 1e3
#: IEC 61400-1 wind classes: annual mean wind speed at hub height V_ave. [m/s]
IEC_CLASS_MEAN_WIND = {"I": 10.0, "II": 8.5, "III": 7.5}
#: The ROSCO toolbox's cut-out wind speed: the upper edge of the last bin. [m/s]
CUT_OUT = 25.0
#: Gauss–Hermite nodes of the mean-power expectation over the wind distribution. [-]
POWER_NODES = 32


@dataclass
class Settings:
    """What the search does.

    Attributes
    ----------
    objective : str
        Key of :data:`OBJECTIVES` the chosen design minimises.
    iec_class : str
        I, II or III (Rayleigh V_ave 10, 8.5, 7.5 m/s).
    turbulence : str
        IEC category (A+, A, B, C).
    population, generations : int
        NSGA-II population size and generations.
    seed : int
    del_each : bool
        Constrain the DEL at every point to the baseline's.
    bandwidth_of_baseline : float or None
        The smallest speed-loop bandwidth relative to the baseline's (0: no such
        constraint); None: :data:`BANDWIDTH_OF_BASELINE` on the full-order plant, 0 on the
        2-DOF plant (whose baseline at 11–12 m/s sits at the edge of stability, Ms 13 and 45
        for ROSCO's file, so its bandwidth there is no reference).
    """

    objective: str = "del"
    iec_class: str = "I"
    turbulence: str = "B"
    population: int = 48
    generations: int = 40
    seed: int = 1
    del_each: bool = True
    bandwidth_of_baseline: float | None = None

    def bandwidth(self, model) -> float:
        """The bandwidth fraction of the ``speed_bandwidth`` constraint on a plant model."""
        if self.bandwidth_of_baseline is not None:
            return float(self.bandwidth_of_baseline)
        return BANDWIDTH_OF_BASELINE if model == "full-order" else 0.0


def combine(values, weights, how):
    """One number from per-point values (:data:`OBJECTIVES`).

    Parameters
    ----------
    values : numpy.ndarray, shape (..., n)
    weights : numpy.ndarray, shape (n,)
        Bin probabilities.
    how : str
        ``del4`` (m = 4 damage sum), ``rms`` or ``mean``.

    Returns
    -------
    numpy.ndarray, shape (...)
    """
    w = np.asarray(weights, float) / np.sum(weights)
    v = np.asarray(values, float)
    if how == "del4":
        return np.sum(w * v**4, axis=-1) ** 0.25
    if how == "rms":
        return np.sqrt(np.sum(w * v**2, axis=-1))
    return np.sum(w * v, axis=-1)


def constraints(pred, base, rated_rotor_speed, *, del_each=True,
                bandwidth=BANDWIDTH_OF_BASELINE):
    """The constraint values g (<= 0 is met) of one prediction, :data:`CONSTRAINTS` order.

    Parameters
    ----------
    pred, base : dict
        :meth:`Problem.predict` of the candidate and of the baseline.
    rated_rotor_speed : float
        [rad/s]
    del_each : bool
    bandwidth : float
        The smallest speed-loop bandwidth relative to the baseline's (0: none). [-]

    Returns
    -------
    numpy.ndarray, shape (len(CONSTRAINTS),)
    """
    def worst(x):
        x = np.asarray(x, float)
        return INFEASIBLE if not np.all(np.isfinite(x)) else float(np.max(x))

    with np.errstate(divide="ignore", invalid="ignore"):
        g = [
            float(np.max(pred["max_real"])) + 1e-9,
            worst(pred["ms"] - np.maximum(MS_LIMIT, base["ms"])),
            worst(pred["rotor_speed_max"] / (base["rotor_speed_max"] * (1 + OVERSPEED_MARGIN))
                  - 1.0),
            worst(pred["rotor_speed_max"] / (OVERSPEED_OF_RATED * rated_rotor_speed) - 1.0),
            worst(pred["platform_pitch_std"] / base["platform_pitch_std"] - 1.0),
            worst(np.abs(pred["mean_power"] / base["mean_power"] - 1.0) - POWER_TOLERANCE)
            if np.all(np.isfinite(base["mean_power"])) else 0.0,
            worst(pred["pitch_travel_rate"] / base["pitch_travel_rate"]
                  - (1.0 + PITCH_TRAVEL_MARGIN)),
            worst(pred["tower_del_m4"] / base["tower_del_m4"] - 1.0) if del_each else 0.0,
            worst(bandwidth - pred["speed_loop_bandwidth"] / base["speed_loop_bandwidth"])
            if bandwidth > 0 else 0.0,
        ]
    return np.array(g)


@dataclass
class Problem:
    """Everything a worker needs to evaluate designs (picklable).

    Attributes
    ----------
    plant : fowt_tune.core.full_plant.FullPlant
        The above-rated points the search predicts (full-order or 2-DOF).
    env : fowt_tune.tuning.predict.Environment
        Wind and sea at those points.
    response : fowt_tune.core.full_loop.PlantResponse
        The plant's open-loop response on the prediction grid (computed once).
    space : fowt_tune.tuning.design_space.DesignSpace
    template : dict
        The DISCON values designs are patched into (ROSCO names).
    power : dict or None
        The mean-power model (:func:`power_model`; None without a rotor performance file).
    model : str
        ``full-order`` or ``2-DOF``.
    """

    plant: object
    env: object
    response: object
    space: object
    template: dict
    power: dict | None = None
    model: str = "2-DOF"

    @property
    def wind_speed(self):
        """The points' wind speeds. [m/s]"""
        return self.plant.wind_speed

    def values(self, x) -> dict:
        """The full DISCON mapping of design ``x``."""
        return {**self.template, **self.space.decode(x)}

    def predict(self, designs) -> list:
        """Predictions of DISCON mappings at the points, one dict per design.

        Parameters
        ----------
        designs : sequence of mapping
            DISCON values (``.get``).

        Returns
        -------
        list of dict
            The statistics of :data:`fowt_tune.tuning.predict.STATISTICS` (SI units, NaN
            where the loop is unstable), ``ms`` (= ``speed_loop_ms``), ``stable``,
            ``max_real`` [1/s] and ``mean_power`` [W], arrays over the points.
        """
        from .predict import STATISTICS, predict_plant

        designs = list(designs)
        table = predict_plant(self.plant, designs, self.env, response=self.response,
                              modes=False, still_water=False, model=self.model)
        out = []
        for d, values in enumerate(designs):
            nan = np.where(table.stable[d], 1.0, np.nan)
            p = {k: table.values[k][d] * nan for k in STATISTICS}
            p.update(ms=p["speed_loop_ms"], stable=table.stable[d],
                     max_real=table.max_real[d], mean_power=mean_power(self.power, values))
            out.append(p)
        return out


def evaluate_chunk(task):
    """Predictions of a chunk of designs (the task function of the pool).

    Parameters
    ----------
    task : tuple
        (:class:`Problem`, designs of shape (k, n_parameters)).

    Returns
    -------
    list of dict
        :meth:`Problem.predict` per design.
    """
    problem, X = task
    return problem.predict([problem.values(x) for x in np.atleast_2d(X)])


@dataclass
class Archive:
    """Every design evaluated, in evaluation order.

    Attributes
    ----------
    X : list of numpy.ndarray
    predictions : list of dict
    F : list of numpy.ndarray
        Objectives (:data:`OBJECTIVES` order, all three).
    G : list of numpy.ndarray
        Constraints (:data:`CONSTRAINTS` order).
    generation : list of int
    """

    X: list = field(default_factory=list)
    predictions: list = field(default_factory=list)
    F: list = field(default_factory=list)
    G: list = field(default_factory=list)
    generation: list = field(default_factory=list)


@dataclass
class Result:
    """The outcome of :func:`optimize`.

    Attributes
    ----------
    problem : Problem
    settings : Settings
    weights : numpy.ndarray
        Bin probabilities of the points. [-]
    baseline : dict
        The baseline's predictions.
    archive : Archive
    best : int or None
        Archive index of the chosen design (None if no design is feasible).
    front : numpy.ndarray of int
        Archive indices of the feasible non-dominated designs (DEL, platform-pitch std),
        sorted by DEL.
    evaluations : int
    baseline_values : dict
        The baseline's DISCON values.
    """

    problem: Problem
    settings: Settings
    weights: np.ndarray
    baseline: dict
    archive: Archive
    best: int | None
    front: np.ndarray
    evaluations: int
    baseline_values: dict = field(default_factory=dict)

    def values(self, index=None) -> dict:
        """The DISCON mapping of an archived design (default the chosen one)."""
        return self.problem.values(self.archive.X[self.best if index is None else index])

    def changes(self, index=None) -> dict:
        """The DISCON values the design changes (what is patched into the template)."""
        return self.problem.space.decode(self.archive.X[self.best if index is None else index])


def objectives(pred, weights):
    """The three objective values of one prediction.

    Parameters
    ----------
    pred : dict
        :meth:`Problem.predict`.
    weights : numpy.ndarray
        Bin probabilities of the points. [-]

    Returns
    -------
    numpy.ndarray, shape (3,)
        :data:`OBJECTIVES` order, units of their predictions; inf where a statistic does
        not exist (an unstable point).
    """
    out = []
    for key, how in OBJECTIVES.values():
        v = combine(pred[key], weights, how)
        out.append(float(v) if np.isfinite(v) else math.inf)
    return np.array(out)


def point_weights(wind_speed, case, iec_class):
    """Rayleigh probabilities of the points' bins, from rated to :data:`CUT_OUT` m/s.

    Parameters
    ----------
    wind_speed : array_like
        The points. [m/s]
    case : fowt_tune.inputs.case.Case
        Its ``turbine.rated_wind_speed`` [m/s] is the lower edge.
    iec_class : str

    Returns
    -------
    numpy.ndarray
        [-]
    """
    u = np.asarray(wind_speed, float)
    rated = case.turbine.rated_wind_speed
    lower = float(rated) if rated and rated < u[0] else None
    upper = CUT_OUT if u[-1] < CUT_OUT else None
    return rayleigh_bin_probabilities(u, iec_class, lower=lower, upper=upper)


def build_problem(case, template, settings, *, inputs=None, model=None, plant_model=None,
                  structure=None, wave_excitation=None, sea=None) -> Problem:
    """The problem of a case and a template (the DISCON values designs are patched into).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    template : mapping
        DISCON values (``.get``) of the template.
    settings : Settings
    inputs : AnalysisInputs, optional
    model : str, optional
        ``full-order`` (needs the case's plant model or ``plant_model``) or ``2-DOF``;
        default the full-order plant where the case has one.
    plant_model : str or Path, optional
        A full-order plant file in place of the case's.
    structure : fowt_tune.core.full_plant.Structure, optional
        The 2-DOF plant's rigid tower and RNA.
    wave_excitation : tuple, optional
        The 2-DOF plant's first-order pitch excitation (omega [rad/s], complex moment per
        metre of wave amplitude [N·m/m]); without it the 2-DOF plant has no waves.
    sea : tuple, optional
        (wind speeds [m/s], Hs [m], Tp [s]) interpolated in place of the site's seas.

    Returns
    -------
    Problem

    Raises
    ------
    InputError
        ``full-order`` without a plant model, or a point the plant model does not have.
    """
    from ..core.full_loop import plant_response
    from ..inputs.errors import InputError
    from .design_space import design_space
    from .inputs import analysis_inputs
    from .predict import case_plant, case_two_dof_plant, environment, frequency_grid

    if inputs is None:
        inputs = analysis_inputs(case)
    two_dof, core = case_two_dof_plant(case, inputs, structure=structure,
                                       wave_excitation=wave_excitation)
    full = None if model == "2-DOF" else case_plant(case, plant_model)
    if model == "full-order" and full is None:
        raise InputError("--model full-order needs a full-order plant: plant_model: in the "
                         "case or --plant-model", path=case.path)
    plant, label = two_dof, "2-DOF"
    if full is not None:
        index = []
        for v in two_dof.wind_speed:
            hit = np.flatnonzero(np.abs(full.wind_speed - v) < 1e-6)
            if not len(hit):
                raise InputError(f"the plant model has no operating point at {v:g} m/s, an "
                                 "above-rated point of the case (it has "
                                 f"{', '.join(f'{x:g}' for x in full.wind_speed)})",
                                 path=case.path)
            index.append(int(hit[0]))
        plant, label = full.take(np.asarray(index, int)), "full-order"
    env = environment(case, plant.wind_speed, turbulence=settings.turbulence)
    if sea is not None:
        v, hs, tp = (np.asarray(x, float) for x in sea)
        env.wave_height = np.interp(plant.wind_speed, v, hs)
        env.wave_period = np.interp(plant.wind_speed, v, tp)
    w = frequency_grid()
    env.wind_psd(w, plant.op.get("rotor_speed"))             # computed once, kept
    env.wave_psd(w)
    sigma_v = np.sqrt(np.trapezoid(env.wind_psd(w), w, axis=-1))
    values = _plain(template)
    space = design_space(case, values, wind_speed=two_dof.wind_speed,
                         pitch=two_dof.op["pitch"], plant=core)
    return Problem(plant=plant, env=env, response=plant_response(plant, w), space=space,
                   template=values, power=power_model(case, plant.wind_speed, sigma_v),
                   model=label)


def power_model(case, wind_speed, sigma_v):
    """The data of :func:`mean_power`: Gauss–Hermite nodes of the wind at each point.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        Its turbine and rotor performance file.
    wind_speed : array_like, shape (n,)
        [m/s]
    sigma_v : array_like, shape (n,)
        Std of the rotor-effective wind. [m/s]

    Returns
    -------
    dict or None
        Nodes ``v`` (n, q) [m/s], ``weights`` (n, q), ``tsr`` (n, q), ``rated_power`` [W],
        ``eta`` [-], ``rho_area`` [kg/m], ``spline`` (Cp(pitch, tsr)) and its ranges, or
        None without a rotor performance file.
    """
    perf = getattr(case, "performance_file", None)
    if perf is None:
        return None
    from ..aero.rotor import optimal_tsr, surface_spline
    from ..readers.cp_surface import read_cp_surface

    t = case.turbine
    u, sigma_v = np.asarray(wind_speed, float), np.asarray(sigma_v, float)
    surface = read_cp_surface(perf)
    x, wq = np.polynomial.hermite_e.hermegauss(POWER_NODES)
    v = np.maximum(u[:, None] + sigma_v[:, None] * x[None, :], 0.1)
    tsr_opt = optimal_tsr(surface, float(t.min_pitch))
    tsr = np.minimum(tsr_opt, float(t.rated_rotor_speed) * float(t.rotor_radius) / v)
    return {"v": v, "weights": np.broadcast_to(wq / wq.sum(), v.shape).copy(), "tsr": tsr,
            "rated_power": float(t.rated_power), "eta": float(t.generator_efficiency),
            "rho_area": 0.5 * float(t.air_density) * math.pi * float(t.rotor_radius) ** 2,
            "spline": surface_spline(surface, surface.cp),
            "tsr_range": (float(surface.tsr[0]), float(surface.tsr[-1])),
            "pitch_range": (float(surface.pitch[0]), float(surface.pitch[-1])),
            "fine_pitch": float(t.min_pitch)}


def pitch_floor(values, wind_speed):
    """The minimum pitch ROSCO applies at a wind speed: PC_FinePit, or the peak-shaving table.

    Parameters
    ----------
    values : mapping
        DISCON values: PS_Mode, PS_WindSpeeds [m/s], PS_BldPitchMin [rad], PC_FinePit [rad].
    wind_speed : array_like
        [m/s]

    Returns
    -------
    numpy.ndarray
        [rad]
    """
    g = values.get
    v = np.asarray(wind_speed, float)
    fine = float(g("PC_FinePit", 0.0) or 0.0)
    if int(g("PS_Mode", 0) or 0) > 0 and g("PS_WindSpeeds") is not None:
        table = np.interp(v, np.atleast_1d(np.asarray(g("PS_WindSpeeds"), float)),
                          np.atleast_1d(np.asarray(g("PS_BldPitchMin"), float)))
        return np.maximum(table, fine)
    return np.full(v.shape, fine)


def mean_power(power, values):
    """Quasi-steady mean electrical power per point (docs/optimize.md, "Mean power").

    Parameters
    ----------
    power : dict or None
        :func:`power_model`.
    values : mapping
        DISCON values.

    Returns
    -------
    numpy.ndarray, shape (n,)
        [W]; NaN without a rotor performance file (``power`` None).
    """
    if power is None:
        return np.nan
    p = power
    beta = np.maximum(pitch_floor(values, p["v"]), p["fine_pitch"])
    beta = np.clip(beta, *p["pitch_range"])
    cp = p["spline"].ev(beta, np.clip(p["tsr"], *p["tsr_range"]))
    watts = np.minimum(p["rated_power"], p["eta"] * p["rho_area"] * p["v"] ** 3 * cp)
    return np.sum(watts * p["weights"], axis=-1)


def _plain(values) -> dict:
    """A DisconFile or mapping as a plain dict of ROSCO name -> value."""
    if isinstance(values, dict):
        return dict(values)
    names = list(getattr(values, "parameters", {})) + list(getattr(values, "extras", {}))
    return {n: values.get(n) for n in names if values.get(n) is not None}


def optimize(case, template, baseline, settings=None, *, pool=None, progress=None,
             inputs=None, **problem) -> Result:
    """Search the design space for the design that minimises the objective (docs/optimize.md).

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    template : mapping
        DISCON values designs are patched into.
    baseline : mapping
        DISCON values of the file to beat (its predictions set the constraints).
    settings : Settings, optional
    pool : fowt_tune.parallel.TaskPool, optional
        Entered pool for the evaluations (default: this process).
    progress : callable, optional
        ``progress(generation, generations, evaluations, best_objective)`` after each
        generation (best_objective NaN while no design is feasible).
    inputs : AnalysisInputs, optional
    **problem
        ``model``, ``plant_model``, ``structure``, ``wave_excitation``, ``sea`` of
        :func:`build_problem`.

    Returns
    -------
    Result
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.optimize import minimize
    from scipy.stats import qmc

    settings = settings or Settings()
    if settings.objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}")
    problem = build_problem(case, template, settings, inputs=inputs, **problem)
    weights = point_weights(problem.wind_speed, case, settings.iec_class)
    baseline_values = _plain(baseline)
    base = problem.predict([baseline_values])[0]
    rated = float(case.turbine.rated_rotor_speed)
    archive = Archive()
    first = list(OBJECTIVES).index(settings.objective)
    second = 1 if first == 0 else 0
    lo, hi = problem.space.bounds
    shared = pool.share(problem) if pool is not None else problem
    workers = pool.size if pool is not None else 1
    state = {"generation": 0}

    def evaluate(X):
        chunks = np.array_split(np.asarray(X, float), min(workers, len(X)))
        tasks = [(shared, c) for c in chunks]
        preds = ([p for out in pool.map(evaluate_chunk, tasks) for p in out] if pool
                 is not None else evaluate_chunk((problem, np.asarray(X, float))))
        F, G = [], []
        for x, p in zip(X, preds):
            f = objectives(p, weights)
            g = constraints(p, base, rated, del_each=settings.del_each,
                            bandwidth=settings.bandwidth(problem.model))
            archive.X.append(np.array(x, float))
            archive.predictions.append(p)
            archive.F.append(f)
            archive.G.append(g)
            archive.generation.append(state["generation"])
            F.append([f[first], f[second]])
            G.append(g)
        F = np.nan_to_num(np.array(F), nan=INFEASIBLE * 1e3, posinf=INFEASIBLE * 1e3)
        return F, np.array(G)

    class _Pymoo(PymooProblem):
        def __init__(self):
            super().__init__(n_var=len(lo), n_obj=2, n_ieq_constr=len(CONSTRAINTS), xl=lo,
                             xu=hi)

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"], out["G"] = evaluate(X)

    sampler = qmc.LatinHypercube(d=len(lo), seed=settings.seed)
    start = lo + sampler.random(settings.population - 1) * (hi - lo)
    initial = np.vstack([problem.space.default(problem.template), start])

    def callback(algorithm):
        state["generation"] += 1
        if progress is not None:
            feasible = [f[first] for f, g in zip(archive.F, archive.G) if np.all(g <= 0)]
            progress(state["generation"], settings.generations, len(archive.X),
                     min(feasible) if feasible else math.nan)

    minimize(_Pymoo(), NSGA2(pop_size=settings.population, sampling=initial,
                             eliminate_duplicates=True),
             ("n_gen", settings.generations), seed=settings.seed, verbose=False,
             callback=callback)
    best, front = _choose(archive, first)
    return Result(problem=problem, settings=settings, weights=weights, baseline=base,
                  archive=archive, best=best, front=front, evaluations=len(archive.X),
                  baseline_values=baseline_values)


def _choose(archive, first):
    """(chosen index or None, Pareto-front indices sorted by DEL) of the archive."""
    F = np.array(archive.F)
    G = np.array(archive.G)
    feasible = np.where(np.all(G <= 0.0, axis=1) & np.all(np.isfinite(F), axis=1))[0]
    if len(feasible) == 0:
        return None, np.array([], int)
    best = int(feasible[np.argmin(F[feasible, first])])       # ties: the first evaluated
    pts = F[feasible][:, :2]
    dominated = np.array([np.any(np.all(pts <= p, axis=1) & np.any(pts < p, axis=1))
                          for p in pts])
    front = feasible[~dominated]
    _, unique = np.unique(F[front][:, :2], axis=0, return_index=True)
    front = front[np.sort(unique)]
    front = front[np.lexsort((front, F[front][:, 1], F[front][:, 0]))]
    return best, front


#: Design groups of the attribution: name -> the DISCON entries the group writes
#: (:meth:`fowt_tune.tuning.design_space.DesignSpace.decode`).
GROUP_ENTRIES = {
    "Fl_Kp(U)": ("Fl_Mode", "Fl_n", "Fl_Kp", "Fl_U"),
    "speed PI": ("PC_GS_n", "PC_GS_angles", "PC_GS_KP", "PC_GS_KI", "PC_GS_KD", "PC_GS_TF"),
    "floating-feedback filter": ("F_FlCornerFreq", "F_FlHighPassFreq"),
    "generator-speed low-pass": ("F_LPFType", "F_LPFCornerFreq"),
    "peak shaving": ("PS_Mode", "PS_BldPitchMin"),
}
#: Lifetime figures of :func:`group_steps`: name -> (prediction key, how combined).
STEP_FIGURES = {**OBJECTIVES, "mean_power": ("mean_power", "mean")}


def group_steps(problem, baseline, chosen, weights) -> list:
    """What each design group buys on its own, from file to file (issue 32 item 3).

    Every group's DISCON entries (:data:`GROUP_ENTRIES`) are moved alone from the baseline
    file to the chosen file's values (``alone``), and the chosen file has each group put
    back to the baseline's (``all but``); the lifetime figures (:data:`STEP_FIGURES`,
    combined over the points as the objectives are) come from the problem's predictor.

    Parameters
    ----------
    problem : Problem
    baseline, chosen : mapping
        DISCON values (ROSCO names) of the two files.
    weights : numpy.ndarray, shape (n,)
        Bin probabilities of the points. [-]

    Returns
    -------
    list of dict
        Rows ``step`` (``baseline``, ``alone``, ``all but``, ``chosen``), ``group`` ('' for
        the two files), each figure (SI: N·m, rad, rad/s, W; inf/NaN where a point is
        unstable; the power NaN without a rotor performance file) and its change against
        the baseline, ``<figure>_change`` [-].
    """
    base, best = _plain(baseline), _plain(chosen)
    variants = [("baseline", "", base)]
    variants += [("alone", group, {**base, **{k: best[k] for k in entries if k in best}})
                 for group, entries in GROUP_ENTRIES.items()]
    variants += [("all but", group, {**best, **{k: base[k] for k in entries if k in base}})
                 for group, entries in GROUP_ENTRIES.items()]
    variants.append(("chosen", "", best))
    preds = problem.predict([v for _, _, v in variants])
    rows = []
    for (step, group, _), pred in zip(variants, preds):
        row = {"step": step, "group": group}
        for name, (key, how) in STEP_FIGURES.items():
            v = float(combine(pred[key], weights, how))
            row[name] = v if np.isfinite(v) or name not in OBJECTIVES else math.inf
        rows.append(row)
    for row in rows:
        for name in STEP_FIGURES:
            row[f"{name}_change"] = row[name] / rows[0][name] - 1.0
    return rows


def relaxations(result) -> list:
    """What the constraints cost: the archive's best design with each constraint dropped.

    The evidence behind a DEL target (issue 32 item 4): per constraint of
    :data:`CONSTRAINTS` the evaluated design of lowest objective among those meeting every
    other constraint, and per point the lowest predicted tower DEL (m = 4) among the same
    designs (each point on its own: the best of each need not be one design).

    Parameters
    ----------
    result : Result

    Returns
    -------
    list of dict
        Rows ``relaxed`` (``none`` first, then each constraint name), ``designs`` (how many
        meet the rest), ``archive_index`` (-1 where none), ``objective_change`` (of the
        search's objective against the baseline) [-] and ``del_change`` (n,), the lowest
        per-point DEL change [-] (NaN where no design qualifies).
    """
    a = result.archive
    G = np.array(a.G)
    F = np.array(a.F)
    k = list(OBJECTIVES).index(result.settings.objective)
    f_base = objectives(result.baseline, result.weights)[k]
    dels = np.array([np.asarray(p["tower_del_m4"], float) for p in a.predictions])
    rel = dels / np.asarray(result.baseline["tower_del_m4"], float) - 1.0
    rows = []
    for relaxed in ("none",) + CONSTRAINTS:
        keep = np.array([c != relaxed for c in CONSTRAINTS])
        ok = np.all(G[:, keep] <= 0.0, axis=1) & np.isfinite(F[:, k])
        idx = np.flatnonzero(ok)
        best = int(idx[np.argmin(F[idx, k])]) if len(idx) else -1
        rows.append({"relaxed": relaxed, "designs": int(len(idx)), "archive_index": best,
                     "objective_change": F[best, k] / f_base - 1.0 if len(idx) else math.nan,
                     "del_change": (np.nanmin(np.where(np.isfinite(rel[idx]), rel[idx],
                                                       np.nan), axis=0) if len(idx)
                                    else np.full(rel.shape[1], np.nan))})
    return rows


def rayleigh_bin_probabilities(wind_speeds, iec_class, *, lower=None, upper=None):
    """Probability of the bins around each wind speed under the IEC class's Rayleigh law.

    P(V < v) = 1 − exp(−π/4·(v/V_ave)²). The bins' edges are the midpoints between the
    sorted wind speeds, and ``lower``/``upper`` (default: half a spacing beyond the ends).

    Parameters
    ----------
    wind_speeds : array_like
        Increasing bin centres. [m/s]
    iec_class : str
        ``I``, ``II`` or ``III`` (:data:`IEC_CLASS_MEAN_WIND`).
    lower, upper : float, optional
        Outer edges (e.g. rated and cut-out wind speed). [m/s]

    Returns
    -------
    numpy.ndarray
        Probability of each bin (not normalised). [-]
    """
    v = np.asarray(wind_speeds, float)
    if v.ndim != 1 or len(v) == 0 or np.any(np.diff(v) <= 0):
        raise ValueError("wind speeds must be a non-empty increasing 1-D array")
    v_ave = IEC_CLASS_MEAN_WIND[iec_class]
    half = 0.5 * (np.diff(v) if len(v) > 1 else np.array([1.0]))
    lo = v[0] - half[0] if lower is None else float(lower)
    hi = v[-1] + half[-1] if upper is None else float(upper)
    edges = np.concatenate([[lo], 0.5 * (v[1:] + v[:-1]), [hi]])
    cdf = 1.0 - np.exp(-math.pi / 4.0 * (np.maximum(edges, 0.0) / v_ave) ** 2)
    return np.diff(cdf)
