"""`python -m smc_offboard.site`: rewrite (or `--check`) the pages' generated blocks."""

import sys

from smc_offboard.site.generate import main

sys.exit(main())
