"""``python -m swimoc`` runs the command-line interface."""

import sys

from swimoc.cli import main

sys.exit(main())
