"""Write ROSCO 2.10 DISCON.IN files: the complete file, or our blocks patched into a template.

:func:`render_discon` writes every section ROSCO 2.10.6's toolbox writer emits, in its order and
with its descriptions (the shipped ``ROSCO_2.10_IEA15_UMaineSemi_DISCON.IN`` layout). Values
come from three places only:

* our schedules (``result.frame``): PC_GS_* over the above-rated points, Fl_* over every point,
  the floating-feedback filters (:func:`choose_fl_filters`) and the k_tau_g schedule in an
  extra section ROSCO ignores (``FT_TauG_*``, see :data:`fowt_tune.rosco.reader.EXTRA_PARAMETERS`);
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
from ..core.convention import to_rosco
from ..aero.cp_file import CpSurface, read_cp_surface
from .reader import EXTRA_PARAMETERS, MAX_LINE_LENGTH, ROSCO_PARAMETERS, parse_discon

#: ROSCO version whose DISCON.IN layout and reader rules this module follows.
ROSCO_VERSION = "2.10.6"
#: Parameters fowt-tune owns (replaced in template mode).
OWNED_PARAMETERS = ("F_FlCornerFreq", "F_FlHighPassFreq", "PC_GS_n", "PC_GS_angles",
                    "PC_GS_KP", "PC_GS_KI", "PC_GS_KD", "PC_GS_TF", "Fl_Mode", "Fl_n", "Fl_Kp",
                    "Fl_U")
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


def format_number(x) -> str:
    """Format one number the way ROSCO's toolbox would, as short as the value allows.

    Parameters
    ----------
    x : int, float or numpy scalar
        The value (booleans are written as 0/1).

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
    for digits in range(6, 17):
        text = f"{f:.{digits}g}"
        if abs(float(text) - f) <= FORMAT_RTOL * abs(f):
            return text
    return repr(f)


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


# --------------------------------------------------------------------------- filters
def fl_filter_response(nu, *, corner_freq, damping, highpass_freq, dt=None):
    """Phase and gain of ROSCO's floating-feedback filter chain on the platform pitch rate.

    ROSCO 2.10 (``Filters.f90``) filters the nacelle rotational acceleration with a
    second-order low-pass ``w^2/(s^2 + 2 zeta w s + w^2)`` (F_FlCornerFreq = [w, zeta]) and a
    first-order high-pass ``s/(s + w_hp)`` (F_FlHighPassFreq), then integrates it to a rate;
    the chain therefore acts on the rate as ``H(s) = LP(s)·HP(s)`` (tower notches, when
    F_TwrTopNotch_N > 0, come on top and are not included here).

    Parameters
    ----------
    nu : float or array_like
        Frequency of evaluation, e.g. nu_plt. [rad/s]
    corner_freq : float
        Low-pass natural frequency. [rad/s]
    damping : float
        Low-pass damping ratio. [-]
    highpass_freq : float
        High-pass corner frequency. [rad/s]
    dt : float, optional
        Controller time step: evaluate ROSCO's Tustin-discretised filters instead. [s]

    Returns
    -------
    phase : float or numpy.ndarray
        Phase of H at nu (negative = lag). [deg]
    gain : float or numpy.ndarray
        |H| at nu. [-]
    """
    nu = np.asarray(nu, float)
    if dt is None:
        s = 1j * nu
    else:
        z = np.exp(1j * nu * dt)
        s = 2.0 / dt * (z - 1.0) / (z + 1.0)
    w = corner_freq
    h = w**2 / (s**2 + 2.0 * damping * w * s + w**2) * s / (s + highpass_freq)
    phase, gain = np.degrees(np.angle(h)), np.abs(h)
    if phase.ndim == 0:
        return float(phase), float(gain)
    return phase, gain


