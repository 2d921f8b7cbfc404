"""``python -m runtime``: the command line (see ``python -m runtime --help``)."""

import sys

from runtime.cli.main import main

sys.exit(main())
