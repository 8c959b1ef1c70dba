# The tuner's starting point (`configs/tuning/smc.yaml`): the paper's structure with the
# remedies of its Section V switched on, gains set by hand, not tuned.
# - X, Y: integral sliding surface S = ė + Kp e + Ki ∫e (Ki 0.5), Kp = K2 = 2;
# - Z, φ, θ, ψ: the Moreno–Osorio STA integral ϖ̇ = −K3 sign(S) − K4 S (SPEC §5), which holds
#   a constant disturbance where the paper's leak −K4 ϖ cannot;
# - θ takes φ's gains (the paper's 0.1 / 1 / 1 / 1 leave pitch a 1 rad/s loop).
gains:
  x:     {kp: 2.0, k1: 0.1, k2: 2.0, delta0: 0.1, a: 2.0, p: 3.0, ki: 0.5, surface_integral_limit: 3.0, boundary_layer: 0.0}
  y:     {kp: 2.0, k1: 0.1, k2: 2.0, delta0: 0.1, a: 2.0, p: 3.0, ki: 0.5, surface_integral_limit: 3.0, boundary_layer: 0.0}
  z:     {kp: 1.0, k1: 2.0, k2: 2.0, k3: 2.0, k4: 2.0, integral_form: moreno_osorio}
  roll:  {kp: 5.0, k1: 1.5, k2: 7.5, k3: 7.5, k4: 7.5, integral_form: moreno_osorio}
  pitch: {kp: 5.0, k1: 1.5, k2: 7.5, k3: 7.5, k4: 7.5, integral_form: moreno_osorio}
  yaw:   {kp: 5.0, k1: 1.0, k2: 5.0, k3: 5.0, k4: 5.0, integral_form: moreno_osorio}
limits:
  tilt_max_rad: 0.6108652
  thrust_min_n: 2.0
  thrust_hat_floor_n: 1.0
  envelope_tilt_rad: 1.3089969
thrust_delay_s: 0.006
