"""A spatial arm pressing 20 N on a tilted plane while tracing a line (``hic run``).

The UR5 (6 joints) or the Panda (7 joints, one redundant with the full-pose
task m = 6, held by the null-space posture) approaches a plane tilted by
15° along its normal, presses λ_d = 20 N and slides 20 cm, keeping its
orientation. Both laws run: the model-based Eq. (14) on a perfect model
and the DOB Eqs. (15)-(19) on a model with the masses scaled by 0.7. The
scenario and its gains are ``ur5_tilted_plane`` / ``panda_tilted_plane`` of
:mod:`hic.scenarios`.

    python examples/tilted_plane_line.py --robot panda --json out/panda.json
    python examples/tilted_plane_line.py --meshcat           # live, prints the URL
    python examples/tilted_plane_line.py --html out/ur5.html  # offline recordings
"""

import argparse
import sys

from hic.cli import main

RUN_FLAGS = (
    "--law, --mass-scale, --no-rotating-frame-terms, --duration, --substeps, "
    "--json FILE, --plot FILE, --meshcat, --html FILE, --host (see 'hic run --help')"
)

if __name__ == "__main__":
    parser = argparse.ArgumentParser(
        description="UR5 or Panda: a line on a tilted plane at 20 N, both laws.",
        epilog=f"Every flag of 'hic run' is accepted too: {RUN_FLAGS}.",
    )
    parser.add_argument("--robot", choices=["ur5", "panda"], default="ur5", help="the arm")
    known, rest = parser.parse_known_args()
    sys.exit(main(["run", f"{known.robot}_tilted_plane", *rest]))
