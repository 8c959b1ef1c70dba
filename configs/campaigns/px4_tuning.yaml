# The offboard gains' training members for PX4 (configs/tuning/px4.yaml): the PX4 SIH scenario
# (PX4's attitude and rate loops at their defaults over SIH's airframe, EKF2's slow estimate
# errors) on the square, each member its own noise and drift realization, with ±10 % mass and
# a steady wind up to 2 N. The tuner trains on members 0-7 (seeds 9000-9007); the validation
# flies members 100 on (px4_validation.yaml) and circles and figure-eights (px4_curves.yaml).
scenario: ../scenarios/px4_sih.yaml
seed: 9000
draws:
  plant.mass_scale: {uniform: [0.9, 1.1]}
  disturbances.wind_n: {uniform: [0.0, 2.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
