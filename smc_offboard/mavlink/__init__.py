"""MAVLink at the edge: framing, transports, the autopilots' conventions, the offboard client."""
