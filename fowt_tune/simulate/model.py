"""The nonlinear, quasi-steady 2-DOF FOWT model flown in the time domain.

States x = (Omega_r, phi, phidot, beta): rotor (LSS) speed [rad/s], platform pitch [rad,
positive nose-down], its rate [rad/s], actual collective blade pitch [rad, positive to
feather]. Inputs held over a controller step: the pitch command beta_c [rad] and the generator
torque Tg [N·m, HSS] from ROSCO; the wind v(t) [m/s] and wave pitch moment tau_w(t) [N·m]
from :mod:`.environment`. Equations (SI, conventions of docs/method.md §1)::

    v_r      = v − h_t·phidot                                   relative wind at the rotor
    lambda   = Omega_r·R / v_r                                  tip-speed ratio
    Ta       = ½·rho·pi·R²·v_r³·Cp(lambda, beta) / Omega_r      aerodynamic torque (LSS)
    Fa       = ½·rho·pi·R²·v_r²·Ct(lambda, beta)                rotor thrust
    J_r·dOmega_r/dt = Ta − N_g·Tg                               drivetrain, rigid, lossless
    J_t·phi'' + D_t·phi' + D_q·|phi'|·phi' + K_t·phi
                                    = h_t·Fa + tau_w(t)          platform pitch
    dbeta/dt = (beta_c − beta)·w_a                              first-order pitch actuator
    P_el     = eta_g·Tg·N_g·Omega_r                             electrical power

Cp and Ct are the bicubic splines of :mod:`fowt_tune.aero.rotor` (the same
interpolant as the operating schedule and its derivatives); lambda and beta are clipped to the
surface (the number of clipped evaluations is reported, never silently extrapolated).
phi is measured from the platform's still-water, no-wind equilibrium and the mean offset
h_t·mean(Fa)/K_t is kept. The generator efficiency eta_g converts mechanical to electrical
power only: with ROSCO's rated torque VS_RtTq = P/(eta_g·Omega_g) the steady aerodynamic
power above rated is P/eta_g, as in the operating schedule.

Tower-base fore-aft bending moment (rigid tower and RNA, positive for a downwind bending)::

    M_tb = Fa·(h_t − z_b) + Σ_i m_i·(z_i − z_b)·(g·sin phi − z_i·phi'') − I_tw·phi''

with masses m_i at heights z_i above the pitch axis (the RNA lumped at the hub, the tower
lumped at its centre of mass, I_tw the tower's pitch inertia about its own centre of mass),
z_b the tower-base height. The inertial term uses the rotational acceleration of the rigid
platform only (surge and heave are not modelled).

Integration: classical RK4 with a fixed step equal to the controller step dt; the commands
are held (zero-order hold) over the step, the wind and wave inputs are sampled at t, t+dt/2
and t+dt.

Validity and what is left out: small platform pitch (sin phi ≈ phi in the restoring moment,
the thrust arm h_t·cos phi ≈ h_t and the rotor-normal wind v_r·cos phi ≈ v_r — 1 % on the
wind at 8°), linear hydrostatics and mooring about the pitch axis, constant added mass
(zero-frequency value in J_t) and linear damping D_t (no radiation memory); viscous drag
only as the optional quadratic pitch damping D_q [N·m·s²/rad²] (default 0, as in the linear
analysis, which sees it as zero at small amplitude),
no surge/heave, rigid blades, tower and drivetrain (no tower or drivetrain modes, so no 3P or
tower-notch interaction), uniform hub-point wind (no shear, rotor averaging or dynamic
inflow: quasi-steady aerodynamics, valid for changes slower than ~R/v ≈ 10 s), no tilt, yaw
or gearbox losses.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..core.full_plant import Structure  # noqa: F401  (the rigid tower: one model)
from ..inputs.errors import InputError

#: Default pitch-actuator bandwidth (first order). [rad/s]
DEFAULT_ACTUATOR_BANDWIDTH = 2.0 * math.pi
GRAVITY = 9.80665


@dataclass
class FowtModel:
    """Parameters of the nonlinear model (SI; see the module docstring).

    Attributes
    ----------
    rotor_inertia : float
        J_r, LSS. [kg·m²]
    gearbox_ratio : float
        N_g. [-]
    generator_efficiency : float
        eta_g. [-]
    hub_height : float
        h_t above the pitch axis. [m]
    rotor_radius : float
        R. [m]
    air_density : float
        rho. [kg/m³]
    pitch_inertia, pitch_damping, pitch_stiffness : float
        J_t [kg·m²], D_t [N·m·s/rad], K_t [N·m/rad].
    performance_file : Path
        ROSCO Cp/Ct file the surface is read from.
    actuator_bandwidth : float
        w_a; ``inf`` for an ideal actuator. [rad/s]
    structure : Structure
    quadratic_damping : float
        D_q, quadratic platform pitch damping (viscous drag). [N·m·s²/rad²]
    """

    rotor_inertia: float
    gearbox_ratio: float
    generator_efficiency: float
    hub_height: float
    rotor_radius: float
    air_density: float
    pitch_inertia: float
    pitch_damping: float
    pitch_stiffness: float
    performance_file: Path
    actuator_bandwidth: float = DEFAULT_ACTUATOR_BANDWIDTH
    structure: Structure = field(default_factory=Structure)
    quadratic_damping: float = 0.0

    @classmethod
    def from_case(cls, case, *, actuator_bandwidth=DEFAULT_ACTUATOR_BANDWIDTH,
                  structure: Structure | None = None, performance_file=None,
                  quadratic_damping: float | None = None) -> "FowtModel":
        """The model of a loaded case (turbine, platform and its performance file).

        Parameters
        ----------
        case : fowt_tune.inputs.case.Case
        actuator_bandwidth : float, optional
            [rad/s]
        structure : Structure, optional
        performance_file : Path, optional
            Overrides ``case.performance_file``.
        quadratic_damping : float, optional
            D_q (default the case's ``platform.pitch_quadratic_damping``). [N·m·s²/rad²]

        Raises
        ------
        InputError
            If the case has no rotor radius or no performance file.
        """
        t, p = case.turbine, case.platform
        perf = performance_file or case.performance_file
        if perf is None:
            raise InputError("the simulation needs the rotor's Cp/Ct surface: give "
                             "performance_file (or a cp_surface source) in the case",
                             path=case.path, field="performance_file")
        if t.rotor_radius is None:
            raise InputError("the simulation needs turbine.rotor_radius [m]", path=case.path,
                             field="turbine.rotor_radius")
        return cls(rotor_inertia=t.rotor_inertia, gearbox_ratio=t.gearbox_ratio,
                   generator_efficiency=t.generator_efficiency, hub_height=t.hub_height,
                   rotor_radius=t.rotor_radius, air_density=t.air_density,
                   pitch_inertia=p.pitch_inertia, pitch_damping=p.pitch_damping,
                   pitch_stiffness=p.pitch_stiffness, performance_file=Path(perf),
                   actuator_bandwidth=float(actuator_bandwidth),
                   structure=structure or Structure(),
                   quadratic_damping=float(getattr(p, "pitch_quadratic_damping", 0.0)
                                           if quadratic_damping is None
                                           else quadratic_damping))

    def to_dict(self) -> dict:
        """JSON-able parameters (for the child process)."""
        d = asdict(self)
        d["performance_file"] = str(self.performance_file)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "FowtModel":
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        d["structure"] = Structure(**d["structure"])
        d["performance_file"] = Path(d["performance_file"])
        return cls(**d)

    def surface(self):
        """The Cp/Ct surface (:func:`~fowt_tune.readers.cp_surface.read_cp_surface`)."""
        from ..readers.cp_surface import read_cp_surface

        return read_cp_surface(self.performance_file)

    def tower_base_moment(self, thrust, phi, phi_ddot):
        """Tower-base fore-aft moment (module docstring), arrays allowed.

        Parameters
        ----------
        thrust : array_like
            Fa. [N]
        phi : array_like
            Platform pitch. [rad]
        phi_ddot : array_like
            Platform pitch acceleration. [rad/s²]

        Returns
        -------
        numpy.ndarray
            [N·m]
        """
        s, h = self.structure, self.hub_height
        zb = s.tower_base_height
        thrust, phi, acc = (np.asarray(a, float) for a in (thrust, phi, phi_ddot))
        m = thrust * (h - zb)
        for mass, z in ((s.rna_mass, h), (s.tower_mass, s.tower_cm_height)):
            if mass:
                m = m + mass * (z - zb) * (GRAVITY * np.sin(phi) - z * acc)
        return m - s.tower_cm_inertia * acc


def cp_ct_evaluator(cp_spline, ct_spline):
    """Cp and Ct at one point, in plain floats: the simulator's inner loop.

    Evaluates the piecewise-polynomial cells of two :class:`~fowt_tune.aero.spline.
    BicubicSpline` fits on the same grid (the schedule's interpolant, to round-off) without
    numpy: a numpy call costs more than the 2 x 16 multiply-adds of a point. The cell of
    (x, y) and its normalised coordinates s, t in [0, 1] are found as in
    ``BicubicSpline.ev``; the value is Σ_b (Σ_a s^a·c_ab)·t^b, summed in that order.

    Parameters
    ----------
    cp_spline, ct_spline : fowt_tune.aero.spline.BicubicSpline
        Fits over (pitch [rad], TSR [-]) on the same breakpoints.

    Returns
    -------
    callable
        ``f(pitch, tsr) -> (cp, ct)`` for a pitch [rad] and TSR [-] inside the grid (the
        caller clamps). [-, -]
    """
    from bisect import bisect_right

    for name in ("breaks_x", "breaks_y"):
        if not np.array_equal(getattr(cp_spline, name), getattr(ct_spline, name)):
            raise ValueError("Cp and Ct splines must share their grid")
    bx, by = cp_spline.breaks_x.tolist(), cp_spline.breaks_y.tolist()
    last_x, last_y = len(bx) - 2, len(by) - 2
    both = np.concatenate([cp_spline.cells.reshape(*cp_spline.cells.shape[:2], 16),
                           ct_spline.cells.reshape(*ct_spline.cells.shape[:2], 16)], axis=2)
    cells = [[tuple(cell) for cell in row] for row in both.tolist()]

    def cp_ct(x, y):
        i = bisect_right(bx, x) - 1
        if i > last_x:
            i = last_x
        j = bisect_right(by, y) - 1
        if j > last_y:
            j = last_y
        lo = bx[i]
        s = (x - lo) / (bx[i + 1] - lo)
        lo = by[j]
        t = (y - lo) / (by[j + 1] - lo)
        s2 = s * s
        s3 = s2 * s
        t2 = t * t
        t3 = t2 * t
        (p00, p01, p02, p03, p10, p11, p12, p13, p20, p21, p22, p23, p30, p31, p32, p33,
         q00, q01, q02, q03, q10, q11, q12, q13, q20, q21, q22, q23, q30, q31, q32,
         q33) = cells[i][j]
        return ((p00 + s * p10 + s2 * p20 + s3 * p30) + (p01 + s * p11 + s2 * p21 + s3 * p31) * t
                + (p02 + s * p12 + s2 * p22 + s3 * p32) * t2
                + (p03 + s * p13 + s2 * p23 + s3 * p33) * t3,
                (q00 + s * q10 + s2 * q20 + s3 * q30) + (q01 + s * q11 + s2 * q21 + s3 * q31) * t
                + (q02 + s * q12 + s2 * q22 + s3 * q32) * t2
                + (q03 + s * q13 + s2 * q23 + s3 * q33) * t3)

    return cp_ct


class Dynamics:
    """Right-hand side and RK4 step of the model, in plain floats (fast inner loop).

    Parameters
    ----------
    model : FowtModel
    surface : CpSurface, optional
        Default: read from ``model.performance_file``.

    Attributes
    ----------
    clipped : int
        Aerodynamic evaluations outside the Cp surface so far (clipped to it). [-]
    """

    def __init__(self, model: FowtModel, surface=None):
        from ..aero.rotor import surface_spline

        surface = surface if surface is not None else model.surface()
        self.model = model
        self._cp_ct = cp_ct_evaluator(surface_spline(surface, surface.cp),
                                      surface_spline(surface, surface.ct))
        self.tsr_range = (float(surface.tsr[0]), float(surface.tsr[-1]))
        self.pitch_range = (float(surface.pitch[0]), float(surface.pitch[-1]))
        self.clipped = 0
        m = model
        self._q = 0.5 * m.air_density * math.pi * m.rotor_radius**2
        self._ideal = not math.isfinite(m.actuator_bandwidth)
        self.rhs = self._derivatives()

    def aero(self, v_rel, omega_r, beta):
        """Aerodynamic torque and thrust, and the tip-speed ratio.

        Parameters
        ----------
        v_rel : float
            Relative wind. [m/s]
        omega_r : float
            Rotor speed. [rad/s]
        beta : float
            Blade pitch. [rad]

        Returns
        -------
        Ta : float
            [N·m]
        Fa : float
            [N]
        tsr : float
            [-]
        """
        R = self.model.rotor_radius
        lam = omega_r * R / v_rel if v_rel > 0 else math.inf
        lo, hi = self.tsr_range
        blo, bhi = self.pitch_range
        if not (lo <= lam <= hi and blo <= beta <= bhi):
            self.clipped += 1
            lam = min(max(lam, lo), hi)
            beta = min(max(beta, blo), bhi)
        cp, ct = self._cp_ct(beta, lam)
        qv2 = self._q * v_rel * v_rel
        return qv2 * v_rel * cp / omega_r, qv2 * ct, lam

    def _derivatives(self):
        """The right-hand side as a closure over the model's constants (see :meth:`rhs`)."""
        m = self.model
        cp_ct, q, radius = self._cp_ct, self._q, m.rotor_radius
        (lo, hi), (blo, bhi) = self.tsr_range, self.pitch_range
        ng, j_r, h = m.gearbox_ratio, m.rotor_inertia, m.hub_height
        d_t, d_q, k_t, j_t = (m.pitch_damping, m.quadratic_damping, m.pitch_stiffness,
                              m.pitch_inertia)
        w_a, ideal, inf = m.actuator_bandwidth, self._ideal, math.inf

        def rhs(om, phi, dphi, beta, v, tau_w, beta_cmd, tg):
            """Time derivatives of (Omega_r, phi, phidot, beta) and (Ta, Fa).

            Parameters
            ----------
            om, phi, dphi, beta : float
                State: rotor speed [rad/s], platform pitch [rad] and rate [rad/s], pitch [rad].
            v, tau_w : float
                Wind [m/s] and wave pitch moment [N·m].
            beta_cmd, tg : float
                Pitch command [rad] and generator torque [N·m].

            Returns
            -------
            tuple of float
                dOmega_r/dt [rad/s²], dphi/dt [rad/s], phi'' [rad/s²], dbeta/dt [rad/s],
                Ta [N·m], Fa [N].
            """
            v_rel = v - h * dphi
            lam = om * radius / v_rel if v_rel > 0 else inf
            b = beta
            if not (lo <= lam <= hi and blo <= b <= bhi):
                self.clipped += 1
                lam = min(max(lam, lo), hi)
                b = min(max(b, blo), bhi)
            cp, ct = cp_ct(b, lam)
            qv2 = q * v_rel * v_rel
            ta = qv2 * v_rel * cp / om
            fa = qv2 * ct
            return ((ta - ng * tg) / j_r, dphi,
                    (h * fa + tau_w - (d_t + d_q * abs(dphi)) * dphi - k_t * phi) / j_t,
                    0.0 if ideal else (beta_cmd - beta) * w_a, ta, fa)

        return rhs

    def step(self, x, dt, v0, vh, v1, w0, wh, w1, beta_cmd, tg, aero0=None):
        """One RK4 step of length dt with the commands held.

        Parameters
        ----------
        x : tuple of float
            (Omega_r, phi, phidot, beta) at t.
        dt : float
            [s]
        v0, vh, v1 : float
            Wind at t, t+dt/2, t+dt. [m/s]
        w0, wh, w1 : float
            Wave moment at the same times. [N·m]
        beta_cmd, tg : float
            Pitch command [rad] and generator torque [N·m].
        aero0 : tuple of float, optional
            (Ta, Fa) already evaluated at x and v0 (saves one aerodynamic evaluation).

        Returns
        -------
        tuple of float
            State at t+dt.
        """
        om, phi, dphi, beta = x
        ideal = self._ideal
        if ideal:
            beta = beta_cmd
        f = self.rhs
        if aero0 is None:
            k1 = f(om, phi, dphi, beta, v0, w0, beta_cmd, tg)
        else:
            m = self.model
            ta, fa = aero0
            k1 = ((ta - m.gearbox_ratio * tg) / m.rotor_inertia, dphi,
                  (m.hub_height * fa + w0 - (m.pitch_damping + m.quadratic_damping
                                             * abs(dphi)) * dphi - m.pitch_stiffness * phi)
                  / m.pitch_inertia,
                  0.0 if ideal else (beta_cmd - beta) * m.actuator_bandwidth)
        h = 0.5 * dt
        a0, a1, a2, a3 = k1[0], k1[1], k1[2], k1[3]
        k2 = f(om + h * a0, phi + h * a1, dphi + h * a2, beta + h * a3, vh, wh, beta_cmd, tg)
        b0, b1, b2, b3 = k2[0], k2[1], k2[2], k2[3]
        k3 = f(om + h * b0, phi + h * b1, dphi + h * b2, beta + h * b3, vh, wh, beta_cmd, tg)
        c0, c1, c2, c3 = k3[0], k3[1], k3[2], k3[3]
        k4 = f(om + dt * c0, phi + dt * c1, dphi + dt * c2, beta + dt * c3, v1, w1, beta_cmd,
               tg)
        c = dt / 6.0
        return (om + c * (a0 + 2 * b0 + 2 * c0 + k4[0]),
                phi + c * (a1 + 2 * b1 + 2 * c1 + k4[1]),
                dphi + c * (a2 + 2 * b2 + 2 * c2 + k4[2]),
                beta_cmd if ideal else beta + c * (a3 + 2 * b3 + 2 * c3 + k4[3]))


@dataclass
class SteadyPoint:
    """Steady operating point of the model at a constant wind (SI)."""

    wind_speed: float
    rotor_speed: float
    pitch: float
    gen_torque: float
    phi: float
    thrust: float
    aero_torque: float
    region: str


def steady_point(model: FowtModel, wind_speed: float, *, rated_rotor_speed: float,
                 rated_power: float, min_pitch: float = 0.0, min_rotor_speed: float = 0.0,
                 tsr_operational: float | None = None, surface=None) -> SteadyPoint:
    """Steady state under constant wind: the operating schedule and the platform offset.

    Rotor speed and pitch come from :func:`~fowt_tune.aero.rotor.steady_schedule`
    (the same law ROSCO's toolbox tunes for); the generator torque balances the aerodynamic
    torque, Tg = Ta/N_g, and phi = h_t·Fa/K_t.

    Parameters
    ----------
    model : FowtModel
    wind_speed : float
        [m/s]
    rated_rotor_speed : float
        [rad/s]
    rated_power : float
        Electrical. [W]
    min_pitch, min_rotor_speed : float
        [rad], [rad/s]
    tsr_operational : float, optional
        Region-2 TSR (default: max Cp). [-]
    surface : CpSurface, optional

    Returns
    -------
    SteadyPoint
    """
    from ..aero.rotor import aero_derivatives, steady_schedule

    surface = surface if surface is not None else model.surface()
    sched = steady_schedule(surface, rotor_radius=model.rotor_radius,
                            air_density=model.air_density, rated_rotor_speed=rated_rotor_speed,
                            rated_power=rated_power,
                            generator_efficiency=model.generator_efficiency,
                            min_rotor_speed=min_rotor_speed, min_pitch=min_pitch,
                            tsr_operational=tsr_operational, wind_speeds=[wind_speed])
    om, beta = float(sched.rotor_speed[0]), float(sched.pitch[0])
    d = aero_derivatives(surface, [wind_speed], [om], [beta], rotor_radius=model.rotor_radius,
                         air_density=model.air_density)
    q = 0.5 * model.air_density * math.pi * model.rotor_radius**2
    ta = q * wind_speed**3 * float(d["cp"][0]) / om
    fa = q * wind_speed**2 * float(d["ct"][0])
    return SteadyPoint(wind_speed=wind_speed, rotor_speed=om, pitch=beta,
                       gen_torque=ta / model.gearbox_ratio,
                       phi=model.hub_height * fa / model.pitch_stiffness, thrust=fa,
                       aero_torque=ta, region=sched.region[0])