def choose_fl_filters(nu_plt, *, ratio=5.0, damping=0.7071):
    """Floating-feedback filters keeping the rate feedback's phase at nu_plt near zero.

    The paper assumes a pure rate feedback; ROSCO's default (low-pass at the platform
    frequency, damping 1) lags about 90° there. We put the low-pass ``ratio`` times above
    nu_plt (it still attenuates the tower and 3P frequencies) and choose the high-pass corner
    so its phase lead cancels the low-pass lag at nu_plt exactly:
    ``w_hp = nu_plt·tan(lag)``, ``lag = atan2(2 zeta r, 1 - r^2)``, ``r = 1/ratio``.

    Parameters
    ----------
    nu_plt : float
        Platform pitch natural frequency. [rad/s]
    ratio : float, optional
        Low-pass natural frequency over nu_plt. [-]
    damping : float, optional
        Low-pass damping ratio. [-]

    Returns
    -------
    dict
        ``F_FlCornerFreq`` ([w, zeta]) [rad/s, -] and ``F_FlHighPassFreq`` [rad/s].
    """
    nu_plt = float(nu_plt)
    if not (nu_plt > 0 and math.isfinite(nu_plt)):
        raise ValueError(f"nu_plt must be a positive frequency, got {nu_plt!r}")
    r = 1.0 / ratio
    lag = math.atan2(2.0 * damping * r, 1.0 - r * r)
    return {"F_FlCornerFreq": (ratio * nu_plt, damping),
            "F_FlHighPassFreq": nu_plt * math.tan(lag)}


# --------------------------------------------------------------------------- turbine defaults
def rosco_turbine_defaults(turbine, cp: CpSurface, options=None, toolbox_options=None) -> dict:
    """ROSCO values the case does not give, derived from the turbine data and the Cp file.

    For a case read from a ROSCO tuning YAML (``toolbox_options`` given) these are exactly
    ROSCO 2.10.6's toolbox values,
    :func:`fowt_tune.tuning.rosco_defaults.toolbox_parameters`. Otherwise:

    Follows the ROSCO 2.10 toolbox (``controller.py``, ``utilities.DISCON_dict``, schema
    defaults) where it can, with these rules:

    * Fine pitch = ``turbine.min_pitch``; TSR_opt = ``tsr_operational`` (case option or
      turbine) if given, else the Cp maximum along fine pitch (VS_TSRopt); VS_Rgn2K =
      ρπR⁵Cp(TSR_opt)/(2 TSR_opt³ N_g³). Minimum rotor speed ``min_rotor_speed`` [rad/s]
      if given, else 0 (VS_MinOMSpd = it times N_g).
    * Cp, Ct and their derivatives come from the smooth surface of
      :mod:`fowt_tune.aero.rotor` (the same interpolant as the sensitivities).
    * Steady operating points at 60 wind speeds (30 from cut-in 3 m/s — or, with a minimum
      rotor speed, from where its TSR enters the Cp table — to rated, 30 from rated to
      cut-out 25 m/s):
      rotor speed min(TSR_opt·V/R, rated), fine pitch below rated, above rated the pitch that
      gives rated power (η = generator_efficiency). Rated wind speed =
      ``turbine.rated_wind_speed`` if given, else where fine-pitch power reaches rated power.
      They give VS_FBP_* (torque = aerodynamic torque on the HSS),
      WE_FOPoles = (dTa/dΩ)/J_r per wind speed, SD_MaxPit, IPC_Vramp = [0.8, 1]·V_rated.
      Computed once per turbine and Cp file (cached): batches reuse it.
    * VS PI (used by VS_ControlMode 2 below rated): ROSCO's ``second_order_PI`` with
      ζ = 1.0, ω = 0.2 rad/s, A = WE_FOPoles at the last below-rated point, B = −N_g²/J_r.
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
    turbine : object
        ``result.case.turbine`` (SI; see :class:`fowt_tune.inputs.case.Turbine`).
    cp : CpSurface
        The rotor performance tables.
    options : dict, optional
        The case's ``cp_surface_options`` (``tsr_operational`` [-], ``min_rotor_speed``
        [rad/s]).
    toolbox_options : dict, optional
        The case's ``rosco_options`` (ROSCO YAML controller_params and turbine extras).

    Returns
    -------
    dict
        ROSCO parameter name -> value.

    Raises
    ------
    InputError
        If the turbine lacks rotor_radius or rated power cannot be reached with the Cp table.
    """
    R = turbine.rotor_radius
    if not R:
        raise InputError("turbine.rotor_radius is needed to write DISCON.IN (ROSCO's wind "
                         "speed estimator)", field="turbine.rotor_radius")
    if toolbox_options is not None:
        from ..tuning.rosco_defaults import toolbox_parameters

        try:
            return toolbox_parameters(turbine, cp, toolbox_options)
        except ValueError as exc:
            raise InputError(str(exc), path=cp.path) from None
    options = dict(options or {})
    extra = tuple((n, options.get(n)) for n in ("tsr_operational", "min_rotor_speed"))
    key = (str(Path(cp.path).resolve()), Path(cp.path).stat().st_mtime_ns, cp.table_size,
           float(R), float(turbine.air_density), float(turbine.gearbox_ratio),
           float(turbine.rotor_inertia), float(turbine.generator_efficiency),
           float(turbine.rated_rotor_speed), float(turbine.rated_power),
           float(turbine.min_pitch), turbine.max_pitch_rate, turbine.max_torque_rate,
           turbine.rated_wind_speed, extra)
    return dict(_turbine_defaults(key))


