"""The gain schedule: laws at every operating point, then the coupled closed-loop analysis.

Data flow: case + operating points → :class:`~fowt_tune.core.plant.Plant` → laws (PI, k_tau_g,
k_beta) → analysis (modes, stability interval, NMPZ) → :class:`TuningResult` (a table with
one row per operating point, and the diagnostics).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core import laws, nmpz
from ..findings import DAMPING_TOLERANCE, FLOOR_TOLERANCE
from .diagnostics import Diagnostic, extreme, format_speeds
from ..core.model import Gains
from .inputs import analysis_inputs
from ..inputs.case import REAL_LOOP_STRATEGIES, TARGET_STRATEGIES
from ..inputs.errors import InputError

#: |zeta_coupled − target| above max(abs, rel·target) is "far from the target".
TARGET_TOLERANCE = (0.02, 0.2)
#: Platform participation share below which the modes count as strongly mixed.
MIXED_MODE_SHARE = 0.6
#: Torque compensation (fraction of rated torque at 2 deg, nu_plt) worth a warning.
TORQUE_FRACTION_WARNING = 0.10

#: Columns of schedule.csv, in order, with their units.
SCHEDULE_COLUMNS = {
    "wind_speed": "m/s", "rotor_speed": "rad/s", "pitch": "rad", "above_rated": "bool",
    "k_P": "s", "k_I": "-", "k_tau_g": "N.m.s/rad (HSS)", "k_tau_g_unlimited": "N.m.s/rad",
    "torque_limited": "bool", "torque_comp_fraction": "- (of rated torque, 2 deg at nu_plt)",
    "k_beta": "s", "PC_GS_KP": "s (ROSCO)", "PC_GS_KI": "- (ROSCO)", "Fl_Kp": "s (ROSCO)",
    "nu_plt": "rad/s", "zeta0_plt": "-", "zeta_plt_decoupled": "-",
    "zeta_plt_target": "-", "zeta_plt_coupled": "-", "nu_plt_coupled": "rad/s",
    "zeta_rot_coupled": "-", "nu_rot_coupled": "rad/s", "platform_share": "-",
    "max_real_eig": "1/s", "stable": "bool", "k_beta_reachable": "bool",
    "phi_nmpz": "bool", "phi_nmpz_zero": "rad/s", "omega_nmpz": "bool",
    "omega_nmpz_zero": "rad/s (real part)", "omega_nmpz_zero_imag": "rad/s",
    "m_tau_g_min": "-", "k_beta_stable_min": "s", "k_beta_stable_max": "s",
    "zeta_plt_with_k_tau_g": "- (ROSCO's loop with the paper's k_tau_g, which ROSCO does not run)",
    "zeta_plt_ideal": "- (paper's unfiltered loop)", "nu_plt_ideal": "rad/s (paper's loop)",
    "zeta_rot_ideal": "- (paper's loop)", "nu_rot_ideal": "rad/s (paper's loop)",
    "stable_ideal": "bool (paper's loop)",
}


@dataclass
class TuningResult:
    """A tuned schedule and its analysis.

    Attributes
    ----------
    case : fowt_tune.inputs.case.Case
    points : fowt_tune.inputs.table.OperatingPoints
    plant : fowt_tune.core.plant.Plant
    columns : dict of str -> numpy.ndarray
        One value per operating point for each of :data:`SCHEDULE_COLUMNS` (SI), in order
        (a ``label`` column first when the table names its rows).
    frame : pandas.DataFrame
        The same as a table (property).
    diagnostics : list of Diagnostic
    discon : dict
        The DISCON values (all but the gain schedules) the analysis was run with
        (:func:`fowt_tune.tuning.rosco_parameters.loop_parameters`); the writer writes them.
    design : fowt_tune.tuning.floating_design.FloatingDesign or None
        The ``coupled`` strategy's floating-feedback design (chosen filter, rotor modes).
    inputs : fowt_tune.tuning.inputs.AnalysisInputs or None
        The inputs the result was analysed from (variant ``index``), so that the file's
        gate and the reference tuning read the operating points once (36 ``.lin`` files
        are seconds); None: they are rebuilt from the case.
    index : int
        The variant of ``inputs``.
    settings : fowt_tune.core.rosco_loop.LoopSettings or None
        The loop the main columns were analysed on (what the DISCON values make ROSCO run).
    """

    case: object
    points: object
    plant: object
    columns: dict
    diagnostics: list = field(default_factory=list)
    discon: dict = field(default_factory=dict)
    design: object = None
    inputs: object = field(default=None, repr=False)
    index: int = 0
    settings: object = None
    _frame: object = field(default=None, repr=False)

    @property
    def frame(self):
        """The columns as a pandas DataFrame (built on first use)."""
        if self._frame is None:
            import pandas as pd

            self._frame = pd.DataFrame(self.columns)
        return self._frame

    def to_frame(self):
        """The schedule as a pandas DataFrame, one row per operating point (SI)."""
        return self.frame

    @property
    def warnings(self):
        """The diagnostics of severity ``warning``."""
        return [d for d in self.diagnostics if d.severity == "warning"]

    @property
    def errors(self):
        """The diagnostics of severity ``error``."""
        return [d for d in self.diagnostics if d.severity == "error"]


def analyse(plant, *, zeta_rot, nu_rot, zeta_plt, m_tau_g, strategy, rated_generator_torque,
            k_beta_value=None, max_torque_fraction=np.nan, pitch_amplitude=None,
            intervals=True, settings=None, k_beta_design=None, reachable_design=None,
            speed_pi_law="paper"):
    """Laws and closed-loop analysis, vectorised over every axis of ``plant``.

    Parameters
    ----------
    plant : Plant
        Shape (..., n): operating points last, design variants before.
    zeta_rot, nu_rot, zeta_plt, m_tau_g : array_like
        Targets broadcasting to the plant: [-], [rad/s], [-], [-].
    strategy : str
        One of :data:`fowt_tune.inputs.case.STRATEGIES` for all variants of the call.
    rated_generator_torque : array_like
        [N·m]
    k_beta_value : array_like, optional
        k_beta for strategy ``value``. [s]
    max_torque_fraction : array_like
        Torque-compensation limit as a fraction of rated torque; NaN for none. [-]
    pitch_amplitude : array_like, optional
        Platform pitch amplitude of the limit (and of the reported fraction); default
        :data:`fowt_tune.inputs.case.DEFAULT_PITCH_AMPLITUDE`. [rad]
    intervals : bool
        Compute the stable k_beta interval (the costliest column; batch summaries skip it
        and compute it only for the variants whose files are written).
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs (from the DISCON values to be written); default the paper's
        idealised loop.
    speed_pi_law : str
        ``control.speed_pi``: ``paper`` or ``filtered`` (:func:`speed_pi`).
    k_beta_design, reachable_design : array_like, optional
        k_beta [s] and its reachable flag from the ``coupled`` / ``recommended``
        floating-feedback design (:func:`coupled_design`), used instead of the idealised-loop
        solver.

    Returns
    -------
    dict of str -> numpy.ndarray
        The numeric columns of :data:`SCHEDULE_COLUMNS` (all but the operating point's
        wind_speed, rotor_speed, pitch, above_rated), each of the plant's shape.
    """
    from ..inputs.case import DEFAULT_PITCH_AMPLITUDE, TorqueLimit

    if pitch_amplitude is None:
        pitch_amplitude = DEFAULT_PITCH_AMPLITUDE
    shape = plant.shape

    def full(value):
        return np.broadcast_to(np.asarray(value, float), shape)

    zeta_plt = full(zeta_plt)
    k_P, k_I = speed_pi(plant, full(zeta_rot), full(nu_rot), speed_pi_law, settings)
    k_tau_full = laws.torque_compensation_gain(plant, full(m_tau_g))
    fraction, amplitude = full(max_torque_fraction), full(pitch_amplitude)
    k_tau_g, torque_limited = laws.limit_torque_compensation(
        k_tau_full, plant, rated_generator_torque, TorqueLimit(fraction, amplitude))
    torque_fraction = laws.torque_compensation_fraction(k_tau_g, plant, rated_generator_torque,
                                                        amplitude)

    gains = Gains(k_P=k_P, k_I=k_I, k_beta=np.zeros(shape), k_tau_g=k_tau_g)
    k_beta_formula = laws.k_beta_zeta(plant, zeta_plt)
    reachable = np.ones(shape, bool)
    if strategy == "zeta":
        k_beta = k_beta_formula
    elif strategy in REAL_LOOP_STRATEGIES and k_beta_design is not None:
        k_beta = full(k_beta_design)
        reachable = np.broadcast_to(np.asarray(reachable_design, bool), shape)
    elif strategy in REAL_LOOP_STRATEGIES:
        # no design given (batch --screen ideal: the paper's loop): the coupled k_beta of
        # the loop analysed, point by point (no filter to choose)
        k_beta, reachable = coupled_k_beta(plant, k_P, k_I, zeta_plt, settings)
        k_beta = np.where(np.isfinite(k_beta), k_beta, k_beta_formula)
    elif strategy == "rosco":
        k_beta = laws.k_beta_rosco(plant)
    elif strategy == "none":
        k_beta = np.zeros(shape)
    elif strategy == "value":
        k_beta = full(k_beta_value)
    else:
        raise ValueError(f"unknown k_beta strategy {strategy!r}")
    gains = gains.replace(k_beta=k_beta)
    uses_target = uses_target_strategy(strategy)
    return {
        "k_tau_g_unlimited": k_tau_full, "torque_limited": torque_limited,
        "torque_comp_fraction": torque_fraction,
        "zeta_plt_target": zeta_plt if uses_target else np.full(shape, np.nan),
        "k_beta_reachable": reachable,
        **closed_loop_analysis(plant, gains, intervals=intervals, settings=settings),
    }


def coupled_k_beta(plant, k_P, k_I, zeta_plt, settings=None):
    """k_beta giving the platform mode of a loop the target damping, point by point, with
    the loop's own floating-feedback filter (:func:`fowt_tune.tuning.floating_design.
    design_floating_feedback` over every point at once).

    Parameters
    ----------
    plant : Plant
        Any shape.
    k_P, k_I : numpy.ndarray
        Our convention, the plant's shape. [s], [-]
    zeta_plt : numpy.ndarray
        Target, the plant's shape. [-]
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        Default the paper's loop.

    Returns
    -------
    k_beta : numpy.ndarray
        NaN where no k_beta is stable. [s]
    reachable : numpy.ndarray of bool
    """
    from dataclasses import fields

    from ..core.plant import Plant
    from ..core.rosco_loop import LoopSettings
    from .floating_design import design_floating_feedback

    settings = settings or LoopSettings.ideal()
    shape = plant.shape
    flat = Plant(**{f.name: np.ravel(getattr(plant, f.name)) for f in fields(Plant)})
    fl = settings.F_FlCornerFreq
    d = design_floating_feedback(flat, np.ravel(k_P), np.ravel(k_I), settings,
                                 np.ravel(np.broadcast_to(zeta_plt, shape)),
                                 corners=None if fl is None else (fl[0],),
                                 dampings=None if fl is None else (fl[1],))
    return d.k_beta.reshape(shape), d.reachable.reshape(shape)


def speed_pi(plant, zeta_rot, nu_rot, law="paper", settings=None):
    """The speed PI gains of ``control.speed_pi``.

    ``filtered`` places the rotor-loop roots on ROSCO's filtered loop
    (:func:`fowt_tune.core.rosco_pi.filtered_speed_pi_gains`: the speed low-pass, notches and
    pitch-actuator filter of ``settings``); ``paper`` is the paper's law
    (:func:`fowt_tune.core.laws.speed_pi_gains`), which the former equals without filters.
    Both include the torque law's slope with the speed (VS_ConstPower 1: constant power, as
    ROSCO's toolbox), so the PI roots land on their target in the loop ROSCO runs.

    Parameters
    ----------
    plant : Plant
    zeta_rot, nu_rot : array_like
        Rotor-loop targets: [-], [rad/s].
    law : str
        ``paper`` or ``filtered``.
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs; without it, the paper's law.

    Returns
    -------
    k_P : numpy.ndarray
        [s]
    k_I : numpy.ndarray
        [-]
    """
    if law == "filtered" and settings is not None:
        from ..core.rosco_pi import filtered_speed_pi_gains

        return filtered_speed_pi_gains(plant, zeta_rot, nu_rot, settings)
    slope = 0.0
    if settings is not None:
        from ..core.rosco_loop import constant_power_slope

        slope = constant_power_slope(settings)
    return laws.speed_pi_gains(plant, zeta_rot, nu_rot, slope)


def closed_loop_analysis(plant, gains, intervals=True, settings=None, gen_speed=None):
    """Modes, stability, stable k_beta interval and NMPZ of the loop closed with ``gains``.

    Parameters
    ----------
    plant : Plant
    gains : Gains
        Arrays of the plant's shape.
    intervals : bool
        Compute k_beta_stable_min/max (NaN otherwise).
    settings : fowt_tune.core.rosco_loop.LoopSettings, optional
        The loop ROSCO runs; default (or ``LoopSettings.ideal()``) the paper's loop, whose
        closed-form columns are then the main ones.
    gen_speed : array_like, optional
        Operating generator speed for VS_ConstPower = 1. [rad/s]

    Returns
    -------
    dict of str -> numpy.ndarray
        The gains (ours and ROSCO's) and the analysis columns of :data:`SCHEDULE_COLUMNS`:
        the main columns of the loop of ``settings``, the ``*_ideal`` ones of the paper's.
    """
    from ..core.convention import to_rosco
    from ..core.rosco_loop import LoopSettings, build_loop, loop_modes

    real = settings is not None and settings != LoopSettings.ideal()
    # the paper's loop: every block off, with its torque compensation k_tau_g
    paper = loop_analysis(plant, gains, LoopSettings.ideal(), intervals=intervals and not real)
    ideal = {"zeta_plt_ideal": paper["zeta_plt_coupled"],
             "nu_plt_ideal": paper["nu_plt_coupled"],
             "zeta_rot_ideal": paper["zeta_rot_coupled"],
             "nu_rot_ideal": paper["nu_rot_coupled"], "stable_ideal": paper["stable"]}
    main, with_k_tau_g = paper, paper["zeta_plt_coupled"]
    if real:
        # the loop ROSCO runs: no torque feedback of the platform pitch rate (k_tau_g is the
        # paper's, in the *_ideal columns); what the file would have with it, beside
        rosco = gains.replace(k_tau_g=np.zeros(np.shape(gains.k_tau_g)))
        main = loop_analysis(plant, rosco, settings, intervals=intervals, gen_speed=gen_speed)
        with_k_tau_g = main["zeta_plt_coupled"]
        if np.any(gains.k_tau_g != 0):
            with_k_tau_g = loop_modes(build_loop(plant, gains.k_P, gains.k_I, gains.k_beta,
                                                 gains.k_tau_g, settings=settings,
                                                 gen_speed=gen_speed).A).zeta_plt
    phi_z, omega_z = main.pop("phi_nmpz_zero"), main.pop("omega_zero")
    PC_GS_KP, PC_GS_KI, Fl_Kp = to_rosco(gains.k_P, gains.k_I, gains.k_beta)
    return {
        "k_P": gains.k_P, "k_I": gains.k_I, "k_tau_g": gains.k_tau_g, "k_beta": gains.k_beta,
        "PC_GS_KP": PC_GS_KP, "PC_GS_KI": PC_GS_KI, "Fl_Kp": Fl_Kp,
        "nu_plt": plant.nu_plt, "zeta0_plt": laws.open_loop_platform_damping(plant),
        "zeta_plt_decoupled": laws.decoupled_platform_damping(plant, gains.k_beta),
        **main, "zeta_plt_with_k_tau_g": with_k_tau_g, **ideal,
        "phi_nmpz": phi_z > 0, "phi_nmpz_zero": phi_z,
        "omega_nmpz": omega_z.real > 0, "omega_nmpz_zero": omega_z.real,
        "omega_nmpz_zero_imag": np.abs(omega_z.imag),
        "m_tau_g_min": nmpz.m_tau_g_min(plant),
    }


def loop_analysis(plant, gains, settings, *, intervals=True, gen_speed=None,
                  numeric_zeros=None):
    """Modes, stability, stable k_beta interval and zeros of a loop (:func:`build_loop`):
    ROSCO's with the file's ``settings`` or the paper's (``LoopSettings.ideal()``).

    Parameters
    ----------
    plant : Plant
    gains : Gains
    settings : fowt_tune.core.rosco_loop.LoopSettings
    intervals : bool
        Compute the exact stable k_beta interval.
    gen_speed : array_like, optional
        [rad/s]
    numeric_zeros : bool, optional
        Compute the zeros numerically (:func:`fowt_tune.core.rosco_loop.transmission_zeros`
        of beta_c → phi, omega). Default: only where they
        differ from the paper's closed forms, i.e. with VS_ConstPower = 1 (torque from the
        filtered speed acts through the other input); the actuator, ROSCO's PA filter and the
        measurement filters add poles but no finite zero to beta → phi / omega (the Padé hold
        delay's zero at 4/DT lies beyond ``rosco_loop.ZERO_HORIZON``).

    Returns
    -------
    dict of str -> numpy.ndarray
        zeta_plt_coupled, nu_plt_coupled, zeta_rot_coupled, nu_rot_coupled, platform_share,
        max_real_eig, stable, k_beta_stable_min/max, phi_nmpz_zero (real part of the
        right-most beta → phi zero) and omega_zero (right-most beta → omega zero, complex).
    """
    from ..core.rosco_loop import build_loop, loop_modes, transmission_zeros
    from ..core.rosco_stability import stable_k_beta_interval

    loop = build_loop(plant, gains.k_P, gains.k_I, gains.k_beta, gains.k_tau_g,
                      settings=settings, gen_speed=gen_speed)
    m = loop_modes(loop.A)
    if intervals:
        k_lo, k_hi = stable_k_beta_interval(loop, gains.k_beta)
    else:
        k_lo = k_hi = np.full(m.zeta_plt.shape, np.nan)
    if numeric_zeros is None:
        numeric_zeros = settings.VS_ConstPower == 1
    if not numeric_zeros:
        return {"zeta_plt_coupled": m.zeta_plt, "nu_plt_coupled": m.nu_plt,
                "zeta_rot_coupled": m.zeta_rot, "nu_rot_coupled": m.nu_rot,
                "platform_share": m.platform_share, "max_real_eig": m.max_real,
                "stable": m.stable, "k_beta_stable_min": k_lo, "k_beta_stable_max": k_hi,
                "phi_nmpz_zero": nmpz.phi_zero(plant),
                "omega_zero": nmpz.omega_zeros(plant, gains.k_tau_g)[..., 0]}
    # with k_P = k_I = k_beta = 0 the floating chain (and, at constant torque, the speed
    # chain) is unobservable: left in, its poles would show up as (decoupling) zeros
    bare = settings.replace(F_FlCornerFreq=None, F_FlHighPassFreq=None, F_TwrTopNotch_Ind=())
    if settings.VS_ConstPower != 1:
        bare = bare.replace(F_LPFType=0, F_LPFCornerFreq=None, F_GenSpdNotch_Ind=())
    open_loop = build_loop(plant, 0.0, 0.0, 0.0, gains.k_tau_g, settings=bare,
                           gen_speed=gen_speed)
    phi_z = transmission_zeros(open_loop.A, open_loop.B[..., :, 0], open_loop.C[0])[..., 0]
    omega_z = transmission_zeros(open_loop.A, open_loop.B[..., :, 0], open_loop.C[1])[..., 0]
    return {"zeta_plt_coupled": m.zeta_plt, "nu_plt_coupled": m.nu_plt,
            "zeta_rot_coupled": m.zeta_rot, "nu_rot_coupled": m.nu_rot,
            "platform_share": m.platform_share, "max_real_eig": m.max_real,
            "stable": m.stable, "k_beta_stable_min": k_lo, "k_beta_stable_max": k_hi,
            "phi_nmpz_zero": np.real(phi_z), "omega_zero": omega_z}


def tune(case, points=None, template=None) -> TuningResult:
    """Compute the gain schedule and its closed-loop analysis for a case.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
    points : fowt_tune.inputs.table.OperatingPoints, optional
        Defaults to the case's sensitivity source.
    template : mapping, optional
        DISCON values (ROSCO names) of the template the result will be patched into: the
        loop designed for and analysed is then the template's
        (:func:`fowt_tune.tuning.rosco_parameters.loop_parameters`).

    Returns
    -------
    TuningResult
    """
    return tune_variants(analysis_inputs(case, points=points), [case], template=template)[0]


def tune_variants(inputs, cases, *, template=None) -> list:
    """:func:`tune` of every variant of analysed inputs, in batched calls.

    Each variant's DISCON values and loop are decided as :func:`tune` decides them (its
    ``coupled`` / ``recommended`` filter search is its own); variants that fly the same loop
    are then analysed together (one batched eigen-solve over variants × points), so a study
    costs one analysis per group of equal loops instead of one per variant.

    Parameters
    ----------
    inputs : fowt_tune.tuning.inputs.AnalysisInputs
        Shape (V, n), from :func:`fowt_tune.tuning.inputs.analysis_inputs`.
    cases : list of fowt_tune.inputs.case.Case
        The V variants' cases (the base case with each variant's overrides).
    template : mapping, optional
        As :func:`tune`, for every variant.

    Returns
    -------
    list of TuningResult
        One per variant, each equal to :func:`tune` of its case.
    """
    from .rosco_parameters import loop_parameters, loop_settings

    V, n = inputs.shape
    controls = inputs.controls
    discons, designs, settings_of, groups = [], [], [], {}
    zeta_plt = np.array(np.broadcast_to(np.asarray(controls["zeta_plt"], float), (V, n)))
    k_design = np.full((V, n), np.nan)
    reach_design = np.ones((V, n), bool)
    nu_plt = np.broadcast_to(inputs.plant.nu_plt, (V, n))
    for i, case in enumerate(cases):
        discons.append(loop_parameters(case, nu_plt[i], inputs.above[i], template=template))
        settings_of.append(loop_settings(discons[i]))
        designs.append(None)
    designed = [i for i in range(len(cases)) if controls["strategy"] in REAL_LOOP_STRATEGIES
                and np.asarray(inputs.above[i], bool).any()]
    # variants with the same rotor-loop targets (the same PI gains) designed one after the
    # other: their filter searches share loops and best-reachable searches
    searches = {}
    designed.sort(key=lambda i: (inputs.row("zeta_rot", i).tobytes(),
                                 inputs.row("nu_rot", i).tobytes()))
    for i in designed:
        design = coupled_design(inputs, settings_of[i], cases[i], index=i, shared=searches)
        discons[i].update({"F_FlCornerFreq": tuple(design.settings.F_FlCornerFreq),
                           "F_FlHighPassFreq": design.settings.F_FlHighPassFreq})
        settings_of[i] = design.settings
        k_design[i], reach_design[i] = design.k_beta_all, design.reachable_all
        zeta_plt[i] = design.target_all
        designs[i] = design
    for i in range(len(cases)):
        groups.setdefault((settings_of[i], designs[i] is not None), []).append(i)
    columns = {}
    for (settings, designed), idx in groups.items():
        idx = np.asarray(idx)
        rows = {k: (np.broadcast_to(v, (V, n))[idx] if isinstance(v, np.ndarray) else v)
                for k, v in controls.items()}
        rows["zeta_plt"] = zeta_plt[idx]
        extra = ({"k_beta_design": k_design[idx], "reachable_design": reach_design[idx]}
                 if designed else {})
        cols = analyse(inputs.plant.take(idx), **rows, settings=settings, **extra)
        for k, a in cols.items():
            a = np.broadcast_to(a, (len(idx), n))
            if k not in columns:
                columns[k] = np.empty((V, n), a.dtype)
            columns[k][idx] = a
    results = []
    for i, case in enumerate(cases):
        result = result_of(case, inputs, columns, i)
        result.discon, result.design = discons[i], designs[i]
        result.settings = settings_of[i]
        results.append(result)
    return results


def zeta_plt_floor(case):
    """The floor on the coupled platform damping of a case: ``control.zeta_plt_floor`` or
    :data:`~fowt_tune.inputs.case.DEFAULT_ZETA_PLT_FLOOR`. [-]"""
    from ..inputs.case import DEFAULT_ZETA_PLT_FLOOR

    floor = getattr(case.control, "zeta_plt_floor", None)
    return DEFAULT_ZETA_PLT_FLOOR if floor is None else float(floor)


def coupled_design(inputs, settings, case, index=0, shared=None):
    """The ``coupled`` / ``recommended`` strategies on ROSCO's loop: one floating-feedback
    filter and k_beta per point.

    :func:`fowt_tune.tuning.floating_design.design_floating_feedback` over the above-rated
    points with the case's PI gains; below-rated rows take the k_beta of the nearest
    above-rated point (ROSCO clamps Fl_Kp at the table ends). ``recommended``
    (docs/recommended.md) adds floors on the coupled rotor mode by default
    (zeta_rot >= :data:`~fowt_tune.inputs.case.RECOMMENDED_ZETA_ROT_MIN`, nu_rot >=
    :data:`~fowt_tune.inputs.case.RECOMMENDED_NU_ROT_MIN_FRACTION` x the smallest
    above-rated nu_rot) and, where the target is out of reach, aims at the best reachable
    damping less :data:`~fowt_tune.inputs.case.RECOMMENDED_TARGET_MARGIN` with the same
    filter (the smallest |k_beta| reaching it, not the peak of the damping curve).

    Parameters
    ----------
    inputs : fowt_tune.tuning.inputs.AnalysisInputs
    settings : fowt_tune.core.rosco_loop.LoopSettings
        ROSCO's other filters (from the DISCON values to be written).
    case : fowt_tune.inputs.case.Case
        ``control.zeta_rot_min`` / ``control.nu_rot_min`` floors, when given.
    index : int
        The variant.
    shared : dict, optional
        The filter searches of other variants
        (:func:`~fowt_tune.tuning.floating_design.design_floating_feedback`'s ``shared``).

    Returns
    -------
    fowt_tune.tuning.floating_design.FloatingDesign
        With ``k_beta_all`` [s], ``reachable_all`` and ``target_all`` (the target the
        design aimed at, [-]) over every operating point, and ``lowered`` (bool, above-rated
        points where ``recommended`` lowered the target).
    """
    from ..inputs.case import (RECOMMENDED_NU_ROT_MIN_FRACTION, RECOMMENDED_TARGET_MARGIN,
                               RECOMMENDED_ZETA_ROT_MIN)
    from .floating_design import design_floating_feedback

    plant = inputs.plant.take(index)
    above = np.asarray(inputs.above[index], bool)
    rows = np.where(above)[0]
    nu_rot = np.broadcast_to(inputs.row("nu_rot", index), plant.shape)
    k_P, k_I = speed_pi(plant, np.broadcast_to(inputs.row("zeta_rot", index), plant.shape),
                        nu_rot, inputs.controls["speed_pi_law"], settings)
    target = np.array(np.broadcast_to(np.asarray(inputs.row("zeta_plt", index), float),
                                      plant.shape))
    control = case.control
    zeta_rot_min = getattr(control, "zeta_rot_min", None)
    nu_rot_min = getattr(control, "nu_rot_min", None)
    recommended = control.k_beta_strategy == "recommended"
    if recommended:
        zeta_rot_min = RECOMMENDED_ZETA_ROT_MIN if zeta_rot_min is None else zeta_rot_min
        if nu_rot_min is None:
            nu_rot_min = RECOMMENDED_NU_ROT_MIN_FRACTION * float(np.min(nu_rot[rows]))
    floor = zeta_plt_floor(case)
    design = design_floating_feedback(plant.take(rows), k_P[rows], k_I[rows], settings,
                                      target[rows], zeta_rot_min=zeta_rot_min,
                                      nu_rot_min=nu_rot_min, zeta_floor=floor,
                                      shared=shared)
    lowered = np.zeros(len(rows), bool)
    if recommended and not design.reachable.all():
        best = np.where(np.isfinite(design.zeta_plt), design.zeta_plt, np.nan)
        lowered = ~design.reachable & np.isfinite(best)
        # just below the best reachable, but never below a floor that is within reach
        floor_p = np.minimum(floor, target[rows])
        aim = np.minimum(target[rows], best - RECOMMENDED_TARGET_MARGIN)
        aim = np.where(best >= floor_p, np.maximum(aim, floor_p), aim)
        aim = np.where(lowered, aim, target[rows])
        s = design.settings
        design = design_floating_feedback(plant.take(rows), k_P[rows], k_I[rows], s, aim,
                                          corners=(s.F_FlCornerFreq[0],),
                                          dampings=(s.F_FlCornerFreq[1],),
                                          high_pass=(s.F_FlHighPassFreq,),
                                          zeta_rot_min=zeta_rot_min, nu_rot_min=nu_rot_min,
                                          zeta_floor=floor, shared=shared)
        target[rows] = aim
    k_rows = np.where(np.isfinite(design.k_beta), design.k_beta,
                      laws.k_beta_zeta(plant.take(rows), target[rows]))
    nearest = rows[np.argmin(np.abs(rows[None, :] - np.arange(plant.shape[-1])[:, None]),
                             axis=1)]
    pos = np.searchsorted(rows, nearest)
    design.k_beta_all = k_rows[pos]
    reach = np.ones(plant.shape[-1], bool)
    reach[rows] = design.reachable
    design.reachable_all = reach
    design.target_all = target
    design.lowered = np.zeros(plant.shape[-1], bool)
    design.lowered[rows] = lowered
    design.rows = rows
    return design


def result_of(case, inputs, columns, index=0, *, interval=None) -> TuningResult:
    """The TuningResult of variant ``index`` of analysed inputs.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        The variant's case (for the report and the diagnostics).
    inputs : fowt_tune.tuning.inputs.AnalysisInputs
        Shape (V, n).
    columns : dict of str -> numpy.ndarray
        :func:`analyse` of ``inputs``, broadcasting to (V, n).
    index : int
        The variant.
    interval : tuple of numpy.ndarray, optional
        Its stable k_beta interval (lo, hi) when ``columns`` were analysed without. [s]

    Returns
    -------
    TuningResult
    """
    shape = inputs.shape
    row = {k: (v if np.shape(v) == shape else np.broadcast_to(v, shape))[index]
           for k, v in columns.items()}
    if interval is not None:
        row["k_beta_stable_min"], row["k_beta_stable_max"] = interval
    points = inputs.points[index]
    columns = schedule_columns(points, inputs.above[index], row)
    diagnostics = diagnose(columns, case, points, inputs.row("nu_rot", index))
    return TuningResult(case=case, points=points, plant=inputs.plant.take(index),
                        columns=columns, diagnostics=diagnostics, inputs=inputs, index=index)


def schedule_columns(points, above, analysis) -> dict:
    """The schedule's columns in :data:`SCHEDULE_COLUMNS` order (label first if any).

    Parameters
    ----------
    points : OperatingPoints
    above : numpy.ndarray of bool
        Pitch-controlled rows.
    analysis : dict of str -> numpy.ndarray
        From :func:`analyse`.

    Returns
    -------
    dict of str -> numpy.ndarray
    """
    data = {"wind_speed": points.wind_speed, "rotor_speed": points.rotor_speed,
            "pitch": points.pitch, "above_rated": np.asarray(above, bool), **analysis}
    out = {"label": np.asarray(points.labels, object)} if points.labels else {}
    out.update((name, np.asarray(data[name])) for name in SCHEDULE_COLUMNS)
    return out


def diagnose(columns, case, points, nu_rot, designed_by=None):
    """Warnings about a schedule (pitch-controlled rows only, unless none are).

    Parameters
    ----------
    columns : dict of str -> numpy.ndarray
        The schedule's columns (:data:`SCHEDULE_COLUMNS`), one value per operating point.
    case : fowt_tune.inputs.case.Case
    points : fowt_tune.inputs.table.OperatingPoints
    nu_rot : numpy.ndarray
        Rotor-loop frequency per point. [rad/s]
    designed_by : str, optional
        The k_beta_strategy that designed the gains, for the findings' next step: default
        the case's; for a checked file the one its header declares ("" if none).

    Returns
    -------
    list of Diagnostic
    """
    out = []
    col = {name: np.asarray(value) for name, value in columns.items()}
    above = col["above_rated"].astype(bool)
    ws = col["wind_speed"]
    strategy = case.control.k_beta_strategy

    def add(code, mask, message):
        mask = np.asarray(mask, bool) & above
        if mask.any():
            out.append(Diagnostic(code, "", message.format(at=format_speeds(ws[mask],
                                                                             ws[above])),
                                  tuple(float(w) for w in ws[mask])))

    if not above.any():
        out.append(Diagnostic("no_above_rated", "",
                              "no operating point is above rated: nothing for the pitch "
                              "controller to schedule (check turbine.rated_wind_speed)"))

    mask = ~col["stable"].astype(bool)
    if (mask & above).any():
        worst = col["max_real_eig"][mask & above].max()
        # the interval is exact over every real k_beta: where it is empty, only the PI gains
        # or the filters can make the point stable
        hopeless = mask & above & np.isnan(col["k_beta_stable_min"])
        hint = ""
        if hopeless.any():
            hint = (f"; at {format_speeds(ws[hopeless], ws[above])} no k_beta is stable "
                    "with these PI "
                    "gains and filters")
            fixes = [] if strategy in REAL_LOOP_STRATEGIES else [
                "k_beta_strategy: recommended designs the floating-feedback filter for "
                "this loop"]
            if case.control.speed_pi == "paper":
                fixes.append("control.speed_pi: filtered places the PI's roots on the loop "
                             "ROSCO runs")
            if fixes:
                hint += f" ({'; '.join(fixes)}; docs/recommended.md)"
        add("unstable", mask, "coupled closed loop UNSTABLE at {at} "
            f"(largest eigenvalue real part {worst:.3g} 1/s); see k_beta_stable_min/max"
            + hint)
    add("phi_nmpz", col["phi_nmpz"], "phi-NMPZ (beta→phi zero in the right half-plane) at "
        "{at}: a pitch step first moves the platform the wrong way; no gain removes it "
        "(it is a rotor property)")
    add("omega_nmpz", col["omega_nmpz"], "omega-NMPZ (beta→omega zero in the right "
        "half-plane) at {at}; the paper's torque compensation would remove it from "
        "m_tau_g = m_tau_g_min, but ROSCO 2.10 does not run it")
    no_fix = col["omega_nmpz"] & ~np.isfinite(col["m_tau_g_min"])
    add("omega_nmpz_unfixable", no_fix, "omega-NMPZ at {at} that no m_tau_g >= 0 removes "
        "(the sign assumption dTa/dV·dFa/dbeta/dTa/dbeta > 0 does not hold)")
    add("m_tau_g_min_above_one", col["m_tau_g_min"] > 1.0, "removing the omega-NMPZ at {at} "
        "needs m_tau_g > 1, beyond the Stockhouse range [0, 1]")
    zeta_all = np.asarray(col["zeta_plt_coupled"], float)
    floor_set = getattr(case.control, "zeta_plt_floor", None) is not None
    floor = zeta_plt_floor(case)
    low = ~(zeta_all >= floor - FLOOR_TOLERANCE)   # NaN (no platform mode) counts as below
    if (low & above).any():
        rows = low & above
        value, at = extreme(np.where(np.isfinite(zeta_all), zeta_all, -np.inf)[rows],
                            ws[rows])
        where = ("control.zeta_plt_floor or --zeta-plt-floor" if floor_set else
                 "the default; set control.zeta_plt_floor to make it an error")
        # the next step: a design for the worst point, unless the case has it already
        hint = ("no floating feedback reaches more with this speed PI and filter: "
                "control.speed_pi: filtered or a slower PI (nu_rot) raise it"
                if (strategy if designed_by is None else designed_by) == "recommended" else
                "k_beta_strategy: recommended designs the floating feedback for the worst "
                "point; or slow the PI, nu_rot")
        message = (f"coupled platform damping below the floor {floor:g} ({where}) at {{at}}: "
                   f"lowest {value:.3g} at {at}, whatever the strategy and target ({hint})")
        if floor_set:
            add("damping_below_floor", low, message)
        else:
            add("damping_below_default_floor", low, message)
    target = np.asarray(col.get("zeta_plt_target", np.full(len(ws), np.nan)), float)
    has_target = np.isfinite(target)
    if (has_target & above).any():
        zeta = col["zeta_plt_coupled"]
        low = has_target & (zeta < target - DAMPING_TOLERANCE)
        if (low & above).any():
            gap = (target - zeta)[low & above].max()
            add("damping_below_target", low, "coupled platform damping more than "
                f"{DAMPING_TOLERANCE:g} below the declared target zeta_plt at {{at}} (up to "
                f"{gap:.3f} below; compare zeta_plt_coupled with zeta_plt_target)")
        tol = np.maximum(TARGET_TOLERANCE[0], TARGET_TOLERANCE[1] * np.abs(target))
        add("target_missed", has_target & (zeta - target > tol), "coupled platform damping "
            "far above the target zeta_plt at {at} (the formula ignores the speed PI loop; "
            "compare zeta_plt_coupled with zeta_plt_target)")
        # only the formula turns a target below zeta0_plt into k_beta < 0; the coupled
        # design aims at the closed loop, whose damping without k_beta is another number
        add("zeta_plt_below_natural", has_target & (target < col["zeta0_plt"])
            & (strategy == "zeta"), "the target "
            "zeta_plt is below the natural platform damping zeta0_plt at {at}: the tuning "
            "REMOVES platform damping (k_beta < 0, Fl_Kp > 0)")
    if strategy == "recommended" and has_target.any():
        from .inputs import per_point

        try:
            asked = per_point(case.control.zeta_plt, ws, "control.zeta_plt", case.path)
        except InputError:  # a checked file's points outside the case's schedule
            asked = target
        add("target_lowered", has_target & (target < asked - 1e-9), "strategy "
            "'recommended' aims below the requested zeta_plt at {at}, where it is out of "
            "reach (at the best reachable damping less 0.01; schedule.csv's zeta_plt_target)")
    if strategy in REAL_LOOP_STRATEGIES and "k_beta_reachable" in col:
        add("target_unreachable", ~col["k_beta_reachable"].astype(bool), "no stable k_beta "
            "reaches the target zeta_plt in ROSCO's filtered loop at {at} (over the searched "
            "floating-feedback filters and the rotor-mode floors); k_beta set to the stable "
            "value of largest platform damping (or to the zeta formula where none is stable)")
    nu_plt = col["nu_plt"]
    near = (nu_rot / nu_plt > 0.5) & (nu_rot / nu_plt < 2.0)
    add("nu_rot_near_nu_plt", near, "nu_rot is within a factor 2 of the platform frequency "
        "nu_plt at {at}: rotor and platform modes interact strongly")
    kp = col["k_P"]
    first = kp[above][0] if above.any() else 0.0
    add("k_P_sign_change", np.sign(kp) != np.sign(first), "k_P changes sign across the "
        "above-rated schedule (so does PC_GS_KP) at {at}")
    add("mixed_modes", col["platform_share"] < MIXED_MODE_SHARE, "platform and rotor modes "
        "are strongly mixed at {at} (platform participation of the 'platform' mode < "
        f"{MIXED_MODE_SHARE:.0%}): modal dampings are less meaningful")
    if "torque_limited" in col:
        add("torque_limited", col["torque_limited"], "torque compensation limited at {at} "
            "(control.torque_compensation_limit)")
    torque = (col["k_tau_g"] != 0) & above
    if torque.any() and "zeta_plt_with_k_tau_g" in col:
        zeta, with_it = (np.asarray(col[k], float) for k in ("zeta_plt_coupled",
                                                             "zeta_plt_with_k_tau_g"))
        # the gate's bars: the declared target less its tolerance, and the floor
        met = floor - FLOOR_TOLERANCE
        bar = np.where(has_target, np.fmax(target - DAMPING_TOLERANCE, met), met)
        needed = torque & ~(zeta >= bar) & (with_it >= bar)
        if needed.any():
            low, low_at = extreme(np.where(np.isfinite(zeta), zeta, -np.inf)[needed],
                                  ws[needed])
            asked = ("its declared target zeta_plt (less 0.02) and the floor "
                     f"{floor:g}" if (has_target & needed).any() else f"the floor {floor:g}")
            add("k_tau_g_needed", needed, f"the file reaches {asked} at {{at}} only with "
                "its generator-torque feedback k_tau_g (FT_TauG_*), which ROSCO 2.10 does "
                "not run: ROSCO will deliver zeta_plt_coupled "
                f"{np.min(zeta[needed]):.3g} to {np.max(zeta[needed]):.3g} there (lowest "
                f"{low:.3g} at {low_at}), against {np.min(with_it[needed]):.3g} to "
                f"{np.max(with_it[needed]):.3g} with k_tau_g; fix: control.m_tau_g: 0 and a "
                "k_beta designed for the loop ROSCO runs (k_beta_strategy: recommended)")
        lost_rows = torque & ~needed
        gap = with_it - zeta
        if lost_rows.any():
            lost, lost_at = extreme(gap[lost_rows], ws[lost_rows], largest=True)
            add("k_tau_g_damping_lost", lost_rows, "k_tau_g is non-zero at {at}, but ROSCO "
                "2.10 does not run a generator-torque feedback of the platform pitch rate "
                "(DISCON.IN carries it in the FOWT-TUNE EXTRA section, FT_TauG_*): the file's "
                f"platform damping is zeta_plt_coupled {np.min(zeta[lost_rows]):.3g} to "
                f"{np.max(zeta[lost_rows]):.3g}, against "
                f"{np.min(with_it[lost_rows]):.3g} to {np.max(with_it[lost_rows]):.3g} with "
                f"it (up to {lost:.3g} lost, at {lost_at}; schedule.csv's "
                "zeta_plt_with_k_tau_g); without it the file still meets its declared target "
                "and floor there")
    if case.control.torque_compensation_limit is None and "torque_comp_fraction" in col:
        add("torque_comp_large", col["torque_comp_fraction"] > TORQUE_FRACTION_WARNING,
            "torque compensation asks more than "
            f"{TORQUE_FRACTION_WARNING:.0%} of rated torque for a 2 deg platform oscillation "
            "at nu_plt at {at}; consider control.torque_compensation_limit")
    out += sign_diagnostics(points, above)
    return out


def sign_diagnostics(points, above):
    """Warnings where a formula's sign assumption does not hold (method.md §1, §4, §6).

    Parameters
    ----------
    points : OperatingPoints
        Sensitivities per rotor speed.
    above : numpy.ndarray of bool
        Pitch-controlled rows (the only ones checked).

    Returns
    -------
    list of Diagnostic
    """
    out = []
    ws = points.wind_speed
    checks = [
        ("sign_dTa_dbeta", points.dTa_dbeta >= 0, "dTa/dbeta >= 0 at {at}: the PI law then "
         "gives k_I <= 0 and the NMPZ conditions as printed (eq. cond_nmpz, cond_nmpz2) "
         "assume dTa/dbeta < 0"),
        ("sign_dFa_dbeta", points.dFa_dbeta > 0, "dFa/dbeta > 0 at {at}: k_beta > 0 then "
         "REMOVES platform damping (the zeta formula still holds)"),
        ("sign_dTa_dOmega", points.dTa_dOmega >= 0, "dTa/dOmega >= 0 at {at}: the rotor is "
         "aerodynamically unstable without control"),
        ("sign_dFa_dV", points.dFa_dV <= 0, "dFa/dV <= 0 at {at}: thrust does not damp the "
         "platform"),
    ]
    for code, mask, message in checks:
        mask = np.asarray(mask) & above
        if mask.any():
            out.append(Diagnostic(code, "", message.format(at=format_speeds(ws[mask],
                                                                             ws[above])),
                                  tuple(float(w) for w in ws[mask])))
    return out


def uses_target_strategy(strategy) -> bool:
    """True for the strategies that aim at control.zeta_plt."""
    return strategy in TARGET_STRATEGIES
