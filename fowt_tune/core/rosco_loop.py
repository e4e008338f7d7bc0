"""Linear model of ROSCO 2.10's above-rated closed loop around the 2-DOF FOWT plant.

The paper's loop (method.md §2) feeds the raw generator speed and platform pitch rate straight
into the blade pitch. ROSCO 2.10 (Filters.f90 ``PreFilterMeasuredSignals``, Controllers.f90
``PitchControl`` / ``VariableSpeedControl`` / ``FloatingFeedback``) computes instead, at every
controller step DT::

    GenSpeedF   = Notch_gs( LPF(GenSpeed) )            F_LPFType 1: 1st order at F_LPFCornerFreq,
                                                       2: 2nd order (F_LPFCornerFreq, F_LPFDamping);
                                                       notches F_GenSpdNotch_Ind
    PC_PitComT  = PC_KP·(PC_RefSpd − GenSpeedF) + ITerm,  ITerm += DT·PC_KI·(PC_RefSpd − GenSpeedF)
    acc_F       = Notch_tt( HPF( LPF2(NacIMU_FA_RAcc) ) )  LPF2 at F_FlCornerFreq = (freq, damping),
                                                       HPF at F_FlHighPassFreq, notches
                                                       F_TwrTopNotch_Ind
    Fl_PitCom   = −Fl_Kp · ∫acc_F dt                    (the ``PIController(…, 0, 1, …)`` integral)
    PitCom      = PC_PitComT + Fl_PitCom
    PitComAct   = PA(PitCom)                           PA_Mode 1: LPF1(PA_CornerFreq),
                                                       2: LPF2(PA_CornerFreq, PA_Damping), 0: none
    GenTq       = VS_RtTq (VS_ConstPower 0) or VS_RtPwr/(VS_GenEff/100)/GenSpeedF (1)

NacIMU_FA_RAcc (avrSWAP 83) is phi'' (positive nose-down), so ∫ HPF·LPF2 of it is the same
linear filter applied to phidot. Every ROSCO filter is the Tustin (bilinear) discretisation of
the continuous filter used here; at DT = 0.01 s the frequency warping at the platform and
rotor frequencies (< 1 rad/s) is below 1e-5 relative, so the continuous filters are used. The
zero-order hold of the commands is an average delay of DT/2: optionally modelled by a
first-order Padé approximant (``LoopSettings.delay``). The gain schedules are evaluated at the
operating point (their perturbation multiplies a zero steady error); ROSCO's setpoint smoother
leaves PC_RefSpd unchanged above rated (it shifts only the torque loop's reference while the
pitch is above its minimum) and is left out, as are the wind-speed estimator and the rate and
position limits. ROSCO 2.10 has no torque feedback of the platform pitch rate; ``k_tau_g``
(tau_g = k_tau_g·phidot, unfiltered) is kept only so that the paper's loop is the special case
``LoopSettings.ideal()``.

The controller is one object, :class:`Controller` (:func:`controller`): inputs the
generator-speed perturbation and the floating feedback's measured signal, outputs the
blade-pitch and generator-torque perturbations, with every filter, the actuator filter and the
torque law of a DISCON.IN. :func:`build_loop`
closes it around the 2-DOF plant; a full-order plant (OpenFAST's linearizations) closes the
same object around itself.

In our convention (method.md §1, :mod:`fowt_tune.core.convention`) the pitch law is::

    beta_c = k_P·omega_f + k_I·theta + k_beta·q,      theta' = omega_f
    tau_g  = k_tau_g·phidot + k_cp·omega_f             k_cp = −VS_RtPwr/(eta_g·Omega_g0²)
                                                       when VS_ConstPower = 1, else 0
    beta   = Act(beta_c)                               ROSCO's PA filter, then the turbine's own
                                                       actuator, then the Padé delay

with omega_f the filtered generator-speed perturbation and q the filtered platform pitch rate.

State vector (the one place it is defined; ``Loop.states`` carries the names)::

    index  name         meaning                                                 unit
    0      theta        integral of the filtered generator-speed perturbation   rad
    1      omega        generator-speed perturbation (HSS)                      rad/s
    2      phi          platform pitch perturbation, positive nose-down         rad
    3      phidot       platform pitch rate                                     rad/s
    then, each block present only when switched on, in this order:
    spd_lpf1            1st-order low-pass output of omega          (F_LPFType 1)   rad/s
    spd_lpf2, spd_lpf2_rate   2nd-order low-pass output and its rate (F_LPFType 2)   rad/s, rad/s²
    spd_notch<i>_a, _b  notch i on the generator speed: x_a' = x_b,
                        x_b' = −w²·x_a − 2·betaDen·w·x_b + input            rad·s, rad/s
    fl_lpf2, fl_lpf2_rate     F_FlCornerFreq low-pass of phidot, and its rate rad/s, rad/s²
    fl_hpf              high-pass lag state q_hp' = w_hp·(input − q_hp)       rad/s
                        (output = input − q_hp)
    fl_notch<i>_a, _b   notch i on the floating-feedback signal (as above)
    pa_lpf1 or pa_lpf2, pa_lpf2_rate   ROSCO's pitch-actuator filter (PA_Mode 1 / 2)  rad, rad/s
    act                 the turbine's first-order actuator (``actuator_bandwidth``)      rad
    delay               first-order Padé state of the DT/2 hold delay                  rad

With every block off the state is (theta, omega, phi, phidot) and ``A`` equals the paper's
``A0 + Bc·K0`` (:mod:`fowt_tune.core.model`) bit for bit.

Inputs of ``Loop.B``: (0) an additive blade-pitch command at beta_c [rad] (sensor-free
pitch disturbance, for beta→phi / beta→omega responses), (1) wind speed v [m/s], (2) wave
input w [unit of w]. Outputs of ``Loop.C``: (0) phi [rad], (1) omega [rad/s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .model import state_matrices


# --------------------------------------------------------------------------- filter blocks
@dataclass(frozen=True)
class Block:
    """Continuous SISO state-space block x' = a·x + b·u, y = c·x + d·u.

    Attributes
    ----------
    a : numpy.ndarray, shape (n, n)
    b : numpy.ndarray, shape (n,)
    c : numpy.ndarray, shape (n,)
    d : float
    names : tuple of str
        State names (length n).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float
    names: tuple

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.names)

    def response(self, w):
        """Frequency response H(jw) = c·(jwI − a)⁻¹·b + d.

        Parameters
        ----------
        w : array_like
            Angular frequency. [rad/s]

        Returns
        -------
        numpy.ndarray (complex)
        """
        return self.at(1j * np.atleast_1d(np.asarray(w, float)))

    def at(self, s):
        """Transfer function H(s) = c·(sI − a)⁻¹·b + d at complex s (:func:`evaluate`).

        Parameters
        ----------
        s : array_like (complex)
            Laplace variable, any shape. [rad/s]

        Returns
        -------
        numpy.ndarray (complex), the shape of ``s``
        """
        s = np.asarray(s, complex)
        if self.n == 0:
            return np.full(s.shape, complex(self.d))
        H = evaluate(self.a, self.b[:, None], self.c[None, :], s.ravel())[:, 0, 0]
        return (H + self.d).reshape(s.shape)

    def derivative_at(self, s):
        """dH/ds = −c·(sI − a)⁻²·b at complex s.

        Parameters
        ----------
        s : array_like (complex)
            Laplace variable, any shape. [rad/s]

        Returns
        -------
        numpy.ndarray (complex), the shape of ``s``. [s]
        """
        s = np.asarray(s, complex)
        if self.n == 0:
            return np.zeros(s.shape, complex)
        flat = s.ravel()
        M = flat[:, None, None] * np.eye(self.n) - self.a
        x = np.linalg.solve(M, np.broadcast_to(self.b[:, None], (flat.size, self.n, 1))
                            .astype(complex))
        return (-(np.linalg.solve(M, x)[..., 0] @ self.c)).reshape(s.shape)


