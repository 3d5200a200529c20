"""``python -m mmgen`` is the ``mmgen`` command."""

import sys

from .cli import main

sys.exit(main())
