# The paper scenario (SPEC §7) flown with the tuned gains (configs/gains/tuned.yaml): for
# `simulate --config` and for the mock's onboard attitude loop (`sitl-mock --config`).
vehicle: ../vehicle/paper.yaml
controller: ../gains/tuned.yaml
plant: {vehicle: ../vehicle/paper.yaml}
trajectory: {kind: paper_square, start_ned: [0.0, 0.0, -2.0]}
disturbances:
  noise: {position_m: 0.01, velocity_mps: 0.01, angle_rad: 0.002, rate_radps: 0.005}
  force_n:
    - {axis: x, amplitude: 0.5, omega_radps: 0.5}
    - {axis: y, amplitude: 0.5, omega_radps: 0.3, phase_rad: 1.5707963267948966}
    - {axis: z, amplitude: 0.3, omega_radps: 0.7}
seed: 1
