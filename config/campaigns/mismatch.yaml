# Three laws x 10 seeds x two sea states x three inertia mismatches, 30 s each (docs/campaigns.md).
name: mismatch
scenario: paper
duration_s: 30
laws: all
seeds: 10
axes:
  sea_state: [0, 2]
  inertia_scale: [0.7, 1.0, 1.3]
chunk_size: 3
