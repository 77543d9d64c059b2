"""``mutmut`` with the editable install's import redirect removed (run by run_mutation.py).

hic is installed editable (scikit-build-core): a finder on ``sys.meta_path``
maps ``import hic`` to the files of the working tree, ahead of ``sys.path``.
mutmut puts its ``mutants/`` copy first on ``sys.path``; with that finder in
place the tests would import the original modules and every mutant would
survive. This removes the finder, then runs mutmut's command line (its
forked test processes inherit the change).
"""

from __future__ import annotations

import sys

sys.meta_path[:] = [f for f in sys.meta_path if not type(f).__module__.startswith("_editable_")]

from mutmut.__main__ import cli  # noqa: E402

if __name__ == "__main__":
    sys.argv[0] = "mutmut"
    cli()
