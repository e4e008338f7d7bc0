"""The DISCON.IN values ROSCO 2.10.6's toolbox (``Controller.tune_controller`` +
``utilities.write_DISCON``) writes for a turbine, for every parameter fowt-tune does not
tune: the one port of the toolbox's rules.

The laws (the region-2 torque PI of ``second_order_PI``, VS_Rgn2K, rated and maximum torque,
shutdown and IPC ramps, wind-speed-estimator poles, the tables) are written once
(:func:`second_order_pi`, :func:`region2_gain`, :func:`_turbine_values`). They are fed with
one of two sets of steady operating points:

* :func:`toolbox_parameters`, when the case comes with a ROSCO tuning YAML: exactly the
  toolbox's, following ``rosco/toolbox/controller.py`` (variable-pitch path, ``VS_FBP = 0``,
  no flaps), ``turbine.RotorPerformance`` (``RectBivariateSpline`` of the Cp/Ct tables and of
  their ``numpy.gradient``) and ``utilities.DISCON_dict``/``write_DISCON``, with the toolbox
  schema's defaults (:data:`TOOLBOX_DEFAULTS`);
* :func:`case_parameters` otherwise: fowt-tune's rotor model (:mod:`fowt_tune.aero.rotor`,
  the interpolant of the sensitivities) on the toolbox's 60 wind speeds, with the rules
  listed there for what a case without a tuning YAML does not say.

The pitch-gain schedule and the floating feedback (PC_GS_*, Fl_*, F_Fl*) the toolbox computes
are fowt-tune's own decisions; :func:`fowt_tune.tuning.rosco_parameters.rosco_parameters`
replaces them with ``owned_parameters``.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.plant import to_generator

#: ROSCO 2.10.6 toolbox_schema.yaml defaults of the controller_params this module reads.
TOOLBOX_DEFAULTS = {
    "LoggingLevel": 1, "F_LPFType": 1, "F_NotchType": 0, "IPC_ControlMode": 0,
    "VS_ControlMode": 2, "VS_ConstPower": 0, "VS_FBP": 0, "PC_ControlMode": 1,
    "Y_ControlMode": 0, "SS_Mode": 1, "WE_Mode": 2, "PS_Mode": 3, "SU_Mode": 0, "SD_Mode": 0,
    "TD_Mode": 0, "TRA_Mode": 0, "Fl_Mode": 0, "Flp_Mode": 0, "PRC_Mode": 0, "ZMQ_Mode": 0,
    "PA_Mode": 0, "PF_Mode": 0, "OL_Mode": 0, "AWC_Mode": 0, "Ext_Mode": 0, "CC_Mode": 0,
    "StC_Mode": 0, "zeta_vs": 1.0, "omega_vs": 0.2, "max_pitch": 1.57, "vs_minspd": 0.0,
    "ss_vsgain": 1.0, "ss_pcgain": 0.05, "ss_separation": 0.0, "ps_percent": 0.8,
    "flp_maxpit": 0.1745, "WS_GS_n": 60, "PC_GS_n": 30, "max_torque_factor": 1.1,
    "IPC_Kp1p": 0.0, "IPC_Kp2p": 0.0, "IPC_Ki1p": 0.0, "IPC_Vramp": [0.0, 0.0],
    "rgn2k_factor": 1.0, "PA_CornerFreq": 3.14, "PA_Damping": 0.707, "PRC_Table_n": 20,
    "twr_freq": 0.0, "ptfm_freq": 0.0, "U_Fl": [],
    # turbine_params / OpenFAST model
    "v_min": 3.0, "v_max": 25.0, "bld_edgewise_freq": 4.0, "bld_flapwise_freq": 0.0,
    "TSR_operational": 0.0, "gearbox_efficiency": 1.0, "tower_height": 0.0,
}

#: filter_params defaults of the toolbox schema. [rad/s]
FILTER_DEFAULTS = {
    "f_we_cornerfreq": 0.20944, "f_fl_highpassfreq": 0.01042, "f_ss_cornerfreq": 0.6283,
    "f_yawerr": 0.17952, "f_sd_pitchcornerfreq": 0.41888, "f_sd_yawerrorcornerfreq": 0.41888,
    "f_sd_genspdcornerfreq": 0.41888, "f_vs_refspd_cornerfreq": 0.20944,
}


#: Where fowt-tune's DISCON.IN deliberately differs from the toolbox's: (parameters, ours,
#: toolbox, reason). Everything else equals the toolbox (tests/tuning/test_rosco_defaults.py).
DELIBERATE_CHOICES = (
    ("PC_GS_n, PC_GS_angles, PC_GS_KP, PC_GS_KI, PC_GS_KD, PC_GS_TF",
     "one row per above-rated operating point, gains of the coupled rotor-platform design",
     "PC_GS_n = 30 rows, second_order_PI on the rotor alone",
     "the pitch gains are what fowt-tune tunes (the platform pitch couples into the speed loop)"),
    ("Fl_Mode, Fl_n, Fl_Kp, Fl_U",
     "Fl_Kp = -k_beta at every operating point (below rated: control.below_rated_k_beta)",
     "Fl_n = 1, one Kp_float at 1.05·v_rated",
     "k_beta is what fowt-tune tunes; a schedule follows its variation with wind speed"),
    ("F_FlCornerFreq, F_FlHighPassFreq",
     "low-pass 5·nu_plt (damping 0.7071), high-pass cancelling its lag at nu_plt",
     "low-pass [ptfm_freq, 1.0], high-pass f_fl_highpassfreq (0.01042 rad/s)",
     "the toolbox's low-pass at the platform frequency lags about 90 deg there, turning the "
     "tuned rate feedback into a stiffness; ours keeps the phase at nu_plt near zero"),
)


def describe_choices() -> str:
    """:data:`DELIBERATE_CHOICES` as a Markdown table (docs/rosco-yaml.md, report.md).

    Returns
    -------
    str
    """
    lines = ["| parameters | fowt-tune | ROSCO 2.10.6 toolbox | why |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in DELIBERATE_CHOICES]
    return "\n".join(lines)


#: Parameters whose value write_DISCON changes when printing it (decimals printed): we return
#: the value ROSCO reads from the toolbox's file.
PRINTED_DECIMALS = {"IPC_IntSat": 1, "PC_Switch": 5}


class _Surface:
    """ROSCO's RotorPerformance: cubic splines of a table and of its numpy gradient."""

    def __init__(self, table, pitch, tsr):
        from scipy.interpolate import RectBivariateSpline

        self.table, self.pitch, self.tsr = np.asarray(table), np.asarray(pitch), np.asarray(tsr)
        g_tsr, g_pitch = np.gradient(self.table)
        self._f = RectBivariateSpline(self.pitch, self.tsr, self.table.T)
        self._g_pitch = RectBivariateSpline(self.pitch, self.tsr, g_pitch.T)
        self._g_tsr = RectBivariateSpline(self.pitch, self.tsr, g_tsr.T)
        self.max = float(np.amax(self.table))
        rows, cols = np.where(self.table == self.max)
        self.tsr_opt, self.pitch_opt = float(self.tsr[rows[-1]]), float(self.pitch[cols[-1]])

    def __call__(self, pitch, tsr):
        return np.squeeze(self._f(pitch, tsr).T)

    def points(self, pitch, tsr):
        """Values at paired points (pitch[i], tsr[i])."""
        return self._f(pitch, tsr, grid=False)

    def rows(self, tsr):
        """The table along the pitch grid at each TSR: shape (len(tsr), len(pitch))."""
        tsr = np.atleast_1d(np.asarray(tsr, float))
        pp, tt = np.meshgrid(self.pitch, tsr)
        return self._f(pp.ravel(), tt.ravel(), grid=False).reshape(pp.shape)

    def gradient(self, pitch, tsr):
        """Per-grid-step gradients (d/dpitch, d/dtsr) at paired points, as ROSCO's."""
        return (self._g_pitch(pitch, tsr, grid=False), self._g_tsr(pitch, tsr, grid=False))


