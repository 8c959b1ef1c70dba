# Held-out validation of configs/gains/px4.yaml on the square: px4_tuning.yaml's draws from seed
# 9100 on, which the tuner (seeds 9000-9007) never saw:
# `smc-offboard campaign --config configs/campaigns/px4_validation.yaml --n 100 --controller smc --gains configs/gains/px4.yaml`
scenario: ../scenarios/px4_sih.yaml
seed: 9100
draws:
  plant.mass_scale: {uniform: [0.9, 1.1]}
  disturbances.wind_n: {uniform: [0.0, 2.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
