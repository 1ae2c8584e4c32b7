import sys

from fuzzyterrain.cli.main import main

sys.exit(main())
