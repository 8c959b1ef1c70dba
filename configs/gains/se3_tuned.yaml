# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/se3.yaml --out configs/gains/se3_tuned.yaml
# tuning file: configs/tuning/se3.yaml; controller: se3
# training set: campaign configs/tuning/../campaigns/tuning.yaml, members [0, 1, 2, 3, 4, 5, 6, 7] (seeds [7000, 7001, 7002, 7003, 7004, 7005, 7006, 7007])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 9, maxiter 31, seed 9; 18432 runs in 6571 s
# result: cost 0.03178; over the training members mean error 16.8 mm, worst max 42 mm, worst chattering 1.03 N, 0 failed
# tuned: position.kx_xy, position.kx_z, position.kv_xy, position.kv_z, position.ki_xy, position.ki_z, attitude.kr[0] (+1), attitude.kw[0] (+1)
position:
  kx_xy: 4.251481840051044
  kx_z: 3.9160138428691025
  kv_xy: 2.9867164312207732
  kv_z: 2.714410604163849
  ki_xy: 4.584891274503573
  ki_z: 3.6185707411657786
  integral_limit: 2.0
  tilt_max_rad: 0.6108652381980153
  thrust_min: 0.12
  thrust_max: 1.0
attitude:
  kr:
  - 30.440652000544304
  - 30.440652000544304
  - 544.0
  kw:
  - 7.605479240607617
  - 7.605479240607617
  - 46.64
