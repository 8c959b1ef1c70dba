# The paper scenario with unmodelled dynamics: the plant is 20 % heavier and has 30 % more
# inertia than the controller's model.
vehicle: ../vehicle/paper.yaml       # the controller's model
controller: ../gains/paper.yaml
plant:
  vehicle: ../vehicle/paper.yaml     # the simulated vehicle (may differ from the model)
  mass_scale: 1.2
  inertia_scale: 1.3
trajectory:
  kind: paper_square
  start_ned: [0.0, 0.0, -2.0]        # m, hover point
  side_m: 4.0                        # m
  hover_s: 5.0                       # s
  side_s: 10.0                       # s per side, rest-to-rest quintic
  yaw_turn_s: 2.0                    # s, yaw quintic at each side's start
  final_hover_s: 5.0                 # s
disturbances:
  noise: {position_m: 0.01, velocity_mps: 0.01, angle_rad: 0.002, rate_radps: 0.005}
  force_n:                           # N, NED: [0.5 sin 0.5t, 0.5 cos 0.3t, 0.3 sin 0.7t]
    - {axis: x, amplitude: 0.5, omega_radps: 0.5}
    - {axis: y, amplitude: 0.5, omega_radps: 0.3, phase_rad: 1.5707963267948966}
    - {axis: z, amplitude: 0.3, omega_radps: 0.7}
  torque_nm: []
rates: {outer_hz: 100.0, inner_hz: 250.0, plant_dt_s: 0.002}
metrics: {start_s: 5.0, chattering_start_s: 5.0, chattering_end_s: 45.0, moving_average_s: 0.5}
seed: 1
duration_s: 0.0                      # 0 = the trajectory's 50 s
max_position_error_m: 20.0
