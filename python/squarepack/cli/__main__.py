"""`python -m squarepack.cli`, the same as the `squarepack` command."""

import sys

from . import main

# The guard keeps a process that imports this module (a spawned worker of `batch --jobs`)
# from running the command again.
if __name__ == "__main__":
    sys.exit(main())
