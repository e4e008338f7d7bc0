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

In our convention (method.md §1, :mod:`fowt_tune.discon.convention`) the pitch law is::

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
``A0 + Bc·K0`` (fowt_tune.model) bit for bit.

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

    def _resolvent_b(self, s):
        flat = np.asarray(s, complex).ravel()
        m = flat[:, None, None] * np.eye(self.n) - self.a
        return m, np.linalg.solve(m, np.broadcast_to(self.b[:, None], (len(flat), self.n, 1))
                                  .astype(complex))

    def at(self, s):
        """Transfer function H(s) = c·(sI − a)⁻¹·b + d at complex s.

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
        _, x = self._resolvent_b(s)
        return (x[..., 0] @ self.c + self.d).reshape(s.shape)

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
        m, x = self._resolvent_b(s)
        return (-(np.linalg.solve(m, x)[..., 0] @ self.c)).reshape(s.shape)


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
        values : mapping or fowt_tune.discon.reader.DisconFile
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
    """Closed-loop matrices of ROSCO's above-rated loop (module docstring), vectorised.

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
        Generator torque (HSS) per raw platform pitch rate (not in ROSCO). [N·m·s/rad]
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
    shape = np.broadcast_shapes(plant.shape, *(np.shape(g) for g in (k_P, k_I, k_beta,
                                                                         k_tau_g)))
    k_P, k_I, k_beta, k_tau_g = (np.broadcast_to(np.asarray(g, float), shape)
                                 for g in (k_P, k_I, k_beta, k_tau_g))
    A0, Bc, Bd = (np.broadcast_to(M, shape + M.shape[-2:]) for M in (A0, Bc, Bd))
    S, F, P = settings.speed_chain(), settings.floating_chain(), settings.actuator_chain()
    states = PLANT_STATES + S.names + F.names + P.names
    m = len(states)
    i_s, i_f, i_p = 4, 4 + S.n, 4 + S.n + F.n
    # constant rows (no batch): filtered speed omega_f and filtered rate q
    wf = np.zeros(m)
    wf[1] = S.d
    wf[i_s:i_f] = S.c
    q = np.zeros(m)
    q[3] = F.d
    q[i_f:i_p] = F.c
    e_theta, e_phidot = np.eye(m)[0], np.eye(m)[3]
    beta_c = (k_P[..., None] * wf + k_I[..., None] * e_theta + k_beta[..., None] * q)
    k_cp = np.zeros(shape)
    if settings.VS_ConstPower == 1:
        om = np.asarray(settings.PC_RefSpd if gen_speed is None else gen_speed, float)
        k_cp = np.broadcast_to(-settings.VS_RtPwr / (settings.VS_GenEff / 100.0) / om**2,
                               shape)
    tau = k_tau_g[..., None] * e_phidot + k_cp[..., None] * wf
    beta = P.d * beta_c
    beta[..., i_p:] += P.c
    U = np.stack([beta, tau], axis=-2)                       # (..., 2, m)
    A = np.zeros(shape + (m, m))
    A[..., :4, :] = Bc @ U
    A[..., :4, :4] += A0
    A[..., 0, :] = wf                                        # theta' = omega_f
    A[..., i_s:i_f, i_s:i_f] = S.a
    A[..., i_s:i_f, 1] = S.b
    A[..., i_f:i_p, i_f:i_p] = F.a
    A[..., i_f:i_p, 3] = F.b
    A[..., i_p:, i_p:] += P.a
    A[..., i_p:, :] += P.b[:, None] * beta_c[..., None, :]
    # inputs: additive pitch command at beta_c, wind, wave
    b_cmd = np.zeros(shape + (m,))
    b_cmd[..., :4] = Bc[..., :, 0] * P.d
    b_cmd[..., i_p:] += P.b
    B = np.zeros(shape + (m, 3))
    B[..., :, 0] = b_cmd
    B[..., :4, 1:] = Bd
    C = np.zeros((2, m))
    C[0, 2] = 1.0
    C[1, 1] = 1.0
    return Loop(A=A, B=B, C=C, states=states, b_k=b_cmd, c_k=q)


