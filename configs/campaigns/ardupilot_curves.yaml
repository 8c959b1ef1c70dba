# Held-out validation of configs/gains/ardupilot.yaml on circles and figure-eights, which no
# tuning member flies, with ardupilot_tuning.yaml's draws:
# `smc-offboard campaign --config configs/campaigns/ardupilot_curves.yaml --n 20 --controller smc --gains configs/gains/ardupilot.yaml`
scenario: ../scenarios/arducopter_sitl.yaml
seed: 9700
draws:
  trajectory.kind: {choice: [circle, figure_eight]}
  plant.mass_scale: {uniform: [0.9, 1.1]}
  disturbances.wind_n: {uniform: [0.0, 3.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
