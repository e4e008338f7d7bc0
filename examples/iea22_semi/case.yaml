# IEA-22-280-RWT on its semi-submersible (IEA Wind, github.com/IEAWindSystems/IEA-22-280-RWT at
# 57979ec). Turbine and platform as `fowt-tune init IEA-22-280-RWT-Semi_ROSCO.yaml` derives
# them from the model (OpenFAST v4 decks: convert them first with `fowt-tune upgrade-model`,
# README.md): the platform pitches about the point its surge-pitch mode rotates about, 5.4 m
# below the water line. Speed-PI schedule: the ROSCO yaml's (omega_pc/zeta_pc over U_pc,
# held at its ends). Sensitivities: the IEA-22 Cp/Ct/Cq surface of the repository.
name: iea22_semi
turbine:
  name: IEA-22-280-RWT
  rotor_inertia: 7.52272514e8     # kg.m^2, LSS: the yaml's rotor_inertia + ElastoDyn GenIner
  gearbox_ratio: 1.0              # direct drive
  hub_height: 175.4332            # m, 170.0 m above SWL + 5.4332 m (pitch rotation point)
  rated_rotor_speed: 0.739436     # rad/s
  rated_power: 22.0e6             # W
  rotor_radius: 142.0             # m
  air_density: 1.225              # kg/m^3
  generator_efficiency: 0.954     # - (ServoDyn GenEff)
  max_pitch_rate: 0.03490659      # rad/s
  max_torque_rate: 4.5e6          # N.m/s
  min_pitch: -0.07                # rad (the yaml's min_pitch)
  rated_wind_speed: 11.51447692   # m/s
platform:
  name: IEA-22-280-RWT semi-submersible
  pitch_inertia: 8.93843e10       # kg.m^2, surge-pitch mode (structure + WAMIT added mass at 0.2372 rad/s)
  pitch_damping: 7.62504e5        # N.m.s/rad, WAMIT radiation in the mode (no AddBLin)
  pitch_stiffness: 5.02997e9      # N.m/rad, hydrostatics + gravity + MoorDyn lines (MoorPy)
  pitch_quadratic_damping: 9.92456e10  # N.m.s^2/rad^2, Morison drag: columns (Cd 0.6) and the
                                  # column bottoms (AxCd 4.0), simulate only
cp_surface: IEA-22-280-RWT_Cp_Ct_Cq.txt
cp_surface_options:
  tsr_operational: 9.15           # - (the yaml's TSR_operational)
performance_file: IEA-22-280-RWT_Cp_Ct_Cq.txt
control:
  zeta_rot:                       # - (the yaml's zeta_pc over U_pc)
    wind_speed: [12.0, 18.0, 24.0]
    value: [1.4662448526479779, 2.030062512228778, 1.8130068579395848]
  nu_rot:                         # rad/s (the yaml's omega_pc over U_pc)
    wind_speed: [12.0, 18.0, 24.0]
    value: [0.11468384902891134, 0.12082643062647291, 0.3959805145442727]
  zeta_plt: 0.25                  # - (lowered where out of reach: note target_lowered)
  k_beta_strategy: recommended    # Fl_Kp and the floating-feedback filter for ROSCO's loop
  m_tau_g: 0.0
