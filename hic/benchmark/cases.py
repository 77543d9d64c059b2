"""The closed loops that ``hic bench`` measures: the paper's cases, the scenarios, a large arm.

Each :class:`BenchCase` runs its real closed loop through the public API
(:func:`hic.study.run_case`, :func:`hic.scenarios.run_scenario` or
:func:`hic.simulate`) and builds, for the timings, a fresh controller
constructed exactly as that run constructs its own (same nominal model,
gains, law, posture and options), with or without ``fast=True``. The replay
of the recorded inputs checks that the copy is faithful: its torques must
equal the run's (:mod:`hic.benchmark.recording`).

Besides the paper's three cases and every scenario of ``hic run`` (both
laws), :data:`LARGE_ARM_CASE` is the Baxter of example-robot-data (nv = 19:
the head, both arms and their grippers; the task is the left gripper's
position, m = 3, the other 16 joints held by the null-space posture)
pressing 20 N on a horizontal plane while sliding 10 cm: the large robot of
the growth table.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hic.controller import HybridImpedanceController
from hic.environment import SpringEnvironment
from hic.exceptions import InvalidInput
from hic.gains import ImpedanceGains, ObserverParams
from hic.kinematics import solve_position_ik
from hic.laws import make_law
from hic.plants import make_plant
from hic.posture import NullSpacePosture
from hic.robot import RobotModel
from hic.robots import load_robot
from hic.scenarios import (
    SCENARIOS,
    PreparedScenario,
    _scenario_gains,
    prepare_scenario,
    run_scenario,
    scenario_cases,
)
from hic.simulation import TickCallback, simulate
from hic.stability import design_force_damping, effective_normal_inertia
from hic.study import PAPER_SURFACE, Case, StudyConfig, case_gains, paper_cases, run_case
from hic.surfaces import Plane, Surface
from hic.trajectory import LineTrajectory, Trajectory, approach_then

RunLoop = Callable[[str, "float | None", "TickCallback | None"], None]
"""Runs a case's closed loop: ``(plant name, duration [s] or None, on_tick)``."""

LARGE_ARM_CASE = "baxter_plane/model-based"
"""Name of the large-robot case of the growth table (see the module docstring)."""


@dataclass(frozen=True)
class BenchCase:
    """One closed loop to record and time.

    Attributes:
        name: Identifier in tables, JSON and ``--cases``.
        group: The paper study (``"paper"``), a scenario's name, or ``"baxter_plane"``.
        robot: Robot label for the tables (name and task axes).
        law: ``"model_based"`` or ``"dob"``.
        mass_scale: Nominal-model mass scale (1 = perfect model).
        duration_s: Simulated time of the whole run [s].
        substeps: Plant substeps per control period of the run.
        control_period: Control period [s].
        true_robot: The plant's robot.
        environment: The plant's spring environment.
        make_controller: A fresh controller built as the run builds its own;
            the argument is ``fast``.
        run: Runs the real closed loop (:data:`RunLoop`).
    """

    name: str
    group: str
    robot: str
    law: str
    mass_scale: float
    duration_s: float
    substeps: int
    control_period: float
    true_robot: RobotModel
    environment: SpringEnvironment
    make_controller: Callable[[bool], HybridImpedanceController]
    run: RunLoop

    @property
    def reference_case(self) -> bool:
        """Whether this is the growth table's row of its robot (model-based, perfect model)."""
        return self.law == "model_based" and self.mass_scale == 1.0


