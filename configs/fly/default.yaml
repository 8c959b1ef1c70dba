# `smc-offboard fly` defaults: the paper vehicle, per-autopilot gains, PX4/ArduPilot link timing, the
# SPEC §7 square as the mission, flown from the ground.
vehicle: ../vehicle/paper.yaml       # the controller's model (T_max = 4 f_max unless hover_thrust)
controller: ../gains/paper.yaml      # Table II: flown where autopilot_gains names no file
autopilot_gains:                     # the SMC's gains per autopilot, unless --gains FILE|NAME
  px4: ../gains/px4.yaml             # tuned over PX4's own attitude loop (configs/tuning/px4.yaml)
  ardupilot: ../gains/ardupilot.yaml # over ArduCopter's (configs/tuning/ardupilot.yaml)
link:
  sysid: 245
  compid: 191                        # MAV_COMP_ID_ONBOARD_COMPUTER
  heartbeat_timeout_s: 10.0
  telemetry_hz: 100.0                # LOCAL_POSITION_NED and ATTITUDE requested at this rate
  min_telemetry_hz: 50.0
  rate_check_s: 1.0
  estimator_timeout_s: 60.0
  stale_timeout_s: 0.2
  invalid_limit: 5
  glitch_gate_m: 1.0                 # position/velocity jumps beyond these are glitches
  glitch_gate_mps: 2.0
  glitch_accel_mps2: 20.0
  latency_s: 0.0                     # round-trip link latency to predict across (e.g. 0.04)
  command_timeout_s: 1.0
  command_retries: 3
  arm_timeout_s: 30.0                # a freshly booted SITL refuses to arm for a few seconds
  mode_timeout_s: 3.0
  prestream_s: 1.0
  land_timeout_s: 60.0
geofence: {radius_m: 30.0, max_altitude_m: 15.0}
mission:
  kind: paper_square
  start_ned: [0.0, 0.0, -2.0]
takeoff_s: 5.0
descend_s: 5.0
land_height_m: 0.3
hover_thrust: 0.0                    # e.g. 0.45 on a real vehicle: T_max = m g / hover_thrust
idle_thrust: 0.05
ardupilot_mode: GUIDED_NOGPS
interrupt_action: hold
failsafe_action: hold
