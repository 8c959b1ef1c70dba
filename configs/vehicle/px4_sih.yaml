# PX4 SITL's SIH quadrotor (airframe 10040 sihsim_quadx, simulator_sih defaults: sih_params.c;
# forces and torques: sih.cpp generate_force_and_torques). SI units.
mass_kg: 1.0                 # SIH_MASS
jx: 0.025                    # SIH_IXX
jy: 0.025                    # SIH_IYY
jz: 0.030                    # SIH_IZZ
l1_m: 0.2                    # SIH_L_PITCH: pitch torque L_PITCH T_MAX (±u0 ∓ u1 ± u2 ∓ u3)
l2_m: 0.2                    # SIH_L_ROLL
yaw_moment_m: 0.02           # SIH_Q_MAX / SIH_T_MAX = 0.1 N m / 5 N
rotor_force_max_n: 5.0       # SIH_T_MAX: thrust linear in the motor output, 5 u N per rotor
rotor_time_constant_s: 0.05  # SIH_T_TAU
gravity_mps2: 9.81
drag_ns_m: 1.0               # SIH_KDV: F = −KDV v (NED)
angular_drag_nms: 0.025      # SIH_KDW: M = −KDW ω (body)
