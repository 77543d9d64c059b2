"""Plant substep µs against bare Pinocchio (no assertions; prints medians and spread).

For the paper's 2-link arm (on its plane 5x + y − 2 = 0) and the Panda (on a
table), in contact (pressed 0.2 mm in, λ = 20 N, held there by τ = g + Jᵀ f so
that it stays in) and in free space (10 cm off), interleaved round by round
in one process:

* ``aba``: bare ``pin.aba`` at the same state;
* ``floor``: ``aba`` plus the contact kinematics a stage needs,
  ``computeJointJacobians(q)`` (the forward kinematics) + ``updateFramePlacement``
  + ``getFrameJacobian`` (free space: ``forwardKinematics`` + ``updateFramePlacement``);
* ``euler``: one semi-implicit Euler substep of :class:`hic.Plant`
  (``Plant.step`` at 100 substeps, divided by 100);
* ``rk4 stage``: one RK4 stage of the default plant, compiled
  (``hic._core.PlantRk4``, C++: :mod:`hic.sim.compiled_rk4`; ``Plant.step`` at
  25 RK4 steps, divided by 100 evaluations); ``rk4 step`` is four of them;
* ``numpy stage``: the same with ``backend="python"`` (the NumPy reference).

``Plant.step``'s once-per-period work (input check, divergence check, the
``PlantState``) is included, spread over the substeps. Then the paper's 3-s
case (ideal model, model-based law): wall time of ``simulate`` with each
integrator at its default substeps.

    python benchmarks/bench_plant.py [--rounds 15]
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import time
from collections.abc import Callable, Iterator

import numpy as np
import pinocchio as pin

import hic
from hic.apps.study import PAPER_SURFACE, StudyConfig, paper_cases, run_case
from hic.model.loading import load_robot
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment


def _placed(robot, surface, point, depth, guess):
    """q with the end effector ``depth`` into ``surface`` at ``point`` (depth < 0: outside)."""
    target = np.asarray(point, dtype=float) + depth * surface.normal(np.asarray(point, float))
    axes = robot.task_axes.translation_dimension
    return hic.solve_position_ik(robot, target[:axes], np.asarray(guess, dtype=float))


def _holding_torque(robot, environment, q):
    """τ = g(q) + Jᵀ f: the arm pressed into the wall stays there."""
    model, data = robot.model, robot.model.createData()
    gravity = pin.computeGeneralizedGravity(model, data, q)
    position = robot.frame_position(q)
    _, force = environment.contact_force(position)
    jacobian = pin.computeFrameJacobian(model, data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)
    return gravity + jacobian[:3].T @ force


@contextlib.contextmanager
def _timed_plant(compiled: bool | None) -> Iterator[list[float]]:
    """Within the block, plants are built with ``compiled`` and ``Plant.step`` is timed."""
    spent = [0.0]
    original_init, original_step = hic.Plant.__init__, hic.Plant.step

    def init(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        kwargs.setdefault("compiled", compiled)
        original_init(self, *args, **kwargs)

    def step(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        start = time.perf_counter()
        try:
            return original_step(self, *args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - start

    hic.Plant.__init__, hic.Plant.step = init, step  # type: ignore[method-assign]
    try:
        yield spent
    finally:
        hic.Plant.__init__, hic.Plant.step = original_init, original_step  # type: ignore[method-assign]


def _cases():
    planar = load_robot("planar_2link")
    panda = load_robot("panda", "xyz")
    table = Plane.table(0.3)
    return [
        ("planar 2-link", planar, PAPER_SURFACE, (0.35, 0.25, 0.0), (0.0, 1.5)),
        ("panda 7-dof", panda, table, (0.5, 0.0, 0.3), (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8)),
    ]


def _timers(robot, surface, point, guess, in_contact: bool) -> dict[str, Callable[[], float]]:
    environment = SpringEnvironment(surface, 1e5)
    depth = 20.0 / 1e5 if in_contact else -0.1
    q = _placed(robot, surface, point, depth, guess)
    v = np.zeros(robot.nv)
    tau = _holding_torque(robot, environment, q)
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id
    aligned = pin.LOCAL_WORLD_ALIGNED
    euler = hic.Plant(robot, environment, q, substeps=100, integrator="euler", check_start=False)
    rk4 = hic.Plant(robot, environment, q, substeps=25, integrator="rk4", check_start=False)
    numpy_rk4 = hic.Plant(
        robot, environment, q, substeps=25, integrator="rk4", check_start=False, backend="python"
    )
    if in_contact:
        assert rk4.state.force_normal > 0.0
    reps = 200

    def timed(call: Callable[[], object], per: int) -> Callable[[], float]:
        def run() -> float:
            start = time.perf_counter()
            call()
            return (time.perf_counter() - start) / per * 1e6

        return run

    def bare() -> None:
        for _ in range(reps):
            pin.aba(model, data, q, v, tau)

    def floor() -> None:
        for _ in range(reps):
            if in_contact:
                pin.computeJointJacobians(model, data, q)
                pin.updateFramePlacement(model, data, frame)
                pin.getFrameJacobian(model, data, frame, aligned)
            else:
                pin.forwardKinematics(model, data, q)
                pin.updateFramePlacement(model, data, frame)
            pin.aba(model, data, q, v, tau)

    def step_euler() -> None:
        euler.step(tau)

    def step_rk4() -> None:
        rk4.step(tau)

    def step_numpy() -> None:
        numpy_rk4.step(tau)

    return {
        "aba": timed(bare, reps),
        "floor": timed(floor, reps),
        "euler substep": timed(step_euler, 100),
        "rk4 stage": timed(step_rk4, 100),
        "numpy stage": timed(step_numpy, 100),
    }


def _interleaved(timers: dict[str, Callable[[], float]], rounds: int) -> dict[str, list[float]]:
    samples: dict[str, list[float]] = {name: [] for name in timers}
    for timer in timers.values():  # warm up
        timer()
    for _ in range(rounds):
        for name, timer in timers.items():
            samples[name].append(timer())
    return samples


def _spread(values: list[float]) -> str:
    median = statistics.median(values)
    low, high = np.percentile(values, [10, 90])
    return f"{median:6.2f} [{low:5.2f}-{high:5.2f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--no-run", action="store_true", help="skip the 3-s paper case")
    args = parser.parse_args()
    print("µs per evaluation: median [10-90 %] over rounds, interleaved")
    header = f"{'robot':<15}{'state':<9}"
    names = ["aba", "floor", "euler substep", "rk4 stage", "numpy stage"]
    print(header + "".join(f"{n:>21}" for n in names) + f"{'stage/floor':>13}{'rk4 step':>10}")
    for label, robot, surface, point, guess in _cases():
        for in_contact in (True, False):
            samples = _interleaved(_timers(robot, surface, point, guess, in_contact), args.rounds)
            medians = {n: statistics.median(samples[n]) for n in names}
            print(
                f"{label:<15}{'contact' if in_contact else 'free':<9}"
                + "".join(f"{_spread(samples[n]):>21}" for n in names)
                + f"{medians['rk4 stage'] / medians['floor']:>13.2f}"
                + f"{4 * medians['rk4 stage']:>10.2f}"
            )
    if args.no_run:
        return
    case = paper_cases()[0]
    run_case(StudyConfig(duration_s=0.1), case)  # warm up
    print("\nthe paper's 3-s case (ideal model, model-based), wall time of one run [s]:")
    for label, integrator, compiled in (
        ("euler, 100 substeps", "euler", None),
        ("rk4, 4 steps, numpy", "rk4", False),
        ("rk4, 4 steps, compiled", "rk4", None),
    ):
        times, plant_times = [], []
        for _ in range(3):
            with _timed_plant(compiled) as spent:
                start = time.perf_counter()
                run_case(StudyConfig(integrator=integrator), case)
                times.append(time.perf_counter() - start)
            plant_times.append(spent[0])
        print(
            f"  {label:<24} run {statistics.median(times):.3f} s "
            f"(min {min(times):.3f}, max {max(times):.3f}), "
            f"of it plant.step {statistics.median(plant_times):.3f} s"
        )


if __name__ == "__main__":
    main()