@functools.lru_cache(maxsize=64)
def _turbine_defaults(key) -> dict:
    from ..aero.cp_file import read_cp_surface
    from ..aero.rotor import aero_derivatives, bisect_root, optimal_tsr, steady_schedule

    (path, _, table_size, R, rho, Ng, J, eta, om_r, P, fine, max_pitch_rate, max_torque_rate,
     rated_wind_speed, extra) = key
    extra = dict(extra)
    surface = read_cp_surface(path)

    def option(name, default):
        value = extra.get(name)
        return default if value is None else float(value)

    tsr_opt = option("tsr_operational", None) or optimal_tsr(surface, fine)
    om_min = option("min_rotor_speed", 0.0)
    # below this speed the minimum rotor speed's TSR leaves the Cp table (no extrapolation)
    v_min = max(CUT_IN_WIND_SPEED, om_min * R / float(surface.tsr[-1]) * (1 + 1e-9))
    v_max = CUT_OUT_WIND_SPEED
    aero = dict(rotor_radius=R, air_density=rho)

    def schedule(v):
        return steady_schedule(surface, rated_rotor_speed=om_r, rated_power=P,
                               generator_efficiency=eta, min_rotor_speed=om_min,
                               min_pitch=fine, tsr_operational=tsr_opt,
                               wind_speeds=np.atleast_1d(v), **aero)

    def fine_power(v):
        omega = np.clip(tsr_opt * v / R, om_min, om_r)
        cp = aero_derivatives(surface, v, omega, np.full_like(v, fine), **aero)["cp"]
        return eta * 0.5 * rho * math.pi * R**2 * v**3 * cp

    if fine_power(np.array([v_max]))[0] < P:
        raise InputError(f"the Cp table cannot reach rated power {P:g} W below "
                         f"{v_max:g} m/s at fine pitch", path=path)
    v_rated = rated_wind_speed or float(bisect_root(lambda v: fine_power(np.array([v]))[0] - P,
                                                v_min, v_max))
    v = np.concatenate([np.linspace(v_min, v_rated, 30), np.linspace(v_rated, v_max, 31)[1:]])
    steady = schedule(v)
    om, pitch = steady.rotor_speed, steady.pitch
    d = aero_derivatives(surface, v, om, pitch, **aero)
    tau = 0.5 * rho * math.pi * R**2 * v**3 * d["cp"] / om
    A = d["dTa_dOmega"] / J
    B_tau = -Ng**2 / J
    A_vs = float(A[29])
    zeta_vs, om_vs = 1.0, 0.2
    rated_torque = P / (eta * om_r * Ng)
    max_pitch_rate = max_pitch_rate or math.radians(2.0)
    max_torque_rate = max_torque_rate or rated_torque / 4.0
    lpf = 2.0 * om_r
    r_tab = np.linspace(0.0, 1.0, 20)
    beta_hi = float(surface.pitch[-1])

    def cp_at(beta):
        return aero_derivatives(surface, np.ones_like(beta), np.full_like(beta, tsr_opt / R),
                                beta, **aero)["cp"]

    cp_max = float(cp_at(np.array([fine]))[0])
    target = r_tab * cp_max
    reachable = cp_at(np.full_like(r_tab, beta_hi)) - target < 0
    found = bisect_root(lambda b: cp_at(b) - target, np.full_like(r_tab, fine),
                    np.full_like(r_tab, beta_hi))
    prc_pitch = np.where(r_tab >= 1.0, fine, np.where(reachable, found, beta_hi))
    return {
        "F_LPFType": 1, "F_LPFCornerFreq": lpf, "F_LPFDamping": 0.7,
        "F_NumNotchFilts": 1,
        "F_NotchFreqs": (3.0 * 3.0 * om_r,),
        "F_NotchBetaNum": (0.25,), "F_NotchBetaDen": (0.25,),
        "F_GenSpdNotch_N": 0, "F_GenSpdNotch_Ind": (0,),
        "F_TwrTopNotch_N": 0, "F_TwrTopNotch_Ind": (0,),
        "F_FlpCornerFreq": (9.0 * om_r, 1.0),
        "PC_MaxRat": max_pitch_rate, "PC_MinRat": -max_pitch_rate,
        "PC_RefSpd": om_r * Ng, "PC_FinePit": fine, "PC_MinPit": fine,
        "IPC_Vramp": (0.8 * v_rated, v_rated),
        "VS_GenEff": 100.0 * eta, "VS_ArSatTq": rated_torque, "VS_MaxRat": max_torque_rate,
        "VS_MaxTq": 1.1 * rated_torque, "VS_MinTq": 0.0, "VS_MinOMSpd": om_min * Ng,
        "VS_Rgn2K": 0.5 * rho * math.pi * R**5 * cp_max / tsr_opt**3 / Ng**3,
        "VS_RtPwr": P, "VS_RtTq": rated_torque, "VS_RefSpd": om_r * Ng, "VS_n": 1,
        "VS_KP": ((2 * zeta_vs * om_vs + A_vs) / B_tau,), "VS_KI": (om_vs**2 / B_tau,),
        "VS_TSRopt": tsr_opt,
        "VS_FBP_n": len(v), "VS_FBP_U": tuple(v), "VS_FBP_Omega": tuple(om * Ng),
        "VS_FBP_Tau": tuple(tau / Ng),
        "PRC_Table_n": len(r_tab), "PRC_R_Table": tuple(r_tab),
        "PRC_Pitch_Table": tuple(float(p) for p in prc_pitch),
        "PRC_WindSpeeds": (v_min, v_max), "PRC_GenSpeeds": (om_r * Ng, om_r * Ng),
        "WE_BladeRadius": R, "WE_GearboxRatio": Ng, "WE_Jtot": J, "WE_RhoAir": rho,
        "PerfTableSize": table_size, "WE_FOPoles_N": len(v), "WE_FOPoles_v": tuple(v),
        "WE_FOPoles": tuple(A),
        "PS_BldPitchMin_N": len(v), "PS_WindSpeeds": tuple(v),
        "PS_BldPitchMin": tuple(np.full(len(v), fine)),
        "SD_MaxPit": float(pitch[-1]), "SD_MaxGenSpd": 1.2 * om_r * Ng,
        "SD_MaxTorqueRate": (0.05 * max_torque_rate,),
        "SD_MaxPitchRate": (0.125 * max_pitch_rate,),
        "_v_rated": v_rated, "_cp_max": cp_max,
    }


