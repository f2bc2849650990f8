# The odometry-rate sweep of docs/reliability.md as a campaign: 100 s of preset paper per
# law and rate (calm: one seed is the whole picture).
name: odometry_rates
scenario: paper
duration_s: 100
laws: all
seeds: 1
axes:
  odometry_rate_hz: [10, 12.5, 20, 50, 100, 1000]
chunk_size: 1
