"""`python -m cosim.cli ...`: the `cosim` command without its console script."""

import sys

from cosim.cli import main

sys.exit(main())
