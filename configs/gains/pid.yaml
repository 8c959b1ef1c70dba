# The PX4-style baseline (`controller_type: pid`): PX4's default gains, which are in
# acceleration / normalized-torque units and so carry over to the paper vehicle unchanged
# (mc_pos_control, mc_att_control, mc_rate_control). A scenario takes them as `pid:`.
position:
  xy_p: 0.95            # 1/s     MPC_XY_P
  z_p: 1.0              # 1/s     MPC_Z_P
  xy_vel_p: 1.8         # 1/s     MPC_XY_VEL_P_ACC
  xy_vel_i: 0.4         # 1/s^2   MPC_XY_VEL_I_ACC
  xy_vel_d: 0.2         # 1       MPC_XY_VEL_D_ACC
  z_vel_p: 4.0          # 1/s     MPC_Z_VEL_P_ACC
  z_vel_i: 2.0          # 1/s^2   MPC_Z_VEL_I_ACC
  z_vel_d: 0.0          # 1       MPC_Z_VEL_D_ACC
  xy_vel_max: 12.0      # m/s     MPC_XY_VEL_MAX
  z_vel_max_up: 3.0     # m/s     MPC_Z_VEL_MAX_UP
  z_vel_max_down: 1.0   # m/s     MPC_Z_VEL_MAX_DN
  tilt_max_rad: 0.7853982  # rad  MPC_TILTMAX_AIR (45 deg)
  thrust_min: 0.12      # of T_max MPC_THR_MIN
  thrust_max: 1.0       # of T_max MPC_THR_MAX
  integral_limit: 2.0   # m/s^2   velocity integrator clamp (anti-windup)
attitude:
  attitude_p: [6.5, 6.5, 2.8]               # 1/s  MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  rate_max_radps: [3.8397, 3.8397, 3.4907]  # rad/s MC_ROLLRATE_MAX 220, MC_PITCHRATE_MAX 220, MC_YAWRATE_MAX 200 deg/s
  rate_p: [0.15, 0.15, 0.2]                 # MC_ROLLRATE_P, MC_PITCHRATE_P, MC_YAWRATE_P
  rate_i: [0.2, 0.2, 0.1]                   # MC_*RATE_I
  rate_d: [0.003, 0.003, 0.0]               # MC_*RATE_D
  integral_limit: [0.3, 0.3, 0.3]           # MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM
