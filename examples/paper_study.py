"""The paper's Section 4 study of the 2-link arm, from the public API.

Runs the three cases (perfect model with Eq. (14); nominal masses x0.5 with
the DOB law Eq. (18); the same model error with Eq. (14)), prints the
metrics table, and optionally writes JSON, the logs and a figure per case.
``hic paper`` does the same with every parameter as a flag.

    python examples/paper_study.py --plot out/paper.png --json out/paper.json
    python examples/paper_study.py --law dob --mass-scale 1.5 --log out/dob.npz
"""

import argparse
import json
from pathlib import Path

import hic
import hic.apps.study


def _with_case(path: Path, name: str, many: bool) -> Path:
    return path.with_name(f"{path.stem}-{name}{path.suffix}") if many else path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--law", choices=["model_based", "dob"], default=None, help="one case")
    parser.add_argument("--mass-scale", type=float, default=0.5, help="nominal / true masses")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--move-duration", type=float, default=2.0, help="along the line [s]")
    parser.add_argument("--substeps", type=int, default=100, help="plant steps per 2 ms")
    parser.add_argument("--json", type=Path, default=None, help="metrics as JSON")
    parser.add_argument("--plot", type=Path, default=None, help="a figure per case (PNG)")
    parser.add_argument("--log", type=Path, default=None, help="the log of each case (.npz/.csv)")
    args = parser.parse_args()

    config = hic.apps.study.StudyConfig(  # the paper's parameters unless given
        mass_scale=args.mass_scale,
        duration_s=args.duration,
        move_duration_s=args.move_duration,
        substeps=args.substeps,
    )
    if args.law is None:
        cases = hic.apps.study.paper_cases(args.mass_scale)
    else:
        cases = [
            hic.apps.study.single_case(args.law, args.mass_scale if args.law == "dob" else 1.0)
        ]
    results = [hic.apps.study.run_case(config, case) for case in cases]
    print(hic.apps.study.format_table(results))
    many = len(results) > 1
    limits = hic.load_robot("planar_2link").effort_limit  # [N m]
    for result in results:
        name = result.case.name
        if args.plot is not None:
            path = hic.plot_log(
                result.log, _with_case(args.plot, name, many), effort_limit=limits, title=name
            )
            print(f"wrote {path}")
        if args.log is not None:
            print(f"wrote {hic.save_log(result.log, _with_case(args.log, name, many))}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        payload = {"cases": [result.to_dict() for result in results]}
        args.json.write_text(json.dumps(payload, indent=2) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
