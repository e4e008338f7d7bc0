# Committed tuning files of the bundled examples (folders beside this file).
# Regenerate all:           fowt-tune regenerate schedules/schedules.yaml --force
# Check (CI, writes nothing): fowt-tune regenerate schedules/schedules.yaml --check
# IEA-15-240-RWT on VolturnUS-S, sensitivities from OpenFAST linearizations; PI as ROSCO's
# IEA-15 example (zeta_rot 1, nu_rot 0.2 rad/s) unless set otherwise.
# Every entry is analysed on the loop ROSCO runs with the file written (its speed low-pass and
# floating-feedback filters); only the 'coupled' entries are designed for it and are stable at
# every above-rated point. The others are the paper's designs (unstable near rated in ROSCO's
# loop; see the *_ideal columns of their schedule.csv for the paper's unfiltered loop).
schedules:
  iea15_quickstart:             # examples/iea15_volturnus/case.yaml as is (README quick start):
    case: ../examples/iea15_volturnus/case.yaml    # coupled design, ROSCO's PI 0.2 rad/s
  iea15_reference:              # k_beta = 0, the paper's reference
    case: ../examples/iea15_volturnus/case.yaml
    set: {control.k_beta_strategy: none}
  iea15_rosco:                  # ROSCO's floating feedback choice
    case: ../examples/iea15_volturnus/case.yaml
    set: {control.k_beta_strategy: rosco}
  iea15_zeta_0.10:              # zeta_plt-fixed strategy
    case: ../examples/iea15_volturnus/case.yaml
    set: {control.k_beta_strategy: zeta, control.zeta_plt: 0.10}
  iea15_zeta_0.25:
    case: ../examples/iea15_volturnus/case.yaml
    set: {control.k_beta_strategy: zeta, control.zeta_plt: 0.25}
  iea15_coupled_0.25:           # coupled-loop target with a slower PI: reached at every point
    case: ../examples/iea15_volturnus/case.yaml
    set: {control.k_beta_strategy: coupled, control.zeta_plt: 0.25, control.nu_rot: 0.05}
  iea15_cp_surface_zeta_0.25:   # sensitivities from the Cp/Ct/Cq surface instead
    case: ../examples/iea15_volturnus/case_cp_surface.yaml
    set: {control.k_beta_strategy: zeta, control.zeta_plt: 0.25}
