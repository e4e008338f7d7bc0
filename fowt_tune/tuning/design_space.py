"""The design space of ``fowt-tune optimize``: what it may change in a DISCON.IN (issue 32 item 1).

A design is a vector x of :class:`Parameter` values; :meth:`DesignSpace.decode` turns it into
the DISCON values it changes (ROSCO names and signs, through
:func:`fowt_tune.core.convention.to_rosco`), which are patched into the template's values
(every other line stays the template's). The parameters:

| parameter | DISCON.IN | bounds | parameterisation |
|---|---|---|---|
| ``fl_kp_<k>`` | Fl_Kp, Fl_U, Fl_n | −30 … 0 s | one value per knot of :attr:`DesignSpace.fl_knots` (Fl_U = the knots): ROSCO interpolates Fl_Kp linearly in its wind-speed estimate between them and holds the end values |
| ``pi_omega_<k>``, ``pi_zeta_<k>`` | PC_GS_KP, PC_GS_KI (PC_GS_angles = the steady pitch of the case's above-rated points) | 0.1 … 0.4 rad/s, 0.3 … 2.5 | omega and zeta of the PI law (the paper's and ROSCO's toolbox law, :func:`fowt_tune.core.laws.speed_pi_gains`) at the knots of :attr:`DesignSpace.pi_knots`; between them the template's own law (its PC_GS gains inverted at every point) moved by the piecewise-linear difference at the knots, so the default design is the template's PI at every point (linear in wind speed without a usable template schedule); the gains of each point follow from its sensitivities, and ROSCO interpolates them linearly in pitch |
| ``fl_corner``, ``fl_damping`` | F_FlCornerFreq | 0.05 … 1.5 rad/s, 0.2 … 1.5 | the floating-feedback low-pass |
| ``fl_highpass`` | F_FlHighPassFreq | 0.001 … 0.15 rad/s | the floating-feedback high-pass |
| ``lpf_type`` | F_LPFType | 1 or 2 | generator-speed low-pass order (F_LPFDamping stays the template's) |
| ``lpf_corner`` | F_LPFCornerFreq | 0.3 … 3 rad/s | its corner |
| ``ps_mode`` | PS_Mode, PS_BldPitchMin | 0, 1 or 2 | 0: peak shaving off (PS_Mode 0); 1: the template's own minimum-pitch table (PS_Mode 1); 2: the table of ``ps_percent`` (PS_Mode 1) |
| ``ps_percent`` | PS_BldPitchMin | 0.75 … 1 | the toolbox's peak shaving: the minimum pitch holding the thrust to this fraction of the largest steady thrust, on the template's PS_WindSpeeds (:func:`fowt_tune.tuning.rosco_defaults.peak_shaving_min_pitch`), rounded to 0.01; the template's own entries below its first fine-pitch entry (the toolbox's low-wind minimum-pitch saturation) are kept |

The two choices (``lpf_type``, ``ps_mode``) are searched as reals on [lowest − 0.5,
highest + 0.5] and rounded, so a population-based search treats them like the others.
Knots: :data:`FL_KNOTS` and :data:`PI_KNOTS` equally spaced from the lowest to the highest
above-rated wind speed of the case. The default design (:meth:`DesignSpace.default`)
is the template's own values where the template has them (its Fl_Kp at the knots, filters,
speed low-pass, its own peak-shaving table when its PS_Mode is on, and the omega and zeta of the
PI law that give its PC_GS_KP/KI at the PI knots) and ROSCO's IEA-15 PI (omega 0.2 rad/s,
zeta 1.0) where it has none.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Knots of Fl_Kp(U) and of the PI's omega(U), zeta(U). [-]
FL_KNOTS = 4
PI_KNOTS = 3
#: ps_percent is rounded to this step (peak-shaving tables are cached per value). [-]
PS_STEP = 0.01


@dataclass(frozen=True)
class Parameter:
    """One design parameter.

    Attributes
    ----------
    name : str
    lower, upper : float
        Bounds (for a choice: the smallest and largest option).
    unit : str
    choice : bool
        An integer option (searched as a real on [lower − 0.5, upper + 0.5], rounded).
    meaning : str
    """

    name: str
    lower: float
    upper: float
    unit: str
    choice: bool = False
    meaning: str = ""

    @property
    def search_bounds(self):
        """(lower, upper) of the real the search varies."""
        if self.choice:
            return self.lower - 0.5, self.upper + 0.5 - 1e-9
        return self.lower, self.upper


@dataclass
class DesignSpace:
    """The parameters, their knots and what a design changes in the DISCON.IN.

    Attributes
    ----------
    parameters : tuple of Parameter
    fl_knots, pi_knots : numpy.ndarray
        Wind speeds of the Fl_Kp and PI knots. [m/s]
    wind_speed, pitch : numpy.ndarray
        The case's above-rated points (PC_GS_angles = pitch, increasing). [m/s], [rad]
    plant : fowt_tune.core.plant.Plant
        Their plant (the PI law's sensitivities).
    ps_schedule : dict or None
        Steady schedule on the template's PS_WindSpeeds for peak shaving: ``wind_speed``,
        ``tsr``, ``pitch`` and the Cp surface, fine pitch, air density, rotor radius.
    pi_shape : tuple of numpy.ndarray or None
        The template's own PI law at every point, (omega [rad/s], zeta [-]): between the
        knots the decoded omega(U), zeta(U) follow it, moved by the piecewise-linear
        difference at the knots (None: linear between the knots).
    """

    parameters: tuple
    fl_knots: np.ndarray
    pi_knots: np.ndarray
    wind_speed: np.ndarray
    pitch: np.ndarray
    plant: object
    ps_schedule: dict | None = None
    pi_shape: tuple | None = None
    _ps_cache: dict = field(default_factory=dict, repr=False)

    @property
    def names(self):
        """Parameter names, in vector order."""
        return tuple(p.name for p in self.parameters)

    @property
    def bounds(self):
        """(lower, upper) arrays of the search."""
        b = np.array([p.search_bounds for p in self.parameters], float)
        return b[:, 0], b[:, 1]

    def values(self, x) -> dict:
        """The design's parameter values by name (choices rounded; ps_percent to PS_STEP).

        Parameters
        ----------
        x : array_like, shape (n_parameters,)

        Returns
        -------
        dict
        """
        x = np.asarray(x, float)
        out = {}
        for p, value in zip(self.parameters, x):
            if p.choice:
                value = float(min(max(round(value), p.lower), p.upper))
            elif p.name == "ps_percent":
                value = round(round(value / PS_STEP) * PS_STEP, 6)
            out[p.name] = float(value)
        return out

    def vector(self, values: dict) -> np.ndarray:
        """The design vector of parameter values by name (clipped to the bounds)."""
        lo, hi = self.bounds
        return np.clip(np.array([values[n] for n in self.names], float), lo, hi)

    def default(self, template) -> np.ndarray:
        """The design closest to a template (module docstring).

        Parameters
        ----------
        template : mapping
            DISCON values (``.get``).

        Returns
        -------
        numpy.ndarray
        """
        from ..core.rosco_loop import gains_from_discon

        g = template.get
        _, _, k_beta = gains_from_discon(template, np.zeros(len(self.fl_knots)), self.fl_knots)
        values = {f"fl_kp_{i}": -float(k) for i, k in enumerate(k_beta)}
        omega, zeta = self._template_pi(template)
        values.update({f"pi_omega_{i}": w for i, w in enumerate(omega)})
        values.update({f"pi_zeta_{i}": z for i, z in enumerate(zeta)})
        # without the template's filter, ROSCO's toolbox's: second order at the platform
        # frequency, damping 1
        nu_plt = float(np.nanmean(np.asarray(self.plant.nu_plt, float)))
        corner = np.atleast_1d(np.asarray(g("F_FlCornerFreq", [nu_plt, 1.0]), float))
        values.update(fl_corner=float(corner[0]),
                      fl_damping=float(corner[1]) if len(corner) > 1 else 1.0,
                      fl_highpass=float(g("F_FlHighPassFreq", 0.01042) or 0.01042),
                      lpf_type=float(g("F_LPFType", 1) or 1),
                      lpf_corner=float(g("F_LPFCornerFreq", 1.0) or 1.0),
                      ps_mode=float(int(g("PS_Mode", 0) or 0) > 0), ps_percent=0.8)
        return self.vector(values)

    def _template_pi(self, template, at=None):
        """omega and zeta of the PI law that give the template's gains at the wind speeds
        ``at`` [m/s] (default: at the points, interpolated to the PI knots; the law
        inverted: nu² = −k_I·b, zeta = (−k_P·b − a_r)/(2·nu)); ROSCO's IEA-15 PI (0.2
        rad/s, 1.0) where the template has no usable schedule."""
        if at is None:                      # the law at the points, read at the knots
            omega, zeta = self._template_pi(template, self.wind_speed)
            return (list(np.interp(self.pi_knots, self.wind_speed, omega)),
                    list(np.interp(self.pi_knots, self.wind_speed, zeta)))
        omega, zeta, ok = template_pi_law(template, self.wind_speed, self.pitch, self.plant, at)
        return (list(np.where(ok, omega, 0.2).astype(float)),
                list(np.where(ok, zeta, 1.0).astype(float)))

    def decode(self, x) -> dict:
        """The DISCON values a design changes (ROSCO names and signs).

        Parameters
        ----------
        x : array_like, shape (n_parameters,)

        Returns
        -------
        dict
            PC_GS_n/angles/KP/KI/KD/TF, Fl_Mode/Fl_n/Fl_Kp/Fl_U, F_FlCornerFreq,
            F_FlHighPassFreq, F_LPFType, F_LPFCornerFreq, PS_Mode and (peak shaving on)
            PS_BldPitchMin.
        """
        from ..core import laws
        from ..core.convention import to_rosco

        v = self.values(x)
        n_pi = len(self.pi_knots)
        at_knots = [np.array([v[f"pi_{q}_{i}"] for i in range(n_pi)]) for q in ("omega", "zeta")]
        if self.pi_shape is None:
            omega, zeta = (np.interp(self.wind_speed, self.pi_knots, k) for k in at_knots)
        else:
            omega, zeta = (shape + np.interp(self.wind_speed, self.pi_knots,
                                             k - np.interp(self.pi_knots, self.wind_speed, shape))
                           for shape, k in zip(self.pi_shape, at_knots))
        k_P, k_I = laws.speed_pi_gains(self.plant, zeta, omega)
        fl = np.array([v[f"fl_kp_{i}"] for i in range(len(self.fl_knots))])
        kp, ki, _ = to_rosco(k_P, k_I, -fl)
        n = len(self.wind_speed)
        out = {"PC_GS_n": n, "PC_GS_angles": tuple(self.pitch), "PC_GS_KP": tuple(kp),
               "PC_GS_KI": tuple(ki), "PC_GS_KD": (0.0,) * n, "PC_GS_TF": (0.0,) * n,
               "Fl_Mode": 2, "Fl_n": len(fl), "Fl_Kp": tuple(fl + 0.0),
               "Fl_U": tuple(self.fl_knots),
               "F_FlCornerFreq": (v["fl_corner"], v["fl_damping"]),
               "F_FlHighPassFreq": v["fl_highpass"],
               "F_LPFType": int(v["lpf_type"]), "F_LPFCornerFreq": v["lpf_corner"],
               "PS_Mode": int(v["ps_mode"] > 0)}
        if v["ps_mode"] == 2 and self.ps_schedule is not None:
            out["PS_BldPitchMin"] = self._peak_shaving(v["ps_percent"])
        return out

    def _peak_shaving(self, ps_percent):
        hit = self._ps_cache.get(ps_percent)
        if hit is None:
            from .rosco_defaults import peak_shaving_min_pitch

            s = self.ps_schedule
            shaved = peak_shaving_min_pitch(
                s["surface"], s["wind_speed"], s["tsr"], s["pitch"], s["fine_pitch"],
                ps_percent, s["air_density"], s["rotor_radius"])
            # the template's low-wind part (the toolbox's Cp-maximising minimum pitch where
            # the minimum rotor speed holds the TSR up) stays: up to its first fine-pitch entry
            kept = s["template_table"]
            at_fine = np.where(kept <= s["fine_pitch"] + 1e-9)[0]
            first = int(at_fine[0]) if len(at_fine) else 0
            shaved[:first] = kept[:first]
            hit = tuple(float(p) for p in shaved)
            self._ps_cache[ps_percent] = hit
        return hit


def design_space(case, template, *, wind_speed, pitch, plant, fl_knots=FL_KNOTS,
                 pi_knots=PI_KNOTS):
    """The design space of a case's above-rated points, patched into a template.

    Parameters
    ----------
    case : fowt_tune.inputs.case.Case
        Its turbine and rotor performance file (peak shaving).
    template : mapping
        DISCON values of the file the design is patched into (PS_WindSpeeds).
    wind_speed, pitch : array_like, shape (n,)
        The above-rated points (PC_GS_angles = pitch, increasing). [m/s], [rad]
    plant : fowt_tune.core.plant.Plant
        Their 2-DOF plant, shape (n,) (the PI law's sensitivities).
    fl_knots, pi_knots : int
        Number of knots. [-]

    Returns
    -------
    DesignSpace
    """
    u = np.asarray(wind_speed, float)
    pitch = np.asarray(pitch, float)
    if np.any(np.diff(pitch) <= 0):
        from ..inputs.errors import InputError

        raise InputError("steady pitch is not strictly increasing over the above-rated "
                         "points; ROSCO schedules its gains on pitch (PC_GS_angles)")
    fl = np.linspace(u[0], u[-1], fl_knots) if len(u) > 1 else u[:1]
    pi = np.linspace(u[0], u[-1], pi_knots) if len(u) > 1 else u[:1]
    params = [Parameter(f"fl_kp_{i}", -30.0, 0.0, "s", meaning=f"Fl_Kp at {k:.4g} m/s")
              for i, k in enumerate(fl)]
    params += [Parameter(f"pi_omega_{i}", 0.1, 0.4, "rad/s",
                         meaning=f"PI law omega at {k:.4g} m/s") for i, k in enumerate(pi)]
    params += [Parameter(f"pi_zeta_{i}", 0.3, 2.5, "-", meaning=f"PI law zeta at {k:.4g} m/s")
               for i, k in enumerate(pi)]
    params += [
        Parameter("fl_corner", 0.05, 1.5, "rad/s", meaning="F_FlCornerFreq frequency"),
        Parameter("fl_damping", 0.2, 1.5, "-", meaning="F_FlCornerFreq damping"),
        Parameter("fl_highpass", 0.001, 0.15, "rad/s", meaning="F_FlHighPassFreq"),
        Parameter("lpf_type", 1, 2, "-", choice=True, meaning="F_LPFType (1st/2nd order)"),
        Parameter("lpf_corner", 0.3, 3.0, "rad/s", meaning="F_LPFCornerFreq"),
        Parameter("ps_mode", 0, 2, "-", choice=True,
                  meaning="peak shaving: 0 off, 1 the template's table, 2 ps_percent's"),
        Parameter("ps_percent", 0.75, 1.0, "-", meaning="peak-shaving thrust fraction"),
    ]
    omega, zeta, ok = template_pi_law(template, u, pitch, plant, u)
    return DesignSpace(parameters=tuple(params), fl_knots=fl, pi_knots=pi, wind_speed=u,
                       pitch=pitch, plant=plant,
                       ps_schedule=_ps_schedule(case, template),
                       pi_shape=(omega, zeta) if np.all(ok) else None)


def template_pi_law(template, wind_speed, pitch, plant, at):
    """omega and zeta of the PI law that give a template's PC_GS gains (the law inverted:
    nu² = −k_I·b, zeta = (−k_P·b − a_r)/(2·nu), at the points' sensitivities interpolated).

    Parameters
    ----------
    template : mapping
        DISCON values (PC_GS_angles, PC_GS_KP, PC_GS_KI).
    wind_speed, pitch : numpy.ndarray, shape (n,)
        The points and their steady pitch. [m/s], [rad]
    plant : fowt_tune.core.plant.Plant
        Their sensitivities.
    at : array_like
        Wind speeds of the answer. [m/s]

    Returns
    -------
    omega : numpy.ndarray
        [rad/s]
    zeta : numpy.ndarray
        [-]
    ok : numpy.ndarray of bool
        Where the template's gains give a positive omega and finite values (all False
        without a usable schedule).
    """
    from ..core.rosco_loop import gains_from_discon

    at = np.atleast_1d(np.asarray(at, float))
    try:
        k_P, k_I, _ = gains_from_discon(template, np.interp(at, wind_speed, pitch), at)
        a = np.interp(at, wind_speed, plant.a * plant.dTa_dOmega)
        b = np.interp(at, wind_speed, plant.a * plant.dTa_dbeta)
        with np.errstate(invalid="ignore", divide="ignore"):
            nu = np.sqrt(-np.asarray(k_I, float) * b)
            zeta = (-np.asarray(k_P, float) * b - a) / (2.0 * nu)
    except (TypeError, ValueError):
        nan = np.full(at.shape, np.nan)
        return nan, nan, np.zeros(at.shape, bool)
    return nu, zeta, np.isfinite(nu) & np.isfinite(zeta) & (nu > 0)


def _ps_schedule(case, template):
    """The steady schedule on the template's PS_WindSpeeds (None without a Cp file)."""
    perf = getattr(case, "performance_file", None)
    v = template.get("PS_WindSpeeds")
    if perf is None or v is None:
        return None
    from ..readers.cp_surface import read_cp_surface
    from ..aero.rotor import steady_schedule

    t = case.turbine
    surface = read_cp_surface(perf)
    v = np.atleast_1d(np.asarray(v, float))
    opts = case.cp_surface_options or {}
    steady = steady_schedule(surface, rotor_radius=float(t.rotor_radius),
                             air_density=float(t.air_density),
                             rated_rotor_speed=float(t.rated_rotor_speed),
                             rated_power=float(t.rated_power),
                             generator_efficiency=float(t.generator_efficiency),
                             min_rotor_speed=float(opts.get("min_rotor_speed") or 0.0),
                             min_pitch=float(t.min_pitch),
                             tsr_operational=opts.get("tsr_operational"), wind_speeds=v)
    tsr = np.asarray(steady.rotor_speed, float) * float(t.rotor_radius) / v
    kept = np.atleast_1d(np.asarray(template.get("PS_BldPitchMin", np.zeros(len(v))), float))
    if len(kept) != len(v):
        kept = np.full(len(v), float(t.min_pitch))
    return {"surface": surface, "wind_speed": v, "tsr": tsr, "template_table": kept,
            "pitch": np.asarray(steady.pitch, float), "fine_pitch": float(t.min_pitch),
            "air_density": float(t.air_density), "rotor_radius": float(t.rotor_radius)}
