"""``python -m ps14``: the ``ps14`` command line."""

import sys

from ps14.cli import main

sys.exit(main())
