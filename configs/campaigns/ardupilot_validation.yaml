# Held-out validation of configs/gains/ardupilot.yaml on the square: ardupilot_tuning.yaml's
# draws from seed 9600 on, which the tuner (seeds 9500-9503) never saw:
# `smc-offboard campaign --config configs/campaigns/ardupilot_validation.yaml --n 20 --controller smc --gains configs/gains/ardupilot.yaml`
scenario: ../scenarios/arducopter_sitl.yaml
seed: 9600
draws:
  plant.mass_scale: {uniform: [0.9, 1.1]}
  disturbances.wind_n: {uniform: [0.0, 3.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