#: ROSCO toolbox cut-in and cut-out wind speeds of the steady operating points. [m/s]
CUT_IN_WIND_SPEED, CUT_OUT_WIND_SPEED = 3.0, 25.0

#: ROSCO 2.10 values for everything we neither tune nor derive (features switched off, or
#: ROSCO toolbox/schema defaults).
ROSCO_DEFAULTS = {
    "LoggingLevel": 1, "DT_Out": 0.0, "Ext_Interface": 1, "Echo": 0,
    "F_LPFType": 1, "IPC_ControlMode": 0, "VS_ControlMode": 2, "VS_ConstPower": 0,
    "VS_FBP": 0, "PC_ControlMode": 1, "Y_ControlMode": 0, "SS_Mode": 1, "PRC_Mode": 0,
    "WE_Mode": 2, "PS_Mode": 0, "SU_Mode": 0, "SD_Mode": 0, "Fl_Mode": 2, "TD_Mode": 0,
    "TRA_Mode": 0, "Flp_Mode": 0, "OL_Mode": 0, "PA_Mode": 0, "PF_Mode": 0, "AWC_Mode": 0,
    "Ext_Mode": 0, "ZMQ_Mode": 0, "CC_Mode": 0, "StC_Mode": 0,
    "F_SSCornerFreq": 0.6283, "F_WECornerFreq": 0.20944, "F_YawErr": 0.17952,
    "F_VSRefSpdCornerFreq": 0.20944,
    "PC_MaxPit": 1.57, "PC_Switch": math.radians(1.0),
    "IPC_SatMode": 2, "IPC_IntSat": 0.2618, "IPC_KP": (0.0, 0.0), "IPC_KI": (0.0, 0.0),
    "IPC_aziOffset": (0.0, 0.0), "IPC_CornerFreqAct": 0.0,
    "SS_VSGain": 1.0, "SS_PCGain": 0.05,
    "PRC_Comm": 0, "PRC_R_Torque": 1.0, "PRC_R_Speed": 1.0, "PRC_R_Pitch": 1.0,
    "PRC_n": 2, "PRC_LPF_Freq": 0.078539,
    "WE_CP_n": 1, "WE_CP": (0.0,), "WE_Gamma": 0.0,
    "Y_uSwitch": 0.0, "Y_ErrThresh": (4.0, 8.0), "Y_Rate": 0.0087, "Y_MErrSet": 0.0,
    "Y_IPC_IntSat": 0.0, "Y_IPC_KP": 0.0, "Y_IPC_KI": 0.0,
    "TRA_ExclSpeed": 0.0, "TRA_ExclBand": 0.0, "TRA_RateLimit": 0.0,
    "FA_KI": 0.0, "FA_HPFCornerFreq": 0.0, "FA_IntSat": 0.0,
    "SU_StartTime": 120.0, "SU_FW_MinDuration": 200.0, "SU_RotorSpeedThresh": 0.52,
    "SU_RotorSpeedCornerFreq": 0.41888, "SU_LoadStages_N": 2, "SU_LoadStages": (0.2, 1.0),
    "SU_LoadRampDuration": (100.0, 100.0), "SU_LoadHoldDuration": (200.0, 100.0),
    "SD_TimeActivate": 0.0, "SD_EnablePitch": 0, "SD_EnableYawError": 0,
    "SD_EnableGenSpeed": 0, "SD_EnableTime": 0, "SD_PitchCornerFreq": 0.41888,
    "SD_MaxYawError": 30.0, "SD_YawErrorCornerFreq": 0.41888, "SD_GenSpdCornerFreq": 0.41888,
    "SD_Time": 9999.0, "SD_Method": 1, "SD_Stage_N": 1, "SD_StageTime": (1000.0,),
    "SD_StagePitch": (math.radians(90.0),),
    "Flp_Angle": 0.0, "Flp_Kp": 0.0, "Flp_Ki": 0.0, "Flp_MaxPit": 0.1745,
    "OL_Filename": "unused", "OL_BP_Mode": 0, "OL_BP_FiltFreq": 0.0, "Ind_Breakpoint": 0,
    "Ind_BldPitch": (0, 0, 0), "Ind_GenTq": 0, "Ind_YawRate": 0, "Ind_Azimuth": 0,
    "RP_Gains": (0.0, 0.0, 0.0, 0.0), "Ind_CableControl": (0,), "Ind_StructControl": (0,),
    "Ind_R_Speed": 0, "Ind_R_Torque": 0, "Ind_R_Pitch": 0,
    "PA_CornerFreq": 3.14, "PA_Damping": 0.707,
    "PF_Offsets": (0.0, 0.0, 0.0), "PF_TimeStuck": (9999.0, 9999.0, 9999.0),
    "AWC_NumModes": 1, "AWC_n": (1,), "AWC_harmonic": (1,), "AWC_freq": (0.05,),
    "AWC_amp": (1.0,), "AWC_clockangle": (0.0,), "AWC_phaseoffset": 0.0,
    "AWC_CntrGains": (0.0, 0.0),
    "DLL_FileName": "unused", "DLL_InFile": "unused", "DLL_ProcName": "DISCON",
    "ZMQ_CommAddress": "tcp://localhost:5555", "ZMQ_UpdatePeriod": 1.0, "ZMQ_ID": 0,
    "CC_Group_N": 1, "CC_GroupIndex": (0,), "CC_ActTau": 20.0,
    "StC_Group_N": 1, "StC_GroupIndex": (0,),
}


