"""The offboard job: fly a mission with the outer sliding-mode loop over MAVLink (SPEC §6, §8)."""
