# Held-out validation of configs/gains/px4.yaml on circles and figure-eights, which no tuning
# member flies, with px4_tuning.yaml's draws:
# `smc-offboard campaign --config configs/campaigns/px4_curves.yaml --n 100 --controller smc --gains configs/gains/px4.yaml`
scenario: ../scenarios/px4_sih.yaml
seed: 9200
draws:
  trajectory.kind: {choice: [circle, figure_eight]}
  plant.mass_scale: {uniform: [0.9, 1.1]}
  disturbances.wind_n: {uniform: [0.0, 2.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