def _options(controller_options):
    opts = dict(TOOLBOX_DEFAULTS)
    opts.update({k: v for k, v in (controller_options or {}).items() if v is not None})
    filters = dict(FILTER_DEFAULTS)
    filters.update(opts.get("filter_params") or {})
    opts["filter_params"] = filters
    return opts


def second_order_pi(zeta, omega, a, b):
    """ROSCO toolbox's ``second_order_PI``: PI gains placing the poles of ``x' = a x + b u``.

    Parameters
    ----------
    zeta : float
        Desired damping ratio. [-]
    omega : float
        Desired natural frequency. [rad/s]
    a : float or numpy.ndarray
        Open-loop pole (e.g. (dTa/dOmega)/J). [1/s]
    b : float or numpy.ndarray
        Input gain (e.g. -N_g^2/J for the generator torque). [rad/(N m s^2)]

    Returns
    -------
    k_p, k_i : float or numpy.ndarray
        ``(2 zeta omega + a)/b`` [N m s/rad] and ``omega^2/b`` [N m/rad].
    """
    return (2 * zeta * omega + a) / b, omega**2 / b


def region2_gain(air_density, rotor_radius, cp, tsr, gearbox_ratio, factor=1.0):
    """VS_Rgn2K: the k omega^2 torque gain that holds a tip-speed ratio below rated.

    .. math:: K = \\frac{\\pi \\rho R^5 C_p}{2 \\lambda^3 N_g^3} \\cdot factor

    Parameters
    ----------
    air_density : float
        [kg/m^3]
    rotor_radius : float
        [m]
    cp : float
        Power coefficient there (times the gearbox efficiency, as the toolbox). [-]
    tsr : float
        Tip-speed ratio. [-]
    gearbox_ratio : float
        [-]
    factor : float, optional
        The toolbox's ``rgn2k_factor``. [-]

    Returns
    -------
    float
        Generator torque per generator speed squared. [N m s^2/rad^2]
    """
    return (math.pi * air_density * rotor_radius**5 * cp
            / (2.0 * tsr**3 * gearbox_ratio**3) * factor)


