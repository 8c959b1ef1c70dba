# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/px4.yaml --out configs/gains/px4.yaml
# tuning file: configs/tuning/px4.yaml; controller: smc
# training set: campaign configs/tuning/../campaigns/px4_tuning.yaml, members [0, 1, 2, 3, 4, 5, 6, 7] (seeds [9000, 9001, 9002, 9003, 9004, 9005, 9006, 9007])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 5, maxiter 24, seed 9; 10000 runs in 1180 s
# result: cost 0.49637; over the training members mean error 329.7 mm, worst max 670 mm, worst chattering 1.19 N, 0 failed
# tuned: gains.x.kp (+1), gains.x.k1 (+1), gains.x.k2 (+1), gains.x.ki (+1), gains.x.boundary_layer (+1), gains.z.kp, gains.z.k1, gains.z.k2, gains.z.k3, gains.z.k4
gains:
  x:
    kp: 0.9411049204059041
    k1: 0.019087998741556346
    k2: 0.5558422785649082
    delta0: 0.1
    a: 2.0
    p: 3.0
    ki: 7.272224946400508
    surface_integral_limit: 3.0
    boundary_layer: 0.41974727365275144
  y:
    kp: 0.9411049204059041
    k1: 0.019087998741556346
    k2: 0.5558422785649082
    delta0: 0.1
    a: 2.0
    p: 3.0
    ki: 7.272224946400508
    surface_integral_limit: 3.0
    boundary_layer: 0.41974727365275144
  z:
    kp: 3.7582877417809155
    k1: 0.1856593426507708
    k2: 0.3205208238882017
    k3: 0.49659486920198626
    k4: 8.918925651814767
    integral_form: moreno_osorio
    integral_limit: 50.0
    ki: 0.0
    surface_integral_limit: 3.0
  roll:
    kp: 8.648490458050759
    k1: 0.01939207913620831
    k2: 6.667223265532777
    k3: 4.570528042317349
    k4: 3.893576442383178
    integral_form: moreno_osorio
    integral_limit: 50.0
    ki: 0.0
    surface_integral_limit: 3.0
  pitch:
    kp: 8.648490458050759
    k1: 0.01939207913620831
    k2: 6.667223265532777
    k3: 4.570528042317349
    k4: 3.893576442383178
    integral_form: moreno_osorio
    integral_limit: 50.0
    ki: 0.0
    surface_integral_limit: 3.0
  yaw:
    kp: 5.0
    k1: 1.0
    k2: 5.0
    k3: 5.0
    k4: 5.0
    integral_form: moreno_osorio
    integral_limit: 50.0
    ki: 0.0
    surface_integral_limit: 3.0
limits:
  tilt_max_rad: 0.6108652
  thrust_min_n: 2.0
  thrust_hat_floor_n: 1.0
  envelope_tilt_rad: 1.3089969
thrust_delay_s: 0.006
