# The paper's gains (Table II) and Kp = diag(1, 1, 1, 5, 5, 5); SPEC §5.
gains:
  x:     {kp: 1.0, k1: 0.1, k2: 0.5, delta0: 0.1, a: 2.0, p: 3.0}   # ERL, eq. 14
  y:     {kp: 1.0, k1: 0.1, k2: 0.5, delta0: 0.1, a: 2.0, p: 3.0}
  z:     {kp: 1.0, k1: 2.0, k2: 2.0, k3: 2.0, k4: 2.0, integral_form: leak}  # STA, eq. 14-15
  roll:  {kp: 5.0, k1: 1.5, k2: 7.5, k3: 7.5, k4: 7.5, integral_form: leak}
  pitch: {kp: 5.0, k1: 0.1, k2: 1.0, k3: 1.0, k4: 1.0, integral_form: leak}
  yaw:   {kp: 5.0, k1: 1.0, k2: 5.0, k3: 5.0, k4: 5.0, integral_form: leak}
limits:
  tilt_max_rad: 0.6108652     # rad (35 deg), clip of phi*, theta*
  thrust_min_n: 2.0           # N, tau1 <= -thrust_min_n
  thrust_hat_floor_n: 1.0     # N, |tau1_hat| below this uses -m g
  envelope_tilt_rad: 1.3089969  # rad (75 deg), the laws refuse beyond
thrust_delay_s: 0.006         # s, L of tau1_hat(t) = tau1(t - L)
