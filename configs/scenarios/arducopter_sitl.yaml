# ArduCopter SITL (`arducopter --model quad`, copter.parm), as the mock's ArduPilot flavour
# hosts it:
#   sitl-mock --autopilot ardupilot --config configs/scenarios/arducopter_sitl.yaml  (onboard: atc)
# The plant is SITL's quad; the onboard loop is AC_AttitudeControl at ArduCopter's defaults
# (copter.parm's yaw rate gains); the estimate is EKF3's on SITL's noiseless GPS.
#
# What the stack believes: MOT_THST_HOVER 0.39 (copter.parm), so the model's full-scale thrust
# is m g / 0.39; SITL's motors hover at 0.369 (CTUN.ThO over the square; with the expo and
# voltage scaling, 0.36 by the formulas), so the plant makes thrust_scale = 0.39 / 0.369 more.
vehicle:
  mass_kg: 3.0
  jx: 0.0229688
  jy: 0.0229688
  jz: 0.0459375
  l1_m: 0.175
  l2_m: 0.175
  yaw_moment_m: 0.016
  rotor_force_max_n: 18.865    # 4 f_max = m g / MOT_THST_HOVER
  rotor_time_constant_s: 0.0
controller: ../gains/paper.yaml   # fly's default gains (and, under --onboard sta, the inner law's)
onboard: atc                       # simulate / campaign / tune: fly's outer loop over the stack's loop
client_vehicle: ../vehicle/paper.yaml   # fly's model (configs/fly/default.yaml)
plant:
  vehicle: ../vehicle/arducopter_sitl.yaml
  thrust_scale: 1.056911            # 0.39 / 0.369
trajectory:
  kind: paper_square
  start_ned: [0.0, 0.0, -2.0]
disturbances:
  # EKF3's estimate on SITL's IMU and noiseless 5 Hz GPS is smooth (no white noise at 100 Hz)
  # and its error is not random. Over the square, the dataflash logs' XKF1 against SIM2 and SIM
  # agree whatever flew (three flights: Table II, tuned and `fly`'s default gains; fitted one
  # at a time, the offset to 0.4 mm/s and the rest within 10 %), and `smc-offboard
  # fit-estimate` fits them all at once (the horizontal keys below): a
  # velocity error that settles to (-0.018, +0.025) m/s in the heading's frame, follows each
  # corner's 90° turn with a 2.7 s time constant and is pushed by the motion (1.7 % of each
  # change of velocity along it, -1.3 % to its right; -1.3 %/s of the velocity to its right),
  # and a position error that integrates it, leaking in 0.97 s, and trails the truth by 18.5 ms
  # of velocity. That explains 91 % of the velocity error's variance; the rest is the drift
  # (σ 0.005 m/s over 2.1 s). Heading 1.58° off, ± 0.13°. The vertical keys are from an
  # earlier session's logs. `smc-offboard fit-estimate LOGS --against arducopter_sitl` tells
  # how much of other flights' error these keys explain (90-91 % for a later session's four).
  noise:
    position_m: 0.0
    velocity_mps: 0.0
    angle_rad: 0.0
    rate_radps: 0.001
    position_bias_m: [0.0, 0.0, 0.001]
    heading_bias_rad: 0.0022
    heading_offset_rad: 0.0276
    velocity_offset_frd_mps: [-0.0177, 0.0251]
    offset_tau_s: 2.68
    offset_from_acceleration_s: [0.0166, -0.0134]
    offset_from_velocity_per_s: [0.0, -0.0133]
    position_lag_s: 0.0185
    drift_mps: [0.0052, 0.0047, 0.0004]
    drift_tau_s: 0.97
    bias_tau_s: 2.1
  force_n: []
  torque_nm: []
rates: {outer_hz: 100.0, inner_hz: 250.0, plant_dt_s: 0.002, split: offboard}
seed: 1
