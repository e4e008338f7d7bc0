# NREL 5 MW on the OC3-Hywind spar (Jonkman 2010, NREL/TP-500-47535). Turbine and platform as
# `fowt-tune init NREL5MW_OC3Spar_ROSCO.yaml` derives them from the model build_model.py
# writes (tests/inputs/test_oc3_spar_model.py checks these numbers against that derivation):
# the spar pitches about the point its surge-pitch mode rotates about, 69.5 m below the water
# line, so h_t is the hub height above that point and J_t, K_t are the mode's.
# Sensitivities: the NREL 5 MW Cp/Ct/Cq surface of ROSCO's examples.
name: nrel5mw_oc3spar
turbine:
  name: NREL-5MW
  rotor_inertia: 43702538.057     # kg.m^2, LSS: ROSCO's NREL5MW.yaml rotor_inertia + GenIner.N_g^2
  gearbox_ratio: 97.0             # -
  hub_height: 159.4555            # m, 90.0 m above SWL + 69.4555 m (pitch rotation point)
  rated_rotor_speed: 1.26711      # rad/s
  rated_power: 5.0e6              # W
  rotor_radius: 63.0              # m
  air_density: 1.225              # kg/m^3
  generator_efficiency: 0.944     # - (ServoDyn GenEff)
  max_pitch_rate: 0.1745          # rad/s
  max_torque_rate: 40000.0        # N.m/s
  min_pitch: 0.0                  # rad
  rated_wind_speed: 11.4          # m/s
platform:
  name: OC3-Hywind spar
  pitch_inertia: 2.85079e10       # kg.m^2, surge-pitch mode (structure + WAMIT added mass at 0.2127 rad/s)
  pitch_damping: 4.82587e8        # N.m.s/rad, HydroDyn AddBLin (surge 1e5 N.s/m x 69.46 m^2) + radiation
  pitch_stiffness: 1.28946e9      # N.m/rad, hydrostatics + gravity + MoorDyn lines (MoorPy)
  pitch_quadratic_damping: 1.95517e10  # N.m.s^2/rad^2, Morison drag of the column (Cd 0.6), simulate only
cp_surface: Cp_Ct_Cq.NREL5MW.txt
performance_file: Cp_Ct_Cq.NREL5MW.txt
control:
  # ROSCO's NREL5MW.yaml has nu_rot 0.6 rad/s, zeta_rot 0.7 and no floating feedback: the
  # classic negative platform damping (ROSCO_toolbox_DISCON.IN: `check --case` finds it
  # unstable from 12 to 25 m/s). With that PI a stable floating feedback needs |Fl_Kp| of
  # 138-918 s; this case slows the PI to Jonkman's OC3 choice (nu_rot 0.2 rad/s, below the
  # spar's 0.2127 rad/s) and designs Fl_Kp and the floating-feedback filter for ROSCO's loop.
  zeta_rot: 0.7                   # -
  nu_rot: 0.2                     # rad/s
  zeta_plt: 0.25                  # - (lowered where out of reach: note target_lowered)
  k_beta_strategy: recommended
  m_tau_g: 0.0
