# End-to-end throughput of the batch core in a sea through the sensors: the three laws x 128
# seeds, sea state 4, gnss, 20 s (384 runs, 7.68 million scenario-steps), in two chunks of
# 192 (one batch a worker). docs/performance.md, "Batch core in a sea".
name: throughput
scenario: paper
duration_s: 20
laws: all
seeds: 128
axes:
  scenario.sensors.preset: [gnss]
  sea_state: [4]
chunk_size: 192
