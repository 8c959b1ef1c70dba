# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/pid.yaml --out configs/gains/pid_tuned.yaml
# tuning file: configs/tuning/pid.yaml; controller: pid
# training set: campaign configs/tuning/../campaigns/tuning.yaml, members [0, 1, 2, 3, 4, 5, 6, 7] (seeds [7000, 7001, 7002, 7003, 7004, 7005, 7006, 7007])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 6, maxiter 31, seed 9; 18432 runs in 6666 s
# result: cost 0.02143; over the training members mean error 11.9 mm, worst max 24 mm, worst chattering 1.06 N, 0 failed
# tuned: position.xy_p, position.z_p, position.xy_vel_p, position.xy_vel_i, position.xy_vel_d, position.z_vel_p, position.z_vel_i, position.z_vel_d, attitude.attitude_p[0] (+1), attitude.rate_p[0] (+1), attitude.rate_i[0] (+1), attitude.rate_d[0] (+1)
position:
  xy_p: 0.903585560903665
  z_p: 2.3764242673786615
  xy_vel_p: 3.0188151840034676
  xy_vel_i: 4.117937496901971
  xy_vel_d: 0.019666768893013463
  z_vel_p: 2.7734731188794735
  z_vel_i: 8.713537591674452
  z_vel_d: 0.00015029854851100755
  xy_vel_max: 12.0
  z_vel_max_up: 3.0
  z_vel_max_down: 1.0
  tilt_max_rad: 0.7853981633974483
  thrust_min: 0.12
  thrust_max: 1.0
  integral_limit: 2.0
attitude:
  attitude_p:
  - 5.625331861582801
  - 5.625331861582801
  - 2.8
  rate_max_radps:
  - 3.839724354387525
  - 3.839724354387525
  - 3.490658503988659
  rate_p:
  - 0.1343568657177445
  - 0.1343568657177445
  - 0.2
  rate_i:
  - 0.3567166056837584
  - 0.3567166056837584
  - 0.1
  rate_d:
  - 0.0007131424752707544
  - 0.0007131424752707544
  - 0.0
  integral_limit:
  - 0.3
  - 0.3
  - 0.3