def identity_block() -> Block:
    """The pass-through block (no state)."""
    return Block(np.zeros((0, 0)), np.zeros(0), np.zeros(0), 1.0, ())


def lpf1_block(w, name) -> Block:
    """First-order low-pass w/(s + w).

    Parameters
    ----------
    w : float
        Corner frequency. [rad/s]
    name : str
        State name.
    """
    return Block(np.array([[-w]]), np.array([w]), np.array([1.0]), 0.0, (name,))


def lpf2_block(w, zeta, name) -> Block:
    """Second-order low-pass w²/(s² + 2·zeta·w·s + w²) (ROSCO ``SecLPFilter``).

    Parameters
    ----------
    w : float
        Natural frequency. [rad/s]
    zeta : float
        Damping ratio. [-]
    name : str
        Prefix of the two state names.
    """
    return Block(np.array([[0.0, 1.0], [-w * w, -2.0 * zeta * w]]), np.array([0.0, w * w]),
                 np.array([1.0, 0.0]), 0.0, (name, name + "_rate"))


def hpf_block(w, name) -> Block:
    """First-order high-pass s/(s + w) (ROSCO ``HPFilter``).

    Parameters
    ----------
    w : float
        Corner frequency. [rad/s]
    name : str
        State name.
    """
    return Block(np.array([[-w]]), np.array([w]), np.array([-1.0]), 1.0, (name,))


def notch_block(w, beta_num, beta_den, name) -> Block:
    """Notch (s² + 2·beta_num·w·s + w²)/(s² + 2·beta_den·w·s + w²) (ROSCO ``NotchFilter``).

    Parameters
    ----------
    w : float
        Notch frequency. [rad/s]
    beta_num, beta_den : float
        Numerator and denominator damping. [-]
    name : str
        Prefix of the two state names.
    """
    return Block(np.array([[0.0, 1.0], [-w * w, -2.0 * beta_den * w]]), np.array([0.0, 1.0]),
                 np.array([0.0, 2.0 * (beta_num - beta_den) * w]), 1.0, (name + "_a", name + "_b"))


def pade_block(delay, name="delay") -> Block:
    """First-order Padé approximant (1 − s·T/2)/(1 + s·T/2) of a delay T.

    Parameters
    ----------
    delay : float
        T. [s]
    name : str
        State name.
    """
    tau = 0.5 * delay
    return Block(np.array([[-1.0 / tau]]), np.array([1.0 / tau]), np.array([2.0]), -1.0, (name,))


def series(*blocks) -> Block:
    """Blocks in series (the first acts first).

    Parameters
    ----------
    *blocks : Block

    Returns
    -------
    Block
    """
    out = identity_block()
    for blk in blocks:
        n1, n2 = out.n, blk.n
        a = np.zeros((n1 + n2, n1 + n2))
        a[:n1, :n1] = out.a
        a[n1:, n1:] = blk.a
        a[n1:, :n1] = np.outer(blk.b, out.c)
        b = np.concatenate([out.b, blk.b * out.d])
        c = np.concatenate([blk.d * out.c, blk.c])
        out = Block(a, b, c, blk.d * out.d, out.names + blk.names)
    return out


# --------------------------------------------------------------------------- settings
def _arr(value):
    return np.atleast_1d(np.asarray(value, float)).ravel()


