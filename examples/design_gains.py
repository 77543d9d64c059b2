"""Gains for a new arm: design B_fd with hic.control.stability, check it, then run it.

The Kinova Gen2 (j2s6s200) from example-robot-data presses 20 N on a table
top at z = 0.34 m (n̂ = −z). The script

1. finds the contact mode's inertia W_nn = 1 / (n̂ᵀ W⁻¹ n̂) at the contact pose
   (hic.control.stability.effective_normal_inertia), for a range of walls k_e;
2. designs B_fd for a damping ratio ζ in discrete time at the control period
   (hic.force_damping_for_ratio, worst case over the k_e range) and prints the
   analysis of that gain and of the continuous-time formula 2ζ√(α k_e W_nn)
   (hic.control.stability.contact_stability);
3. runs both laws with the designed gain and reports the contact.

    python examples/design_gains.py
    python examples/design_gains.py --stiffness 3e4 3e5 --damping-ratio 0.7 --control-rate 1000
"""

import argparse
import math

import numpy as np

import hic
import hic.control.stability

CONTACT = np.array([0.64, 0.0, 0.34])  # on the table top [m]
TABLE = hic.Plane(normal=(0.0, 0.0, -1.0), offset=CONTACT[2])  # φ = 0.34 − z > 0 below


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--stiffness",
        type=float,
        nargs=2,
        default=(5e4, 2e5),
        metavar=("LO", "HI"),
        help="k_e range [N/m]",
    )
    parser.add_argument("--damping-ratio", type=float, default=1.0)
    parser.add_argument("--alpha", type=float, default=0.8)
    parser.add_argument("--control-rate", type=float, default=500.0, help="[Hz]")
    parser.add_argument("--duration", type=float, default=1.0, help="[s]")
    args = parser.parse_args()
    period = 1.0 / args.control_rate
    low, high = args.stiffness

    robot = hic.load_robot("kinova", "xyz", end_effector_frame="j2s6s200_end_effector")
    start = CONTACT + np.array([0.0, 0.0, 0.01])  # 1 cm above the table
    q_start = hic.solve_position_ik(robot, start, robot.neutral_configuration())
    q_contact = hic.solve_position_ik(robot, CONTACT, q_start)
    normal = TABLE.normal(CONTACT)
    inertia = robot.compute_task_dynamics(q_contact, np.zeros(robot.nv)).inertia
    normal_inertia = hic.control.stability.effective_normal_inertia(inertia, normal)  # [kg]
    print(f"W_nn = {normal_inertia:.3f} kg (n̂ᵀ W n̂ = {normal @ inertia @ normal:.3f} kg)")

    print("| law | B_fd [N s/m] | worst ζ at T | margin | continuous 2ζ√(α k_e W_nn) |")
    print("|---|---|---|---|---|")
    designs = {}
    for law in ("model_based", "dob"):
        design = hic.control.stability.design_force_damping(
            args.damping_ratio, args.alpha, (low, high), normal_inertia, period, law=law
        )
        designs[law] = design.damping_force
        continuous = 2 * args.damping_ratio * math.sqrt(args.alpha * high * normal_inertia)
        verdict = hic.control.stability.contact_stability(
            hic.control.stability.ContactLoop(
                period, high, args.alpha, continuous, normal_inertia, law=law
            )
        )
        print(
            f"| {law} | {design.damping_force:.1f} | {design.damping_ratio:.3f} "
            f"| {design.margin:.3f} | {continuous:.1f}: "
            f"{'stable' if verdict.stable else 'UNSTABLE'} (ρ = {verdict.spectral_radius:.2f}) |"
        )

    print("| law | k_e [N/m] | contact losses | steady force error [N] |")
    print("|---|---|---|---|")
    for law, damping in designs.items():
        for stiffness in (low, high):
            controller = hic.HybridImpedanceController(
                robot,
                TABLE,
                hic.ImpedanceGains(alpha=args.alpha, damping_force=damping),
                law,
                control_period=period,
                posture=hic.NullSpacePosture(robot, q_start),
                environment_stiffness=(low, high),  # warns at first contact if unstable
            )
            plant = hic.Plant(
                robot,
                hic.SpringEnvironment(TABLE, stiffness),
                q_start,
                control_period=period,
                substeps=20,
            )
            path = hic.LineTrajectory(start, CONTACT + 0.002 * normal, 0.3, force_normal=20.0)
            metrics = hic.compute_metrics(hic.simulate(controller, plant, path, args.duration))
            error = metrics.steady_force_error_n
            print(
                f"| {law} | {stiffness:g} | {metrics.contact_losses} "
                f"| {'—' if error is None else f'{error:.3f}'} |"
            )


if __name__ == "__main__":
    main()
