"""Embed the controller in your own loop: the 2-link arm pressing a plane.

This is the loop a user writes around ``HybridImpedanceController.compute``:
read the joint state and the force sensor, sample the desired motion, apply
the torque. Here the "robot" is hic's simulated plant; on hardware, replace
``plant.state`` and ``plant.step`` by your drivers.

    python examples/custom_loop.py --law dob --mass-scale 0.5
    python examples/custom_loop.py --meshcat      # watch it: Viewer.display in the loop
    python examples/custom_loop.py --html out/loop.html

With ``--meshcat`` the loop also draws every 15th state with
``hic.apps.visualization.Viewer.display`` (the arm, Σ^c and the force arrow);
``hic.simulate`` does this for you with ``on_tick=viewer.on_tick``. A
``hic.LogRecorder`` turns the loop's steps into a log, for the metrics and
for ``--html`` (``export_html``).
"""

import argparse

import numpy as np

import hic


def main() -> None:
    parser = argparse.ArgumentParser(description="Hybrid impedance control in a hand-written loop.")
    parser.add_argument("--law", choices=["model_based", "dob"], default="dob")
    parser.add_argument("--mass-scale", type=float, default=0.5, help="nominal / true masses")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--force-desired", type=float, default=20.0, help="λ_d [N]")
    parser.add_argument("--meshcat", action="store_true", help="draw the loop in the browser")
    parser.add_argument("--html", default=None, metavar="FILE", help="record the run to HTML")
    args = parser.parse_args()

    true_robot = hic.load_robot("planar_2link")  # the arm the plant simulates
    model = true_robot.with_mass_scale(args.mass_scale)  # what the controller believes
    surface = hic.Plane(normal=(5.0, 1.0, 0.0), offset=-2.0)  # φ = 5x + y − 2 [m]
    controller = hic.HybridImpedanceController(
        model,
        surface,
        hic.ImpedanceGains(alpha=0.8, damping_position=40.0, damping_force=100.0, stiffness=400.0),
        law=args.law,  # "model_based" (Eq. 14) or "dob" (Eqs. 15-19)
        control_period=1.0 / 500.0,  # [s]
    )  # runs the compiled step (controller.backend == "native"): the readable one's torques

    start, end = np.array([0.38, -0.03]), np.array([0.37, 0.23])  # [m]
    trajectory = hic.LineTrajectory(
        start, end, 2.0, start_time=0.2, force_normal=args.force_desired
    )
    q0 = hic.solve_position_ik(true_robot, start, q_initial=[0.0, 1.5])
    plant = hic.Plant(true_robot, hic.SpringEnvironment(surface, stiffness=1e5), q0)

    viewer = None
    if args.meshcat:
        from hic.apps.visualization import Viewer  # needs the viz extra

        viewer = Viewer(true_robot, surface)  # prints its URL; binds 127.0.0.1
        viewer.show_path([start, end])

    recorder = hic.LogRecorder(controller)
    for tick in range(round(args.duration * 500)):
        state = plant.state  # on hardware: encoders and the force sensor
        reference = trajectory.sample(state.time)
        force = state.contact_force[:2]
        output = controller.compute(state.q, state.v, force, reference)
        recorder.append(state.time, reference, output, force)
        plant.step(output.tau)  # on hardware: send output.tau [N m]
        if viewer is not None and tick % 15 == 0:
            viewer.display(
                state.q, rotation=output.rotation, force=force, in_contact=output.in_contact
            )
    if viewer is not None:
        viewer.close()
    log = recorder.log()
    if args.html is not None:
        from hic.apps.visualization import export_html

        print(f"wrote {export_html(true_robot, surface, log, args.html)}")

    metrics = hic.compute_metrics(log)
    print(f"first contact at {metrics.first_contact_time_s} s")
    print(f"contact force {output.force_normal:.3f} N (desired {args.force_desired} N)")
    normal = output.rotation[controller.normal_row]  # n̂, a row of R (Eq. 5)
    tangential = output.error_world - (output.error_world @ normal) * normal
    print(f"tangential error {1e3 * np.linalg.norm(tangential):.3f} mm, tau {output.tau} N m")


if __name__ == "__main__":
    main()
