# `smc-offboard tune --config configs/tuning/smc.yaml --out configs/gains/tuned.yaml`
# Differential evolution over the SMC's gains, from configs/gains/integral_start.yaml, on
# members 0-7 of the tuning campaign (the square under ±20 % mass, ±30 % inertia, wind ≤ 5 N
# and the paper's disturbances). X shares its gains with Y and roll with pitch (a symmetric
# vehicle up to the inertia); yaw, N(S)'s δ0/a/p and the limits stay as they start.
campaign: ../campaigns/tuning.yaml
members: 8
parameters:
  - {keys: [gains.x.kp, gains.y.kp], range: [0.5, 8.0], log: true}
  - {keys: [gains.x.k1, gains.y.k1], range: [0.01, 2.0], log: true}
  - {keys: [gains.x.k2, gains.y.k2], range: [0.2, 10.0], log: true}
  - {keys: [gains.x.ki, gains.y.ki], range: [0.05, 5.0], log: true}
  - {keys: [gains.x.boundary_layer, gains.y.boundary_layer], range: [0.0, 0.5]}
  - {keys: [gains.z.kp], range: [0.5, 8.0], log: true}
  - {keys: [gains.z.k1], range: [0.01, 5.0], log: true}
  - {keys: [gains.z.k2], range: [0.2, 20.0], log: true}
  - {keys: [gains.z.k3], range: [0.01, 20.0], log: true}
  - {keys: [gains.z.k4], range: [0.01, 20.0], log: true}
  - {keys: [gains.roll.kp, gains.pitch.kp], range: [1.0, 20.0], log: true}
  - {keys: [gains.roll.k1, gains.pitch.k1], range: [0.01, 5.0], log: true}
  - {keys: [gains.roll.k2, gains.pitch.k2], range: [0.5, 30.0], log: true}
  - {keys: [gains.roll.k3, gains.pitch.k3], range: [0.1, 30.0], log: true}
  - {keys: [gains.roll.k4, gains.pitch.k4], range: [0.1, 30.0], log: true}
objective:
  max_weight: 0.25            # cost = mean error + 0.25 × max error (m) ...
  chattering_budget_n: 0.9    # ... + 0.1 m per N of chattering above 0.9 N
  chattering_weight: 0.1
  failure_cost: 10.0          # m, a member that diverges, is refused or saturates
optimizer: {popsize: 5, maxiter: 30, seed: 9, recombination: 0.7, tol: 0.0}
