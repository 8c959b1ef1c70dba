# Held-out validation on the square: the tuning campaign's draws (±20 % mass, ±30 % inertia,
# wind up to 5 N, the paper's disturbances) from seed 7100 on, which the tuner (seeds
# 7000-7007) never saw. Fly it with the tuned gains:
# `smc-offboard campaign --config configs/campaigns/validation_square.yaml --n 100 --gains configs/gains/tuned.yaml`
scenario: ../scenarios/paper_integral.yaml
seed: 7100
draws:
  plant.mass_scale: {uniform: [0.8, 1.2]}
  plant.inertia_scale: {uniform: [0.7, 1.3]}
  disturbances.wind_n: {uniform: [0.0, 5.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