def _paper_case(config: StudyConfig, case: Case) -> BenchCase:
    """A case of the paper's study, as :func:`hic.study.run_case` runs it."""
    true_robot = load_robot("planar_2link")

    def make_controller(fast: bool) -> HybridImpedanceController:
        nominal = (
            true_robot if case.mass_scale == 1.0 else true_robot.with_mass_scale(case.mass_scale)
        )
        return HybridImpedanceController(
            nominal,
            PAPER_SURFACE,
            case_gains(config, case),
            make_law(case.law, ObserverParams(cutoff_hz=config.q_cutoff_hz)),
            control_period=config.control_period,
            contact_detection=config.contact_detection,
            tangential_force_feedback=config.tangential_force_feedback,
            fast=fast,
        )

    def run(plant: str, duration: float | None, on_tick: TickCallback | None) -> None:
        changes: dict[str, object] = {"plant": plant}
        if duration is not None:
            changes["duration_s"] = duration
        run_case(dataclasses.replace(config, **changes), case, on_tick=on_tick)  # type: ignore[arg-type]

    return BenchCase(
        name=case.name,
        group="paper",
        robot="planar_2link xy",
        law=case.law,
        mass_scale=case.mass_scale,
        duration_s=config.duration_s,
        substeps=config.substeps,
        control_period=config.control_period,
        true_robot=true_robot,
        environment=config.environment(),
        make_controller=make_controller,
        run=run,
    )


def _scenario_case(prepared: PreparedScenario, case: Case) -> BenchCase:
    """A case of a scenario, as :func:`hic.scenarios.run_scenario` runs it."""
    scenario, robot = prepared.scenario, prepared.robot

    def make_controller(fast: bool) -> HybridImpedanceController:
        nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
        posture = None
        if robot.task_dimension < robot.nv:
            posture = NullSpacePosture(nominal, prepared.q_start, scenario.posture)
        gains = prepared.gains
        if case.law != "model_based" or case.mass_scale != 1.0:
            gains, _ = _scenario_gains(
                scenario, prepared.normal_inertia_range, case.law, case.mass_scale
            )
        return HybridImpedanceController(
            nominal,
            scenario.surface,
            gains,
            make_law(case.law, ObserverParams(cutoff_hz=scenario.q_cutoff_hz)),
            control_period=scenario.control_period,
            posture=posture,
            fast=fast,
        )

    def run(plant: str, duration: float | None, on_tick: TickCallback | None) -> None:
        run_scenario(prepared, case, plant=plant, duration_s=duration, on_tick=on_tick)

    return BenchCase(
        name=case.name,
        group=scenario.name,
        robot=f"{scenario.robot} {scenario.task_axes}",
        law=case.law,
        mass_scale=case.mass_scale,
        duration_s=prepared.duration_s,
        substeps=scenario.substeps,
        control_period=scenario.control_period,
        true_robot=robot,
        environment=SpringEnvironment(scenario.surface, scenario.environment_stiffness),
        make_controller=make_controller,
        run=run,
    )


_BAXTER_BENT = {"s0": 0.6, "s1": -0.6, "e1": 1.6, "w1": 0.9}
"""Baxter's arms bent in front of it [rad] (mirrored for the right arm): the start."""


