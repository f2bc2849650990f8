# Preset "paper": the project's default reading of the paper (docs/model-and-laws.md).
description: >-
  Eq. 29 disturbance read as a force (U_d = J^T Gamma), derived Coriolis matrix,
  Shtessel adaptation for AST-TDE, exact nominal model, start at rest at the origin.
plant:
  dt_s: 0.001
  vessel: paper_mass
  coriolis: derived
  disturbance:
    model: paper_eq29
    inertia_scaling: false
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
      adaptation: shtessel
  command_limits:  # body wrench [N, N, N m]; never reached here (docs/reliability.md)
    max_abs: [500.0, 500.0, 100.0]
    max_rate: [0.0, 0.0, 0.0]  # 0: no rate limit
run:
  duration_s: 100.0
