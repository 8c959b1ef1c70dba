"""The commands of `smc-offboard`, one module each: its parser (`register`) and its `run`.

Every command module provides `register(sub)`, which adds its subparser with `func=run`, and
`run(args) -> int`, the exit code. `smc_offboard.cli` assembles them; the option builders both
command lines share are in `options`.
"""
