# `smc-offboard tune --config configs/tuning/pid.yaml --out configs/gains/pid_tuned.yaml`
# The PX4-style PID cascade tuned as the SMC is (configs/tuning/smc.yaml): the same optimizer,
# objective and training members (0-7 of the tuning campaign), from PX4's defaults, with
# 18,432 runs (popsize 6 × 12 parameters × 32 generations × 8 members) against the SMC's
# 18,600 (popsize 5 × 15 × 31 × 8). X shares with Y and roll with pitch; yaw and the limits
# stay at PX4's defaults.
campaign: ../campaigns/tuning.yaml
controller: pid
members: 8
parameters:
  - {keys: [position.xy_p], range: [0.2, 5.0], log: true}
  - {keys: [position.z_p], range: [0.2, 5.0], log: true}
  - {keys: [position.xy_vel_p], range: [0.3, 10.0], log: true}
  - {keys: [position.xy_vel_i], range: [0.02, 5.0], log: true}
  - {keys: [position.xy_vel_d], range: [0.01, 2.0], log: true}
  - {keys: [position.z_vel_p], range: [0.5, 20.0], log: true}
  - {keys: [position.z_vel_i], range: [0.1, 10.0], log: true}
  - {keys: [position.z_vel_d], range: [0.0, 1.0]}
  - {keys: ["attitude.attitude_p[0]", "attitude.attitude_p[1]"], range: [2.0, 20.0], log: true}
  - {keys: ["attitude.rate_p[0]", "attitude.rate_p[1]"], range: [0.03, 0.6], log: true}
  - {keys: ["attitude.rate_i[0]", "attitude.rate_i[1]"], range: [0.02, 1.0], log: true}
  - {keys: ["attitude.rate_d[0]", "attitude.rate_d[1]"], range: [0.0003, 0.02], log: true}
objective:
  max_weight: 0.25
  chattering_budget_n: 0.9
  chattering_weight: 0.1
  failure_cost: 10.0
optimizer: {popsize: 6, maxiter: 31, seed: 9, recombination: 0.7, tol: 0.0}
