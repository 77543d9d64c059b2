"""A spatial arm pressing 20 N on a tilted plane while tracing a line, from the public API.

The UR5 (6 joints) or the Panda (7 joints, one redundant with the full-pose
task m = 6, held by the null-space posture) approaches a plane tilted by
15° along its normal, presses λ_d = 20 N and slides 20 cm, keeping its
orientation. Both laws run: the model-based Eq. (14) on a perfect model
and the DOB Eqs. (15)-(19) on a model with the masses scaled by 0.7. The
scenario and its gains (B_fd designed in discrete time over the contact
inertias met along the path) are ``ur5_tilted_plane`` /
``panda_tilted_plane``; ``hic run`` runs them with every option as a flag.

    python examples/tilted_plane_line.py --robot panda --plot out/panda.png
    python examples/tilted_plane_line.py --law dob --log out/ur5.npz
"""

import argparse
from pathlib import Path

import hic
import hic.apps.scenarios
import hic.apps.study


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", choices=["ur5", "panda"], default="ur5", help="the arm")
    parser.add_argument("--law", choices=["model_based", "dob"], default=None, help="one law")
    parser.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    parser.add_argument("--substeps", type=int, default=None, help="plant steps per 2 ms")
    parser.add_argument("--plot", type=Path, default=None, help="a figure per case (PNG)")
    parser.add_argument("--log", type=Path, default=None, help="the log of each case")
    args = parser.parse_args()

    scenario = hic.apps.scenarios.get_scenario(f"{args.robot}_tilted_plane")
    prepared = hic.apps.scenarios.prepare_scenario(
        scenario
    )  # checks reach and gains before any run
    cases = [c for c in hic.apps.scenarios.scenario_cases(scenario) if args.law in (None, c.law)]
    print(
        f"B_fd = {prepared.gains.damping_force:.0f} N s/m (W_nn = {prepared.normal_inertia:.2f} kg)"
    )
    results = [
        hic.apps.scenarios.run_scenario(
            prepared, case, substeps=args.substeps, duration_s=args.duration
        )
        for case in cases
    ]
    print(hic.apps.study.format_table(results))
    for result in results:
        slug = result.case.name.replace("/", "-")
        if args.plot is not None:
            path = args.plot.with_name(f"{args.plot.stem}-{slug}{args.plot.suffix}")
            limits = prepared.robot.effort_limit
            print(f"wrote {hic.plot_log(result.log, path, effort_limit=limits, title=slug)}")
        if args.log is not None:
            path = args.log.with_name(f"{args.log.stem}-{slug}{args.log.suffix}")
            print(f"wrote {hic.save_log(result.log, path)}")


if __name__ == "__main__":
    main()
