"""``python -m vsi``: the command line of :mod:`vsi.cli`."""

import sys

from .cli import main

sys.exit(main())
