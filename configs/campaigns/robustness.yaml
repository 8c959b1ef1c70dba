# The robustness campaign: the SPEC §7 paper square over drawn vehicles, disturbances and
# sensors. `smc-offboard campaign --config configs/campaigns/robustness.yaml --n 1000`.
# Members are seeds 1000, 1001, …; `simulate --config THIS --seed S` replays one.
scenario: ../scenarios/paper.yaml
seed: 1000
draws:
  plant.mass_scale: {uniform: [0.8, 1.2]}                 # ±20 % mass
  plant.inertia_scale: {uniform: [0.7, 1.3]}              # ±30 % inertia
  plant.vehicle.rotor_force_max_n: {uniform: [17.66, 21.58]}   # f_max ±10 %
  plant.vehicle.rotor_time_constant_s: {uniform: [0.01, 0.04]}
  plant.vehicle.yaw_moment_m: {uniform: [0.9, 1.1]}       # yaw coefficient c ±10 %
  plant.thrust_scale: {normal: [1.0, 0.03], clip: [0.9, 1.1]}  # hover-thrust error
  disturbances.wind_n: {uniform: [0.0, 5.0]}              # steady wind force, up to 5 N
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
  disturbances.gust_n: {uniform: [0.0, 4.0]}              # one 1 − cos gust
  disturbances.gust_start_s: {uniform: [10.0, 40.0]}
  disturbances.gust_length_s: {uniform: [0.5, 3.0]}
  disturbances.gust_dir_deg: {uniform: [0.0, 360.0]}
  disturbances.noise.position_m: {uniform: [0.005, 0.03]}
  disturbances.noise.velocity_mps: {uniform: [0.005, 0.03]}
  sensor_delay_s: {choice: [0.0, 0.002, 0.004, 0.01]}
  initial_offset_ned: {uniform: [-0.3, 0.3]}
