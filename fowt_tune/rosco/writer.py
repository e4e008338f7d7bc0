"""Write ROSCO 2.10 DISCON.IN files: the complete file, or our blocks patched into a template.

:func:`render_discon` writes every section ROSCO 2.10.6's toolbox writer emits, in its order and
with its descriptions (the shipped ``ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN`` layout). Values
come from three places only:

* our schedules (``result.frame``): PC_GS_* over the above-rated points, Fl_* over every point,
  the floating-feedback filters (:func:`choose_fl_filters`) and the k_tau_g schedule in an
  extra section ROSCO ignores (``FT_TauG_*``, see :data:`fowt_tune.readers.discon.EXTRA_PARAMETERS`);
* the turbine data and the Cp file, through :func:`rosco_turbine_defaults` — the one place
  where ROSCO-toolbox rules derive what the case does not give;
* ROSCO 2.10 defaults for features we switch off (yaw, IPC, flaps, ...).

Signs go through :mod:`fowt_tune.core.convention` only. Numbers are written with ``repr`` so
they read back bit-identical. No date is written, so a file regenerates byte-identically.

:func:`patch_template` replaces only the lines we own in an existing DISCON.IN.
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path

import numpy as np

from ..inputs.errors import InputError
from ..readers.cp_surface import read_cp_surface
from ..tuning.rosco_parameters import (  # noqa: F401  (re-exported for callers)
    CUT_IN_WIND_SPEED, CUT_OUT_WIND_SPEED, OWNED_PARAMETERS, ROSCO_DEFAULTS, _column, _columns,
    choose_fl_filters, filter_report, fl_filter_response, owned_parameters,
    rosco_turbine_defaults)
from .header import header_schedule
from ..readers.discon import EXTRA_PARAMETERS, MAX_LINE_LENGTH, ROSCO_PARAMETERS, parse_discon

#: ROSCO version whose DISCON.IN layout and reader rules this module follows.
ROSCO_VERSION = "2.10.6"
#: Title of the extra section holding what ROSCO 2.10 has no parameter for.
EXTRA_SECTION = "FOWT-TUNE EXTRA (not read by ROSCO 2.10)"
_EXTRA_DESCRIPTIONS = {
    "FT_TauG_n": "fowt-tune: number of entries of the generator-torque platform-pitch-rate "
                 "schedule [-]. ROSCO 2.10 ignores this section.",
    "FT_TauG_U": "fowt-tune: wind speeds of the FT_TauG_Kp schedule [m/s]",
    "FT_TauG_Kp": "fowt-tune: generator torque (HSS) per platform pitch rate, "
                  "tau_g = FT_TauG_Kp*phidot, phidot positive nose-down [N.m.s/rad]",
}

# The ROSCO 2.10.6 DISCON.IN layout: (section title, ((name, description), ...)), as the
# ROSCO toolbox writes it (taken from ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN).
_LAYOUT = (
    ('SIMULATION CONTROL', (
        ('LoggingLevel',
         '0: write no debug files, 1: write standard output .dbg-file, 2: LoggingLevel 1 + '
         'ROSCO LocalVars (.dbg2) 3: LoggingLevel 2 + complete avrSWAP-array (.dbg3)'),
        ('DT_Out', 'Time step to output .dbg* files, or 0 to match sampling period of OpenFAST'),
        ('Ext_Interface',
         '(0 - use standard bladed interface, 1 - Use the extened DLL interface introduced in '
         'OpenFAST 3.5.0.)'),
        ('Echo', '(0 - no Echo, 1 - Echo input data to <RootName>.echo)'),
    )),
    ('CONTROLLER FLAGS', (
        ('F_LPFType',
         '1: first-order low-pass filter, 2: second-order low-pass filter, [rad/s] (currently '
         'filters generator speed and pitch control signals'),
        ('IPC_ControlMode',
         'Turn Individual Pitch Control (IPC) for fatigue load reductions (pitch contribution)'
         ' (0: off, 1: 1P reductions, 2: 1P+2P reductions)'),
        ('VS_ControlMode',
         'Generator torque control mode in below rated conditions (0- no torque control, 1- '
         'k*omega^2 with PI transitions, 2- WSE TSR Tracking, 3- Power-based TSR Tracking, 4- '
         'Torque-based TSR Tracking)'),
        ('VS_ConstPower',
         'Do constant power torque control, where above rated torque varies, 0 for constant '
         'torque)'),
        ('VS_FBP',
         'Fixed blade pitch configuration mode (0- variable pitch (disabled), 1- constant '
         'power overspeed, 2- WSE-lookup reference tracking, 3- torque-lookup reference '
         'tracking)'),
        ('PC_ControlMode',
         'Blade pitch control mode (0: No pitch, fix to fine pitch, 1: active PI blade pitch '
         'control)'),
        ('Y_ControlMode',
         'Yaw control mode (0: no yaw control, 1: yaw rate control, 2: yaw-by-IPC)'),
        ('SS_Mode',
         'Setpoint Smoother mode (0: no setpoint smoothing, 1: introduce setpoint smoothing)'),
        ('PRC_Mode',
         'Power reference tracking mode (0: power control disabled, 1: lookup table from wind '
         'speed to generator speed setpoints, 2: change speed, torque, pitch to control power)'),
        ('WE_Mode',
         'Wind speed estimator mode (0: One-second low pass filtered hub height wind speed, 1:'
         ' Immersion and Invariance Estimator, 2: Extended Kalman Filter)'),
        ('PS_Mode',
         'Pitch saturation mode (0: no pitch saturation, 1: implement pitch saturation)'),
        ('SU_Mode', 'Startup mode (0: no startup procedure, 1: startup enabled)'),
        ('SD_Mode', 'Shutdown mode (0: no shutdown procedure, 1: shutdown enabled)'),
        ('Fl_Mode',
         'Floating specific feedback mode (0: no nacelle velocity feedback, 1: feed back '
         'translational velocity, 2: feed back rotational velocity)'),
        ('TD_Mode',
         'Tower damper mode (0- no tower damper, 1- feed back translational nacelle '
         'accelleration to pitch angle'),
        ('TRA_Mode',
         'Tower resonance avoidance mode (0- no tower resonsnace avoidance, 1- use torque '
         'control setpoints to avoid a specific frequency'),
        ('Flp_Mode',
         'Flap control mode (0: no flap control, 1: steady state flap angle, 2: Proportional '
         'flap control, 2: Cyclic (1P) flap control)'),
        ('OL_Mode',
         'Open loop control mode (0: no open loop control, 1: open loop control vs. time, 2: '
         'rotor position control)'),
        ('PA_Mode',
         'Pitch actuator mode (0 - not used, 1 - first order filter, 2 - second order filter)'),
        ('PF_Mode', 'Pitch fault mode (0 - not used, 1 - constant offset on one or more blades)'),
        ('AWC_Mode',
         'Active wake control (0 - not used, 1 - complex number method, 2 - Coleman transform '
         'method)'),
        ('Ext_Mode', 'External control mode (0 - not used, 1 - call external dynamic library)'),
        ('ZMQ_Mode', 'Fuse ZeroMQ interface (0: unused, 1: Yaw Control)'),
        ('CC_Mode', 'Cable control mode [0- unused, 1- User defined, 2- Open loop control]'),
        ('StC_Mode', 'Structural control mode [0- unused, 1- User defined, 2- Open loop control]'),
    )),
    ('FILTERS', (
        ('F_LPFCornerFreq', 'Corner frequency (-3dB point) in the low-pass filters, [rad/s]'),
        ('F_LPFDamping', 'Damping coefficient (used only when F_FilterType = 2) [-]'),
        ('F_NumNotchFilts', 'Number of notch filters placed on sensors'),
        ('F_NotchFreqs',
         'Natural frequency of the notch filters. Array with length F_NumNotchFilts'),
        ('F_NotchBetaNum',
         'Damping value of numerator (determines the width of notch). Array with length '
         'F_NumNotchFilts, [-]'),
        ('F_NotchBetaDen',
         'Damping value of denominator (determines the depth of notch). Array with length '
         'F_NumNotchFilts, [-]'),
        ('F_GenSpdNotch_N', 'Number of notch filters on generator speed'),
        ('F_GenSpdNotch_Ind', 'Indices of notch filters on generator speed'),
        ('F_TwrTopNotch_N', 'Number of notch filters on tower top acceleration signal'),
        ('F_TwrTopNotch_Ind', 'Indices of notch filters on tower top acceleration signal'),
        ('F_SSCornerFreq',
         'Corner frequency (-3dB point) in the first order low pass filter for the setpoint '
         'smoother, [rad/s].'),
        ('F_WECornerFreq',
         'Corner frequency (-3dB point) in the first order low pass filter for the wind speed '
         'estimate [rad/s].'),
        ('F_YawErr', 'Low pass filter corner frequency for yaw controller [rad/s].'),
        ('F_FlCornerFreq',
         'Natural frequency and damping in the second order low pass filter of the tower-top '
         'fore-aft motion for floating feedback control [rad/s, -].'),
        ('F_FlHighPassFreq',
         'Natural frequency of first-order high-pass filter for nacelle fore-aft motion '
         '[rad/s].'),
        ('F_FlpCornerFreq',
         'Corner frequency and damping in the second order low pass filter of the blade root '
         'bending moment for flap control'),
        ('F_VSRefSpdCornerFreq',
         'Corner frequency (-3dB point) in the first order low pass filter of the generator '
         'speed reference used for TSR tracking torque control [rad/s].'),
    )),
    ('BLADE PITCH CONTROL', (
        ('PC_GS_n', 'Amount of gain-scheduling table entries'),
        ('PC_GS_angles', 'Gain-schedule table: pitch angles [rad].'),
        ('PC_GS_KP', 'Gain-schedule table: pitch controller kp gains [s].'),
        ('PC_GS_KI', 'Gain-schedule table: pitch controller ki gains [-].'),
        ('PC_GS_KD', 'Gain-schedule table: pitch controller kd gains'),
        ('PC_GS_TF', 'Gain-schedule table: pitch controller tf gains (derivative filter)'),
        ('PC_MaxPit', 'Maximum physical pitch limit, [rad].'),
        ('PC_MinPit', 'Minimum physical pitch limit, [rad].'),
        ('PC_MaxRat', 'Maximum pitch rate (in absolute value) in pitch controller, [rad/s].'),
        ('PC_MinRat', 'Minimum pitch rate (in absolute value) in pitch controller, [rad/s].'),
        ('PC_RefSpd', 'Desired (reference) HSS speed for pitch controller, [rad/s].'),
        ('PC_FinePit', 'Record 5: Below-rated pitch angle set-point, [rad]'),
        ('PC_Switch', 'Angle above lowest minimum pitch angle for switch, [rad]'),
    )),
    ('INDIVIDUAL PITCH CONTROL', (
        ('IPC_Vramp',
         'Start and end wind speeds for cut-in ramp function. First entry: IPC inactive, '
         'second entry: IPC fully active. [m/s]'),
        ('IPC_SatMode',
         'IPC Saturation method (0 - no saturation (except by PC_MinPit), 1 - saturate by '
         'PS_BldPitchMin, 2 - saturate sotfly (full IPC cycle) by PC_MinPit, 3 - saturate '
         'softly by PS_BldPitchMin)'),
        ('IPC_IntSat',
         'Integrator saturation (maximum signal amplitude contribution to pitch from IPC), '
         '[rad]'),
        ('IPC_KP',
         'Proportional gain for the individual pitch controller: first parameter for 1P '
         'reductions, second for 2P reductions, [-]'),
        ('IPC_KI',
         'Integral gain for the individual pitch controller: first parameter for 1P '
         'reductions, second for 2P reductions, [-]'),
        ('IPC_aziOffset',
         'Phase offset added to the azimuth angle for the individual pitch controller, [rad].'),
        ('IPC_CornerFreqAct',
         'Corner frequency of the first-order actuators model, to induce a phase lag in the '
         'IPC signal (0: Disable), [rad/s]'),
    )),
    ('VS TORQUE CONTROL', (
        ('VS_GenEff',
         'Generator efficiency mechanical power -> electrical power, [should match the '
         'efficiency defined in the generator properties!], [%]'),
        ('VS_ArSatTq', 'Above rated generator torque PI control saturation, [Nm]'),
        ('VS_MaxRat', 'Maximum torque rate (in absolute value) in torque controller, [Nm/s].'),
        ('VS_MaxTq', 'Maximum generator torque in Region 3 (HSS side), [Nm].'),
        ('VS_MinTq', 'Minimum generator torque (HSS side), [Nm].'),
        ('VS_MinOMSpd', 'Minimum generator speed [rad/s]'),
        ('VS_Rgn2K',
         'Generator torque constant in Region 2 (HSS side). Only used in VS_ControlMode = '
         '1,3,4'),
        ('VS_RtPwr', 'Wind turbine rated power [W]'),
        ('VS_RtTq', 'Rated torque, [Nm].'),
        ('VS_RefSpd', 'Rated generator speed [rad/s]'),
        ('VS_n', 'Number of generator PI torque controller gains'),
        ('VS_KP',
         'Proportional gain for generator PI torque controller [-]. (Only used in the '
         'transitional 2.5 region if VS_ControlMode =/ 2)'),
        ('VS_KI',
         'Integral gain for generator PI torque controller [s]. (Only used in the transitional'
         ' 2.5 region if VS_ControlMode =/ 2)'),
        ('VS_TSRopt',
         'Power-maximizing region 2 tip-speed-ratio. Only used in VS_ControlMode = 2.'),
    )),
    ('FIXED PITCH REGION 3 TORQUE CONTROL', (
        ('VS_FBP_n', 'Number of gain-scheduling table entries'),
        ('VS_FBP_U', 'Operating schedule table: Wind speeds [m/s].'),
        ('VS_FBP_Omega', 'Operating schedule table: Generator speeds [rad/s].'),
        ('VS_FBP_Tau', 'Operating schedule table: Generator torques [N m].'),
    )),
    ('SETPOINT SMOOTHER', (
        ('SS_VSGain', 'Variable speed torque controller setpoint smoother gain, [-].'),
        ('SS_PCGain', 'Collective pitch controller setpoint smoother gain, [-].'),
    )),
    ('POWER REFERENCE TRACKING', (
        ('PRC_Comm',
         'Power reference communication mode when PRC_Mode = 2, 0- use constant DISCON inputs,'
         ' 1- use open loop inputs, 2- use ZMQ inputs'),
        ('PRC_R_Torque',
         'Constant power rating through changing the rated torque, used if PRC_Mode = 2, '
         'PRC_Comm = 0, default is 1, effective above rated [-]'),
        ('PRC_R_Speed',
         'Constant power rating through changing the rated generator speed, used if PRC_Mode ='
         ' 2, PRC_Comm = 0, default is 1, effective above rated [-]'),
        ('PRC_R_Pitch',
         'Constant power rating through changing the fine pitch angle, used if PRC_Mode = 2, '
         'PRC_Comm = 0, default is 1, effective below rated [-]'),
        ('PRC_Table_n', 'Number of elements in PRC_R to _Pitch table. Used if PRC_Mode = 1.'),
        ('PRC_R_Table',
         'Table of turbine rating versus fine pitch (PRC_Pitch_Table), length should be '
         'PRC_Table_n, default is 1 [-]. Used if PRC_Mode = 1.'),
        ('PRC_Pitch_Table',
         'Table of fine pitch versus PRC_R_Table, length should be PRC_Table_n [rad]. Used if '
         'PRC_Mode = 1.'),
        ('PRC_n', 'Number of elements in PRC_WindSpeeds and PRC_GenSpeeds array'),
        ('PRC_LPF_Freq',
         'Frequency of the low pass filter on the wind speed estimate used to set '
         'PRC_GenSpeeds [rad/s]'),
        ('PRC_WindSpeeds',
         'Array of wind speeds used in rotor speed vs. wind speed lookup table [m/s]'),
        ('PRC_GenSpeeds', 'Array of generator speeds corresponding to PRC_WindSpeeds [rad/s]'),
    )),
    ('WIND SPEED ESTIMATOR', (
        ('WE_BladeRadius', 'Blade length (distance from hub center to blade tip), [m]'),
        ('WE_CP_n', 'Amount of parameters in the Cp array'),
        ('WE_CP', 'Parameters that define the parameterized CP(lambda) function'),
        ('WE_Gamma', 'Adaption gain of the wind speed estimator algorithm [m/rad]'),
        ('WE_GearboxRatio', 'Gearbox ratio [>=1], [-]'),
        ('WE_Jtot',
         'Total drivetrain inertia, including blades, hub and casted generator inertia to LSS,'
         ' [kg m^2]'),
        ('WE_RhoAir', 'Air density, [kg m^-3]'),
        ('PerfFileName',
         'File containing rotor performance tables (Cp,Ct,Cq) (absolute path or relative to '
         'this file)'),
        ('PerfTableSize',
         'Size of rotor performance tables, first number refers to number of blade pitch '
         'angles, second number referse to number of tip-speed ratios'),
        ('WE_FOPoles_N', 'Number of first-order system poles used in EKF'),
        ('WE_FOPoles_v', 'Wind speeds corresponding to first-order system poles [m/s]'),
        ('WE_FOPoles', 'First order system poles [1/s]'),
    )),
    ('YAW CONTROL', (
        ('Y_uSwitch',
         'Wind speed to switch between Y_ErrThresh. If zero, only the second value of '
         'Y_ErrThresh is used [m/s]'),
        ('Y_ErrThresh',
         'Yaw error threshold/deadbands. Turbine begins to yaw when it passes this. If '
         'Y_uSwitch is zero, only the second value is used. [deg].'),
        ('Y_Rate', 'Yaw rate [rad/s]'),
        ('Y_MErrSet',
         'Integrator saturation (maximum signal amplitude contribution to pitch from '
         'yaw-by-IPC), [rad]'),
        ('Y_IPC_IntSat',
         'Integrator saturation (maximum signal amplitude contribution to pitch from '
         'yaw-by-IPC), [rad]'),
        ('Y_IPC_KP', 'Yaw-by-IPC proportional controller gain Kp'),
        ('Y_IPC_KI', 'Yaw-by-IPC integral controller gain Ki'),
    )),
    ('TOWER CONTROL', (
        ('TRA_ExclSpeed', 'Rotor speed for exclusion [LSS, rad/s]'),
        ('TRA_ExclBand',
         'Size of the rotor frequency exclusion band [LSS, rad/s]. Torque controller reference'
         ' will be TRA_ExclSpeed +/- TRA_ExlBand/2'),
        ('TRA_RateLimit',
         'Rate limit of change in rotor speed reference [LSS, rad/s]. Suggested to be '
         'VS_RefSpd/400.'),
        ('FA_KI', 'Integral gain for the fore-aft tower damper controller, [rad*s/m]'),
        ('FA_HPFCornerFreq',
         'Corner frequency (-3dB point) in the high-pass filter on the fore-aft acceleration '
         'signal [rad/s]'),
        ('FA_IntSat',
         'Integrator saturation (maximum signal amplitude contribution to pitch from FA '
         'damper), [rad]'),
    )),
    ('MINIMUM PITCH SATURATION', (
        ('PS_BldPitchMin_N',
         'Number of values in minimum blade pitch lookup table (should equal number of values '
         'in PS_WindSpeeds and PS_BldPitchMin)'),
        ('PS_WindSpeeds', 'Wind speeds corresponding to minimum blade pitch angles [m/s]'),
        ('PS_BldPitchMin', 'Minimum blade pitch angles [rad]'),
    )),
    ('STARTUP', (
        ('SU_StartTime', 'Time to start startup routine [s]'),
        ('SU_FW_MinDuration', 'Free-wheel minimum duration [s]'),
        ('SU_RotorSpeedThresh',
         'Rotor speed threshhold to switch from freewheel to loads [rad/s]'),
        ('SU_RotorSpeedCornerFreq',
         'Cutoff Frequency for first order low-pass filter for rotor speed for startup [rad/s]'),
        ('SU_LoadStages_N',
         'Number of load staged for startup (should equal number of values in SU_LoadStages, '
         'SU_LoadRampDuration and SU_LoadHoldDuration)'),
        ('SU_LoadStages',
         'Array containing loads as a fraction of full generator torque during startup'),
        ('SU_LoadRampDuration',
         'Array containing ramp duration to reach the corresponding partial loads during '
         'startup [s]'),
        ('SU_LoadHoldDuration',
         'Array containing duration to hold the partial loads during startup [s]'),
    )),
    ('SHUTDOWN', (
        ('SD_TimeActivate',
         'Time to acitvate shutdown modes; no shutdown events will occur before this time. [s]'),
        ('SD_EnablePitch', 'Shutdown when collective blade pitch exceeds a threshold, [-]'),
        ('SD_EnableYawError', 'Shutdown when yaw error exceeds a threshold, [-]'),
        ('SD_EnableGenSpeed', 'Shutdown when generator speed exceeds a threshold, [-]'),
        ('SD_EnableTime', 'Shutdown at a predefined time, [-]'),
        ('SD_MaxPit', 'Maximum blade pitch angle to initiate shutdown, [rad]'),
        ('SD_PitchCornerFreq',
         'Cutoff Frequency for first order low-pass filter for blade pitch angle for shutdown,'
         ' [rad/s]'),
        ('SD_MaxYawError', 'Maximum yaw error to initiate shutdown, [deg]'),
        ('SD_YawErrorCornerFreq',
         'Cutoff Frequency for first order low-pass filter for yaw error for shutdown, [rad/s]'),
        ('SD_MaxGenSpd', 'Maximum generator speed to initiate shutdown, [rad/s]'),
        ('SD_GenSpdCornerFreq',
         'Cutoff Frequency for first order low-pass filter for generator speed for shutdown, '
         '[rad/s]'),
        ('SD_Time', 'Shutdown time, [s]'),
        ('SD_Method',
         'Shutdown method {1- Reduce generator torque and increase blade pitch in timed stages'
         ' (SD_StageTime), 2- stages depend on pitch angle (SD_StagePitch)}'),
        ('SD_Stage_N',
         'Number of shutdown stages (should equal number of values in SD_MaxPitchRate and '
         'SD_MaxTorqueRate) [-]'),
        ('SD_StageTime', 'Array containing the time to spend in each shutdown stage [s]'),
        ('SD_StagePitch',
         'Array with pitch angles to reach in each shutdown stage [rad]. If the pitch < '
         'SD_StagePitch[i], the SD_Stage = i. If pitch > SD_StagePitch[SD_Stage_N], the '
         'maximum rates are used.'),
        ('SD_MaxTorqueRate', 'Maximum torque rate for shutdown [Nm/s]'),
        ('SD_MaxPitchRate', 'Maximum pitch rate used for shutdown [rad/s]'),
    )),
    ('Floating', (
        ('Fl_n', 'Number of Fl_Kp gains in gain scheduling, optional with default of 1'),
        ('Fl_Kp', 'Nacelle pitching proportional feedback gain [s]'),
        ('Fl_U', 'Wind speeds for scheduling Fl_Kp, optional if Fl_Kp is single value [m/s]'),
    )),
    ('FLAP ACTUATION', (
        ('Flp_Angle', 'Initial or steady state flap angle [rad]'),
        ('Flp_Kp', 'Blade root bending moment proportional gain for flap control [s]'),
        ('Flp_Ki', 'Flap displacement integral gain for flap control [-]'),
        ('Flp_MaxPit', 'Maximum (and minimum) flap pitch angle [rad]'),
    )),
    ('Open Loop Control', (
        ('OL_Filename',
         'Input file with open loop timeseries (absolute path or relative to this file)'),
        ('OL_BP_Mode',
         'Breakpoint mode for open loop control, 0 - indexed by time (default), 1 - indexed by'
         ' wind speed]'),
        ('OL_BP_FiltFreq',
         'Natural frequency of 1st order filter on breakpoint for open loop control. 0 will '
         'skip filter.'),
        ('Ind_Breakpoint',
         'The column in OL_Filename that contains the breakpoint (time if OL_Mode = 1)'),
        ('Ind_BldPitch',
         'The columns in OL_Filename that contains the blade pitch (1,2,3) inputs in rad '
         '[array]'),
        ('Ind_GenTq', 'The column in OL_Filename that contains the generator torque in Nm'),
        ('Ind_YawRate', 'The column in OL_Filename that contains the yaw rate in rad/s'),
        ('Ind_Azimuth',
         'The column in OL_Filename that contains the desired azimuth position in rad (used if'
         ' OL_Mode = 2)'),
        ('RP_Gains',
         'PID gains and Tf of derivative for rotor position control (used if OL_Mode = 2)'),
        ('Ind_CableControl',
         'The column(s) in OL_Filename that contains the cable control inputs in m [Used with '
         'CC_Mode = 2, must be the same size as CC_Group_N]'),
        ('Ind_StructControl',
         'The column(s) in OL_Filename that contains the structural control inputs [Used with '
         'StC_Mode = 2, must be the same size as StC_Group_N]'),
        ('Ind_R_Speed', 'Index (column, 1-indexed) of power rating via speed offset'),
        ('Ind_R_Torque', 'Index (column, 1-indexed) of power rating via torque offset'),
        ('Ind_R_Pitch', 'Index (column, 1-indexed) of power rating via pitch offset'),
    )),
    ('Pitch Actuator Model', (
        ('PA_CornerFreq', 'Pitch actuator bandwidth/cut-off frequency [rad/s]'),
        ('PA_Damping', 'Pitch actuator damping ratio [-, unused if PA_Mode = 1]'),
    )),
    ('Pitch Actuator Faults', (
        ('PF_Offsets',
         'Pitch angle offsets for each blade (array with length of 3), only used if PF_Mode = '
         '1'),
        ('PF_TimeStuck',
         'Time pitch actuator becomes stuck at last value for each blade (array with length of'
         ' 3), only used if PF_Mode = 2'),
    )),
    ('Active Wake Control', (
        ('AWC_NumModes', 'Number of user-defined AWC forcing modes'),
        ('AWC_n',
         'Azimuthal mode number(s) (i.e., the number and direction of the lobes of the wake '
         'structure)'),
        ('AWC_harmonic',
         'Harmonic(s) to apply in the AWC Inverse Coleman Transformation (only used when '
         'AWC_Mode = 2)'),
        ('AWC_freq', 'Frequency(s) of forcing mode(s) [Hz]'),
        ('AWC_amp', 'Pitch amplitude(s) of individual forcing mode(s) [deg]'),
        ('AWC_clockangle', 'Initial angle(s) of forcing mode(s) [deg]'),
        ('AWC_phaseoffset', 'Azimuth offset in the Coleman transformation [deg]'),
        ('AWC_CntrGains', 'KP and KI/KR gain of the active wake controller [-]'),
    )),
    ('External Controller Interface', (
        ('DLL_FileName', 'Name/location of the dynamic library in the Bladed-DLL format'),
        ('DLL_InFile', 'Name of input file sent to the DLL (-)'),
        ('DLL_ProcName', 'Name of procedure in DLL to be called (-)'),
    )),
    ('ZeroMQ Interface', (
        ('ZMQ_CommAddress', 'Communication address for ZMQ server, (e.g. "tcp://localhost:5555")'),
        ('ZMQ_UpdatePeriod',
         'Update period at zmq interface to send measurements and wait for setpoint [sec.]'),
        ('ZMQ_ID', 'Integer identifier of turbine'),
    )),
    ('Cable Control', (
        ('CC_Group_N', 'Number of cable control groups'),
        ('CC_GroupIndex', 'First index for cable control group, should correspond to deltaL'),
        ('CC_ActTau', 'Time constant for line actuator [s]'),
    )),
    ('Structural Controllers', (
        ('StC_Group_N', 'Number of cable control groups'),
        ('StC_GroupIndex',
         'First index for structural control group, options specified in ServoDyn summary '
         'output'),
    )),
)


# --------------------------------------------------------------------------- formatting
#: Largest relative change format_number may make to a float (rounding away float noise such
#: as 7.125120000000001 -> 7.12512); far below what `check --case` must reproduce (1e-9).
FORMAT_RTOL = 1e-12


def format_number(x, rtol: float = FORMAT_RTOL) -> str:
    """Format one number the way ROSCO's toolbox would, as short as the value allows.

    Parameters
    ----------
    x : int, float or numpy scalar
        The value (booleans are written as 0/1).
    rtol : float
        Largest relative change the text may make to a float [-] (tables use a tighter
        one, a few units in the last place of a double).

    Returns
    -------
    str
        ``str(int)`` for integers; for floats the shortest ``%.Ng`` form (N >= 6 significant
        digits) that reads back within :data:`FORMAT_RTOL` of the value: 7.12512 rather than
        7.125120000000001, while tuned gains keep the 12+ digits their closed loop needs.

    Raises
    ------
    ValueError
        For NaN or infinite values (ROSCO cannot use them).
    """
    if isinstance(x, (bool, np.bool_)):
        return str(int(x))
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    f = float(x)
    if not math.isfinite(f):
        raise ValueError(f"cannot write the non-finite number {f!r} to DISCON.IN")
    tolerance = rtol * abs(f)
    text = f"{f:.6g}"
    if abs(float(text) - f) <= tolerance:
        return text
    if abs(f) > 1e307:  # rounding up can overflow to inf: not monotone, scan
        return next((t for t in (f"{f:.{n}g}" for n in range(7, 17))
                     if abs(float(t) - f) <= tolerance), repr(f))
    # the smallest N in 7..16 by bisection: rounding to N + 1 digits is never farther from
    # f than rounding to N (the N-digit text is an (N + 1)-digit decimal too), so the test
    # is monotone in N
    lo, hi = 7, 17
    while lo < hi:
        mid = (lo + hi) // 2
        if abs(float(f"{f:.{mid}g}") - f) <= tolerance:
            hi = mid
        else:
            lo = mid + 1
    return f"{f:.{lo}g}" if lo <= 16 else repr(f)


def format_value(value, kind: str) -> str:
    """Format a parameter value for its DISCON.IN line.

    Parameters
    ----------
    value : int, float, str or sequence
        The value; arrays are written on one line separated by three blanks.
    kind : str
        ``int``, ``float``, ``str``, ``int[]`` or ``float[]`` (strings are double-quoted).

    Returns
    -------
    str
    """
    if kind == "str":
        return f'"{value}"'
    if np.ndim(value) == 0 and not isinstance(value, (list, tuple)):
        value = value if kind != "int" else int(value)
        return format_number(value)
    conv = int if kind.startswith("int") else float
    return "   ".join(format_number(conv(v)) for v in value)


def format_line(name: str, value, kind: str, description: str = "") -> str:
    """One DISCON.IN line: values, then ``! name - description``.

    Parameters
    ----------
    name : str
        Parameter name.
    value : int, float, str or sequence
        Its value (see :func:`format_value`).
    kind : str
        Its type (see :func:`format_value`).
    description : str, optional
        Text after the name; dropped if the line would exceed ROSCO's 2048 characters.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If the values alone do not fit in ROSCO's line length.
    """
    vals = format_value(value, kind)
    line = f"{vals:<19} ! {name:<17} - {description}".rstrip()
    if len(line) > MAX_LINE_LENGTH:
        line = f"{vals} ! {name}"
        if len(line) > MAX_LINE_LENGTH:
            raise ValueError(f"{name}: {len(line)} characters, more than ROSCO's "
                             f"{MAX_LINE_LENGTH}-character line")
    return line


def _kind(name: str) -> str:
    if name in ROSCO_PARAMETERS:
        return ROSCO_PARAMETERS[name][0]
    if name in EXTRA_PARAMETERS:
        return EXTRA_PARAMETERS[name][0]
    return {"WE_CP_n": "int", "WE_CP": "float[]"}.get(name, "float")



# --------------------------------------------------------------------------- header
def _yes(flag) -> str:
    try:
        return "yes" if bool(flag) else "no"
    except (TypeError, ValueError):
        return "?"


def _short(x) -> str:
    try:
        return f"{float(x):.6g}"
    except (TypeError, ValueError):
        return str(x)


def _declared_target(result):
    """The zeta_plt the header declares: the case's, or for strategy 'recommended' (which
    lowers an out-of-reach target) the one designed for, per above-rated wind speed."""
    c = result.case.control
    if getattr(c, "k_beta_strategy", None) != "recommended":
        return getattr(c, "zeta_plt", "?")
    f = _columns(result)
    above = np.asarray(f["above_rated"], bool)
    return {"wind_speed": [float(w) for w in np.asarray(f["wind_speed"])[above]],
            "value": [float(z) for z in np.asarray(f["zeta_plt_target"])[above]]}


def _header(result, ours, *, tool_version, case_path, perf_name) -> list:
    t, c = result.case.turbine, result.case.control
    plat = result.case.platform
    w, z = ours["F_FlCornerFreq"]
    nu_mean = float(np.nanmean(_column(_columns(result), "nu_plt")))
    ph, g = fl_filter_response(nu_mean, corner_freq=w, damping=z,
                               highpass_freq=ours["F_FlHighPassFreq"])
    out = [
        f"! Controller parameter input file for the {t.name} wind turbine on the {plat.name}"
        " platform",
        f"!    - File written by fowt-tune {tool_version} for ROSCO version {ROSCO_VERSION}"
        " (ROSCO toolbox layout)",
        f"!    - case file: {case_path}",
        f"!    - strategy: k_beta_strategy={getattr(c, 'k_beta_strategy', '?')}"
        f" zeta_plt={header_schedule(_declared_target(result))}"
        f" zeta_rot={header_schedule(getattr(c, 'zeta_rot', '?'))}"
        f" nu_rot={header_schedule(getattr(c, 'nu_rot', '?'))}"
        f" m_tau_g={header_schedule(getattr(c, 'm_tau_g', '?'))}",
        "!    - signs: ROSCO PC_GS_KP=-k_P PC_GS_KI=-k_I Fl_Kp=-k_beta (fowt-tune k_beta>0 feathers"
        " while the rotor moves downwind)",
        f"!    - floating feedback filters at nu_plt={nu_mean:.6g} rad/s: phase {ph:+.2f} deg,"
        f" gain {g:.4f} (low-pass {w:.6g} rad/s zeta {z:.4g}, high-pass"
        f" {ours['F_FlHighPassFreq']:.6g} rad/s)",
        "!    - the generator-torque feedback k_tau_g is written in the last section (FT_TauG_*);"
        " ROSCO 2.10 does NOT apply it",
        f"!    - rotor performance file: {perf_name}",
        "!",
        "!    operating points:  U[m/s]  above_rated  stable  phi_nmpz  omega_nmpz"
        "  k_P[s]  k_I[-]  k_beta[s]  k_tau_g[N.m.s/rad]",
    ]
    f = _columns(result)
    n = len(f["wind_speed"])
    cols = {k: (list(f[k]) if k in f else [None] * n) for k in
            ("wind_speed", "above_rated", "stable", "phi_nmpz", "omega_nmpz", "k_P", "k_I",
             "k_beta", "k_tau_g")}
    for i in range(n):
        out.append("!      " + "  ".join([
            _short(cols["wind_speed"][i]), _yes(cols["above_rated"][i]), _yes(cols["stable"][i]),
            _yes(cols["phi_nmpz"][i]), _yes(cols["omega_nmpz"][i]), _short(cols["k_P"][i]),
            _short(cols["k_I"][i]), _short(cols["k_beta"][i]), _short(cols["k_tau_g"][i])]))
    warn = []
    for i in range(n):
        if cols["above_rated"][i] is not None and not bool(cols["above_rated"][i]):
            continue  # ROSCO's pitch loop is inactive below rated (as report.md says)
        issues = []
        if cols["stable"][i] is not None and not bool(cols["stable"][i]):
            issues.append("closed loop UNSTABLE")
        if cols["phi_nmpz"][i] is not None and bool(cols["phi_nmpz"][i]):
            issues.append("non-minimum-phase zero beta->phi")
        if cols["omega_nmpz"][i] is not None and bool(cols["omega_nmpz"][i]):
            issues.append("non-minimum-phase zero beta->omega")
        if issues:
            warn.append(f"!    WARNING at {_short(cols['wind_speed'][i])} m/s: "
                        + "; ".join(issues))
    for d in getattr(result, "diagnostics", None) or []:
        ws = getattr(d, "wind_speeds", None)
        msg = " ".join(str(getattr(d, "message", "")).split())
        where = (f" (at {', '.join(_short(x) for x in ws)} m/s)"
                 if ws is not None and len(ws) and "m/s" not in msg else "")
        warn.append(f"!    {str(getattr(d, 'severity', 'note')).upper()} "
                    f"[{getattr(d, 'code', '?')}]: {msg}{where}")
    if warn:
        out += ["!"] + warn
    return [_ascii(_one_line(line)) for line in out]


def _one_line(text: str) -> str:
    """A comment line that stays one line: control characters (a newline in a case name or
    path) are shown escaped, so no text of the user's can start a parameter line."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


