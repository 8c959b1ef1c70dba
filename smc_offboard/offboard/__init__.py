"""The vehicle-facing jobs over MAVLink (SPEC §6, §8): `fly` (flight: the sequence, with
preflight, frame_gate, setpoints, metrics, report, safety, collector), its `demo` and `soak`,
and `watch` (passive inspection). Recorders are reached through the Protocols of `recorders`."""