def _turbine_values(*, v, omega_gen, tau_gen, fo_poles, pitch_op, ps_min, prc_r, prc_pitch,
                    v_range, v_rated, R, rho, Ng, J, gen_eff, om_r, P, fine_pitch,
                    max_pitch_rate, max_torque_rate, max_torque_factor, vs_min_speed,
                    vs_rgn2k, vs_ref_speed, vs_pi, tsr, ipc_vramp, table_size) -> dict:
    """The DISCON values both operating-point sources share, from their steady schedule
    (arrays over the wind speeds ``v`` [m/s]; generator speed [rad/s], HSS torque [N m],
    pitch [rad], estimator poles [1/s]) and the turbine (SI)."""
    rated_speed = to_generator(om_r, Ng, "speed")
    rated_torque = P / (gen_eff * rated_speed)
    return {
        "PC_MaxRat": max_pitch_rate, "PC_MinRat": -max_pitch_rate, "PC_RefSpd": rated_speed,
        "PC_FinePit": fine_pitch, "PC_MinPit": fine_pitch, "IPC_Vramp": tuple(ipc_vramp),
        "VS_GenEff": 100.0 * gen_eff, "VS_ArSatTq": rated_torque, "VS_MaxRat": max_torque_rate,
        "VS_MaxTq": max_torque_factor * rated_torque, "VS_MinTq": 0.0,
        "VS_MinOMSpd": to_generator(vs_min_speed, Ng, "speed"), "VS_Rgn2K": vs_rgn2k,
        "VS_RtPwr": P,
        "VS_RtTq": rated_torque, "VS_RefSpd": vs_ref_speed, "VS_n": 1,
        "VS_KP": (float(vs_pi[0]),), "VS_KI": (float(vs_pi[1]),), "VS_TSRopt": tsr,
        "VS_FBP_n": len(v), "VS_FBP_U": tuple(v), "VS_FBP_Omega": tuple(omega_gen),
        "VS_FBP_Tau": tuple(tau_gen),
        "PRC_Table_n": len(prc_r), "PRC_R_Table": tuple(prc_r),
        "PRC_Pitch_Table": tuple(float(p) for p in prc_pitch),
        "PRC_WindSpeeds": tuple(v_range), "PRC_GenSpeeds": (rated_speed, rated_speed),
        "WE_BladeRadius": R, "WE_GearboxRatio": Ng, "WE_Jtot": J, "WE_RhoAir": rho,
        "PerfTableSize": tuple(table_size), "WE_FOPoles_N": len(v), "WE_FOPoles_v": tuple(v),
        "WE_FOPoles": tuple(fo_poles),
        "PS_BldPitchMin_N": len(v), "PS_WindSpeeds": tuple(v), "PS_BldPitchMin": tuple(ps_min),
        "SD_MaxPit": float(pitch_op[-1]), "SD_MaxGenSpd": 1.2 * float(np.max(omega_gen)),
        "SD_MaxTorqueRate": (0.05 * max_torque_rate,),
        "SD_MaxPitchRate": (0.125 * max_pitch_rate,),
        "_v_rated": v_rated,
    }


