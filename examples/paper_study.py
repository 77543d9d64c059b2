"""The paper's Section 4 study of the 2-link arm (same as ``hic paper``).

Runs the three cases (perfect model with Eq. (14); nominal masses x0.5 with
the DOB law Eq. (18); the same model error with Eq. (14)), prints the
metrics table, and optionally writes JSON and the panels of Figs. 5 and 6.

    python examples/paper_study.py --plot out/paper.png --json out/paper.json
    python examples/paper_study.py --law dob --mass-scale 1.5

Every flag of ``hic paper --help`` is accepted.
"""

import sys

from hic.cli import main

if __name__ == "__main__":
    sys.exit(main(["paper", *sys.argv[1:]]))
