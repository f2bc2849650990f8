# Three laws x 10 seeds x sea states 0 and 4 x three inertia mismatches, 30 s each (docs/campaigns.md).
name: mismatch
scenario: paper
duration_s: 30
laws: all
seeds: 10
axes:
  sea_state: [0, 4]
  inertia_scale: [0.7, 1.0, 1.3]
chunk_size: 3
