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
    J_t·phi'' + D_t·phi' + K_t·phi = h_t·Fa + tau_w(t)          platform pitch
    dbeta/dt = (beta_c − beta)·w_a                              first-order pitch actuator
    P_el     = eta_g·Tg·N_g·Omega_r                             electrical power

Cp and Ct are the bicubic splines of :mod:`fowt_tune.sources.cp_surface` (the same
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
(zero-frequency value in J_t) and linear damping D_t (no radiation memory, no quadratic drag),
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

from ..errors import InputError

#: Default pitch-actuator bandwidth (first order). [rad/s]
DEFAULT_ACTUATOR_BANDWIDTH = 2.0 * math.pi
GRAVITY = 9.80665


@dataclass(frozen=True)
class Structure:
    """Tower and RNA data for the tower-base moment (SI). Heights above the pitch axis.

    Attributes
    ----------
    tower_base_height : float
        Height of the tower base z_b. [m]
    rna_mass : float
        Rotor-nacelle assembly mass, lumped at the hub. [kg]
    tower_mass : float
        Tower mass. [kg]
    tower_cm_height : float
        Height of the tower's centre of mass. [m]
    tower_cm_inertia : float
        Tower pitch inertia about its own centre of mass. [kg·m²]
    """

    tower_base_height: float = 0.0
    rna_mass: float = 0.0
    tower_mass: float = 0.0
    tower_cm_height: float = 0.0
    tower_cm_inertia: float = 0.0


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

    @classmethod
    def from_case(cls, case, *, actuator_bandwidth=DEFAULT_ACTUATOR_BANDWIDTH,
                  structure: Structure | None = None, performance_file=None) -> "FowtModel":
        """The model of a loaded case (turbine, platform and its performance file).

        Parameters
        ----------
        case : fowt_tune.case.Case
        actuator_bandwidth : float, optional
            [rad/s]
        structure : Structure, optional
        performance_file : Path, optional
            Overrides ``case.performance_file``.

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
                   structure=structure or Structure())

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
        """The Cp/Ct surface (:func:`~fowt_tune.sources.cp_surface.read_cp_surface`)."""
        from ..sources.cp_surface import read_cp_surface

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


class Dynamics:
    """Right-hand side and RK4 step of the model, in plain floats (fast inner loop).

    Parameters
    ----------
    model : FowtModel
    surface : CpSurface, optional
        Default: read from ``model.performance_file``.
    """

    def __init__(self, model: FowtModel, surface=None):
        from ..sources.cp_surface import _spline

        surface = surface if surface is not None else model.surface()
        self.model = model
        self._cp = _spline(surface, surface.cp).ev
        self._ct = _spline(surface, surface.ct).ev
        self.tsr_range = (float(surface.tsr[0]), float(surface.tsr[-1]))
        self.pitch_range = (float(surface.pitch[0]), float(surface.pitch[-1]))
        self.clipped = 0
        m = model
        self._q = 0.5 * m.air_density * math.pi * m.rotor_radius**2
        self._ideal = not math.isfinite(m.actuator_bandwidth)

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
        cp = float(self._cp(beta, lam))
        ct = float(self._ct(beta, lam))
        qv2 = self._q * v_rel * v_rel
        return qv2 * v_rel * cp / omega_r, qv2 * ct, lam

    def rhs(self, om, phi, dphi, beta, v, tau_w, beta_cmd, tg):
        """Time derivatives of (Omega_r, phi, phidot, beta) and (Ta, Fa).

        Returns
        -------
        tuple of float
            dOmega_r/dt [rad/s²], dphi/dt [rad/s], phi'' [rad/s²], dbeta/dt [rad/s],
            Ta [N·m], Fa [N].
        """
        m = self.model
        ta, fa, _ = self.aero(v - m.hub_height * dphi, om, beta)
        d_om = (ta - m.gearbox_ratio * tg) / m.rotor_inertia
        dd_phi = (m.hub_height * fa + tau_w - m.pitch_damping * dphi
                  - m.pitch_stiffness * phi) / m.pitch_inertia
        d_beta = 0.0 if self._ideal else (beta_cmd - beta) * m.actuator_bandwidth
        return d_om, dphi, dd_phi, d_beta, ta, fa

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
        if self._ideal:
            beta = beta_cmd
        f = self.rhs
        if aero0 is None:
            k1 = f(om, phi, dphi, beta, v0, w0, beta_cmd, tg)
        else:
            m = self.model
            ta, fa = aero0
            k1 = ((ta - m.gearbox_ratio * tg) / m.rotor_inertia, dphi,
                  (m.hub_height * fa + w0 - m.pitch_damping * dphi - m.pitch_stiffness * phi)
                  / m.pitch_inertia,
                  0.0 if self._ideal else (beta_cmd - beta) * m.actuator_bandwidth)
        h = 0.5 * dt
        k2 = f(om + h * k1[0], phi + h * k1[1], dphi + h * k1[2], beta + h * k1[3], vh, wh,
               beta_cmd, tg)
        k3 = f(om + h * k2[0], phi + h * k2[1], dphi + h * k2[2], beta + h * k2[3], vh, wh,
               beta_cmd, tg)
        k4 = f(om + dt * k3[0], phi + dt * k3[1], dphi + dt * k3[2], beta + dt * k3[3], v1,
               w1, beta_cmd, tg)
        c = dt / 6.0
        return (om + c * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                phi + c * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
                dphi + c * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]),
                beta_cmd if self._ideal else beta + c * (k1[3] + 2 * k2[3] + 2 * k3[3]
                                                         + k4[3]))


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

    Rotor speed and pitch come from :func:`~fowt_tune.sources.cp_surface.steady_schedule`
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
    from ..sources.cp_surface import aero_derivatives, steady_schedule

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
