# The paper's quadrotor (Paiva et al., Table I; SPEC §2). SI units.
mass_kg: 4.0                 # kg, m
jx: 0.111132                 # kg m^2
jy: 0.13282                  # kg m^2
jz: 0.249039                 # kg m^2
l1_m: 0.2                    # m, rotor x offset (pitch arm)
l2_m: 0.2                    # m, rotor y offset (roll arm)
yaw_moment_m: 1.0            # m, yaw moment coefficient c of the mixer T (the paper's T has c = 1)
rotor_force_max_n: 19.62     # N, f_max per rotor: thrust-to-weight 2 (2 m g / 4)
rotor_time_constant_s: 0.02  # s, first-order rotor lag (SPEC §7: 20 ms)
gravity_mps2: 9.81           # m/s^2
