"""``python -m omnicert``: the same as the ``omnicert`` command."""

import sys

from omnicert.cli import main

sys.exit(main())