_ASCII = {"\u2192": "->", "\u2190": "<-", "\u2264": "<=", "\u2265": ">=", "\u00b7": "*",
          "\u2212": "-", "\u03b2": "beta", "\u03c9": "omega", "\u03b6": "zeta",
          "\u03bd": "nu", "\u03c6": "phi", "\u00b2": "^2", "\u2013": "-", "\u2014": "-"}


@functools.lru_cache(maxsize=4096)
def _ascii(text: str) -> str:
    """Comment text in plain ASCII (the Fortran reader and old editors see bytes)."""
    for k, v in _ASCII.items():
        text = text.replace(k, v)
    return text.encode("ascii", "replace").decode("ascii")


# --------------------------------------------------------------------------- render / patch
#: How DISCON.IN names its rotor performance file: a copy beside it (default), the path
#: kept relative to DISCON.IN, or an absolute path.
PERF_FILE_MODES = ("copy", "keep", "absolute")


def check_perf_name(name: str, source=None) -> str:
    """A PerfFileName value ROSCO reads whole, or an InputError.

    Parameters
    ----------
    name : str
        The value (a path, relative to DISCON.IN or absolute).
    source : Path, optional
        The Cp file it names, for the message.

    Returns
    -------
    str
        ``name`` with forward slashes.
    """
    name = str(name).replace(os.sep, "/")
    if len(name) > 200 or any(ch in name for ch in " ,;!'\"\t"):
        raise InputError("the Cp file's name in DISCON.IN (PerfFileName) must be at most 200 "
                         "characters without blanks, commas, semicolons, '!' or quotes (ROSCO "
                         f"splits or cuts it): {name!r} (try --perf-file copy)", path=source)
    return name


