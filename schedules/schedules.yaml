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
  # IEA-22-280-RWT on its semi-submersible (examples/iea22_semi/): the recommended design
  # patched into the DISCON.IN the IEA-22 repository ships (its filters, peak shaving and
  # estimator kept; only fowt-tune's PC_GS_*, Fl_* and F_Fl* blocks replaced)
  iea22_recommended:
    case: ../examples/iea22_semi/case.yaml
    template: ../examples/iea22_semi/IEA-22-280-RWT-Semi_DISCON.IN
  # NREL 5 MW on the OC3-Hywind spar (examples/nrel5mw_oc3spar/)
  oc3_recommended:              # the PI slowed to 0.2 rad/s, Fl_Kp designed for ROSCO's loop
    case: ../examples/nrel5mw_oc3spar/case.yaml
  oc3_fast_pi_no_feedback:      # ROSCO's NREL5MW.yaml PI (0.6 rad/s, zeta 0.7), Fl_Mode 0:
    case: ../examples/nrel5mw_oc3spar/case.yaml    # the classic negative platform damping
    set: {control.nu_rot: 0.6, control.k_beta_strategy: none}
