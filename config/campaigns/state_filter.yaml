# The TDE laws' remedy against noise at scale: ST-TDE and AST-TDE x 20 seeds x rtk / gnss x
# state_filter_hz 0 (as published) / 2 / 5, sea state 4, 60 s each: 240 runs
# (docs/campaigns.md, "Sensor noise"). Chunks of 40: one grid point's seeds and laws.
name: state_filter
scenario: paper
duration_s: 60
laws: [st_tde, ast_tde]
seeds: 20
axes:
  scenario.sensors.preset: [rtk, gnss]
  law.state_filter_hz: [0.0, 2.0, 5.0]
  sea_state: [4]
chunk_size: 40