def perf_file_name(perf_file, discon_path, mode: str = "copy") -> str:
    """The PerfFileName a DISCON.IN at ``discon_path`` gets for the Cp file ``perf_file``.

    ROSCO resolves a relative PerfFileName against the DISCON.IN's folder.

    Parameters
    ----------
    perf_file : str or Path
        The rotor performance (Cp/Ct/Cq) file.
    discon_path : str or Path
        Where the DISCON.IN will be written.
    mode : {"copy", "keep", "absolute"}
        ``copy``: the file's own name (the caller writes a copy beside DISCON.IN); ``keep``:
        the path relative to DISCON.IN's folder; ``absolute``: the resolved absolute path.

    Returns
    -------
    str
    """
    perf, disc_dir = Path(perf_file), Path(discon_path).parent
    if mode == "copy":
        return check_perf_name(perf.name, perf)
    if mode == "absolute":
        return check_perf_name(str(perf.resolve()), perf)
    try:
        rel = os.path.relpath(perf.resolve(), disc_dir.resolve())
    except ValueError:  # other drive (Windows)
        rel = str(perf.resolve())
    return check_perf_name(rel, perf)


def _format_line_cached(name, value, kind, description):
    """format_line, memoised: most lines are the same in every file of a batch."""
    try:
        return _FORMAT_CACHE[(name, value, kind)]
    except KeyError:
        line = format_line(name, value, kind, description)
        if len(_FORMAT_CACHE) < 100_000:
            _FORMAT_CACHE[(name, value, kind)] = line
        return line
    except TypeError:  # unhashable value
        return format_line(name, value, kind, description)


