# The paper scenario in a sea with noisy, late and lossy sensors
# (test_sil_equivalence.py: lockstep and offline must agree, noise for noise).
description: paper scenario in sea state 4 (seed 3), RTK sensors, 3 steps latency, 5 % dropouts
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
environment:
  sea_state: 4
  seed: 3
sensors:
  preset: rtk
  latency_steps: 3
  dropout_probability: 0.05