def _large_arm_case() -> BenchCase:
    """The Baxter presses 20 N on a horizontal plane 4 cm below its left gripper and slides."""
    robot = load_robot("baxter", "xyz", end_effector_frame="left_gripper")
    model = robot.model
    q_start = pin.neutral(model)
    for index in range(1, model.njoints):
        name = str(model.names[index])
        for side, sign in (("left_", 1.0), ("right_", -1.0)):
            joint = name.removeprefix(side)
            if name.startswith(side) and joint in _BAXTER_BENT:
                value = _BAXTER_BENT[joint]
                q_start[model.joints[index].idx_q] = sign * value if joint == "s0" else value
    start = robot.frame_position(q_start)
    normal = np.array([0.0, 0.0, -1.0])  # into the table, below the gripper
    contact = start + 0.04 * normal
    surface: Surface = Plane(normal, -float(normal @ contact))
    depth = 0.003 * normal  # the path runs 3 mm inside the surface: λ_d = 20 N needs 0.2 mm
    path: Trajectory = LineTrajectory(
        contact + depth, contact + depth + (0.1, 0.0, 0.0), 2.0, start_time=1.7, force_normal=20.0
    )
    trajectory = approach_then(path, start, 1.5, start_time=0.2)
    stiffness, period, duration = 1.0e5, 1.0 / 500.0, 4.0
    q_contact = solve_position_ik(robot, contact, q_start)
    inertia = effective_normal_inertia(
        robot.compute_task_dynamics(q_contact, np.zeros(robot.nv)).inertia, normal
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        design = design_force_damping(1.0, 0.8, stiffness, (inertia, inertia), period)
    gains = ImpedanceGains(
        alpha=0.8, damping_position=80.0, damping_force=design.damping_force, stiffness=1600.0
    )
    environment = SpringEnvironment(surface, stiffness)

    def make_controller(fast: bool) -> HybridImpedanceController:
        return HybridImpedanceController(
            robot,
            surface,
            gains,
            "model_based",
            control_period=period,
            posture=NullSpacePosture(robot, q_start),
            fast=fast,
        )

    def run(plant: str, duration_s: float | None, on_tick: TickCallback | None) -> None:
        controller = make_controller(False)
        simulated = make_plant(
            plant, robot, environment, q_start, control_period=period, substeps=50
        )
        simulate(controller, simulated, trajectory, duration_s or duration, on_tick=on_tick)

    return BenchCase(
        name=LARGE_ARM_CASE,
        group="baxter_plane",
        robot="baxter xyz",
        law="model_based",
        mass_scale=1.0,
        duration_s=duration,
        substeps=50,
        control_period=period,
        true_robot=robot,
        environment=environment,
        make_controller=make_controller,
        run=run,
    )


def case_names() -> list[str]:
    """Every case :func:`build_cases` knows, in table order (cheap: nothing is loaded)."""
    names = [case.name for case in paper_cases()]
    for scenario in SCENARIOS.values():
        names += [case.name for case in scenario_cases(scenario)]
    return [*names, LARGE_ARM_CASE]


def case_groups() -> list[str]:
    """Names that select a group of cases: ``paper``, each scenario, ``baxter_plane``."""
    return ["paper", *SCENARIOS, "baxter_plane"]


def select_cases(selection: list[str] | None) -> list[str]:
    """The case names a selection of case or group names stands for, in table order.

    Args:
        selection: Case names (:func:`case_names`) or group names
            (:func:`case_groups`); None for every case.

    Raises:
        InvalidInput: ``cases``, on an unknown name (the message lists the choices).
    """
    names = case_names()
    if selection is None:
        return names
    groups = {group: [n for n in names if n.split("/")[0] == group] for group in case_groups()}
    groups["paper"] = [case.name for case in paper_cases()]
    chosen: set[str] = set()
    for item in selection:
        if item in names:
            chosen.add(item)
        elif item in groups:
            chosen.update(groups[item])
        else:
            raise InvalidInput(
                "cases", f"case or group names from {names + list(groups)}", repr(item)
            )
    if not chosen:
        raise InvalidInput("cases", "at least one case", "none")
    return [name for name in names if name in chosen]


def build_cases(names: list[str]) -> list[BenchCase]:
    """The cases called ``names`` (from :func:`select_cases`), in that order.

    Scenarios are prepared once each (:func:`hic.scenarios.prepare_scenario`,
    its contact-stability warnings silenced: ``hic run`` reports them).
    """
    built: dict[str, BenchCase] = {}
    config = StudyConfig()
    for case in paper_cases(config.mass_scale):
        if case.name in names:
            built[case.name] = _paper_case(config, case)
    for scenario in SCENARIOS.values():
        cases = [case for case in scenario_cases(scenario) if case.name in names]
        if cases:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prepared = prepare_scenario(scenario)
            for case in cases:
                built[case.name] = _scenario_case(prepared, case)
    if LARGE_ARM_CASE in names:
        built[LARGE_ARM_CASE] = _large_arm_case()
    return [built[name] for name in names]


__all__ = [
    "LARGE_ARM_CASE",
    "BenchCase",
    "RunLoop",
    "build_cases",
    "case_groups",
    "case_names",
    "select_cases",
]
