"""``python -m hic.cli``, the same as ``python -m hic`` and the ``hic`` script."""

import sys

from hic.cli import main

sys.exit(main())