def toolbox_parameters(turbine, cp_surface, controller_options=None) -> dict:
    """Every DISCON.IN value ROSCO 2.10.6's toolbox writes, for a turbine and Cp file.

    Parameters
    ----------
    turbine : fowt_tune.inputs.case.Turbine
        rotor_radius [m], air_density [kg/m³], gearbox_ratio [-], rotor_inertia (J_r incl.
        generator, ROSCO's ``turbine.J``) [kg·m²], generator_efficiency [-],
        rated_rotor_speed [rad/s], rated_power [W], rated_wind_speed [m/s],
        max_pitch_rate [rad/s], max_torque_rate [N·m/s], min_pitch [rad] (ROSCO's
        ``controller_params.min_pitch``).
    cp_surface : fowt_tune.readers.cp_surface.CpSurface
        The rotor performance tables (pitch [rad], tsr [-], cp, ct [-]).
    controller_options : dict, optional
        ROSCO tuning-YAML ``controller_params`` (modes, vs_minspd [rad/s], ps_percent [-],
        zeta_vs [-], omega_vs [rad/s], twr_freq/ptfm_freq [rad/s], PC_GS_n, WS_GS_n,
        PA_*, filter_params ...) plus turbine_params ``v_min``/``v_max`` [m/s],
        ``bld_edgewise_freq``/``bld_flapwise_freq`` [rad/s], ``TSR_operational`` [-] and the
        model's ``tower_height`` [m], ``gearbox_efficiency`` [-]. Missing keys take
        :data:`TOOLBOX_DEFAULTS`.

    Returns
    -------
    dict
        ROSCO parameter name -> value as the toolbox writes it (SI, ROSCO signs); plus
        ``_v_rated`` [m/s] and ``_cp_max`` [-].

    Raises
    ------
    ValueError
        For toolbox paths not reproduced here (VS_FBP > 0, Flp_Mode > 0), or missing turbine
        data.
    """
    from scipy import interpolate

    o = _options(controller_options)
    if int(o["VS_FBP"]) > 0 or int(o["Flp_Mode"]) > 0:
        raise ValueError("toolbox_parameters reproduces the toolbox's variable-pitch path only "
                         "(VS_FBP = 0, Flp_Mode = 0)")
    R, rho, Ng, J = (float(turbine.rotor_radius), float(turbine.air_density),
                     float(turbine.gearbox_ratio), float(turbine.rotor_inertia))
    om_r, P = float(turbine.rated_rotor_speed), float(turbine.rated_power)
    gen_eff, gbox_eff = float(turbine.generator_efficiency), float(o["gearbox_efficiency"])
    v_rated = turbine.rated_wind_speed
    if not (R and v_rated and turbine.max_pitch_rate and turbine.max_torque_rate):
        raise ValueError("toolbox_parameters needs rotor_radius, rated_wind_speed, "
                         "max_pitch_rate and max_torque_rate")
    v_rated = float(v_rated)
    max_pitch_rate, max_torque_rate = float(turbine.max_pitch_rate), float(turbine.max_torque_rate)
    v_min, v_max = float(o["v_min"]), float(o["v_max"])
    pitch_tab, tsr_tab = np.asarray(cp_surface.pitch), np.asarray(cp_surface.tsr)
    Cp = _Surface(cp_surface.cp, pitch_tab, tsr_tab)
    Ct = _Surface(cp_surface.ct, pitch_tab, tsr_tab)
    tsr_oper = float(o["TSR_operational"]) or Cp.tsr_opt
    Ar = math.pi * R**2
    min_pitch = float(o["min_pitch"]) if "min_pitch" in o else Cp.pitch_opt

    vs_minspd = float(o["vs_minspd"])
    vs_minspd = max(vs_minspd, tsr_oper * v_min / R) if vs_minspd else tsr_oper * v_min / R

    # operating points
    n_ws, n_pc = int(o["WS_GS_n"]), int(o["PC_GS_n"])
    v_br = np.linspace(v_min, v_rated, n_ws - n_pc)[:-1]
    v_ar = np.linspace(v_rated, v_max, n_pc + 1)
    v = np.concatenate((v_br, v_ar))
    nb = len(v_br)
    tsr_rated = om_r * R / v_rated
    tsr_br = np.minimum(tsr_oper, om_r * R / v_br)
    tsr_ar = om_r * R / v_ar
    tsr_op = np.concatenate((tsr_br, tsr_ar))
    cp_ar = float(Cp(min_pitch, tsr_ar[0])) * (tsr_ar / tsr_rated) ** 3
    cp_op = np.concatenate((Cp.points(np.full(nb, min_pitch), tsr_br), cp_ar))

    # steady pitch: invert Cp(beta) beyond its maximum at each TSR (ROSCO's interp1d)
    pitch_op = np.empty(len(v))
    cp_rows = Cp.rows(tsr_op)  # (n_points, n_pitch)
    for i, row in enumerate(cp_rows):
        k = int(row.argmax())
        cp_op[i] = np.clip(cp_op[i], row[k:].min(), row[k:].max())
        beta = float(interpolate.interp1d(row[k:], pitch_tab[k:])(cp_op[i]))
        pitch_op[i] = min(min_pitch, beta) if v[i] <= v_rated else max(min_pitch, beta)
    dcp_b, dcp_t = Cp.gradient(pitch_op, tsr_op)
    ct_rows = Ct.rows(tsr_op)
    ct_op = np.array([np.interp(b, pitch_tab, row) for b, row in zip(pitch_op, ct_rows)])
    ct_op = np.clip(ct_op, ct_rows.min(axis=1), ct_rows.max(axis=1))

    P_op = 0.5 * rho * Ar * cp_op * v**3 * gbox_eff * gen_eff
    omega_op = np.maximum(np.minimum(om_r, tsr_op * v / R), vs_minspd)
    omega_gen = to_generator(omega_op, Ng, "speed")
    tau_op = P_op / omega_gen / gen_eff

    dcp_dbeta = dcp_b / np.diff(pitch_tab)[0]
    dcp_dtsr = dcp_t / np.diff(tsr_tab)[0]
    dtau_dbeta = Ng / 2 * rho * Ar * R / tsr_op * dcp_dbeta * v**2
    dtau_dlambda = Ng / 2 * rho * Ar * R * v**2 / tsr_op**2 * (dcp_dtsr * tsr_op - cp_op)
    A = dtau_dlambda * (R / v / Ng) / J
    if int(o["VS_ConstPower"]):
        A[-len(v_ar) + 1:] += Ng**2 / J * P / (Ng**2 * om_r**2)
    B_tau = -Ng**2 / J
    dtau_dv = 0.5 * rho * Ar / om_r * (dcp_dtsr * (-tsr_op / v) * v**3 + cp_op * 3 * v**2)

    # region-2 torque PI at the last below-rated point (second_order_PI, not linearised)
    zeta_vs, om_vs = float(o["zeta_vs"]), float(o["omega_vs"])
    vs_pi = second_order_pi(zeta_vs, om_vs, A[nb - 1], B_tau)
    vs_rgn2k = region2_gain(rho, R, Cp.max * gbox_eff, Cp.tsr_opt, Ng, float(o["rgn2k_factor"]))
    vs_refspd = to_generator(min(tsr_oper * v_rated / R, om_r), Ng, "speed")
    ipc_vramp = list(o["IPC_Vramp"])
    if max(ipc_vramp) == 0.0:
        ipc_vramp = [v_rated * 0.8, v_rated]

    # minimum pitch: peak shaving (PS_Mode 1, 3) and Cp-maximising saturation (2, 3)
    ps_mode = int(o["PS_Mode"])
    ps_min = np.full(len(v), min_pitch)
    if ps_mode in (1, 3):
        ps_min = _peak_shaving(Ct, v, tsr_op, pitch_op, min_pitch, float(o["ps_percent"]), rho, Ar)
    if ps_mode in (2, 3):
        ps_min = _min_pitch_saturation(Cp, v_br, tsr_op.copy(), ps_min, vs_minspd, R)

    # power reference tables
    n_prc = int(o["PRC_Table_n"])
    pitch_range = np.linspace(min_pitch, float(o["max_pitch"]), 100)
    cp_tsr_opt = Cp(pitch_range, Cp.tsr_opt)
    r_range = np.linspace(0.0, 1.0, n_prc)
    prc_pitch = np.interp(r_range * Cp.max, np.flip(cp_tsr_opt), np.flip(pitch_range))

    # floating feedback (fowt-tune replaces these) and the notch it switches on
    fl_mode = int(o["Fl_Mode"])
    notch_type = int(o["F_NotchType"])
    kp_float, u_fl = np.array([0.0]), np.array([0.0])
    if fl_mode >= 1:
        u_fl = o["U_Fl"]
        if isinstance(u_fl, str) and u_fl == "all":
            u_fl = v[-len(v_ar) + 1:]
        u_fl = np.atleast_1d(np.asarray(u_fl, float)) if np.size(u_fl) else np.array(
            [v_rated * 1.05])
        if o.get("Kp_float") is not None and not o.get("tune_Fl", True):
            kp_float = np.atleast_1d(np.asarray(o["Kp_float"], float))
        else:
            kp = dtau_dv / dtau_dbeta * Ng * (float(o["tower_height"]) if fl_mode == 2 else 1.0)
            kp_float = np.interp(u_fl, v, kp)
        notch_type = notch_type or 2
    notch = {"F_NumNotchFilts": 0, "F_NotchFreqs": [0.0], "F_NotchBetaNum": [0.0],
             "F_NotchBetaDen": [0.0], "F_GenSpdNotch_N": 0, "F_GenSpdNotch_Ind": [0],
             "F_TwrTopNotch_N": 0, "F_TwrTopNotch_Ind": [0]}
    if notch_type:
        notch.update({"F_NumNotchFilts": 1, "F_NotchFreqs": [float(o["twr_freq"])],
                      "F_NotchBetaNum": [0.0], "F_NotchBetaDen": [0.25]})
        key = "F_GenSpdNotch" if notch_type in (1, 3) else "F_TwrTopNotch"
        notch.update({f"{key}_N": 1, f"{key}_Ind": [1]})

    f = o["filter_params"]
    lpf_type = int(o["F_LPFType"])
    out = {
        "LoggingLevel": int(o["LoggingLevel"]), "F_LPFType": lpf_type,
        "IPC_ControlMode": int(o["IPC_ControlMode"]), "VS_ControlMode": int(o["VS_ControlMode"]),
        "VS_ConstPower": int(o["VS_ConstPower"]), "VS_FBP": int(o["VS_FBP"]),
        "PC_ControlMode": int(o["PC_ControlMode"]), "Y_ControlMode": int(o["Y_ControlMode"]),
        "SS_Mode": int(o["SS_Mode"]), "PRC_Mode": int(o["PRC_Mode"]),
        "WE_Mode": int(o["WE_Mode"]), "PS_Mode": int(ps_mode > 0),
        "SU_Mode": int(o["SU_Mode"]), "SD_Mode": int(o["SD_Mode"]), "Fl_Mode": fl_mode,
        "TD_Mode": int(o["TD_Mode"]), "TRA_Mode": int(o["TRA_Mode"]),
        "Flp_Mode": int(o["Flp_Mode"]), "OL_Mode": int(o["OL_Mode"]),
        "PA_Mode": int(o["PA_Mode"]), "PF_Mode": int(o["PF_Mode"]),
        "AWC_Mode": int(o["AWC_Mode"]), "Ext_Mode": int(o["Ext_Mode"]),
        "ZMQ_Mode": int(o["ZMQ_Mode"]), "CC_Mode": int(o["CC_Mode"]),
        "StC_Mode": int(o["StC_Mode"]),
        # write_DISCON uses turbine.bld_edgewise_freq/4 whatever filter_params says
        "F_LPFCornerFreq": float(o["bld_edgewise_freq"]) / 4.0,
        "F_LPFDamping": 0.7 if lpf_type == 2 else 0.0,
        **notch,
        "F_SSCornerFreq": float(f["f_ss_cornerfreq"]),
        "F_WECornerFreq": float(f["f_we_cornerfreq"]), "F_YawErr": float(f["f_yawerr"]),
        "F_FlCornerFreq": [float(o["ptfm_freq"]), 1.0],
        "F_FlHighPassFreq": float(f["f_fl_highpassfreq"]),
        "F_FlpCornerFreq": [float(o["bld_flapwise_freq"]) * 3.0, 1.0],
        "F_VSRefSpdCornerFreq": float(f["f_vs_refspd_cornerfreq"]),
        "PC_MaxPit": float(o["max_pitch"]),
        # write_DISCON prints '{:<014.5f}' (zeros padded on the right): ROSCO reads 0.01745
        "PC_Switch": round(math.radians(1.0), PRINTED_DECIMALS["PC_Switch"]),
        # DISCON_dict says 0.2618; write_DISCON prints it with '%.1f', so ROSCO reads 0.3
        "IPC_IntSat": round(0.2618, PRINTED_DECIMALS["IPC_IntSat"]), "IPC_SatMode": 2,
        "IPC_KP": [float(o["IPC_Kp1p"]), float(o["IPC_Kp2p"])],
        # the toolbox reads Ki_ipc2p from IPC_Kp2p (controller.py)
        "IPC_KI": [float(o["IPC_Ki1p"]), float(o["IPC_Kp2p"])],
        "IPC_aziOffset": [0.0, 0.0], "IPC_CornerFreqAct": 0.0,
        "SS_VSGain": float(o["ss_vsgain"]), "SS_PCGain": float(o["ss_pcgain"]),
        "PRC_n": 2, "WE_CP_n": 1, "WE_CP": [0.0], "WE_Gamma": 0.0,
        "Fl_n": len(kp_float), "Fl_Kp": list(kp_float), "Fl_U": list(u_fl),
        "Flp_MaxPit": float(o["flp_maxpit"]),
        "PA_CornerFreq": float(o["PA_CornerFreq"]), "PA_Damping": float(o["PA_Damping"]),
        # pitch gain schedule (fowt-tune writes its own)
        "PC_GS_n": n_pc, "PC_GS_angles": list(pitch_op[-len(v_ar) + 1:]),
        "_cp_max": Cp.max,
        **_turbine_values(
            v=v, omega_gen=omega_gen, tau_gen=tau_op, fo_poles=A, pitch_op=pitch_op,
            ps_min=ps_min, prc_r=r_range, prc_pitch=prc_pitch, v_range=(v_min, v_max),
            v_rated=v_rated, R=R, rho=rho, Ng=Ng, J=J, gen_eff=gen_eff, om_r=om_r, P=P,
            fine_pitch=min_pitch, max_pitch_rate=max_pitch_rate,
            max_torque_rate=max_torque_rate, max_torque_factor=float(o["max_torque_factor"]),
            vs_min_speed=vs_minspd, vs_rgn2k=vs_rgn2k,
            vs_ref_speed=vs_refspd * (1 - float(o["ss_separation"])), vs_pi=vs_pi,
            tsr=tsr_oper, ipc_vramp=ipc_vramp, table_size=(len(pitch_tab), len(tsr_tab))),
    }
    # the YAML's controller_params.DISCON pass-through, last, as DISCON_dict applies it
    out.update(o.get("DISCON") or {})
    return out


