"""Your own robot: the Kinova Gen2 arm of example-robot-data pressing 20 N on a table.

A walk-through for an arm that is not one of hic's scenarios (README, "Your
own robot"):

1. load the robot and choose its end-effector frame (a wrong name raises
   ``FrameNotFound``, whose message lists the frames);
2. build the table (``hic.Plane.table``: the material below z = height) and
   a straight line on it, after an approach along the normal;
3. design the gains: the contact inertia W_nn = 1 / (n̂ᵀ W⁻¹ n̂) along the
   line (``hic.control.stability.effective_normal_inertia``), B_fd for a damping ratio in
   discrete time over that range (``hic.control.stability.design_force_damping``), checked
   with ``hic.control.stability.contact_stability``;
4. run it (``hic.simulate``), plot it (``hic.plot_log``) and record it
   (``hic.save_log``); ``--hand-written-loop`` runs the same loop by hand
   with a ``hic.LogRecorder``, as on hardware.

    python examples/your_own_robot.py --out out/kinova
    python examples/your_own_robot.py --law model_based --mass-scale 1 --duration 2
"""

import argparse
from pathlib import Path

import numpy as np

import hic
import hic.control.stability

TABLE_HEIGHT = 0.30  # [m]
LINE = (np.array([0.55, -0.10, TABLE_HEIGHT]), np.array([0.55, 0.10, TABLE_HEIGHT]))  # [m]
DEPTH = 0.003  # the desired path lies this far into the table [m]
FORCE = 20.0  # λ_d [N]
STIFFNESS = 1.0e5  # the table's k_e [N/m]
PERIOD = 1.0 / 500.0  # control period T [s]
# ζ of the contact mode: the DOB's Q-filter lag caps it at 0.44 here at 500 Hz
# (hic.control.stability.design_force_damping warns and returns its best if asked for more).
DAMPING_RATIO = {"model_based": 1.0, "dob": 0.4}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out/your_own_robot"), help="directory")
    parser.add_argument("--duration", type=float, default=4.5, help="simulated time [s]")
    parser.add_argument("--law", choices=["model_based", "dob"], default="dob")
    parser.add_argument("--mass-scale", type=float, default=0.8, help="model / true masses")
    parser.add_argument("--substeps", type=int, default=20, help="plant steps per period")
    parser.add_argument("--hand-written-loop", action="store_true", help="LogRecorder loop")
    args = parser.parse_args()

    # 1. The robot (j2s6s200: 6 joints), and the frame that touches the table.
    robot = hic.load_robot("kinova", "xyz", end_effector_frame="j2s6s200_end_effector")
    model = robot.with_mass_scale(args.mass_scale)  # what the controller believes

    # 2. The table (n̂ = −z points into it) and the path: 3 cm above the line's
    # start, down in 1.5 s, then 20 cm along y in 2 s, pressing λ_d.
    table = hic.Plane.table(TABLE_HEIGHT)
    normal = table.normal(LINE[0])  # (0, 0, −1)
    start, end = (point + DEPTH * normal for point in LINE)
    line = hic.LineTrajectory(start, end, 2.0, start_time=1.7, force_normal=FORCE)
    above = LINE[0] - 0.03 * normal
    trajectory = hic.approach_then(line, above, 1.5, start_time=0.2)
    guess = robot.neutral_configuration()  # selects the IK branch [rad]
    q_start = hic.solve_position_ik(robot, above, guess)

    # 3. Gains. W_nn along the line sets B_fd (hic.control.stability); K_d and B_pd
    # give the tangential rows W ë + B ė + K e = 0 a bandwidth of √(K/W).
    inertias: list[float] = []
    q = q_start
    for s in np.linspace(0.0, 1.0, 5):
        q = hic.solve_position_ik(robot, (1.0 - s) * LINE[0] + s * LINE[1], q)
        inertia = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
        inertias.append(hic.control.stability.effective_normal_inertia(inertia, normal))
    span = (min(inertias), max(inertias))
    design = hic.control.stability.design_force_damping(
        DAMPING_RATIO[args.law],
        0.8,
        STIFFNESS,
        span,
        PERIOD,
        law=args.law,
        nominal_inertia_ratio=args.mass_scale,
    )
    gains = hic.ImpedanceGains(
        alpha=0.8, damping_position=80.0, damping_force=design.damping_force, stiffness=1600.0
    )
    for w_nn in span:
        loop = hic.control.stability.ContactLoop(
            PERIOD,
            STIFFNESS,
            gains.alpha,
            design.damping_force,
            w_nn,
            law=args.law,
            nominal_inertia_ratio=args.mass_scale,
        )
        verdict = hic.control.stability.contact_stability(loop)
        print(
            f"W_nn = {w_nn:.2f} kg: B_fd = {design.damping_force:.0f} N s/m is "
            f"{'stable' if verdict.stable else 'UNSTABLE'} (ρ = {verdict.spectral_radius:.3f})"
        )
    controller = hic.HybridImpedanceController(
        model,
        table,
        gains,
        args.law,
        control_period=PERIOD,
        posture=hic.NullSpacePosture(model, q_start),  # 6 joints, m = 3: 3 redundant
        environment_stiffness=STIFFNESS,  # warns at first contact if unstable
    )
    plant = hic.Plant(
        robot,
        hic.SpringEnvironment(table, STIFFNESS),
        q_start,
        control_period=PERIOD,
        substeps=args.substeps,
    )

    # 4. Run, plot, record.
    if args.hand_written_loop:
        recorder = hic.LogRecorder(controller)
        for _ in range(round(args.duration / PERIOD)):
            state = plant.state  # on hardware: the encoders and the force sensor
            reference = trajectory.sample(state.time)
            output = controller.compute(state.q, state.v, state.contact_force, reference)
            recorder.append(state.time, reference, output, state.contact_force)
            plant.step(output.tau)  # on hardware: send output.tau [N m]
        log = recorder.log()
    else:
        log = hic.simulate(controller, plant, trajectory, args.duration)
    metrics = hic.compute_metrics(log)
    png = hic.plot_log(log, args.out / "kinova_table.png", effort_limit=robot.effort_limit)
    saved = hic.save_log(log, args.out / "kinova_table.npz")
    print(
        f"W_nn {span[0]:.2f}–{span[1]:.2f} kg: B_fd {design.damping_force:.0f} N s/m, "
        f"worst ζ {design.damping_ratio:.2f}"
    )
    print(
        f"first contact {metrics.first_contact_time_s} s, contact losses "
        f"{metrics.contact_losses}, final λ {log.force_normal[-1]:.2f} N (λ_d {FORCE:g} N)"
    )
    print(f"wrote {png} and {saved}")


if __name__ == "__main__":
    main()
