# `smc-offboard tune --config configs/tuning/px4.yaml --out configs/gains/px4.yaml`
# The offboard gains for PX4, tuned against the pairing `fly` flies there: fly's outer loop
# (its own 4 kg model, τ1 normalized by MPC_THR_HOVER) over PX4's attitude and rate
# controllers at their defaults, on SIH's 1 kg airframe with EKF2's slow estimate errors and
# PX4's 8 ms estimate grid (configs/scenarios/px4_sih.yaml). Differential evolution from the
# paper-model tune (configs/gains/tuned.yaml) on members 0-7 of px4_tuning.yaml; validated on
# its held-out members (px4_validation.yaml) and on circles and figure-eights (px4_curves.yaml).
# Only the outer loop's gains are tuned: on PX4 the attitude loop is PX4's, not the STA.
campaign: ../campaigns/px4_tuning.yaml
start: ../gains/tuned.yaml
members: 8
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
optimizer: {popsize: 5, maxiter: 24, seed: 9, recombination: 0.7, tol: 0.0}
