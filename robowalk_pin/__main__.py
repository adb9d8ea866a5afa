"""``python -m robowalk_pin`` runs the ``robowalk`` command line."""

import sys

from .cli import main

sys.exit(main())