_FORMAT_CACHE: dict = {}


def _mtime(path):
    try:
        return Path(path).stat().st_mtime_ns
    except OSError:
        return None  # read_cp_surface reports the missing file


@functools.lru_cache(maxsize=16)
def _read_cp_cached(path, mtime):
    """The Cp file read as ROSCO reads it, once per file version (a batch writes many DISCON.IN from one Cp file)."""
    return read_cp_surface(path, strict=True)


def render_discon(result, *, discon_path, perf_file, tool_version, case_path, ours=None,
                  perf_name=None) -> str:
    """The complete ROSCO 2.10 DISCON.IN text for a tuning result.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        ``frame`` (one row per operating point), ``case`` (turbine, platform, control, path)
        and ``diagnostics``.
    discon_path : str or Path
        Where the file will be written (PerfFileName is made relative to its folder).
    perf_file : str or Path
        The rotor performance (Cp/Ct/Cq) file; read for PerfTableSize and the defaults of
        :func:`rosco_turbine_defaults`.
    tool_version : str
        fowt-tune version, written in the header.
    case_path : str or Path
        The case file, written in the header as given.
    ours : dict, optional
        :func:`owned_parameters` of ``result`` when the caller has it already.
    perf_name : str, optional
        The PerfFileName to write (see :func:`perf_file_name`); default the path of
        ``perf_file`` relative to ``discon_path``'s folder.

    Returns
    -------
    str
        The file content (ends with a newline).

    Raises
    ------
    InputError
        Missing/unsuitable Cp file, turbine data or schedules.
    """
    cp = _read_cp_cached(str(Path(perf_file).resolve()), _mtime(perf_file))
    if perf_name is None:
        perf_name = perf_file_name(perf_file, discon_path, "keep")
    ours = owned_parameters(result) if ours is None else ours
    derived = rosco_turbine_defaults(result.case.turbine, cp,
                                     getattr(result.case, "cp_surface_options", None),
                                     getattr(result.case, "rosco_options", None))
    values = dict(ROSCO_DEFAULTS)
    values.update({k: v for k, v in derived.items() if not k.startswith("_")})
    # the values the analysis was run with (fowt_tune.tuning.rosco_parameters)
    values.update({k: v for k, v in (getattr(result, "discon", None) or {}).items()
                   if not k.startswith("_")})
    values.update({k: v for k, v in ours.items() if not k.startswith("FT_")})
    values["PerfFileName"] = perf_name
    out = _header(result, ours, tool_version=tool_version, case_path=case_path,
                  perf_name=perf_name)
    for title, items in _LAYOUT:
        out += ["", f"!------- {title} " + "-" * max(3, 70 - len(title))]
        for name, desc in items:
            if name not in values:
                raise KeyError(f"internal: no value for ROSCO parameter {name}")
            out.append(_format_line_cached(name, values[name], _kind(name), desc))
    out += ["", f"!------- {EXTRA_SECTION} " + "-" * 20]
    for name in EXTRA_PARAMETERS:
        out.append(format_line(name, ours[name], _kind(name), _EXTRA_DESCRIPTIONS[name]))
    return "\n".join(out) + "\n"


