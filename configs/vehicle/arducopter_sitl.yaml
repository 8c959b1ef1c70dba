# ArduCopter SITL's built-in quad (`arducopter --model quad`, libraries/SITL/SIM_Frame.cpp,
# SIM_Motor.cpp) with Tools/autotest/default_params/copter.parm. SI units.
# SITL's quad is a plus frame with its motors 0.35 m out; here it is the X of the same
# roll/pitch authority (a differential pair at 0.35 m ≡ four rotors at 0.175 m).
mass_kg: 3.0
jx: 0.0229688                # SIM_Frame.cpp: m (d/2)² / 4, d = 0.35 m
jy: 0.0229688
jz: 0.0459375                # m (d/2)² / 2
l1_m: 0.175
l2_m: 0.175
# τz = c 0.0175 T per motor at command c, T = T_max (0.35 c + 0.65 c²): about 0.016 m of
# yaw moment per newton of a rotor's thrust change at hover (c = 0.55).
yaw_moment_m: 0.016
# With MOT_THST_EXPO 0.65 undoing the motor curve, thrust is about linear in throttle; SITL
# hovers at 0.369 (CTUN.ThO; MOT_THST_HOVER says 0.39): 4 f_max = m g / 0.369.
rotor_force_max_n: 19.94
rotor_time_constant_s: 0.0   # no lag: a slew limit only (full scale in 6.7 ms)
gravity_mps2: 9.81
drag_ns_m: 0.72              # rotor momentum drag at hover (0.18 N/(m/s) per motor)
quadratic_drag_ns2_m2: 0.1   # SITL's body drag ½ ρ areaCd v|v| (areaCd 0.174 m², 584 m), per body
                             # axis there, per NED axis here (the same when level)
angular_drag_nms: 0.0
