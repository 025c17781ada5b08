"""``python -m durer`` runs the durer command."""

import sys

from durer.cli import main

sys.exit(main())
