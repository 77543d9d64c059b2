"""The paper's study with a real force sensor: noise, bias and dropouts.

Runs the paper's 2-link path (Section 4) twice with the same seeded sensor
faults: once with the paper's bare contact test σ(λ > 0), once with hic's
default detector (tare, noise-scaled hysteresis, distance gate), and prints
what each did: ticks of false contact in free motion, contact losses, the
time of first contact and the RMS error of the *true* contact force.

    python examples/noisy_sensor.py --force-noise 0.5 --force-bias 3
    python examples/noisy_sensor.py --force-noise 2 --law dob --dropouts 5
"""

import argparse

import numpy as np

import hic
import hic.logs
import hic.sim

SURFACE = hic.Plane(normal=(5.0, 1.0, 0.0), offset=-2.0)  # φ(x) = 5x + y − 2 [m]


def run(args: argparse.Namespace, detection: hic.ContactDetection | None) -> hic.logs.RunMetrics:
    robot = hic.load_robot("planar_2link")
    nominal = robot if args.law == "model_based" else robot.with_mass_scale(args.mass_scale)
    trajectory = hic.LineTrajectory(
        [0.38, -0.03], [0.37, 0.23], duration=2.0, start_time=0.2, force_normal=20.0
    )
    q0 = hic.solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])
    controller = hic.HybridImpedanceController(
        nominal,
        SURFACE,
        hic.ImpedanceGains(alpha=0.8, damping_position=40.0, damping_force=100.0, stiffness=400.0),
        law=args.law,
        contact_detection=detection,
    )
    plant = hic.Plant(robot, hic.SpringEnvironment(SURFACE, 1e5), q0, substeps=args.substeps)
    faults = hic.sim.SensorFaults(
        force_noise=args.force_noise,  # σ per axis [N]
        force_bias=hic.sim.bias_along(SURFACE.normal(np.zeros(3)), args.force_bias, 2),  # [N]
        dropout_rate_hz=args.dropouts,  # held samples, 4 ms each
        dropout_duration_s=0.004,
        seed=args.seed,
    )
    sensor = hic.sim.FaultySensor(faults, force_dimension=2)
    log = hic.simulate(controller, plant, trajectory, args.duration, sensor)
    return hic.compute_metrics(log)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--law", choices=["model_based", "dob"], default="dob")
    parser.add_argument("--mass-scale", type=float, default=0.5, help="DOB's nominal masses")
    parser.add_argument("--force-noise", type=float, default=0.5, help="σ per axis [N]")
    parser.add_argument("--force-bias", type=float, default=3.0, help="along n̂ [N]")
    parser.add_argument("--dropouts", type=float, default=0.0, help="dropouts per second")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--substeps", type=int, default=20)
    parser.add_argument("--duration", type=float, default=3.0, help="[s]")
    args = parser.parse_args()
    print(f"sensor: σ = {args.force_noise} N, bias {args.force_bias} N along n̂, law {args.law}")
    print("| contact test | false contact [ticks] | losses | first contact [s] | RMS λ error [N] |")
    print("|---|---|---|---|---|")
    for name, detection in (
        ("paper σ(λ > 0)", hic.ContactDetection.paper()),
        ("hic default", None),
    ):
        metrics = run(args, detection)
        first = (
            "—" if metrics.first_contact_time_s is None else f"{metrics.first_contact_time_s:.3f}"
        )
        rms = (
            "—"
            if metrics.steady_force_rms_error_n is None
            else f"{metrics.steady_force_rms_error_n:.3f}"
        )
        print(
            f"| {name} | {metrics.false_contact_ticks} | {metrics.contact_losses} "
            f"| {first} | {rms} |"
        )


if __name__ == "__main__":
    main()
