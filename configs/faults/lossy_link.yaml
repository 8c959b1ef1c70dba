# A bad radio link: a fifth of the packets lost each way, 20 ms ± 10 ms each way.
# `sitl-mock --faults configs/faults/lossy_link.yaml`; fly with link.latency_s: 0.04 (the round trip).
seed: 1
uplink: {loss: 0.2, latency_ms: 20.0, jitter_ms: 10.0}
downlink: {loss: 0.2, latency_ms: 20.0, jitter_ms: 10.0}