def _replace_value(text: str, name: str, value) -> str:
    """Replace the values of one line, keeping its comment part and column when possible."""
    cr = "\r" if text.endswith("\r") else ""
    body = text[:-1] if cr else text
    vals = format_value(value, _kind(name))
    bang = body.find("!")
    if bang < 0:
        return f"{vals} {name}{cr}"
    comment = body[bang:]
    pad = max(bang - len(vals), 1)
    return f"{vals}{' ' * pad}{comment}{cr}"


def patch_template(template_text: str, ours: dict, *, force=False, perf_name=None) -> str:
    """Put our values into an existing DISCON.IN, leaving every other line byte-identical.

    Each owned parameter's value is replaced on the line ROSCO reads it from (the last
    match; its comment part is kept). Extra parameters (FT_*) missing from the template are
    appended in a marked section at the end.

    Parameters
    ----------
    template_text : str
        The template file's content.
    ours : dict
        Parameter name -> value, e.g. :func:`owned_parameters` output.
    force : bool, optional
        Accept a template whose header names another ROSCO version than 2.10, or none.
    perf_name : str, optional
        A new PerfFileName (see :func:`perf_file_name`); default: the template's, unchanged.

    Returns
    -------
    str
        The patched text.

    Raises
    ------
    InputError
        Other ROSCO version (without ``force``), an owned parameter ROSCO cannot find in the
        template, or an unknown parameter name in ``ours``.
    """
    disc = parse_discon(template_text, "template")
    want = ".".join(ROSCO_VERSION.split(".")[:2])
    have = disc.rosco_version
    if not force and (have is None or ".".join(have.split(".")[:2]) != want):
        said = (f"says ROSCO version {have}" if have
                else "does not say which ROSCO version it is for")
        raise InputError(f"the template {said}; fowt-tune writes ROSCO {want} files "
                         "(use --force to patch it anyway)")
    lines = template_text.split("\n")
    appended = []
    if perf_name is not None:
        ours = {**ours, "PerfFileName": perf_name}
    for name, value in ours.items():
        if name in ROSCO_PARAMETERS:
            par = disc.parameters.get(name)
            if par is None or par.line is None:
                # the array length may change with its count: look for the name anywhere
                par_line = _line_by_name(disc, name)
                if par_line is None:
                    raise InputError(f"the template has no usable {name} line to replace")
            else:
                par_line = par.line
            lines[par_line - 1] = _replace_value(lines[par_line - 1], name, value)
        elif name in EXTRA_PARAMETERS:
            line = _line_by_name(disc, name)
            if line is None:
                appended.append(format_line(name, value, _kind(name), _EXTRA_DESCRIPTIONS[name]))
            else:
                lines[line - 1] = _replace_value(lines[line - 1], name, value)
        else:
            raise InputError(f"{name} is not a ROSCO 2.10 or fowt-tune parameter")
    text = "\n".join(lines)
    if appended:
        eol = "\r\n" if "\r\n" in template_text else "\n"
        if not text.endswith("\n"):
            text += eol
        text += eol.join(["", f"!------- {EXTRA_SECTION} " + "-" * 20] + appended) + eol
    return text


def _line_by_name(disc, name):
    """Line (1-based) of the last entry whose name is ``name``, whatever its length."""
    hits = [e.line for e in disc.entries if e.name.upper() == name.upper()]
    return hits[-1] if hits else None
