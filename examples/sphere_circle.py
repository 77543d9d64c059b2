"""The Panda tracing a circle on a sphere while pressing 20 N, built from the API.

Everything ``hic run panda_sphere_circle`` does, spelt out with the public
API so that it can be pasted and changed: the robot by name, the surface,
a path (approach along the normal, then a circle of latitude at up to
0.3 m/s), gains for this arm (B_fd from a damping ratio), the null-space
posture for the 4 redundant joints (m = 3 on 7 joints), and both laws.

    python examples/sphere_circle.py                    # both laws, metrics table
    python examples/sphere_circle.py --no-rotating-frame-terms   # see λ sag
    python examples/sphere_circle.py --plot out/sphere.png --log out/sphere.npz
    python examples/sphere_circle.py --html out/sphere.html   # needs hic[viz]
"""

import argparse
import math
from pathlib import Path

import numpy as np

import hic
import hic.apps.study
import hic.control.stability

READY = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])  # [rad]


def main() -> None:
    parser = argparse.ArgumentParser(description="Panda: a circle on a sphere at 20 N.")
    parser.add_argument("--mass-scale", type=float, default=0.7, help="DOB nominal / true masses")
    parser.add_argument("--force-desired", type=float, default=20.0, help="λ_d [N]")
    parser.add_argument("--circle-duration", type=float, default=4.0, help="one turn [s]")
    parser.add_argument("--damping-ratio", type=float, default=1.0, help="ζ of the contact mode")
    parser.add_argument("--no-rotating-frame-terms", action="store_true", help="drop Ṙ terms")
    parser.add_argument("--substeps", type=int, default=50, help="plant steps per 2 ms")
    parser.add_argument("--plot", type=Path, default=None, help="a figure per law (PNG)")
    parser.add_argument("--log", type=Path, default=None, help="the log of each law")
    parser.add_argument("--html", type=Path, default=None, help="a recording per law")
    args = parser.parse_args()

    robot = hic.load_robot("panda", "xyz")  # 7 joints, position task m = 3
    sphere = hic.Sphere(center=(0.45, 0.0, 0.20), radius=0.15)  # [m]
    circle = hic.CircleTrajectory.on_sphere(
        sphere.center,
        sphere.radius,
        polar_angle=math.radians(40.0),
        duration=args.circle_duration,
        depth=0.003,  # 3 mm inside: the normal is force-controlled in contact anyway
        start_angle=math.pi,
        start_time=1.7,
        force_normal=args.force_desired,
    )
    first_contact = circle.sample(circle.start_time).position
    approach_from = first_contact - 0.04 * sphere.normal(first_contact)  # 4 cm out
    trajectory = hic.approach_then(circle, approach_from, 1.5, start_time=0.2)
    q_start = hic.solve_position_ik(robot, approach_from, READY)

    # Gains for this arm: the contact mode's inertia W_nn = 1 / (n̂ᵀ W⁻¹ n̂) ≈ 1.6 kg
    # at first contact (the paper's arm: 0.37 kg); B_fd designed at the 500 Hz rate.
    normal_inertia = hic.control.stability.effective_normal_inertia(
        robot.compute_task_dynamics(q_start, np.zeros(robot.nv)).inertia,
        sphere.normal(first_contact),
    )
    gains = hic.ImpedanceGains(
        alpha=0.8,
        damping_position=80.0,  # [N s/m]
        damping_force=hic.force_damping_for_ratio(args.damping_ratio, 0.8, 1e5, normal_inertia),
        stiffness=1600.0,  # [N/m]
    )
    duration = circle.end_time + 0.5
    cases = [
        hic.apps.study.Case("sphere-model-based", "model_based", 1.0, "perfect model, Eq. (14)"),
        hic.apps.study.Case(
            "sphere-dob", "dob", args.mass_scale, f"mass x{args.mass_scale:g}, DOB"
        ),
    ]
    results = []
    for case in cases:
        nominal = robot.with_mass_scale(case.mass_scale)  # what the controller believes
        controller = hic.HybridImpedanceController(
            nominal,
            sphere,
            gains,
            case.law,
            posture=hic.NullSpacePosture(nominal, q_start),  # keeps the elbow in place
            rotating_frame_terms=not args.no_rotating_frame_terms,
        )
        plant = hic.Plant(
            robot, hic.SpringEnvironment(sphere, 1e5), q_start, substeps=args.substeps
        )
        log = hic.simulate(controller, plant, trajectory, duration)
        sliding = (circle.start_time + 0.3, circle.end_time)  # steady window [s]
        metrics = hic.compute_metrics(
            log, steady_interval_s=sliding if sliding[0] < sliding[1] else None
        )
        results.append(hic.apps.study.CaseResult(case, metrics, log))
        for option, write in ((args.plot, hic.plot_log), (args.log, hic.save_log)):
            if option is not None:
                path = option.with_name(f"{option.stem}-{case.name}{option.suffix}")
                print(f"wrote {write(log, path)}")
        if args.html is not None:
            from hic.apps.visualization import export_html  # the viz extra

            path = args.html.with_name(f"{args.html.stem}-{case.name}.html")
            print(f"wrote {export_html(robot, sphere, log, path)}")
    print(f"B_fd = {gains.damping_force:.0f} N s/m for W_nn = {normal_inertia:.2f} kg")
    print(hic.apps.study.format_table(results))


if __name__ == "__main__":
    main()
