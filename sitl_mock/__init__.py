"""A MAVLink autopilot in pure Python that hosts the quadrotor plant (see the README)."""
