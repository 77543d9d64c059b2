"""A spatial arm: the UR5 (6 joints, full-pose task m = 6) pressing on a table.

The same controller class as for the planar arm drives the UR5 from
example-robot-data. The end effector moves along a line that dips 1.5 cm
below a horizontal table, presses λ_d along the table normal while it
slides, and keeps its orientation. Both laws run; the DOB's nominal model
has the masses scaled by ``--mass-scale``.

Gains are per axis of the constraint frame (t̂1, t̂2, n̂, then the three
rotational rows): with M_d = W_c the closed-loop bandwidth is √(K/W) and the
damping rate B/W, so the light wrist needs far smaller rotational gains
than the translational ones to stay stable at 500 Hz.

    python examples/ur5_press_table.py --mass-scale 0.7
"""

import argparse

import numpy as np

import hic
from hic.study import Case, CaseResult, format_table


def run(law: str, mass_scale: float, duration: float, force_desired: float) -> hic.SimulationLog:
    robot = hic.load_robot("ur5", "pose")
    q_start = np.array([0.0, -1.4, 1.6, -1.8, -1.57, 0.0])  # [rad]
    placement = robot.frame_placement(q_start)
    start = placement.translation.copy()  # [m]
    table = hic.Plane(normal=(0.0, 0.0, -1.0), offset=start[2] - 0.03)  # table 3 cm below
    end = start + np.array([0.15, 0.10, -0.045])  # 1.5 cm past the table top [m]
    gains = hic.ImpedanceGains(
        alpha=0.8,
        damping_position=(80.0, 80.0, 80.0, 0.5, 0.5, 0.5),  # [N s/m], [N m s/rad]
        damping_force=(200.0, 200.0, 200.0, 0.5, 0.5, 0.5),
        stiffness=(800.0, 800.0, 800.0, 5.0, 5.0, 5.0),  # [N/m], [N m/rad]
    )
    controller = hic.HybridImpedanceController(robot.with_mass_scale(mass_scale), table, gains, law)
    plant = hic.Plant(robot, hic.SpringEnvironment(table, stiffness=1e5), q_start)
    trajectory = hic.LineTrajectory(
        start, end, 2.0, start_time=0.2, force_normal=force_desired, rotation=placement.rotation
    )
    return hic.simulate(controller, plant, trajectory, duration)


def main() -> None:
    parser = argparse.ArgumentParser(description="UR5 pressing on a table, both laws.")
    parser.add_argument("--mass-scale", type=float, default=0.7, help="DOB nominal / true masses")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--force-desired", type=float, default=20.0, help="λ_d [N]")
    args = parser.parse_args()
    results = []
    for case in (
        Case("ur5-model-based", "model_based", 1.0, "perfect model, Eq. (14)"),
        Case("ur5-dob", "dob", args.mass_scale, f"mass x{args.mass_scale:g}, DOB Eq. (18)"),
    ):
        log = run(case.law, case.mass_scale, args.duration, args.force_desired)
        results.append(CaseResult(case, hic.compute_metrics(log), log))
    print(format_table(results))


if __name__ == "__main__":
    main()
