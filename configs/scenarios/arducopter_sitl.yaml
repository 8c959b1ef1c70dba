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
  # SITL's IMU noise is small (0.01 m/s², 0.04 °/s) and its GPS noiseless (100 ms lag, which
  # EKF3 is told of): the estimate stays close to the truth. Measured over the square with the
  # tuned gains (the dataflash log's XKF1 against SIM2 and SIM): position σ 0.017, 0.016,
  # 0.001 m, velocity σ 0.015, 0.016, 0.0004 m/s, correlation times 3-5 s; heading 1.57° off,
  # ± 0.12°. EKF3 keeps its position and velocity consistent: here the position error is the
  # velocity error integrated (the drift, leaking in 1.5 s: σ 0.019 m of it).
  noise:
    position_m: 0.001
    velocity_mps: 0.002
    angle_rad: 0.001
    rate_radps: 0.001
    position_bias_m: [0.0, 0.0, 0.001]
    heading_bias_rad: 0.002
    heading_offset_rad: 0.0274
    drift_mps: [0.015, 0.016, 0.0004]
    drift_tau_s: 1.5
    bias_tau_s: 4.0
  force_n: []
  torque_nm: []
rates: {outer_hz: 100.0, inner_hz: 250.0, plant_dt_s: 0.002, split: offboard}
seed: 1