@dataclass(frozen=True)
class LoopSettings:
    """ROSCO 2.10 settings that shape the above-rated loop (DISCON.IN names, SI units).

    ``None`` (or 0 for a count / mode) switches a block off; :meth:`ideal` is every block off,
    the paper's loop.

    Attributes
    ----------
    F_LPFType : int
        Generator-speed low-pass: 1 first order, 2 second order, 0 off (not a ROSCO value).
    F_LPFCornerFreq : float or None
        Its corner frequency. [rad/s]
    F_LPFDamping : float
        Its damping (F_LPFType 2). [-]
    F_NotchFreqs, F_NotchBetaNum, F_NotchBetaDen : tuple of float
        Notch frequencies [rad/s] and numerator / denominator damping [-].
    F_GenSpdNotch_Ind, F_TwrTopNotch_Ind : tuple of int
        1-based indices of the notches on the generator speed and on the tower-top
        (floating-feedback) signal (ROSCO uses the first F_GenSpdNotch_N / F_TwrTopNotch_N).
    F_FlCornerFreq : tuple (float, float) or None
        Floating-feedback low-pass (natural frequency [rad/s], damping [-]).
    F_FlHighPassFreq : float or None
        Floating-feedback high-pass corner (0 acts as no filter, as in ROSCO). [rad/s]
    PA_Mode : int
        ROSCO pitch-actuator filter: 0 off, 1 first order, 2 second order.
    PA_CornerFreq : float
        [rad/s]
    PA_Damping : float
        [-]
    VS_ConstPower : int
        0 constant torque above rated, 1 constant power (torque from the filtered speed).
    VS_RtPwr : float
        Rated power. [W]
    VS_GenEff : float
        Generator efficiency, ROSCO's percent. [%]
    PC_RefSpd : float
        Rated generator speed, the default operating speed for VS_ConstPower. [rad/s]
    actuator_bandwidth : float or None
        The turbine's own first-order pitch actuator outside ROSCO (e.g. the simulation
        model's); not a DISCON parameter. [rad/s]
    DT : float
        Controller step. [s]
    delay : bool
        Model the DT/2 hold delay by a first-order Padé approximant.
    """

    F_LPFType: int = 0
    F_LPFCornerFreq: float | None = None
    F_LPFDamping: float = 0.7
    F_NotchFreqs: tuple = ()
    F_NotchBetaNum: tuple = ()
    F_NotchBetaDen: tuple = ()
    F_GenSpdNotch_Ind: tuple = ()
    F_TwrTopNotch_Ind: tuple = ()
    F_FlCornerFreq: tuple | None = None
    F_FlHighPassFreq: float | None = None
    PA_Mode: int = 0
    PA_CornerFreq: float = math.inf
    PA_Damping: float = 0.707
    VS_ConstPower: int = 0
    VS_RtPwr: float = 0.0
    VS_GenEff: float = 100.0
    PC_RefSpd: float = 0.0
    actuator_bandwidth: float | None = None
    DT: float = 0.01
    delay: bool = False

    @classmethod
    def ideal(cls) -> LoopSettings:
        """Every filter off, ideal actuator, constant torque: the paper's loop."""
        return cls()

    @classmethod
    def from_discon(cls, values, *, actuator_bandwidth=None, delay=False) -> LoopSettings:
        """Settings from DISCON.IN values (a mapping, or a :class:`DisconFile`, by ROSCO name).

        Parameters
        ----------
        values : mapping or fowt_tune.readers.discon.DisconFile
            Anything with ``.get(name, default)`` returning ROSCO's values.
        actuator_bandwidth : float, optional
            The turbine's own first-order actuator. [rad/s]
        delay : bool
            Model the DT/2 hold delay (Padé).

        Returns
        -------
        LoopSettings
        """
        g = values.get

        def num(name, default):
            v = g(name, default)
            return default if v is None else v

        lpf_type = int(num("F_LPFType", 1))
        corner = num("F_LPFCornerFreq", None)
        n_gs, n_tt = int(num("F_GenSpdNotch_N", 0)), int(num("F_TwrTopNotch_N", 0))
        n_notch = int(num("F_NumNotchFilts", 0))
        fl = _arr(num("F_FlCornerFreq", [np.nan]))
        fl_corner = None if not np.isfinite(fl[0]) else (float(fl[0]),
                                                         float(fl[1]) if len(fl) > 1 else 1.0)
        pa_mode = int(num("PA_Mode", 0))
        return cls(
            F_LPFType=lpf_type if corner is not None else 0,
            F_LPFCornerFreq=None if corner is None else float(corner),
            F_LPFDamping=float(num("F_LPFDamping", 0.7)),
            F_NotchFreqs=tuple(_arr(num("F_NotchFreqs", []))[:n_notch]) if n_notch else (),
            F_NotchBetaNum=tuple(_arr(num("F_NotchBetaNum", []))[:n_notch]) if n_notch else (),
            F_NotchBetaDen=tuple(_arr(num("F_NotchBetaDen", []))[:n_notch]) if n_notch else (),
            F_GenSpdNotch_Ind=tuple(int(i) for i in _arr(num("F_GenSpdNotch_Ind", []))[:n_gs]),
            F_TwrTopNotch_Ind=tuple(int(i) for i in _arr(num("F_TwrTopNotch_Ind", []))[:n_tt]),
            F_FlCornerFreq=fl_corner,
            F_FlHighPassFreq=(None if num("F_FlHighPassFreq", None) is None
                              else float(num("F_FlHighPassFreq", 0.0))),
            PA_Mode=pa_mode,
            PA_CornerFreq=float(num("PA_CornerFreq", math.inf)),
            PA_Damping=float(num("PA_Damping", 0.707)),
            VS_ConstPower=int(num("VS_ConstPower", 0)),
            VS_RtPwr=float(num("VS_RtPwr", 0.0)),
            VS_GenEff=float(num("VS_GenEff", 100.0)),
            PC_RefSpd=float(num("PC_RefSpd", 0.0)),
            actuator_bandwidth=actuator_bandwidth,
            DT=float(num("DT", 0.01)),
            delay=bool(delay),
        )

    def replace(self, **changes) -> LoopSettings:
        """A copy with some fields replaced (e.g. another floating-feedback filter)."""
        return replace(self, **changes)

    # ----------------------------------------------------------------- the three chains
    def _notches(self, indices, prefix):
        blocks = []
        for i in indices:
            if not 1 <= i <= len(self.F_NotchFreqs):
                raise ValueError(f"notch index {i} outside F_NotchFreqs (length "
                                 f"{len(self.F_NotchFreqs)})")
            blocks.append(notch_block(self.F_NotchFreqs[i - 1], self.F_NotchBetaNum[i - 1],
                                      self.F_NotchBetaDen[i - 1], f"{prefix}{i}"))
        return blocks

    def speed_chain(self) -> Block:
        """omega → omega_f: the generator-speed low-pass and notches."""
        blocks = []
        if self.F_LPFType == 1 and self.F_LPFCornerFreq is not None:
            blocks.append(lpf1_block(self.F_LPFCornerFreq, "spd_lpf1"))
        elif self.F_LPFType == 2 and self.F_LPFCornerFreq is not None:
            blocks.append(lpf2_block(self.F_LPFCornerFreq, self.F_LPFDamping, "spd_lpf2"))
        blocks += self._notches(self.F_GenSpdNotch_Ind, "spd_notch")
        return series(*blocks)

    def floating_chain(self) -> Block:
        """phidot → q: ROSCO's floating-feedback low-pass, high-pass and tower-top notches."""
        blocks = []
        if self.F_FlCornerFreq is not None:
            blocks.append(lpf2_block(self.F_FlCornerFreq[0], self.F_FlCornerFreq[1], "fl_lpf2"))
        if self.F_FlHighPassFreq:
            blocks.append(hpf_block(self.F_FlHighPassFreq, "fl_hpf"))
        blocks += self._notches(self.F_TwrTopNotch_Ind, "fl_notch")
        return series(*blocks)

    def actuator_chain(self) -> Block:
        """beta_c → beta: ROSCO's PA filter, the turbine's actuator, the Padé hold delay."""
        blocks = []
        if self.PA_Mode == 1:
            blocks.append(lpf1_block(self.PA_CornerFreq, "pa_lpf1"))
        elif self.PA_Mode == 2:
            blocks.append(lpf2_block(self.PA_CornerFreq, self.PA_Damping, "pa_lpf2"))
        if self.actuator_bandwidth is not None and math.isfinite(self.actuator_bandwidth):
            blocks.append(lpf1_block(self.actuator_bandwidth, "act"))
        if self.delay:
            blocks.append(pade_block(0.5 * self.DT))
        return series(*blocks)


# --------------------------------------------------------------------------- the controller
#: Controller inputs and outputs, in order (:class:`Controller`).
CONTROLLER_INPUTS = ("omega", "fl_signal")
CONTROLLER_OUTPUTS = ("beta", "tau_g")


