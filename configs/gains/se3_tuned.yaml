# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/se3.yaml --out configs/gains/se3_tuned.yaml
# tuning file: configs/tuning/se3.yaml; controller: se3
# training set: campaign configs/tuning/../campaigns/tuning.yaml, members [0, 1, 2, 3, 4, 5, 6, 7] (seeds [7000, 7001, 7002, 7003, 7004, 7005, 7006, 7007])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 9, maxiter 25, seed 9; 14976 runs in 4316 s
# result: cost 0.03260; over the training members mean error 18.7 mm, worst max 39 mm, worst chattering 1.04 N, 0 failed
# tuned: position.kx_xy, position.kx_z, position.kv_xy, position.kv_z, position.ki_xy, position.ki_z, attitude.kr[0] (+1), attitude.kw[0] (+1)
position:
  kx_xy: 4.246750520301496
  kx_z: 4.1079131326497675
  kv_xy: 2.156927757088774
  kv_z: 2.111607930182418
  ki_xy: 3.281284059954987
  ki_z: 3.3677497413098005
  integral_limit: 2.0
  tilt_max_rad: 0.6108652381980153
  thrust_min: 0.12
  thrust_max: 1.0
attitude:
  kr:
  - 35.94780973049531
  - 35.94780973049531
  - 544.0
  kw:
  - 5.694979274657985
  - 5.694979274657985
  - 46.64
