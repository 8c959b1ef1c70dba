# The soak mix (`smc-offboard soak`): a lossy, jittery link that duplicates and reorders, with
# telemetry glitches, gusts and a weak rotor on the way; nothing that should end the flight.
# Times are seconds of flight clock (from boot in real time); they come round every repeat_s.
seed: 7
repeat_s: 100.0
uplink: {loss: 0.05, latency_ms: 10.0, jitter_ms: 5.0, duplicate: 0.01, reorder: 0.01}
downlink: {loss: 0.05, latency_ms: 10.0, jitter_ms: 5.0, duplicate: 0.01, reorder: 0.01}
faults:
  - {kind: spike_position, start_s: 30.005, duration_s: 0.01}    # one spike (one frame period,
                                                                  # between frame times)
  - {kind: nan_position, start_s: 45.0, duration_s: 0.025}       # a short burst of NaN
  - {kind: frozen_position, start_s: 60.0, duration_s: 0.025}    # a short freeze
  - {kind: gust, start_s: 75.0, duration_s: 3.0, value: [3.0, -2.0, 0.0]}
  - {kind: rotor_loss, start_s: 90.0, duration_s: 10.0, value: [2, 0.1]}
