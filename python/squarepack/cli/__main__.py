"""`python -m squarepack.cli`, the same as the `squarepack` command."""

import sys

from . import main

sys.exit(main())
