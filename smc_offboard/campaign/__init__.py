"""Campaigns: thousands of simulated flights over drawn vehicles, disturbances and references."""