@dataclass
class Controller:
    """ROSCO 2.10's above-rated controller of a DISCON.IN as one LTI system, batched.

    x' = A·x + B·u, y = C·x + D·u, arrays over the leading axes (operating points, variants)
    with the gain schedules evaluated at each operating point. Every filter of the file, its
    actuator filter and torque law are in it, and nothing ROSCO does not run (no k_tau_g).

    Inputs u (:data:`CONTROLLER_INPUTS`):
        (0) omega, the generator-speed perturbation (HSS) [rad/s];
        (1) fl_signal, the floating feedback's measured signal: for Fl_Mode 2 the nacelle
            pitch rate (the time integral of NacIMU_FA_RAcc, avrSWAP 83), positive nose-down
            [rad/s]; for Fl_Mode 1 the tower-top fore-aft translational velocity (integral of
            avrSWAP 53), positive downwind [m/s].
    Outputs y (:data:`CONTROLLER_OUTPUTS`):
        (0) beta, the blade-pitch perturbation after ROSCO's PA filter (and the turbine's
            actuator and the hold delay when the settings set them) [rad], positive to
            feather;
        (1) tau_g, the generator-torque perturbation (HSS) [N·m]: the constant-power slope
            on the filtered speed (VS_ConstPower 1), else 0.
    States: theta (the integral of the filtered speed, [rad]), then the speed chain, the
    floating chain and the actuator chain of :class:`LoopSettings` (``states`` names them).

    Attributes
    ----------
    A : numpy.ndarray, shape (..., n, n)
        [1/s]
    B : numpy.ndarray, shape (..., n, 2)
    C : numpy.ndarray, shape (..., 2, n)
    D : numpy.ndarray, shape (..., 2, 2)
        [s] and [rad per signal unit] from the inputs to beta; [N·m·s/rad] to tau_g.
    states : tuple of str
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple

    def system(self, index=()):
        """One point's controller as a python-control ``StateSpace`` (named signals).

        Parameters
        ----------
        index : tuple of int
            Index into the leading axes (``()`` when there are none).

        Returns
        -------
        control.StateSpace
        """
        import control

        return control.ss(self.A[index], self.B[index], self.C[index], self.D[index],
                          inputs=list(CONTROLLER_INPUTS), outputs=list(CONTROLLER_OUTPUTS),
                          states=list(self.states), name="rosco")


def constant_power_slope(settings, gen_speed=None):
    """d tau_g / d omega_f of ROSCO's torque law above rated, −VS_RtPwr/(eta·Omega_g²) with
    VS_ConstPower = 1 (tau_g = VS_RtPwr/(VS_GenEff/100)/GenSpeedF), else 0.

    Parameters
    ----------
    settings : LoopSettings
    gen_speed : array_like, optional
        Operating generator speed (default PC_RefSpd). [rad/s]

    Returns
    -------
    numpy.ndarray
        [N·m·s/rad] (HSS)
    """
    if settings.VS_ConstPower != 1:
        return np.zeros(np.shape(gen_speed) if gen_speed is not None else ())
    om = np.asarray(settings.PC_RefSpd if gen_speed is None else gen_speed, float)
    return -settings.VS_RtPwr / (settings.VS_GenEff / 100.0) / om**2


def controller(settings, k_P, k_I, k_fl, gen_speed=None) -> Controller:
    """ROSCO's controller (:class:`Controller`) with the gains of each operating point.

    Parameters
    ----------
    settings : LoopSettings
        The file's filters, actuator and torque law (:meth:`LoopSettings.from_discon`).
    k_P, k_I : array_like
        PI gains, our sign (= −PC_GS_KP, −PC_GS_KI at the point's pitch). [s], [-]
    k_fl : array_like
        Pitch per measured floating-feedback signal, our sign (= −Fl_Kp at the point's wind
        speed): [s] for Fl_Mode 2, [rad·s/m] for Fl_Mode 1; 0 for Fl_Mode 0.
    gen_speed : array_like, optional
        Operating generator speed for VS_ConstPower = 1 (default PC_RefSpd). [rad/s]

    Returns
    -------
    Controller
    """
    S, F, P = settings.speed_chain(), settings.floating_chain(), settings.actuator_chain()
    k_cp = constant_power_slope(settings, gen_speed)
    shape = np.broadcast_shapes(*(np.shape(g) for g in (k_P, k_I, k_fl, k_cp)))
    k_P, k_I, k_fl, k_cp = (np.broadcast_to(np.asarray(g, float), shape)
                            for g in (k_P, k_I, k_fl, k_cp))
    states = ("theta",) + S.names + F.names + P.names
    n = len(states)
    i_s, i_f, i_p = 1, 1 + S.n, 1 + S.n + F.n
    # rows over (states, inputs) that form the filtered speed, the filtered rate, beta_c
    wf = np.zeros(n + 2)
    wf[i_s:i_f], wf[n] = S.c, S.d
    q = np.zeros(n + 2)
    q[i_f:i_p], q[n + 1] = F.c, F.d
    beta_c = (k_P[..., None] * wf + k_I[..., None] * np.eye(n + 2)[0]
              + k_fl[..., None] * q)                                   # (..., n + 2)
    M = np.zeros(shape + (n, n + 2))                                  # [A | B]
    M[..., 0, :] = wf                                                  # theta' = omega_f
    M[..., i_s:i_f, i_s:i_f] = S.a
    M[..., i_s:i_f, n] = S.b
    M[..., i_f:i_p, i_f:i_p] = F.a
    M[..., i_f:i_p, n + 1] = F.b
    M[..., i_p:, i_p:n] += P.a
    M[..., i_p:, :] += P.b[:, None] * beta_c[..., None, :]
    out = np.zeros(shape + (2, n + 2))                                 # [C | D]
    out[..., 0, :] = P.d * beta_c
    out[..., 0, i_p:n] += P.c
    out[..., 1, :] = k_cp[..., None] * wf
    return Controller(A=M[..., :n], B=M[..., n:], C=out[..., :n], D=out[..., n:],
                      states=states)


@dataclass
class ControllerResponse:
    """Frequency response of :func:`controller`, with the two factors the speed loop's
    sensitivity needs (:func:`controller_response`).

    Attributes
    ----------
    K : numpy.ndarray (complex), shape (..., nw, 2, 2)
        Outputs (beta, tau_g) per inputs (omega, fl_signal) (:data:`CONTROLLER_INPUTS`,
        :data:`CONTROLLER_OUTPUTS`). [s], [rad per signal unit], [N·m·s/rad]
    pi_law : numpy.ndarray (complex), shape (..., nw)
        The PI's pitch command per generator-speed perturbation, (k_P + k_I/(jw))·S(jw)
        with S the speed chain. [s]
    actuator : numpy.ndarray (complex), shape (nw,)
        beta per pitch command beta_c, the actuator chain P(jw). [-]
    """

    K: np.ndarray
    pi_law: np.ndarray
    actuator: np.ndarray


def controller_response(settings, k_P, k_I, k_fl, w, gen_speed=None) -> ControllerResponse:
    """The frequency response of :func:`controller` at real frequencies, batched.

    From the chains of ``settings`` (speed S, floating F, actuator P) and the gains, the
    controller of :func:`controller` is, in the frequency domain,
    beta = P·((k_P + k_I/(jw))·S·omega + k_fl·F·fl_signal), tau_g = k_cp·S·omega: each chain's
    response is computed once for all operating points, which makes this much cheaper than
    C·(jwI − A)⁻¹·B + D of the state-space form for many points and designs.

    Parameters
    ----------
    settings : LoopSettings
    k_P, k_I, k_fl : array_like
        As :func:`controller` (our sign). [s], [-], [s] or [rad·s/m]
    w : array_like, shape (nw,)
        Angular frequencies, > 0. [rad/s]
    gen_speed : array_like, optional
        Operating generator speed for VS_ConstPower = 1 (default PC_RefSpd). [rad/s]

    Returns
    -------
    ControllerResponse
        Leading axes: the broadcast shape of the gains.
    """
    w = np.atleast_1d(np.asarray(w, float))
    S, F, P = settings.speed_chain(), settings.floating_chain(), settings.actuator_chain()
    s, f, a = S.response(w), F.response(w), P.response(w)
    k_cp = constant_power_slope(settings, gen_speed)
    k_P, k_I, k_fl, k_cp = (np.asarray(g, float)[..., None]
                            for g in np.broadcast_arrays(k_P, k_I, k_fl, k_cp))
    pi_law = (k_P + k_I / (1j * w)) * s
    K = np.zeros(pi_law.shape + (2, 2), complex)
    K[..., 0, 0] = a * pi_law
    K[..., 0, 1] = a * (k_fl * f)
    K[..., 1, 0] = k_cp * s
    return ControllerResponse(K=K, pi_law=pi_law, actuator=a)


# --------------------------------------------------------------------------- the loop
#: Names of the plant states, always first.
PLANT_STATES = ("theta", "omega", "phi", "phidot")


@dataclass
class Loop:
    """The closed loop of :func:`build_loop`, batched over the leading axes.

    Attributes
    ----------
    A : numpy.ndarray, shape (..., m, m)
        Closed-loop matrix. [1/s]
    B : numpy.ndarray, shape (..., m, 3)
        Inputs: pitch command [rad], wind speed [m/s], wave input (module docstring).
    C : numpy.ndarray, shape (m,) x 2 -> (2, m)
        Outputs phi [rad] and omega [rad/s].
    states : tuple of str
        State names (module docstring).
    b_k : numpy.ndarray, shape (..., m)
        dA/dk_beta = b_k·c_kᵀ: the column where beta_c enters. [1/s per s]
    c_k : numpy.ndarray, shape (m,)
        The row that forms the filtered rate q.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    states: tuple
    b_k: np.ndarray
    c_k: np.ndarray = field(repr=False)

    def with_k_beta(self, k_beta, k_beta_now):
        """The matrix at another k_beta: A + (k_beta − k_beta_now)·b_k·c_kᵀ.

        Parameters
        ----------
        k_beta : array_like
            New gain (broadcasts against the leading axes). [s]
        k_beta_now : array_like
            The gain ``A`` was built with. [s]

        Returns
        -------
        numpy.ndarray, shape (..., m, m)
        """
        dk = np.asarray(k_beta, float) - np.asarray(k_beta_now, float)
        return self.A + dk[..., None, None] * (self.b_k[..., :, None] * self.c_k)


def build_loop(plant, k_P, k_I, k_beta, k_tau_g=0.0, settings: LoopSettings | None = None,
               gen_speed=None) -> Loop:
    """ROSCO's controller (:func:`controller`) closed around the 2-DOF plant, vectorised.

    The plant is x_p = (omega, phi, phidot) of method.md §2 (A0, Bc, Bd without the theta
    row: the integrator is the controller's); it feeds the controller omega and phidot (the
    floating signal of Fl_Mode 2, so ``k_beta`` is the controller's k_fl), and the
    controller's beta and tau_g drive it. ``k_tau_g`` adds the paper's torque compensation
    tau_g = k_tau_g·phidot, which ROSCO 2.10 does not run: only the paper's loop
    (``LoopSettings.ideal()``, the ``*_ideal`` columns) uses it.

    Parameters
    ----------
    plant : fowt_tune.plant.Plant
        Arrays over operating points / variants; speed derivatives per generator speed.
    k_P : array_like
        Pitch per filtered generator-speed perturbation, our sign (= −PC_GS_KP). [s]
    k_I : array_like
        Pitch per integrated filtered speed perturbation (= −PC_GS_KI). [-]
    k_beta : array_like
        Pitch per filtered platform pitch rate (= −Fl_Kp). [s]
    k_tau_g : array_like
        Generator torque (HSS) per raw platform pitch rate (the paper's; not in ROSCO).
        [N·m·s/rad]
    settings : LoopSettings, optional
        Default :meth:`LoopSettings.ideal`.
    gen_speed : array_like, optional
        Operating generator speed for VS_ConstPower = 1 (default PC_RefSpd). [rad/s]

    Returns
    -------
    Loop
    """
    settings = settings or LoopSettings.ideal()
    A0, Bc, Bd = state_matrices(plant)
    ctrl = controller(settings, k_P, k_I, k_beta, gen_speed)
    shape = np.broadcast_shapes(plant.shape, ctrl.A.shape[:-2], np.shape(k_tau_g))
    Ap, Bp, Bw = (np.broadcast_to(M[..., 1:, :], shape + (3, M.shape[-1])) for M in (A0, Bc, Bd))
    Ap = Ap[..., 1:]                                          # (omega, phi, phidot)
    Ac, Bk, Ck, Dk = (np.broadcast_to(M, shape + M.shape[-2:])
                      for M in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    n = Ac.shape[-1]
    m = n + 3
    # controller inputs from the plant states: omega, phidot
    Cp = np.zeros((2, 3))
    Cp[0, 0] = Cp[1, 2] = 1.0
    Dk = np.array(Dk)
    Dk[..., 1, 1] += np.asarray(k_tau_g, float)              # the paper's tau_g = k_tau_g·phidot
    # closed-loop order: theta, (omega, phi, phidot), then the controller's filter states
    order = np.r_[0, n:m, 1:n]
    A = np.zeros(shape + (m, m))                              # over (x_c, x_p), then permuted
    A[..., :n, :n] = Ac
    A[..., :n, n:] = Bk @ Cp
    A[..., n:, :n] = Bp @ Ck
    A[..., n:, n:] = Ap + Bp @ Dk @ Cp
    A = A[..., order[:, None], order[None, :]]
    # the rank-one k_beta term: beta_c += k·q, q from the floating chain (controller rows)
    F, P = settings.floating_chain(), settings.actuator_chain()
    S = settings.speed_chain()
    i_f, i_p = 1 + S.n, 1 + S.n + F.n
    q = np.zeros(n + 3)
    q[i_f:i_p] = F.c
    q[n + 2] = F.d
    b_c = np.zeros(shape + (n + 3,))                          # d(x_c, x_p)'/d beta_c
    b_c[..., i_p:n] = P.b
    b_c[..., n:] = Bp[..., :, 0] * P.d
    b_k, c_k = b_c[..., order], q[order]
    B = np.zeros(shape + (m, 3))
    B[..., :, 0] = b_k
    B[..., :, 1:] = np.zeros(shape + (n + 3, 2))[..., order, :]
    B[..., 1:4, 1:] = Bw
    C = np.zeros((2, m))
    C[0, 2] = 1.0
    C[1, 1] = 1.0
    states = ("theta",) + PLANT_STATES[1:] + ctrl.states[1:]
    return Loop(A=A, B=B, C=C, states=states, b_k=b_k, c_k=c_k)


#: An eigenvector matrix this ill-conditioned (a nearly defective A: the double root of a
#: critically damped PI) is not used for responses; they are solved per frequency instead.
EIGEN_CONDITION = 1e8


def evaluate(A, B, C, s, D=None, eigen=None):
    """C·(sI − A)⁻¹·B (+ D) at complex s: the one evaluation of every transfer function
    (frequency responses at s = jω, Block.at, the PI law's chain).

    By the eigendecomposition A = V·diag(λ)·V⁻¹ (one per system, then O(m²) per s):
    C·V·diag(1/(s − λ))·V⁻¹·B; a system whose V is ill-conditioned
    (:data:`EIGEN_CONDITION`) is solved at each s instead.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., m, m)
    B : numpy.ndarray, shape (..., m, k)
    C : numpy.ndarray, shape (..., p, m)
    s : array_like (complex), shape (ns,)
        [rad/s]
    D : numpy.ndarray, optional, shape (..., p, k)
    eigen : tuple of numpy.ndarray, optional
        (λ, V, W = V⁻¹) of A, when already computed (:func:`eigensystem`).

    Returns
    -------
    numpy.ndarray (complex), shape (..., ns, p, k)
    """
    A, B, C = (np.asarray(x, float) for x in (A, B, C))
    s = np.atleast_1d(np.asarray(s, complex))
    shape = np.broadcast_shapes(A.shape[:-2], B.shape[:-2], C.shape[:-2])
    m = A.shape[-1]
    if m == 0:
        H = np.zeros(shape + (s.size, C.shape[-2], B.shape[-1]), complex)
    else:
        lam, V, W = eigensystem(A) if eigen is None else eigen
        with np.errstate(all="ignore"):
            cond = np.linalg.norm(V, axis=(-2, -1)) * np.linalg.norm(W, axis=(-2, -1))
        good = np.broadcast_to(np.isfinite(cond) & (cond < EIGEN_CONDITION), shape)
        CV, WB = C @ V, W @ B
        g = 1.0 / (s[:, None] - lam[..., None, :])                      # (..., ns, m)
        H = np.broadcast_to(CV[..., None, :, :] @ (g[..., :, :, None] * WB[..., None, :, :]),
                            shape + (s.size, C.shape[-2], B.shape[-1])).copy()
        if not good.all():
            bad = ~good
            Ab, Bb, Cb = (np.broadcast_to(x, shape + x.shape[-2:])[bad] for x in (A, B, C))
            M = s[:, None, None] * np.eye(m) - Ab[:, None]
            X = np.linalg.solve(M, np.broadcast_to(Bb[:, None], M.shape[:-1] + Bb.shape[-1:])
                                .astype(complex))
            H[bad] = Cb[:, None] @ X
    return H if D is None else H + np.asarray(D)[..., None, :, :]


def frequency_response(A, B, C, w, D=None, eigen=None):
    """C·(jωI − A)⁻¹·B (+ D), batched: :func:`evaluate` at s = jω.

    Parameters
    ----------
    A, B, C, D, eigen
        As :func:`evaluate`.
    w : array_like, shape (nw,)
        Angular frequencies. [rad/s]

    Returns
    -------
    numpy.ndarray (complex), shape (..., nw, p, k)
    """
    return evaluate(A, B, C, 1j * np.atleast_1d(np.asarray(w, float)), D, eigen)


#: Zeros beyond this magnitude are the filters' / numerics' (not the rotor's). [rad/s]
ZERO_HORIZON = 100.0


def transmission_zeros(A, b, c, horizon=ZERO_HORIZON):
    """Finite zeros of the SISO systems c·(sI − A)⁻¹·b, batched over the leading axes.

    The finite generalized eigenvalues of the Rosenbrock pencil [[A, b], [c, 0]] −
    s·[[I, 0], [0, 0]] (as python-control's ``zeros`` without slycot).

    Parameters
    ----------
    A : numpy.ndarray, shape (..., m, m)
    b, c : numpy.ndarray, shape (..., m)
    horizon : float
        Zeros with |z| >= horizon are left out, and so is the origin (|z| <= 1e-8). [rad/s]

    Returns
    -------
    numpy.ndarray (complex), shape (..., m)
        NaN-padded, sorted by decreasing real part. [rad/s]
    """
    from scipy.linalg import eigvals

    A = np.asarray(A, float)
    shape, m = A.shape[:-2], A.shape[-1]
    b, c = np.broadcast_to(b, shape + (m,)), np.broadcast_to(c, shape + (m,))
    out = np.full(shape + (m,), np.nan + 0j)
    E = np.zeros((m + 1, m + 1))
    E[:m, :m] = np.eye(m)
    for idx in np.ndindex(shape):
        M = np.zeros((m + 1, m + 1))
        M[:m, :m], M[:m, m], M[m, :m] = A[idx], b[idx], c[idx]
        with np.errstate(all="ignore"):
            z = eigvals(M, E)
        z = z[np.isfinite(z)]
        z = z[(np.abs(z) > 1e-8) & (np.abs(z) < horizon)]
        out[idx][:len(z)] = z[np.argsort(-z.real, kind="stable")]
    return out


# --------------------------------------------------------------------------- modes
#: The labels of the 2-DOF loop's modes (:func:`loop_modes`).
PAIR_LABELS = ("platform_pitch", "rotor")


@dataclass
class LoopModes:
    """Labelled closed-loop modes, arrays over the leading axes: the one modes class.

    The 2-DOF loop's :func:`loop_modes` labels ``platform_pitch`` and ``rotor``
    (:data:`PAIR_LABELS`); the full-order loop's
    :func:`fowt_tune.core.full_loop.loop_modes` labels its main groups, ``platform_pitch``
    and ``rotor`` among them, so the named properties below serve both.

    Attributes
    ----------
    eigenvalues : numpy.ndarray (complex), shape (..., m)
        [1/s]
    labels : tuple of str
        The labelled modes, in the order of the last axis of ``index``, ``nu``, ``zeta``
        and ``share``.
    index : numpy.ndarray of int, shape (..., len(labels))
        The eigenvalue of each label in ``eigenvalues`` (Im >= 0).
    nu, zeta : numpy.ndarray, shape (..., len(labels))
        Natural frequency [rad/s] and damping ratio [-] of each label: |λ| and −Re λ/|λ|
        of an oscillatory mode; a 2-DOF label on a pair of real roots λ1, λ2 gets
        nu = sqrt|λ1·λ2| and zeta = −(λ1 + λ2)/(2·nu) (so zeta >= 1).
    share : numpy.ndarray, shape (..., len(labels))
        The label's participation share in its mode. [-]
    max_real : numpy.ndarray
        Largest real part; < 0 is stable. [1/s]
    vectors, left : numpy.ndarray (complex), shape (..., m, m), optional
        Right eigenvectors (columns) and their inverse, where the labeller computed them
        (the full-order loop; None otherwise).
    shares : numpy.ndarray, shape (..., m, groups), optional
        Group shares of each eigenvalue (the full-order loop's
        :data:`fowt_tune.core.full_loop.LOOP_GROUPS`; None otherwise). [-]
    """

    eigenvalues: np.ndarray
    labels: tuple
    index: np.ndarray
    nu: np.ndarray
    zeta: np.ndarray
    share: np.ndarray
    max_real: np.ndarray
    vectors: np.ndarray | None = None
    left: np.ndarray | None = None
    shares: np.ndarray | None = None

    @property
    def stable(self):
        """True where every eigenvalue has a negative real part."""
        return self.max_real < 0.0

    def of(self, label):
        """(nu [rad/s], zeta [-]) of one label.

        Parameters
        ----------
        label : str

        Returns
        -------
        tuple of numpy.ndarray
        """
        k = self.labels.index(label)
        return self.nu[..., k], self.zeta[..., k]

    def eigenvalue(self, label):
        """The eigenvalue (Im >= 0) of one label. [1/s]

        Parameters
        ----------
        label : str

        Returns
        -------
        numpy.ndarray (complex), the leading shape
        """
        k = self.labels.index(label)
        return np.take_along_axis(self.eigenvalues, self.index[..., k:k + 1], -1)[..., 0]

    def rows(self, select):
        """The modes of the rows ``select`` (mask or indices) of a flat batch.

        Parameters
        ----------
        select : numpy.ndarray of bool or int

        Returns
        -------
        LoopModes
        """
        return LoopModes(labels=self.labels, **{
            f: None if getattr(self, f) is None else getattr(self, f)[select]
            for f in self.__dataclass_fields__ if f != "labels"})

    @property
    def platform_eigenvalue(self):
        """Platform-pitch eigenvalue (Im >= 0). [1/s]"""
        return self.eigenvalue("platform_pitch")

    @property
    def rotor_eigenvalue(self):
        """Rotor eigenvalue (Im >= 0). [1/s]"""
        return self.eigenvalue("rotor")

    @property
    def nu_plt(self):
        """Platform-pitch natural frequency. [rad/s]"""
        return self.of("platform_pitch")[0]

    @property
    def zeta_plt(self):
        """Platform-pitch damping ratio. [-]"""
        return self.of("platform_pitch")[1]

    @property
    def nu_rot(self):
        """Rotor natural frequency. [rad/s]"""
        return self.of("rotor")[0]

    @property
    def zeta_rot(self):
        """Rotor damping ratio. [-]"""
        return self.of("rotor")[1]

    @property
    def platform_share(self):
        """Platform-pitch participation share in its mode. [-]"""
        return self.share[..., self.labels.index("platform_pitch")]


#: A pair counts as a platform mode when its platform share is at least this fraction of the
#: largest platform share. [-]
PLATFORM_SHARE_FRACTION = 0.5
#: Platform pairs whose damping ratios differ by less than this are tied; the tie goes to the
#: larger platform share. [-]
MODE_TIE = 1e-9


def _pair(lam, share):
    """The two eigenvalues with the largest share (ties by Im, so conjugates stay together):
    the index of the member with the larger Im, the pair's nu, zeta and mean share, and both
    indices."""
    order = np.lexsort((-lam.imag, -np.round(share, 9)), axis=-1)
    l1 = np.take_along_axis(lam, order[..., :1], -1)[..., 0]
    l2 = np.take_along_axis(lam, order[..., 1:2], -1)[..., 0]
    s = 0.5 * (np.take_along_axis(share, order[..., :1], -1)[..., 0]
               + np.take_along_axis(share, order[..., 1:2], -1)[..., 0])
    nu = np.sqrt(np.abs((l1 * l2).real))
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -(l1 + l2).real / (2.0 * nu)
    upper = np.where(l1.imag >= l2.imag, order[..., 0], order[..., 1])
    return upper, nu, zeta, s, order[..., :2]


def loop_modes(A) -> LoopModes:
    """Platform and rotor modes of closed-loop matrices with the state order of this module.

    Participation of state k in eigenvalue i is p_ki = |V_ki·W_ik| (right eigenvectors V,
    W = V⁻¹), independent of the state scaling. The platform pair is the two eigenvalues with
    the largest share of (phi, phidot); of the others, the rotor pair is the two with the
    largest share of (theta, omega). Filter poles carry little of either.

    With ROSCO's floating-feedback low-pass near the platform frequency the platform motion
    splits over two oscillatory pairs of similar share (IEA-15: 0.15 and 0.27 rad/s, shares
    0.3 each). The platform mode is then the least-damped oscillatory pair whose platform
    share is at least :data:`PLATFORM_SHARE_FRACTION` of the largest: the one that governs
    how slowly a platform-pitch disturbance dies out. Where one pair dominates (the paper's
    loop, whose 4 x 4 matrix gets its participation in closed form) this is the pair with the
    largest share.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., m, m)

    Returns
    -------
    LoopModes
    """
    A = np.asarray(A, float)
    if A.shape[-1] == 4 and _paper_structure(A):
        lam = np.linalg.eigvals(A)
        s_plt = _paper_platform_share(A, lam)
        return _modes_of_shares(lam, s_plt, 1.0 - s_plt)
    return modes_of_eigensystem(*eigensystem(A))


def _paper_structure(A) -> bool:
    """True when rows 0 and 2 of every 4 x 4 matrix are theta' = omega and phi' = phidot."""
    return bool(np.all(A[..., 0, :] == (0.0, 1.0, 0.0, 0.0))
                and np.all(A[..., 2, :] == (0.0, 0.0, 0.0, 1.0)))


def _paper_platform_share(A, lam):
    """Platform participation share of each eigenvalue of the paper's 4 x 4 loop, closed form.

    For A with rows theta' = omega and phi' = phidot, right eigenvectors are
    v = (v0, λ·v0, v2, λ·v2) with v0·p(λ) = a13·λ·v2 and v2·q(λ) = (a30 + a31·λ)·v0, where
    p = λ² − a11·λ − a10 and q = λ² − a33·λ − a32; left eigenvectors satisfy
    w1·p = w3·(a30 + a31·λ), w3·q = a13·λ·w1, w0 = (λ − a11)·w1 − a31·w3,
    w2 = (λ − a33)·w3 − a13·w1. The share (|v2·w2| + |v3·w3|)/Σ_k |v_k·w_k| needs no
    normalisation; it equals :func:`eigensystem`'s, without the eigenvector matrix and its
    inverse (the paper's loop of millions of batch variants).
    """
    a = A[..., None]  # broadcast over the eigenvalue axis
    a10, a11, a13 = a[..., 1, 0, :], a[..., 1, 1, :], a[..., 1, 3, :]
    a30, a31, a32, a33 = a[..., 3, 0, :], a[..., 3, 1, :], a[..., 3, 2, :], a[..., 3, 3, :]
    p = lam * lam - a11 * lam - a10
    q = lam * lam - a33 * lam - a32
    c = a30 + a31 * lam
    a13_lam = a13 * lam
    use_a = np.abs(a13_lam) ** 2 + np.abs(p) ** 2 >= np.abs(q) ** 2 + np.abs(c) ** 2
    v0 = np.where(use_a, a13_lam, q)
    v2 = np.where(use_a, p, c)

    def left(w1, w3):
        return (lam - a11) * w1 - a31 * w3, w1, (lam - a33) * w3 - a13 * w1, w3

    la, lb = left(c, p), left(q, a13_lam)
    norm_a = sum(np.abs(x) ** 2 for x in la)
    norm_b = sum(np.abs(x) ** 2 for x in lb)
    w0, w1, w2, w3 = (np.where(norm_a >= norm_b, xa, xb) for xa, xb in zip(la, lb))
    parts = (np.abs(v0 * w0), np.abs(lam * v0 * w1), np.abs(v2 * w2), np.abs(lam * v2 * w3))
    total = parts[0] + parts[1] + parts[2] + parts[3]
    with np.errstate(invalid="ignore", divide="ignore"):
        share = (parts[2] + parts[3]) / total
    return np.where(np.isfinite(share), share, 0.0)


def eigensystem(A):
    """Eigenvalues, right eigenvectors V and W = V⁻¹ (rows: left eigenvectors, W·V = I).

    Parameters
    ----------
    A : numpy.ndarray, shape (..., m, m)

    Returns
    -------
    lam : numpy.ndarray (complex), shape (..., m)
        [1/s]
    V, W : numpy.ndarray (complex), shape (..., m, m)
    """
    lam, V = np.linalg.eig(np.asarray(A, float))
    with np.errstate(all="ignore"):
        W = np.linalg.inv(V)
    return lam, V, W


def modes_of_eigensystem(lam, V, W):
    """:func:`loop_modes` from an :func:`eigensystem`.

    Parameters
    ----------
    lam : numpy.ndarray (complex), shape (..., m)
        Eigenvalues. [1/s]
    V, W : numpy.ndarray (complex), shape (..., m, m)
        Right eigenvectors and W = V⁻¹.

    Returns
    -------
    LoopModes
        Labels :data:`PAIR_LABELS`.
    """
    part = np.abs(V * np.swapaxes(W, -1, -2))
    total = part.sum(axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        s_plt = np.nan_to_num((part[..., 2, :] + part[..., 3, :]) / total)
        s_rot = np.nan_to_num((part[..., 0, :] + part[..., 1, :]) / total)
    return _modes_of_shares(lam, s_plt, s_rot)


def _modes_of_shares(lam, s_plt, s_rot):
    """:func:`modes_of_eigensystem` from the eigenvalues and their platform and rotor
    participation shares."""
    # platform: the least-damped complex pair among those carrying at least half the largest
    # platform share (filters at the platform frequency split it into two mixed pairs; the
    # least damped one dominates the decay of phi)
    upper = lam.imag > 1e-9 * (1.0 + np.abs(lam))
    s_up = np.where(upper, s_plt, -1.0)
    s_max = s_up.max(axis=-1, keepdims=True)
    ok = upper & (s_up >= PLATFORM_SHARE_FRACTION * s_max)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta_each = -lam.real / np.abs(lam)
    # ties (two pairs within MODE_TIE in damping) go to the larger platform share, so that
    # round-off cannot swap the reported mode
    z_ok = np.where(ok, zeta_each, np.inf)
    z_min = z_ok.min(axis=-1, keepdims=True)
    ok &= z_ok <= z_min + MODE_TIE
    i_up = np.argmax(np.where(ok, s_up, -np.inf), axis=-1)[..., None]
    p_eig = np.take_along_axis(lam, i_up, -1)[..., 0]
    i_lo = np.argmin(np.abs(lam - np.conj(p_eig)[..., None])
                     + np.where(np.arange(lam.shape[-1]) == i_up, np.inf, 0.0), axis=-1)[..., None]
    has_complex = upper.any(axis=-1)
    f_up, f_nu, f_zeta, f_share, f_idx = _pair(lam, s_plt)   # no oscillatory mode at all
    nu_p = np.where(has_complex, np.abs(p_eig), f_nu)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta_p = np.where(has_complex, -p_eig.real / np.abs(p_eig), f_zeta)
    share_p = np.where(has_complex, np.take_along_axis(s_plt, i_up, -1)[..., 0], f_share)
    idx = np.where(has_complex[..., None], np.concatenate([i_up, i_lo], -1), f_idx)
    # exclude the platform pair from the rotor choice
    s_rot = s_rot.copy()
    np.put_along_axis(s_rot, idx, -1.0, axis=-1)
    r_up, nu_r, zeta_r, share_r, _ = _pair(lam, s_rot)
    return LoopModes(eigenvalues=lam, labels=PAIR_LABELS,
                     index=np.stack([np.where(has_complex, i_up[..., 0], f_up), r_up], -1),
                     nu=np.stack([nu_p, nu_r], -1), zeta=np.stack([zeta_p, zeta_r], -1),
                     share=np.stack([share_p, share_r], -1), max_real=lam.real.max(axis=-1))


# --------------------------------------------------------------------------- DISCON gains
def scheduled_gains(values, pitch, wind_speed):
    """ROSCO's scheduled gains at operating points, in ROSCO's sign (Controllers.f90).

    PC_GS_KP / PC_GS_KI are interpolated at the steady blade pitch (ROSCO schedules on its
    filtered pitch command), Fl_Kp at the wind speed (ROSCO: on its wind-speed estimate,
    clamped at the table ends like ``interp1d``). ``FloatingFeedback`` runs for Fl_Mode 1
    and 2 only: Fl_Mode 0 gives Fl_Kp = 0.

    Parameters
    ----------
    values : mapping or fowt_tune.readers.discon.DisconFile
    pitch : array_like
        Steady blade pitch. [rad]
    wind_speed : array_like
        [m/s]

    Returns
    -------
    PC_GS_KP, PC_GS_KI, Fl_Kp : numpy.ndarray
        [s], [-], and [s] (Fl_Mode 2) or [s·rad/m] (Fl_Mode 1).
    """
    g = values.get
    angles = _arr(g("PC_GS_angles"))
    kp = np.interp(pitch, angles, _arr(g("PC_GS_KP")))
    ki = np.interp(pitch, angles, _arr(g("PC_GS_KI")))
    fl_kp = _arr(g("Fl_Kp", 0.0))
    fl_u = _arr(g("Fl_U", [0.0]))
    fl = (np.interp(wind_speed, fl_u, fl_kp) if len(fl_kp) > 1
          else np.full(np.shape(wind_speed), fl_kp[0]))
    if floating_mode(values) == 0:
        fl = np.zeros(np.shape(wind_speed))
    return kp, ki, fl


def floating_mode(values) -> int:
    """Fl_Mode of DISCON values (0 when missing).

    Parameters
    ----------
    values : mapping or fowt_tune.readers.discon.DisconFile

    Returns
    -------
    int
    """
    mode = values.get("Fl_Mode", 0)
    return int(np.atleast_1d(0 if mode is None else mode)[0])


def gains_from_discon(values, pitch, wind_speed, hub_height=None):
    """ROSCO's scheduled gains at operating points, in our convention, k_beta per platform
    pitch rate (:func:`scheduled_gains`, :func:`fowt_tune.core.convention.from_rosco`).

    Fl_Mode 2 feeds back the nacelle pitch rate: k_beta = −Fl_Kp. Fl_Mode 1 feeds back the
    tower-top translational velocity, h_t·phidot on the rigid 2-DOF platform: k_beta =
    −Fl_Kp·h_t. Fl_Mode 0: k_beta = 0.

    Parameters
    ----------
    values : mapping or fowt_tune.readers.discon.DisconFile
    pitch : array_like
        Steady blade pitch. [rad]
    wind_speed : array_like
        [m/s]
    hub_height : array_like, optional
        h_t, the rotor height above the platform pitch axis; needed for Fl_Mode 1. [m]

    Returns
    -------
    k_P, k_I, k_beta : numpy.ndarray
        [s], [-], [s]
    """
    from .convention import floating_gain_per_pitch_rate, from_rosco

    kp, ki, fl = scheduled_gains(values, pitch, wind_speed)
    k_P, k_I, k_fl = from_rosco(kp, ki, fl)
    return k_P, k_I, floating_gain_per_pitch_rate(k_fl, floating_mode(values), hub_height)
