"""``python -m hic`` runs the ``hic`` command line."""

import sys

from hic.apps.cli import main

sys.exit(main())
