"""Regenerate the figures and result files of the README (docs/).

    python docs/make_figures.py            # everything (a few minutes)
    python docs/make_figures.py --only panda_sphere_circle

Writes, for the paper's study, ``paper_study.json`` and ``paper_study.png``
(Figs. 5 and 6); for each scenario of ``hic run``, ``<name>.json`` (both
laws), ``<name>.png`` (a screenshot of the DOB run mid-path, from its HTML
recording in headless Chromium) and ``<name>_plot.png`` (the panels). Needs
the ``dev`` extra and Chromium (``apt-get install chromium chromium-driver``).
"""

import argparse
import json
import tempfile
from pathlib import Path

from hic.apps.cli import main as hic_main
from hic.apps.scenarios import SCENARIOS, prepare_scenario, run_scenario, scenario_cases
from hic.apps.study import format_table
from hic.apps.visualization import export_html, screenshot_html

DOCS = Path(__file__).resolve().parent


def scenario_figures(name: str) -> None:
    scenario = SCENARIOS[name]
    prepared = prepare_scenario(scenario)
    results = [run_scenario(prepared, case) for case in scenario_cases(scenario)]
    print(format_table(results))
    payload = {"cases": [result.to_dict() for result in results]}
    (DOCS / f"{name}.json").write_text(json.dumps(payload, indent=2) + "\n")
    from hic.apps.plotting import plot_study

    plot_study(results, DOCS / f"{name}_plot.png", prepared.robot.effort_limit.tolist())
    start, end = prepared.steady_interval_s
    with tempfile.TemporaryDirectory() as scratch:
        html = export_html(
            prepared.robot, scenario.surface, results[1].log, Path(scratch) / "r.html"
        )
        screenshot_html(
            html, DOCS / f"{name}.png", time_s=0.5 * (start + end), width=960, height=640
        )
    print(f"wrote docs/{name}.json, docs/{name}.png, docs/{name}_plot.png")


def paper_figures() -> None:
    hic_main(
        ["paper", "--json", str(DOCS / "paper_study.json"), "--plot", str(DOCS / "paper_study.png")]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=["paper", *SCENARIOS], default=None)
    args = parser.parse_args()
    if args.only in (None, "paper"):
        paper_figures()
    for name in SCENARIOS:
        if args.only in (None, name):
            scenario_figures(name)


if __name__ == "__main__":
    main()
