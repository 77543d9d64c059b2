"""The guarded approach with a ±30 % gravity error: docs/guarded_approach.png and .json.

The Kinova of 'Your own robot' goes down onto a table to a line that lies
3 mm into it, with its model's gravity scaled by 0.7, 1 and 1.3, both laws,
with the guarded approach (the default) and without it
(``approach=None``). Prints the first contact and the speed of the impact.

    python docs/make_approach_figures.py
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

import hic

HERE = Path(__file__).resolve().parent
TABLE = hic.Plane.table(0.30)
CORNER = np.array([0.55, -0.10, 0.30])
NORMAL = TABLE.normal(CORNER)


def run(law: str, gravity_scale: float, guarded: bool) -> hic.SimulationLog:
    """One run (the setup of tests/test_controller_approach.py)."""
    robot = hic.load_robot("kinova", "xyz")
    gravity = np.array(robot.model.gravity.linear) * gravity_scale
    model = hic.RobotModel(robot.model, robot.end_effector_frame, "xyz", gravity=gravity)
    start = CORNER + 0.003 * NORMAL
    end = start + np.array([0.0, 0.2, 0.0])
    line = hic.LineTrajectory(start, end, 2.0, start_time=1.7, force_normal=20.0)
    above = CORNER - 0.03 * NORMAL
    trajectory = hic.approach_then(line, above, 1.5, start_time=0.2)
    q0 = hic.solve_position_ik(robot, above, robot.neutral_configuration())
    gains = hic.ImpedanceGains(damping_force=300.0 if law == "model_based" else 250.0)
    options = {} if guarded else {"approach": None}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        controller = hic.HybridImpedanceController(
            model, TABLE, gains, law, posture=hic.NullSpacePosture(model, q0), **options
        )
        plant = hic.Plant(robot, hic.SpringEnvironment(TABLE, 1e5), q0, substeps=10)
        return hic.simulate(controller, plant, trajectory, 3.0)


def first_contact(log: hic.SimulationLog) -> tuple[float | None, float | None]:
    """(time [s], speed along n̂ just before [m/s]) of the first contact."""
    ticks = np.flatnonzero(log.in_contact)
    if not ticks.size:
        return None, None
    i = int(ticks[0])
    speed = float((log.position[i] - log.position[i - 1]) @ NORMAL) / log.control_period
    return float(log.time[i]), speed


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    rows = []
    for column, law in enumerate(("model_based", "dob")):
        for scale, color in ((0.7, "tab:blue"), (1.0, "k"), (1.3, "tab:red")):
            for guarded in (True, False):
                if not guarded and scale == 1.0:
                    continue
                log = run(law, scale, guarded)
                time, speed = first_contact(log)
                rows.append(
                    {
                        "law": law,
                        "gravity_scale": scale,
                        "guarded": guarded,
                        "first_contact_s": time,
                        "impact_speed_m_s": speed,
                        "final_force_n": float(log.force_normal[-1]),
                    }
                )
                print(rows[-1])
                style = "-" if guarded else ":"
                label = f"gravity ×{scale:g}{'' if guarded else ', no guard'}"
                depth = np.array([TABLE.signed_distance(p) for p in log.position]) * 1e3
                axes[0, column].plot(log.time, depth, style, color=color, label=label)
                axes[1, column].plot(log.time, log.force_normal, style, color=color)
        axes[0, column].set_title(f"{law}: depth into the table [mm]")
        axes[1, column].set_title(f"{law}: λ [N]")
        axes[1, column].set_xlabel("t [s]")
        axes[0, column].axhline(0.0, color="0.6", lw=0.8)
        axes[0, column].set_ylim(-20, 5)
        axes[0, column].legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(HERE / "guarded_approach.png", dpi=110)
    (HERE / "guarded_approach.json").write_text(json.dumps(rows, indent=1) + "\n")
    print("wrote docs/guarded_approach.png, docs/guarded_approach.json")


if __name__ == "__main__":
    main()
