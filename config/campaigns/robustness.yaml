# Issue 11's campaign: three laws x 200 seeds x sea states 0/2/4/6 x three inertia
# mismatches, 60 s each: 7200 runs (docs/campaigns.md, "The robustness campaign"). Chunks of
# 120 runs: one batch each in the batch core (at most 128 scenarios in a sea per batch, for
# memory: 25 MB of wave coefficients each), 60 chunks for the workers.
name: robustness
scenario: paper
duration_s: 60
laws: all
seeds: 200
axes:
  sea_state: [0, 2, 4, 6]
  inertia_scale: [0.7, 1.0, 1.3]
chunk_size: 120
