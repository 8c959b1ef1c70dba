# `smc-offboard tune --config configs/tuning/se3.yaml --out configs/gains/se3_tuned.yaml`
# The geometric SE(3) controller tuned as the SMC is (configs/tuning/smc.yaml): the same
# optimizer, objective and training members (0-7 of the tuning campaign), from RotorPy's
# defaults, with 18,432 runs (popsize 9 × 8 parameters × 32 generations × 8 members) against
# the SMC's 18,600 (popsize 5 × 15 × 31 × 8). Roll shares with pitch; yaw and the limits stay
# as they start.
# The integral gains start at their floor (0.01: next to Lee 2010's none).
campaign: ../campaigns/tuning.yaml
controller: se3
members: 8
parameters:
  - {keys: [position.kx_xy], range: [0.5, 40.0], log: true}
  - {keys: [position.kx_z], range: [0.5, 60.0], log: true}
  - {keys: [position.kv_xy], range: [0.5, 20.0], log: true}
  - {keys: [position.kv_z], range: [0.5, 30.0], log: true}
  - {keys: [position.ki_xy], range: [0.01, 20.0], log: true}
  - {keys: [position.ki_z], range: [0.01, 20.0], log: true}
  - {keys: ["attitude.kr[0]", "attitude.kr[1]"], range: [20.0, 2000.0], log: true}
  - {keys: ["attitude.kw[0]", "attitude.kw[1]"], range: [2.0, 150.0], log: true}
objective:
  max_weight: 0.25
  chattering_budget_n: 0.9
  chattering_weight: 0.1
  failure_cost: 10.0
optimizer: {popsize: 9, maxiter: 31, seed: 9, recombination: 0.7, tol: 0.0}
