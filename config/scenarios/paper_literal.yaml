# Preset "paper_literal": the paper's equations read to the letter (docs/model-and-laws.md).
# U_d = M J^T Gamma with the constant, non-symmetric M; Coriolis entry (1,2) as printed;
# AST-TDE gain k1 grows whenever s != 0 (Eq. 11 as printed). Expected to diverge.
description: >-
  Eq. 2 disturbance U_d = M J^T Gamma (inertia scaling), printed Coriolis matrix,
  Eq. 11 adaptation as printed; the literal reading, reported honestly when it diverges.
plant:
  dt_s: 0.001
  vessel: paper_mass
  coriolis: printed
  disturbance:
    model: paper_eq29
    inertia_scaling: true
  mismatch:
    inertia_factor: 1.0
    damping_factor: 1.0
  initial_state:
    eta: [0.0, 0.0, 0.0]
    eta_dot: [0.0, 0.0, 0.0]
control:
  reference:
    type: circle_eq31
    radius_m: 20.0
    angular_rate_rad_s: 0.06283185307179587   # 0.02 pi
    yaw_rate_rad_s: 0.031415926535897934      # 0.01 pi
  law_overrides:
    ast_tde:
      adaptation: paper
  command_limits:  # the paper has no actuator limits: its divergence is shown unclipped
    max_abs: [1.0e9, 1.0e9, 1.0e9]
run:
  duration_s: 100.0
