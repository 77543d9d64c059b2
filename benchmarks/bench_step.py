"""Print the cost of one control step and one plant substep (no assertions).

Compares ``HybridImpedanceController.compute`` with the bare Pinocchio calls
it needs (``computeAllTerms``, frame placement, Jacobian, drift, Cholesky
M⁻¹), for the planar arm and example-robot-data arms; the last rows add what
the spatial scenarios use: a sphere (the Ṙ terms) and the null-space posture.

    python benchmarks/bench_step.py --repeat 2000
"""

import argparse
import timeit
import warnings
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import hic


def bare_pinocchio(robot: hic.RobotModel, q: np.ndarray, v: np.ndarray) -> Callable[[], None]:
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id

    def call() -> None:
        pin.computeAllTerms(model, data, q, v)
        pin.updateFramePlacement(model, data, frame)
        pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        pin.cholesky.decompose(model, data)
        pin.cholesky.computeMinv(model, data)

    return call


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2000, help="calls per measurement")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    warnings.simplefilter("ignore", hic.RedundancyWarning)  # the Panda with m = 3 < nv
    print(f"{'robot':<26}{'law':<13}{'bare pin [us]':>14}{'step [us]':>11}{'ratio':>7}")
    cases = (
        ("planar_2link", "xy", False),
        ("ur5", "pose", False),
        ("panda", "xyz", False),
        ("panda", "xyz", True),
    )
    for name, axes, curved in cases:
        robot = hic.load_robot(name, axes)
        q = pin.randomConfiguration(robot.model)
        v = rng.uniform(-0.5, 0.5, robot.nv)
        k = robot.task_axes.translation_dimension
        m = robot.task_dimension
        if curved:
            surface: hic.Surface = hic.Sphere((0.45, 0.0, 0.2), 0.15)
            posture = hic.NullSpacePosture(robot, q)
            label = f"{name} sphere+posture"
        else:
            surface = hic.Plane((0.0, 0.0, -1.0) if k == 3 else (5.0, 1.0, 0.0), -5.0)
            posture = None
            label = name
        reference = hic.TaskReference(
            position=robot.frame_position(q)[:k],
            velocity=np.full(m, 0.1),
            acceleration=np.zeros(m),
            force_normal=20.0,
            rotation=robot.frame_placement(q).rotation if m == 6 else None,
        )
        bare = min(timeit.repeat(bare_pinocchio(robot, q, v), number=args.repeat, repeat=5))
        for law in ("model_based", "dob"):
            controller = hic.HybridImpedanceController(
                robot, surface, law=law, effort_limit=np.inf, posture=posture
            )
            force = np.zeros(k)

            def step(controller=controller, force=force, reference=reference, q=q, v=v) -> None:
                controller.compute(q, v, force, reference)

            full = min(timeit.repeat(step, number=args.repeat, repeat=5))
            print(
                f"{label:<26}{law:<13}{1e6 * bare / args.repeat:>14.2f}"
                f"{1e6 * full / args.repeat:>11.2f}{full / bare:>7.1f}"
            )
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    plant = hic.Plant(robot, hic.SpringEnvironment(plane), q0, substeps=100)
    tau = np.zeros(2)
    period = min(timeit.repeat(lambda: plant.step(tau), number=50, repeat=5)) / 50
    print(f"plant: {1e6 * period / plant.substeps:.2f} us per substep (planar arm, in contact)")


if __name__ == "__main__":
    main()
