# Where the laws stop working: three laws x 20 seeds x odometry rates 10-100 Hz x three
# inertia mismatches in sea state 4, 60 s each: 900 runs (docs/campaigns.md, "A failure
# boundary"). Chunks of 60 runs: one grid point's seeds and laws, one batch each.
name: boundary
scenario: paper
duration_s: 60
laws: all
seeds: 20
axes:
  odometry_rate_hz: [10, 12.5, 20, 50, 100]
  inertia_scale: [0.7, 1.0, 1.3]
  sea_state: [4]
chunk_size: 60
