# The three laws as published through the sensor presets: 20 seeds x perfect / rtk / gnss x
# calm and sea state 4, 60 s each: 360 runs (docs/campaigns.md, "Sensor noise"). Chunks of
# 60: one grid point's seeds and laws, one batch each.
name: sensor_noise
scenario: paper
duration_s: 60
laws: all
seeds: 20
axes:
  scenario.sensors.preset: [perfect, rtk, gnss]
  sea_state: [0, 4]
chunk_size: 60
