# `smc-offboard tune --config configs/tuning/ardupilot.yaml --out configs/gains/ardupilot.yaml`
# The offboard gains for ArduPilot, tuned against the pairing `fly` flies there: fly's outer
# loop (its own 4 kg model, τ1 normalized by MOT_THST_HOVER) over ArduCopter's
# AC_AttitudeControl at its defaults, on SITL's 3 kg quad with EKF3's drift
# (configs/scenarios/arducopter_sitl.yaml). Differential evolution from the paper-model tune
# (configs/gains/tuned.yaml) on members 0-3 of ardupilot_tuning.yaml; validated on its held-out
# members (ardupilot_validation.yaml) and on circles and figure-eights (ardupilot_curves.yaml).
# ArduCopter's loop steps one vehicle at a time (about 1.3 s a member here, against 0.08 s
# batched for PX4's), so this search is smaller than px4.yaml's: 30 candidates, 4 members,
# 13 generations. Only the outer loop's gains are tuned: the attitude loop is ArduCopter's.
campaign: ../campaigns/ardupilot_tuning.yaml
start: ../gains/tuned.yaml
members: 4
parameters:
  - {keys: [gains.x.kp, gains.y.kp], range: [0.2, 8.0], log: true}
  - {keys: [gains.x.k1, gains.y.k1], range: [0.01, 2.0], log: true}
  - {keys: [gains.x.k2, gains.y.k2], range: [0.2, 10.0], log: true}
  - {keys: [gains.x.ki, gains.y.ki], range: [0.05, 8.0], log: true}
  - {keys: [gains.x.boundary_layer, gains.y.boundary_layer], range: [0.0, 0.5]}
  - {keys: [gains.z.kp], range: [0.2, 8.0], log: true}
  - {keys: [gains.z.k1], range: [0.01, 5.0], log: true}
  - {keys: [gains.z.k2], range: [0.2, 20.0], log: true}
  - {keys: [gains.z.k3], range: [0.01, 20.0], log: true}
  - {keys: [gains.z.k4], range: [0.01, 20.0], log: true}
objective:
  max_weight: 0.25            # as configs/tuning/smc.yaml
  chattering_budget_n: 0.9
  chattering_weight: 0.1
  failure_cost: 10.0
optimizer: {popsize: 3, maxiter: 12, seed: 9, recombination: 0.7, tol: 0.0}
