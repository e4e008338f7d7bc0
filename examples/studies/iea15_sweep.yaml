# Sweep of the IEA-15 / VolturnUS-S tuning: platform damping target x PI bandwidth.
case: ../iea15_volturnus/case.yaml
mode: grid
vary:
  control.zeta_plt: [0.10, 0.15, 0.20, 0.25, 0.30]
  control.nu_rot: {start: 0.01, stop: 0.2, num: 5}
  control.k_beta_strategy: [zeta, coupled]