#: Cut-in and cut-out wind speeds of the steady operating points (the toolbox's v_min,
#: v_max defaults). [m/s]
CUT_IN_WIND_SPEED, CUT_OUT_WIND_SPEED = 3.0, 25.0


def case_parameters(surface, table_size, *, rotor_radius, air_density, gearbox_ratio,
                    rotor_inertia, generator_efficiency, rated_rotor_speed, rated_power,
                    min_pitch, max_pitch_rate=None, max_torque_rate=None, rated_wind_speed=None,
                    tsr_operational=None, min_rotor_speed=None) -> dict:
    """The toolbox's DISCON values on fowt-tune's rotor model, for a case without a ROSCO
    tuning YAML.

    The toolbox's laws (:func:`_turbine_values`) on these operating points and rules:

    * Fine pitch = ``min_pitch``; TSR_opt = ``tsr_operational`` if given, else the Cp maximum
      along fine pitch (VS_TSRopt); VS_Rgn2K = :func:`region2_gain` at Cp(TSR_opt). Minimum
      rotor speed ``min_rotor_speed`` if given, else 0 (VS_MinOMSpd = it times N_g).
    * Cp, Ct and their derivatives come from the smooth surface of
      :mod:`fowt_tune.aero.rotor` (the same interpolant as the sensitivities).
    * Steady operating points at the toolbox's 60 wind speeds (30 from cut-in 3 m/s to rated,
      30 from rated to cut-out 25 m/s): rotor speed min(TSR_opt·V/R, rated), fine pitch below
      rated, above rated the pitch that gives rated power (η = generator_efficiency). Rated
      wind speed = ``rated_wind_speed`` if given, else where fine-pitch power reaches rated
      power. They give VS_FBP_* (torque = aerodynamic torque on the HSS), WE_FOPoles =
      (dTa/dΩ)/J_r per wind speed, SD_MaxPit, IPC_Vramp = [0.8, 1]·V_rated.
    * VS PI (used by VS_ControlMode 2 below rated): :func:`second_order_pi` with ζ = 1.0,
      ω = 0.2 rad/s, A = WE_FOPoles at the last below-rated point, B = −N_g²/J_r;
      VS_RefSpd = PC_RefSpd = rated generator speed.
    * VS_RtTq = P/(η Ω_g), VS_MaxTq = 1.1·VS_RtTq, VS_ArSatTq = VS_RtTq; missing
      max_pitch_rate → 2 deg/s, missing max_torque_rate → VS_RtTq/4 per second.
    * F_LPFCornerFreq = 2·rated rotor speed (1st-order filter, F_LPFType 1); F_FlpCornerFreq
      = 9·rated rotor speed (flaps are off).
    * One neutral notch (β_num = β_den, so H = 1) that no signal uses, which keeps ROSCO's
      reader free of "did not find" warnings (the case file has no tower frequency).
    * PRC tables: pitch at which Cp(TSR_opt, β) = r·Cp_max for r = 0…1 (20 points).
    * Minimum-pitch table (PS_Mode 0, unused): fine pitch at every wind speed.

    Parameters
    ----------
    surface : fowt_tune.readers.cp_surface.CpSurface
        The rotor performance tables.
    table_size : tuple of int
        ROSCO's PerfTableSize (number of pitch angles, number of tip-speed ratios).
    rotor_radius, air_density, gearbox_ratio, rotor_inertia : float
        [m], [kg/m³], [-], J_r incl. generator [kg·m²].
    generator_efficiency, rated_rotor_speed, rated_power, min_pitch : float
        [-], [rad/s], [W], [rad].
    max_pitch_rate, max_torque_rate, rated_wind_speed : float, optional
        [rad/s], [N·m/s], [m/s].
    tsr_operational, min_rotor_speed : float, optional
        The case's ``cp_surface_options``: [-], [rad/s].

    Returns
    -------
    dict
        ROSCO parameter name -> value (SI, ROSCO signs); plus ``_v_rated`` [m/s] and
        ``_cp_max`` [-].

    Raises
    ------
    ValueError
        If rated power cannot be reached with the Cp table below cut-out.
    """
    from ..aero.rotor import (aero_derivatives, bisect_root, optimal_tsr, steady_schedule,
                              surface_spline)

    R, rho, Ng, J = rotor_radius, air_density, gearbox_ratio, rotor_inertia
    eta, om_r, P, fine = generator_efficiency, rated_rotor_speed, rated_power, min_pitch
    tsr_opt = (None if tsr_operational is None else float(tsr_operational)) or optimal_tsr(
        surface, fine)
    om_min = 0.0 if min_rotor_speed is None else float(min_rotor_speed)
    # below this speed the minimum rotor speed's TSR leaves the Cp table (no extrapolation)
    v_min = max(CUT_IN_WIND_SPEED, om_min * R / float(surface.tsr[-1]) * (1 + 1e-9))
    v_max = CUT_OUT_WIND_SPEED
    aero = dict(rotor_radius=R, air_density=rho)

    def fine_power(v):
        omega = np.clip(tsr_opt * v / R, om_min, om_r)
        cp = aero_derivatives(surface, v, omega, np.full_like(v, fine), **aero)["cp"]
        return eta * 0.5 * rho * math.pi * R**2 * v**3 * cp

    if fine_power(np.array([v_max]))[0] < P:
        raise ValueError(f"the Cp table cannot reach rated power {P:g} W below {v_max:g} m/s "
                         "at fine pitch")
    v_rated = rated_wind_speed or float(bisect_root(lambda v: fine_power(np.array([v]))[0] - P,
                                                    v_min, v_max))
    v = np.concatenate([np.linspace(v_min, v_rated, 30), np.linspace(v_rated, v_max, 31)[1:]])
    steady = steady_schedule(surface, rated_rotor_speed=om_r, rated_power=P,
                             generator_efficiency=eta, min_rotor_speed=om_min, min_pitch=fine,
                             tsr_operational=tsr_opt, wind_speeds=v, **aero)
    om, pitch = steady.rotor_speed, steady.pitch
    d = aero_derivatives(surface, v, om, pitch, **aero)
    tau = 0.5 * rho * math.pi * R**2 * v**3 * d["cp"] / om
    A = d["dTa_dOmega"] / J
    rated_torque = P / (eta * to_generator(om_r, Ng, "speed"))

    cp_spline = surface_spline(surface, surface.cp)  # the interpolant aero_derivatives uses

    def cp_at(beta):
        return cp_spline.ev(beta, np.full_like(beta, tsr_opt))

    cp_max = float(cp_at(np.array([fine]))[0])
    r_tab = np.linspace(0.0, 1.0, 20)
    beta_hi = float(surface.pitch[-1])
    target = r_tab * cp_max
    reachable = cp_at(np.full_like(r_tab, beta_hi)) - target < 0
    found = bisect_root(lambda b: cp_at(b) - target, np.full_like(r_tab, fine),
                        np.full_like(r_tab, beta_hi))
    prc_pitch = np.where(r_tab >= 1.0, fine, np.where(reachable, found, beta_hi))
    return {
        "F_LPFType": 1, "F_LPFCornerFreq": 2.0 * om_r, "F_LPFDamping": 0.7,
        "F_NumNotchFilts": 1, "F_NotchFreqs": (3.0 * 3.0 * om_r,),
        "F_NotchBetaNum": (0.25,), "F_NotchBetaDen": (0.25,),
        "F_GenSpdNotch_N": 0, "F_GenSpdNotch_Ind": (0,),
        "F_TwrTopNotch_N": 0, "F_TwrTopNotch_Ind": (0,),
        "F_FlpCornerFreq": (9.0 * om_r, 1.0),
        "_cp_max": cp_max,
        **_turbine_values(
            v=v, omega_gen=to_generator(om, Ng, "speed"),
            tau_gen=to_generator(tau, Ng, "torque"), fo_poles=A, pitch_op=pitch,
            ps_min=np.full(len(v), fine), prc_r=r_tab, prc_pitch=prc_pitch,
            v_range=(v_min, v_max), v_rated=v_rated, R=R, rho=rho, Ng=Ng, J=J, gen_eff=eta,
            om_r=om_r, P=P, fine_pitch=fine,
            max_pitch_rate=max_pitch_rate or math.radians(2.0),
            max_torque_rate=max_torque_rate or rated_torque / 4.0, max_torque_factor=1.1,
            vs_min_speed=om_min, vs_rgn2k=region2_gain(rho, R, cp_max, tsr_opt, Ng),
            vs_ref_speed=to_generator(om_r, Ng, "speed"),
            vs_pi=second_order_pi(1.0, 0.2, float(A[29]), -Ng**2 / J),
            tsr=tsr_opt, ipc_vramp=(0.8 * v_rated, v_rated), table_size=table_size),
    }


