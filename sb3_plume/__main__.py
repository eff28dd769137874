"""``python -m sb3_plume`` runs the command line."""

import sys

from sb3_plume.cli.main import main

sys.exit(main())
