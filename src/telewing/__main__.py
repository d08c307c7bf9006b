"""``python -m telewing ...`` runs the ``telewing`` command line."""

import sys

from .cli import main

sys.exit(main())