def _peak_shaving(Ct, v, tsr_op, pitch_op, min_pitch, ps_percent, rho, Ar):
    """ROSCO's ControllerBlocks.peak_shaving: minimum pitch keeping thrust <= ps_percent·max."""
    from scipy import interpolate

    pitch_tab = Ct.pitch
    ct_op = Ct.points(pitch_op, tsr_op)
    T = 0.5 * rho * Ar * v**2 * ct_op
    t_max = ps_percent * np.max(T)
    ct_rows = Ct.rows(tsr_op)
    ct_max = t_max / (0.5 * rho * Ar * v**2)
    ct_max = np.where(T > t_max, ct_max, np.minimum(ct_rows.max(axis=1), ct_max))
    out = np.empty(len(v))
    for i, row in enumerate(ct_rows):
        f = interpolate.interp1d(row, pitch_tab, kind="linear", bounds_error=False,
                                 fill_value=(pitch_tab[0], pitch_tab[-1]))
        out[i] = max(min_pitch, float(f(ct_max[i])))
    return out


def _min_pitch_saturation(Cp, v_br, tsr_op, ps_min, pc_minspd, R):
    """ROSCO's ControllerBlocks.min_pitch_saturation: Cp-maximising pitch where the minimum
    rotor speed holds the TSR above its operating value (stops at the first point where it
    does not, as ROSCO's loop does)."""
    from scipy import interpolate, optimize

    ps_min = ps_min.copy()
    tsr_min = pc_minspd * R / v_br
    for i in range(len(tsr_min)):
        if not tsr_min[i] > tsr_op[i]:
            break
        cp_row = Cp(Cp.pitch, tsr_min[i])
        f = interpolate.interp1d(Cp.pitch, -cp_row, kind="quadratic", bounds_error=False,
                                 fill_value=(Cp.pitch[0], Cp.pitch[-1]))
        res = optimize.minimize(f, 0.0)
        ps_min[i] = max(ps_min[i], float(res.x[0]))
    return ps_min


