"""µs per ``compute(..., fast=True)`` against the bare-Pinocchio floor (no assertions).

Records closed-loop inputs in contact (the Ṙ branch included on the curved
surfaces) for each case, then times, round by round and interleaved in one
process: the floor (the fastest bare Pinocchio route for J, J̇q̇, M⁻¹ and h:
``forwardKinematics(q, v, 0)`` + ``computeJointJacobians`` +
``getFrameJacobian`` + ``getFrameClassicalAcceleration`` +
``computeMinverse`` + ``nonLinearEffects``), the fast ``compute`` of this
tree and, with ``--baseline REV``, the fast ``compute`` of the compiled-step
modules at git revision REV (loaded from ``git show`` into a private
package, so old and new run side by side on the same inputs). Each round
calls every recorded input once per variant, input by input (each call
timed alone, the order of the variants rotating by round); the table gives
the median over rounds of each round's median µs per call, ± half the
interquartile range over rounds.

    python benchmarks/bench_fast_path.py --rounds 40 --baseline aac231d
"""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import hic
from hic import scenarios as sc
from hic.laws import make_law

ROOT = Path(__file__).resolve().parents[1]
MODULES = ("_kernel", "_fast_step", "_fast_shell")


def floor(robot: hic.RobotModel) -> Callable[..., None]:
    """The bare Pinocchio calls the fast step needs (no crba, no log3)."""
    model, data, fid = robot.model, robot.model.createData(), robot.frame_id
    zero = np.zeros(robot.nv)
    lwa = pin.LOCAL_WORLD_ALIGNED

    def call(q: np.ndarray, v: np.ndarray, force: object, reference: object) -> None:
        pin.forwardKinematics(model, data, q, v, zero)
        pin.computeJointJacobians(model, data)
        pin.getFrameJacobian(model, data, fid, lwa)
        pin.getFrameClassicalAcceleration(model, data, fid, lwa)
        pin.computeMinverse(model, data, q)
        pin.nonLinearEffects(model, data, q, v)

    return call


