"""``python -m fuzzyterrain``: the command line, as the ``fuzzyterrain`` script."""

import sys

from fuzzyterrain.cli.main import main

sys.exit(main())
