"""Telemetry to Rerun (live or recorded) and the paper's figures as PNG: the visual edge."""
