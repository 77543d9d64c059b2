"""A table registered only roughly: the constraint frame estimated online from force and motion.

The Kinova Gen2 of "Your own robot" slides 20 cm along a table it believes
is at z = 0.30 m and flat. The real table is 12 mm lower and tilted 6°, with
Coulomb friction μ = 0.3, and the force sensor has σ = 0.5 N of noise. The
path is planned on the prior (3 mm into it), as a user would.

- ``hic.EstimatedSurface(prior, 10°, 2 cm, anchor=...)`` (default here): the
  guarded approach goes on to the real table, and the controller learns its
  normal from the force orthogonal to the slip while it slides.
- ``--prior-as-exact``: the same controller given the prior as a plain
  ``hic.Plane``: it presses 6° off the true normal.
- ``--known``: given the real table, and the path planned on it: the baseline.

Prints the normal the controller used against the true one, the force
error and the contact losses, and the plane ``fit_surface_from_log`` finds
in the log afterwards. Estimated, the normal is within 0.7° while it slides
and the force within 1.8 N (model-based; 0.4 N with ``--known``): the rest
is the path's, planned on the prior, which crosses the real table at about
1 cm/s, and the force row damps that desired normal speed (B_fd ṙ_d of
Eq. (12)).

    python examples/rough_surface.py
    python examples/rough_surface.py --prior-as-exact --law dob
"""

from __future__ import annotations

import argparse
import math
import warnings

import numpy as np

import hic
from hic.logs.surface_fit import fit_surface_from_log
from hic.logs.surface_metrics import surface_metrics
from hic.sim.sensing import FaultySensor, SensorFaults

CORNER = np.array([0.55, -0.10, 0.30])
"""Where the table was registered: the prior passes through it."""


def true_table(tilt_deg: float, drop_m: float) -> hic.Plane:
    """The real table: ``drop_m`` below the corner, tilted ``tilt_deg`` about x."""
    tilt = math.radians(tilt_deg)
    up = np.array([0.0, -math.sin(tilt), math.cos(tilt)])
    return hic.Plane.from_point_normal(CORNER - np.array([0.0, 0.0, drop_m]), up)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--law", choices=["model_based", "dob"], default="model_based")
    parser.add_argument("--prior-as-exact", action="store_true", help="give the prior as a Plane")
    parser.add_argument("--known", action="store_true", help="give the real table (the baseline)")
    parser.add_argument("--tilt", type=float, default=6.0, help="the real table's tilt [deg]")
    parser.add_argument("--drop", type=float, default=0.012, help="how much lower it is [m]")
    args = parser.parse_args()

    robot = hic.load_robot("kinova", "xyz")
    prior = hic.Plane.table(float(CORNER[2]))
    table = true_table(args.tilt, args.drop)
    surface: hic.Surface = prior
    if args.known:
        surface = table
    elif not args.prior_as_exact:
        surface = hic.EstimatedSurface(prior, 10.0, 0.02, anchor=CORNER)
    # The path, planned on what the user knows: 3 mm into it, after an approach
    # from 3 cm above (the real table only with --known).
    planned = table if args.known else prior
    corner = CORNER - planned.signed_distance(CORNER) * planned.normal(CORNER)
    start = corner + 0.003 * planned.normal(corner)
    along = np.array([0.0, 0.2, 0.0])
    along = along - float(along @ planned.normal(corner)) * planned.normal(corner)
    line = hic.LineTrajectory(start, start + along, 2.5, start_time=2.2, force_normal=20.0)
    above = corner - 0.03 * planned.normal(corner)
    trajectory = hic.approach_then(line, above, 1.5, start_time=0.2)
    q0 = hic.solve_position_ik(robot, above, robot.neutral_configuration())
    gains = hic.ImpedanceGains(damping_force=300.0 if args.law == "model_based" else 250.0)
    noise = 0.5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hic.exceptions.RedundancyWarning)
        controller = hic.HybridImpedanceController(
            robot,
            surface,
            gains,
            args.law,
            posture=hic.NullSpacePosture(robot, q0),
            # Inside the band of plausible tables the tare cannot run: state the noise.
            contact_detection=hic.ContactDetection(noise_std=noise),
        )
    plant = hic.Plant(robot, hic.SpringEnvironment(table, 1e5, friction=0.3), q0, substeps=10)
    sensor = FaultySensor(SensorFaults(force_noise=noise, seed=1), 3, controller.control_period)
    log = hic.simulate(controller, plant, trajectory, 5.2, sensor)

    window = (line.start_time + 0.5, line.end_time)
    metrics = hic.compute_metrics(log, steady_interval_s=window)
    measured = surface_metrics(log, table, window)
    print(f"the controller was given {surface!r}")
    print(f"the real table: {table!r}")
    for time in (1.0, 2.0, 2.4, 2.8, 3.5, 4.5):
        row = round(time / log.control_period)
        print(
            f"t = {time:.1f} s: normal error {measured.normal_error_deg[row]:5.2f} deg, "
            f"λ = {log.force_normal_true[row]:5.1f} N"
        )
    print(
        f"sliding window {window[0]:.1f}-{window[1]:.1f} s: force error "
        f"{metrics.steady_force_error_n:.2f} N, contact losses {metrics.contact_losses}, "
        f"normal error at most {measured.normal_error_after_deg:.2f} deg"
    )
    fitted = fit_surface_from_log(log)
    tilt = math.degrees(math.acos(min(1.0, float(fitted.unit_normal @ table.unit_normal))))
    print(
        f"fit_surface_from_log: the table's normal within {tilt:.2f} deg, the corner "
        f"{table.signed_distance(CORNER) * 1e3:+.1f} mm from the real one and "
        f"{fitted.signed_distance(CORNER) * 1e3:+.1f} mm from the fit"
    )


if __name__ == "__main__":
    main()
