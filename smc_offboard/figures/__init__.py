"""`smc-offboard figures`: every deterministic figure the documentation's tables quote.

The sections' runs (`runs`, `campaigns`) fly in-process or over the mock in lockstep, all
seeded, so each figure is bit-for-bit repeatable; they go to docs/figures.json (`store`), and
the tables (`tables`) are rendered from that file into the pages that hold their
`<!-- figures:NAME begin/end -->` markers (`command`). Tests fly samples of the same runs
against the file and check the pages against it. Speed is the bench's (`bench.py`), not here.
"""
