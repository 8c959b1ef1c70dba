# Held-out validation: circles and figure-eights, which no tuning member flies, with the
# tuning campaign's draws (±20 % mass, ±30 % inertia, wind up to 5 N) and the paper's
# disturbances. Fly it with the tuned gains:
# `smc-offboard campaign --config configs/campaigns/validation_curves.yaml --n 100 --gains configs/gains/tuned.yaml`
scenario: ../scenarios/paper_integral.yaml
seed: 8000
draws:
  trajectory.kind: {choice: [circle, figure_eight]}
  plant.mass_scale: {uniform: [0.8, 1.2]}
  plant.inertia_scale: {uniform: [0.7, 1.3]}
  disturbances.wind_n: {uniform: [0.0, 5.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
