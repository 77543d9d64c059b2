"""``python -m hic.apps.cli``, the same as ``python -m hic`` and the ``hic`` script."""

import sys

from hic.apps.cli import main

sys.exit(main())
