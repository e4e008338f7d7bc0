# IEA-15 / VolturnUS-S (case_cp_surface.yaml) with control.below_rated_k_beta: formula
name: iea15_below_rated_formula
turbine:
  name: IEA-15-240-RWT
  rotor_inertia: 3.12456e8
  gearbox_ratio: 1.0
  hub_height: 150.0
  rated_rotor_speed: 0.79168
  rated_power: 15.0e6
  rotor_radius: 120.97
  air_density: 1.225
  generator_efficiency: 0.95756
  max_pitch_rate: 0.0349
  max_torque_rate: 4.5e6
  min_pitch: 0.0
  rated_wind_speed: 10.74
platform:
  name: UMaine VolturnUS-S
  pitch_inertia: 5.634e10
  pitch_damping: 0.0
  pitch_stiffness: 2.751e9
cp_surface: ../Cp_Ct_Cq.IEA15MW.txt
control:
  zeta_rot: 1.0
  nu_rot: 0.2
  zeta_plt: 0.25
  k_beta_strategy: zeta
  m_tau_g: 0.0
  below_rated_k_beta: formula
