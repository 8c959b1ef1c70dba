# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/pid.yaml --out configs/gains/pid_tuned.yaml
# tuning file: configs/tuning/pid.yaml; controller: pid
# training set: campaign configs/tuning/../campaigns/tuning.yaml, members [0, 1, 2, 3, 4, 5, 6, 7] (seeds [7000, 7001, 7002, 7003, 7004, 7005, 7006, 7007])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 6, maxiter 25, seed 9; 14976 runs in 4427 s
# result: cost 0.02650; over the training members mean error 15.4 mm, worst max 72 mm, worst chattering 1.01 N, 0 failed
# tuned: position.xy_p, position.z_p, position.xy_vel_p, position.xy_vel_i, position.xy_vel_d, position.z_vel_p, position.z_vel_i, position.z_vel_d, attitude.attitude_p[0] (+1), attitude.rate_p[0] (+1), attitude.rate_i[0] (+1), attitude.rate_d[0] (+1)
position:
  xy_p: 0.7659517186244895
  z_p: 1.7464422461283358
  xy_vel_p: 2.3620473718190116
  xy_vel_i: 4.342731572030725
  xy_vel_d: 0.023372523788556723
  z_vel_p: 1.9752152679001067
  z_vel_i: 2.7404521497422425
  z_vel_d: 0.02072745234935336
  xy_vel_max: 12.0
  z_vel_max_up: 3.0
  z_vel_max_down: 1.0
  tilt_max_rad: 0.7853981633974483
  thrust_min: 0.12
  thrust_max: 1.0
  integral_limit: 2.0
attitude:
  attitude_p:
  - 4.043379771654532
  - 4.043379771654532
  - 2.8
  rate_max_radps:
  - 3.839724354387525
  - 3.839724354387525
  - 3.490658503988659
  rate_p:
  - 0.12502964411539877
  - 0.12502964411539877
  - 0.2
  rate_i:
  - 0.3930106889576202
  - 0.3930106889576202
  - 0.1
  rate_d:
  - 0.0008573009540981081
  - 0.0008573009540981081
  - 0.0
  integral_limit:
  - 0.3
  - 0.3
  - 0.3
