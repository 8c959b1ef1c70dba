# Held-out validation outside the training distribution: the tuner trained on the square with
# mass ±20 %, inertia ±30 % and a steady wind up to 5 N (configs/campaigns/tuning.yaml); here
# every range is wider than that and the references are shapes no training member flew:
# random waypoints, circles and figure-eights, with mass ±35 %, inertia ±50 %, wind up to 8 N,
# a 1 − cos gust up to 4 N, rotor lag 10-40 ms and a start offset up to 0.2 m per axis, over
# the paper's noise and sinusoidal force. `smc-offboard figures` flies it for every controller;
# one: `smc-offboard campaign --config configs/campaigns/validation_wide.yaml --n 100
# --controller smc --gains configs/gains/tuned.yaml`.
scenario: ../scenarios/paper_integral.yaml
seed: 9000
draws:
  trajectory.kind: {choice: [random_waypoints, circle, figure_eight]}
  plant.mass_scale: {uniform: [0.65, 1.35]}
  plant.inertia_scale: {uniform: [0.5, 1.5]}
  plant.vehicle.rotor_time_constant_s: {uniform: [0.01, 0.04]}
  disturbances.wind_n: {uniform: [0.0, 8.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
  disturbances.gust_n: {uniform: [0.0, 4.0]}
  disturbances.gust_start_s: {uniform: [10.0, 35.0]}
  disturbances.gust_length_s: {uniform: [0.5, 3.0]}
  disturbances.gust_dir_deg: {uniform: [0.0, 360.0]}
  initial_offset_ned: {uniform: [-0.2, 0.2]}
random_waypoints: {count: 5, box_m: [3.0, 3.0, 0.5], segment_s: 8.0, hover_s: 5.0}
