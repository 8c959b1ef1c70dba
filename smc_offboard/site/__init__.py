"""The documentation site's generated parts: the blocks between markers in README.md and
docs/**/*.md, the CLI and configuration references, and their generator
(`python -m smc_offboard.site`)."""