# --------------------------------------------------------------------------- our schedules
def _columns(result) -> dict:
    """The result's per-point columns as a mapping name -> array (DataFrame or dict)."""
    columns = getattr(result, "columns", None)
    return columns if isinstance(columns, dict) else result.frame


def _column(frame, name):
    return np.asarray(frame[name], float)


def owned_parameters(result) -> dict:
    """The DISCON.IN values fowt-tune owns, computed from a tuning result.

    Parameters
    ----------
    result : fowt_tune.tuning.schedule.TuningResult
        Uses ``result.frame`` columns wind_speed [m/s], pitch [rad], above_rated, k_P [s],
        k_I [-], k_beta [s], k_tau_g [N·m·s/rad, HSS], nu_plt [rad/s].

    Returns
    -------
    dict
        PC_GS_* (above-rated rows, by wind speed), Fl_Mode/Fl_n/Fl_Kp/Fl_U (all rows with a
        finite k_beta, sorted by wind speed; below rated as ``control.below_rated_k_beta``
        says, :func:`fowt_tune.tuning.below_rated.apply_below_rated_policy`),
        F_FlCornerFreq/F_FlHighPassFreq
        (:func:`choose_fl_filters` at the mean nu_plt) and FT_TauG_n/FT_TauG_U/FT_TauG_Kp.

    Raises
    ------
    InputError
        If there is no above-rated point, a gain is not finite, PC_GS_angles are not strictly
        increasing, or two points share a wind speed.
    """
    f = _columns(result)
    above = np.asarray(f["above_rated"], bool)
    if not above.any():
        raise InputError("no above-rated operating point: ROSCO's pitch gain schedule "
                         "(PC_GS_*) needs at least one")
    u = _column(f, "wind_speed")
    from ..tuning.below_rated import apply_below_rated_policy

    control = getattr(getattr(result, "case", None), "control", None)
    k_beta = apply_below_rated_policy(u, _column(f, "k_beta"), above,
                                      getattr(control, "below_rated_k_beta", "formula"),
                                      getattr(control, "below_rated_k_beta_zero_at", None))
    kP, kI, kb = to_rosco(_column(f, "k_P"), _column(f, "k_I"), k_beta)
    pitch = _column(f, "pitch")
    idx = np.where(above)[0]
    idx = idx[np.argsort(u[idx], kind="stable")]
    bad = [u[i] for i in idx if not (np.isfinite(kP[i]) and np.isfinite(kI[i])
                                     and np.isfinite(pitch[i]))]
    if bad:
        raise InputError(f"pitch gains or pitch not finite at above-rated wind speeds {bad} m/s")
    angles = pitch[idx]
    if np.any(np.diff(angles) <= 0):
        raise InputError("steady pitch is not strictly increasing with wind speed over the "
                         "above-rated points; ROSCO schedules its gains on pitch "
                         "(PC_GS_angles must be increasing)")
    fl = np.where(np.isfinite(kb))[0]
    fl = fl[np.argsort(u[fl], kind="stable")]
    if len(fl) == 0:
        raise InputError("k_beta is not finite at any operating point")
    if np.any(np.diff(u[fl]) <= 0):
        raise InputError("two operating points share a wind speed; ROSCO's Fl_U must be "
                         "strictly increasing")
    nu = _column(f, "nu_plt")
    nu_rows = nu[above] if np.isfinite(nu[above]).any() else nu
    nu_design = float(np.nanmean(nu_rows))
    ours = {"PC_GS_n": len(idx), "PC_GS_angles": tuple(angles), "PC_GS_KP": tuple(kP[idx]),
            "PC_GS_KI": tuple(kI[idx]), "PC_GS_KD": tuple(np.zeros(len(idx))),
            "PC_GS_TF": tuple(np.zeros(len(idx))),
            "Fl_Mode": 2, "Fl_n": len(fl), "Fl_Kp": tuple(kb[fl] + 0.0), "Fl_U": tuple(u[fl])}
    ours.update(choose_fl_filters(nu_design))
    ktg = _column(f, "k_tau_g") if "k_tau_g" in f else np.zeros(len(u))
    tg = np.where(np.isfinite(ktg))[0]
    tg = tg[np.argsort(u[tg], kind="stable")]
    ours.update({"FT_TauG_n": len(tg), "FT_TauG_U": tuple(u[tg]),
                 "FT_TauG_Kp": tuple(ktg[tg])})
    return ours


