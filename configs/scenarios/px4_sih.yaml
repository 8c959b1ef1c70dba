# PX4 SITL with its SIH quadrotor (airframe 10040), as the mock's PX4 flavour hosts it:
#   sitl-mock --autopilot px4 --config configs/scenarios/px4_sih.yaml      (onboard: pid)
# The plant is SIH's airframe; the onboard loop is PX4's attitude and rate controllers at their
# defaults; the estimate errs slowly as EKF2's does on SIH. Sources: configs/vehicle/px4_sih.yaml.
#
# What the stack believes: MPC_THR_HOVER 0.5 (its default; SIH hovers at 0.49), so the model's
# full-scale thrust is m g / 0.5 and the plant makes thrust_scale = 20 N / 19.62 N more of it.
vehicle:
  mass_kg: 1.0
  jx: 0.025
  jy: 0.025
  jz: 0.030
  l1_m: 0.2
  l2_m: 0.2
  yaw_moment_m: 0.02
  rotor_force_max_n: 4.905     # 4 f_max = m g / MPC_THR_HOVER
  rotor_time_constant_s: 0.05
controller: ../gains/paper.yaml   # fly's default gains (and, under --onboard sta, the inner law's)
onboard: pid                       # simulate / campaign / tune: fly's outer loop over the stack's loop
client_vehicle: ../vehicle/paper.yaml   # fly's model (configs/fly/default.yaml)
pid:
  attitude:
    attitude_p: [6.5, 6.5, 2.8]               # MC_ROLL_P, MC_PITCH_P, MC_YAW_P
    rate_max_radps: [3.8397, 3.8397, 3.4907]  # MC_ROLLRATE_MAX 220, MC_PITCHRATE_MAX 220, MC_YAWRATE_MAX 200 deg/s
    rate_p: [0.15, 0.15, 0.2]                 # MC_*RATE_P
    rate_i: [0.2, 0.2, 0.1]                   # MC_*RATE_I
    rate_d: [0.003, 0.003, 0.0]               # MC_*RATE_D
    integral_limit: [0.3, 0.3, 0.3]           # MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM
    yaw_weight: 0.4                           # MC_YAW_WEIGHT
    gyro_cutoff_hz: 40.0                      # IMU_GYRO_CUTOFF
    dgyro_cutoff_hz: 30.0                     # IMU_DGYRO_CUTOFF
    integral_fade_radps: 6.9813               # rate_control.cpp: 400 deg/s
    mix_per_rotor: [0.70711, 0.70711, 1.0]    # control_allocator's normalized X-quad mix
plant:
  vehicle: ../vehicle/px4_sih.yaml
  thrust_scale: 1.019368                     # 20 N / 19.62 N
trajectory:
  kind: paper_square
  start_ned: [0.0, 0.0, -2.0]
disturbances:
  # SIH's gyro noise with the rotors on is σ (0.14, 0.07, 0.03) rad/s before PX4's 40 Hz
  # low-pass. EKF2's estimate wanders off SIH's truth (the ULog's vehicle_local_position
  # against vehicle_local_position_groundtruth, two flights of the square): its position by σ
  # 0.1-0.23 m, slowly and in step with its velocity (a client following it sees a smooth
  # estimate: the drift, σ 0.056 m/s integrated with a 5 s leak, σ 0.17 m); its velocity also
  # by σ 0.14-0.30 m/s horizontally and 0.08-0.12 m/s vertically more, which its position
  # does not share (the accelerometers' noise, σ 0.5, 1.7, 1.4 m/s², goes into it), with
  # correlation times of 2-8 s; its heading by −3.2° ± 1.5°.
  noise:
    position_m: 0.005
    velocity_mps: 0.02
    angle_rad: 0.003
    rate_radps: 0.09
    velocity_bias_mps: [0.25, 0.25, 0.1]
    heading_bias_rad: 0.026
    heading_offset_rad: -0.056
    drift_mps: [0.056, 0.056, 0.056]
    drift_tau_s: 5.0
    bias_tau_s: 3.0
  force_n: []
  torque_nm: []
rates: {outer_hz: 100.0, inner_hz: 250.0, plant_dt_s: 0.002, split: offboard}
# EKF2 publishes the position every 8 ms (the ULog's vehicle_local_position): at a 100 Hz
# request one LOCAL_POSITION_NED in four comes 16 ms after the one before.
estimate_period_s: 0.008
seed: 1