def peak_shaving_min_pitch(cp_surface, wind_speed, tsr, pitch, min_pitch, ps_percent,
                           air_density, rotor_radius):
    """ROSCO's peak-shaving minimum pitch (``ControllerBlocks.peak_shaving``) on any schedule.

    The minimum blade pitch that keeps the thrust at most ``ps_percent`` of the largest steady
    thrust of the schedule (the toolbox's PS_BldPitchMin for PS_Mode 1), with the toolbox's
    own Ct interpolant (:func:`toolbox_parameters` calls the same code).

    Parameters
    ----------
    cp_surface : fowt_tune.readers.cp_surface.CpSurface
        Its ``ct`` table, ``pitch`` [rad] and ``tsr`` [-].
    wind_speed : array_like
        Steady schedule wind speeds (ROSCO's PS_WindSpeeds). [m/s]
    tsr : array_like
        Steady tip-speed ratio there. [-]
    pitch : array_like
        Steady blade pitch there. [rad]
    min_pitch : float
        Fine pitch. [rad]
    ps_percent : float
        Fraction of the largest steady thrust allowed. [-]
    air_density : float
        [kg/m³]
    rotor_radius : float
        [m]

    Returns
    -------
    numpy.ndarray
        PS_BldPitchMin at each wind speed. [rad]
    """
    ct = _Surface(cp_surface.ct, cp_surface.pitch, cp_surface.tsr)
    return _peak_shaving(ct, np.asarray(wind_speed, float), np.asarray(tsr, float),
                         np.asarray(pitch, float), float(min_pitch), float(ps_percent),
                         float(air_density), math.pi * float(rotor_radius) ** 2)
