"""The vehicle-facing jobs over MAVLink (SPEC §6, §8): `fly` (`run`: one flight built, opened, flown
and closed; `flight`: the sequence, with preflight, frame_gate, setpoints, metrics, report,
safety, collector), its `demo` (the mock as a process: `mock_process`) and `soak`, and `watch`
(passive inspection). Recorders are reached through the Protocols of `recorders`."""
