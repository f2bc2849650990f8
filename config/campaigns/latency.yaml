# How much odometry latency each law takes: three laws x 20 seeds x latency 0-100 plant
# steps (0-100 ms at the model's dt, noise-free, perfect otherwise) x three inertia
# mismatches in sea state 4, 60 s each: 1080 runs (docs/campaigns.md, "Latency").
# Chunks of 60: one grid point's seeds and laws, one batch each.
name: latency
scenario: paper
duration_s: 60
laws: all
seeds: 20
axes:
  scenario.sensors.latency_steps: [0, 5, 10, 20, 50, 100]
  inertia_scale: [0.7, 1.0, 1.3]
  sea_state: [4]
chunk_size: 60
