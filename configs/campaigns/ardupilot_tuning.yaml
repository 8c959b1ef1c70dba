# The offboard gains' training members for ArduPilot (configs/tuning/ardupilot.yaml): the
# ArduCopter SITL scenario (AC_AttitudeControl at ArduCopter's defaults over SITL's 3 kg quad,
# EKF3's small drift) on the square, each member its own noise and drift realization, with
# ±10 % mass and a steady wind up to 3 N. The tuner trains on members 0-3 (seeds 9500-9503);
# the validation flies members 100 on (ardupilot_validation.yaml) and circles and figure-eights
# (ardupilot_curves.yaml).
scenario: ../scenarios/arducopter_sitl.yaml
seed: 9500
draws:
  plant.mass_scale: {uniform: [0.9, 1.1]}
  disturbances.wind_n: {uniform: [0.0, 3.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