def transfer(A, B, C, w, D=None):
    """Frequency response C·(jwI − A)⁻¹·B (+ D), batched.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., m, m)
    B : numpy.ndarray, shape (..., m, k)
    C : numpy.ndarray, shape (..., p, m)
    w : array_like, shape (nw,)
        [rad/s]
    D : numpy.ndarray, optional, shape (p, k)

    Returns
    -------
    numpy.ndarray (complex), shape (..., nw, p, k)
    """
    w = np.atleast_1d(np.asarray(w, float))
    m = A.shape[-1]
    M = 1j * w[:, None, None] * np.eye(m) - A[..., None, :, :]
    X = np.linalg.solve(M, np.broadcast_to(B[..., None, :, :], M.shape[:-1] + B.shape[-1:])
                        .astype(complex))
    H = C[..., None, :, :] @ X if np.ndim(C) > 2 else np.einsum("pm,...mk->...pk", C, X)
    return H if D is None else H + D


# --------------------------------------------------------------------------- modes
@dataclass
class LoopModes:
    """Platform and rotor modes of the filtered loop, arrays over the leading axes.

    Attributes
    ----------
    eigenvalues : numpy.ndarray (complex), shape (..., m)
        [rad/s]
    platform_eigenvalue, rotor_eigenvalue : numpy.ndarray (complex)
        The pair member with Im >= 0. [rad/s]
    nu_plt, zeta_plt, nu_rot, zeta_rot : numpy.ndarray
        Natural frequency [rad/s] and damping ratio [-] of each pair (nu = sqrt|λ1·λ2|,
        zeta = −Re(λ1 + λ2)/(2·nu), so a pair of real roots gives zeta >= 1).
    platform_share, rotor_share : numpy.ndarray
        Participation share of (phi, phidot), resp. (theta, omega), in the chosen pair. [-]
    max_real : numpy.ndarray
        Largest real part; < 0 is stable. [1/s]
    """

    eigenvalues: np.ndarray
    platform_eigenvalue: np.ndarray
    rotor_eigenvalue: np.ndarray
    nu_plt: np.ndarray
    zeta_plt: np.ndarray
    nu_rot: np.ndarray
    zeta_rot: np.ndarray
    platform_share: np.ndarray
    rotor_share: np.ndarray
    max_real: np.ndarray

    @property
    def stable(self):
        """True where every eigenvalue has a negative real part."""
        return self.max_real < 0.0


#: A pair counts as a platform mode when its platform share is at least this fraction of the
#: largest platform share. [-]
PLATFORM_SHARE_FRACTION = 0.5


