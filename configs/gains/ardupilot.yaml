# Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:
#   smc-offboard tune --config configs/tuning/ardupilot.yaml --out configs/gains/ardupilot.yaml
# tuning file: configs/tuning/ardupilot.yaml; controller: smc
# training set: campaign configs/tuning/../campaigns/ardupilot_tuning.yaml, members [0, 1, 2, 3] (seeds [9500, 9501, 9502, 9503])
# objective: mean over members of mean error + 0.25 × max error + 0.1 m/N × (chattering − 0.9 N)⁺; failure 10 m
# optimizer: popsize 3, maxiter 12, seed 9; 1560 runs in 4090 s
# result: cost 0.04251; over the training members mean error 27.6 mm, worst max 65 mm, worst chattering 0.89 N, 0 failed
# tuned: gains.x.kp (+1), gains.x.k1 (+1), gains.x.k2 (+1), gains.x.ki (+1), gains.x.boundary_layer (+1), gains.z.kp, gains.z.k1, gains.z.k2, gains.z.k3, gains.z.k4
gains:
  x:
    kp: 3.15365757532181
    k1: 0.9815489903642708
    k2: 2.208135390243329
    delta0: 0.1
    a: 2.0
    p: 3.0
    ki: 7.796111535143356
    surface_integral_limit: 3.0
    boundary_layer: 0.27574360838544826
  y:
    kp: 3.15365757532181
    k1: 0.9815489903642708
    k2: 2.208135390243329
    delta0: 0.1
    a: 2.0
    p: 3.0
    ki: 7.796111535143356
    surface_integral_limit: 3.0
    boundary_layer: 0.27574360838544826
  z:
    kp: 0.5809252936271567
    k1: 0.7213896757613192
    k2: 1.3827028784716069
    k3: 1.2480675316519154
    k4: 7.175175373894548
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
