# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/smc.yaml --out configs/gains/tuned.yaml
# tuning file: configs/tuning/smc.yaml
# training set: campaign configs/tuning/../campaigns/tuning.yaml, members [0, 1, 2, 3, 4, 5, 6, 7] (seeds [7000, 7001, 7002, 7003, 7004, 7005, 7006, 7007])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 5, maxiter 30, seed 9; 18600 runs in 984 s
# result: cost 0.01968; over the training members mean error 9.4 mm, worst max 54 mm, worst chattering 0.98 N, 0 failed
# tuned: gains.x.kp (+1), gains.x.k1 (+1), gains.x.k2 (+1), gains.x.ki (+1), gains.x.boundary_layer (+1), gains.z.kp, gains.z.k1, gains.z.k2, gains.z.k3, gains.z.k4, gains.roll.kp (+1), gains.roll.k1 (+1), gains.roll.k2 (+1), gains.roll.k3 (+1), gains.roll.k4 (+1)
gains:
  x:
    kp: 0.6027922890162669
    k1: 0.1204434149792704
    k2: 2.8269001079940783
    delta0: 0.1
    a: 2.0
    p: 3.0
    ki: 3.615830962387843
    surface_integral_limit: 3.0
    boundary_layer: 0.35951854891316765
  y:
    kp: 0.6027922890162669
    k1: 0.1204434149792704
    k2: 2.8269001079940783
    delta0: 0.1
    a: 2.0
    p: 3.0
    ki: 3.615830962387843
    surface_integral_limit: 3.0
    boundary_layer: 0.35951854891316765
  z:
    kp: 0.8845735426343233
    k1: 0.08228692193982164
    k2: 0.7624686519022066
    k3: 0.14874977741648113
    k4: 4.704027421024178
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
