"""``python -m swimoc.atlas run|info|plot|assemble ...`` (works without the main CLI)."""

import sys

from swimoc.atlas.cli import main

sys.exit(main())