def _pair(lam, share):
    """The two eigenvalues with the largest share (ties by Im, so conjugates stay together)."""
    order = np.lexsort((-lam.imag, -np.round(share, 9)), axis=-1)
    l1 = np.take_along_axis(lam, order[..., :1], -1)[..., 0]
    l2 = np.take_along_axis(lam, order[..., 1:2], -1)[..., 0]
    s = 0.5 * (np.take_along_axis(share, order[..., :1], -1)[..., 0]
               + np.take_along_axis(share, order[..., 1:2], -1)[..., 0])
    nu = np.sqrt(np.abs((l1 * l2).real))
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -(l1 + l2).real / (2.0 * nu)
    return np.where(l1.imag >= l2.imag, l1, l2), nu, zeta, s, order[..., :2]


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
    loop) this is the pair with the largest share, as in :mod:`fowt_tune.modes`.

    Parameters
    ----------
    A : numpy.ndarray, shape (..., m, m)

    Returns
    -------
    LoopModes
    """
    A = np.asarray(A, float)
    lam, V = np.linalg.eig(A)
    with np.errstate(all="ignore"):
        W = np.linalg.inv(V)
    part = np.abs(V * np.swapaxes(W, -1, -2))
    total = part.sum(axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        s_plt = np.nan_to_num((part[..., 2, :] + part[..., 3, :]) / total)
        s_rot = np.nan_to_num((part[..., 0, :] + part[..., 1, :]) / total)
    # platform: the least-damped complex pair among those carrying at least half the largest
    # platform share (filters at the platform frequency split it into two mixed pairs; the
    # least damped one dominates the decay of phi)
    upper = lam.imag > 1e-9 * (1.0 + np.abs(lam))
    s_up = np.where(upper, s_plt, -1.0)
    s_max = s_up.max(axis=-1, keepdims=True)
    ok = upper & (s_up >= PLATFORM_SHARE_FRACTION * s_max)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta_each = -lam.real / np.abs(lam)
    i_up = np.argmin(np.where(ok, zeta_each, np.inf), axis=-1)[..., None]
    p_eig = np.take_along_axis(lam, i_up, -1)[..., 0]
    i_lo = np.argmin(np.abs(lam - np.conj(p_eig)[..., None])
                     + np.where(np.arange(lam.shape[-1]) == i_up, np.inf, 0.0), axis=-1)[..., None]
    has_complex = upper.any(axis=-1)
    f_eig, f_nu, f_zeta, f_share, f_idx = _pair(lam, s_plt)   # no oscillatory mode at all
    nu_p = np.where(has_complex, np.abs(p_eig), f_nu)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta_p = np.where(has_complex, -p_eig.real / np.abs(p_eig), f_zeta)
    share_p = np.where(has_complex, np.take_along_axis(s_plt, i_up, -1)[..., 0], f_share)
    p_eig = np.where(has_complex, p_eig, f_eig)
    idx = np.where(has_complex[..., None], np.concatenate([i_up, i_lo], -1), f_idx)
    # exclude the platform pair from the rotor choice
    s_rot = s_rot.copy()
    np.put_along_axis(s_rot, idx, -1.0, axis=-1)
    r_eig, nu_r, zeta_r, share_r, _ = _pair(lam, s_rot)
    return LoopModes(eigenvalues=lam, platform_eigenvalue=p_eig, rotor_eigenvalue=r_eig,
                     nu_plt=nu_p, zeta_plt=zeta_p, nu_rot=nu_r, zeta_rot=zeta_r,
                     platform_share=share_p, rotor_share=share_r,
                     max_real=lam.real.max(axis=-1))


# --------------------------------------------------------------------------- DISCON gains
def gains_from_discon(values, pitch, wind_speed):
    """ROSCO's scheduled gains at operating points, in our convention.

    PC_GS_KP / PC_GS_KI are interpolated at the steady blade pitch (ROSCO schedules on its
    filtered pitch command), Fl_Kp at the wind speed (ROSCO: on its wind-speed estimate,
    clamped at the table ends like ``interp1d``); Fl_Mode 0 gives k_beta = 0.

    Parameters
    ----------
    values : mapping or fowt_tune.discon.reader.DisconFile
    pitch : array_like
        Steady blade pitch. [rad]
    wind_speed : array_like
        [m/s]

    Returns
    -------
    k_P, k_I, k_beta : numpy.ndarray
        [s], [-], [s]
    """
    from .convention import from_rosco
    g = values.get
    angles = _arr(g("PC_GS_angles"))
    kp = np.interp(pitch, angles, _arr(g("PC_GS_KP")))
    ki = np.interp(pitch, angles, _arr(g("PC_GS_KI")))
    fl_kp = _arr(g("Fl_Kp", 0.0))
    fl_u = _arr(g("Fl_U", [0.0]))
    fl = (np.interp(wind_speed, fl_u, fl_kp) if len(fl_kp) > 1
          else np.full(np.shape(wind_speed), fl_kp[0]))
    if int(g("Fl_Mode", 0) or 0) == 0:
        fl = np.zeros(np.shape(wind_speed))
    return from_rosco(kp, ki, fl)