def filter_report(result, ours=None) -> list:
    """Phase [deg] and gain of the floating-feedback filter chain at each point's nu_plt.

    Parameters
    ----------
    result : TuningResult
        The tuning result (``frame.wind_speed``, ``frame.nu_plt``).
    ours : dict, optional
        :func:`owned_parameters` output (computed if not given).

    Returns
    -------
    list of dict
        One per operating point: wind_speed [m/s], nu_plt [rad/s], phase_deg [deg], gain [-].
    """
    ours = ours or owned_parameters(result)
    w, z = ours["F_FlCornerFreq"]
    rows = []
    f = _columns(result)
    for u, nu in zip(_column(f, "wind_speed"), _column(f, "nu_plt")):
        ph, g = fl_filter_response(nu, corner_freq=w, damping=z,
                                   highpass_freq=ours["F_FlHighPassFreq"])
        rows.append({"wind_speed": float(u), "nu_plt": float(nu), "phase_deg": ph, "gain": g})
    return rows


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
        f" zeta_plt={getattr(c, 'zeta_plt', '?')} zeta_rot={getattr(c, 'zeta_rot', '?')}"
        f" nu_rot={getattr(c, 'nu_rot', '?')} m_tau_g={getattr(c, 'm_tau_g', '?')}",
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