def load_baseline(rev: str) -> tuple[Any, Any]:
    """(FastStep, compute_fast) of the compiled-step modules at git revision ``rev``."""
    name = f"hic_fast_{rev}"
    package = Path("/tmp") / "hic_bench_baseline" / name  # fixed: numba's cache survives
    package.mkdir(parents=True, exist_ok=True)
    (package / "__init__.py").write_text("")
    for module in MODULES:
        text = subprocess.run(
            ["git", "-C", str(ROOT), "show", f"{rev}:hic/{module}.py"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        for other in MODULES:
            text = text.replace(f"from hic import {other} ", f"from {name} import {other} ")
            text = text.replace(f"from hic.{other} import", f"from {name}.{other} import")
        path = package / f"{module}.py"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
    sys.path.insert(0, str(package.parent))
    step = importlib.import_module(f"{name}._fast_step")
    shell = importlib.import_module(f"{name}._fast_shell")
    return step.FastStep, shell.compute_fast


Inputs = list[tuple[np.ndarray, np.ndarray, np.ndarray, hic.TaskReference]]


def _recorder(recorded: Inputs) -> type[hic.HybridImpedanceController]:
    class Recorder(hic.HybridImpedanceController):
        def compute(self, q, v, force, reference):  # type: ignore[no-untyped-def]
            out = super().compute(q, v, force, reference)
            if out.in_contact:
                recorded.append((q.copy(), v.copy(), np.array(force, float), reference))
            return out

    return Recorder


def record_scenario(name: str, law: str, count: int) -> tuple[Callable[[], Any], Any, Inputs]:
    """A factory of fresh fast controllers, the nominal robot and in-contact inputs."""
    recorded: Inputs = []
    original = sc.HybridImpedanceController
    sc.HybridImpedanceController = _recorder(recorded)  # type: ignore[misc]
    try:
        prepared = sc.prepare_scenario(sc.SCENARIOS[name])
        case = sc.scenario_cases(prepared.scenario)[0 if law == "model_based" else 1]
        sc.run_scenario(prepared, case, substeps=10, duration_s=2.6)
    finally:
        sc.HybridImpedanceController = original  # type: ignore[misc]
    robot = prepared.robot
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    posture = (
        hic.NullSpacePosture(nominal, prepared.q_start) if robot.task_dimension < robot.nv else None
    )

    def make() -> hic.HybridImpedanceController:
        return hic.HybridImpedanceController(
            nominal,
            prepared.scenario.surface,
            prepared.gains,
            law=make_law(law),
            posture=posture,
            fast=True,
        )

    return make, nominal, recorded[:count]


def record_planar(law: str, count: int) -> tuple[Callable[[], Any], Any, Inputs]:
    """The paper's planar case (as in tests/test_fast_step.py)."""
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    recorded: Inputs = []
    controller = _recorder(recorded)(robot, plane, law=law)
    plant = hic.Plant(robot, hic.SpringEnvironment(plane, 1e4), q0, substeps=10)
    start = robot.frame_position(q0)[:2]
    trajectory = hic.LineTrajectory(start, start + np.array([-0.02, 0.1]), 1.0, force_normal=10.0)
    hic.simulate(controller, plant, trajectory, 1.0)

    def make() -> hic.HybridImpedanceController:
        return hic.HybridImpedanceController(robot, plane, law=law, fast=True)

    return make, robot, recorded[:count]


CASES = (
    ("planar 2-link", None),
    ("UR5 pose", "ur5_tilted_plane"),
    ("Panda sphere", "panda_sphere_circle"),
    ("Panda tilted plane", "panda_tilted_plane"),
)


def time_case(
    make: Callable[[], Any], robot: Any, inputs: Inputs, rounds: int, baseline: Any
) -> dict[str, np.ndarray]:
    """Per-round µs per call of each variant, interleaved round by round."""
    variants: dict[str, Callable[..., Any]] = {"floor": floor(robot)}
    new = make()
    variants["fast"] = new.compute
    if baseline is not None:
        old = make()
        old._fast = baseline[0](old)
        old._compute_fast = baseline[1]
        variants["base"] = old.compute
    for call in variants.values():  # warm up (and compile)
        for q, v, f, r in inputs[:20]:
            call(q, v, f, r)
    names = list(variants)
    times: dict[str, list[float]] = {name: [] for name in names}
    clock = time.perf_counter
    calls = [variants[name] for name in names]
    for i in range(rounds):
        shift = i % len(names)
        order = list(range(shift, len(names))) + list(range(shift))
        per_call: list[list[float]] = [[] for _ in names]
        for q, v, f, r in inputs:
            for j in order:
                call = calls[j]
                t = clock()
                call(q, v, f, r)
                per_call[j].append(clock() - t)
        for j, name in enumerate(names):
            times[name].append(1e6 * float(np.median(per_call[j])))
    return {name: np.array(x) for name, x in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=40)
    parser.add_argument("--inputs", type=int, default=400, help="recorded inputs per case")
    parser.add_argument("--baseline", help="git revision of the compiled step to compare")
    parser.add_argument("--case", action="append", help="only these cases (substring)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    baseline = load_baseline(args.baseline) if args.baseline else None

    def fmt(x: np.ndarray) -> str:
        q1, q2, q3 = np.percentile(x, [25, 50, 75])
        return f"{q2:6.2f} ±{(q3 - q1) / 2:4.2f}"

    head = f"{'case':<20}{'law':<12}{'floor µs':>14}{'fast µs':>14}{'fast/floor':>11}"
    if baseline is not None:
        head += f"{'base µs':>14}{'base/floor':>11}"
    print(head)
    for label, name in CASES:
        if args.case and not any(c.lower() in label.lower() for c in args.case):
            continue
        for law in ("model_based", "dob"):
            if name is None:
                make, robot, inputs = record_planar(law, args.inputs)
            else:
                make, robot, inputs = record_scenario(name, law, args.inputs)
            t = time_case(make, robot, inputs, args.rounds, baseline)
            f0 = np.median(t["floor"])
            row = f"{label:<20}{law:<12}{fmt(t['floor']):>14}{fmt(t['fast']):>14}"
            row += f"{np.median(t['fast']) / f0:>11.2f}"
            if baseline is not None:
                row += f"{fmt(t['base']):>14}{np.median(t['base']) / f0:>11.2f}"
            print(row, flush=True)


if __name__ == "__main__":
    main()
