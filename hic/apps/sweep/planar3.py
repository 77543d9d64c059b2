"""The ``planar3`` base of ``hic sweep``: random 3-link planar arms, fixed against scheduled gains.

Issue 20's sweep: a cell is one random arm (``arm_seed``,
:mod:`hic.apps.sweep.random_arms`) on one path (``path``,
:mod:`hic.apps.sweep.planar3_setup`), a floor of stiffness
``environment_stiffness``, a ``law`` and a ``gains`` mode. The arm comes down
on the floor, presses λ_d = 15 N and slides 10 cm, at 500 Hz with the
null-space posture held at the start pose. The gains are:

- ``"fixed"``, the user's choice of the issue: B_fd =
  ``hic.force_damping_for_ratio(1.0, α, k_e, W_nn)`` at the start pose (the
  call as the issue's user writes it, with its default law, the model-based
  one, for either law), the other gains the defaults; the controller gets
  ``environment_stiffness=k_e`` so that its run-time check covers the force
  row. If the design raises :class:`~hic.exceptions.UnstableContact` the cell
  has no gain to run: ``fixed_design_feasible`` is False and it is refused.
- ``"scheduled"``: ``hic.ScheduledGains(k_e, alpha=α)``.

**Feasible.** The analysis calls a cell feasible when both hold, before any run:

- ``table_feasible``: the schedule's table
  (:func:`~hic.control.stability.schedule_table.force_row_table` for the
  law and k_e, as ``ScheduledGains`` builds it) has a stable B_fd over the
  W_nn range the path meets
  (:func:`~hic.apps.sweep.planar3_setup.table_feasible` of
  :func:`~hic.apps.sweep.planar3_setup.planned_inertia`: the line sampled
  with the posture in the loop);
- ``impact_feasible``: the first impact, at the W_nn of the line's first
  point, lasts at least two control periods
  (:func:`~hic.control.stability.describe_impact_limit`, the limit the other
  sweep bases refuse on first): else the arm rebounds off the floor before
  the loop can act, whatever the gains.

The flags depend on the arm, path, k_e and law only, so a cell's two gain
modes share them.

**Recorded** per cell (:data:`~hic.apps.sweep.planar3_record.PLANAR3_COLUMNS`,
after the common columns; :mod:`hic.apps.sweep.planar3_record`):
contact losses and force errors (:func:`hic.compute_metrics` over the slide
and the hold after it), the :class:`~hic.exceptions.ContactStabilityWarning`
s issued during the run and when the first came, the ticks the check calls
unstable (``ControlOutput.unstable_rows``), the events of a
:class:`~hic.control.watchdog.Watchdog` fed the loop's v, λ, σ, saturation
and task speed every tick, and W_nn along the log in contact (the
controller's ``gains.row_inertia`` of the normal row).
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from hic.apps.sweep.planar3_record import PLANAR3_COLUMNS, TickRecorder, record_run
from hic.apps.sweep.planar3_setup import (
    LINE_START,
    CellTask,
    build_task,
    get_path,
    interval_at,
    planned_inertia,
    table_feasible,
    table_unreached,
)
from hic.apps.sweep.random_arms import ArmSpec, build_arm, random_arm
from hic.control.controller import HybridImpedanceController
from hic.control.gain_schedule import make_gain_schedule
from hic.control.gains import ImpedanceGains, ObserverParams, force_damping_for_ratio
from hic.control.posture import NullSpacePosture
from hic.control.scheduled_gains import ScheduledGains
from hic.control.stability import describe_impact_limit, effective_normal_inertia
from hic.control.stability.impact import impact_duration
from hic.control.stability.schedule_table import ForceRowTable
from hic.control.watchdog import WatchdogSettings
from hic.exceptions import (
    ContactStabilityWarning,
    InvalidParameter,
    PlantDiverged,
    UnstableContact,
)
from hic.logs.log import SimulationLog
from hic.logs.metrics import RunMetrics
from hic.model.robot import RobotModel
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import simulate
from hic.sim.plant import Plant

GAIN_MODES = ("fixed", "scheduled")
"""The ``gains`` of a cell."""
LAWS = ("model_based", "dob")
"""The ``law`` of a cell."""
CONTROL_PERIOD = 1.0 / 500.0
"""T [s]."""
DAMPING_RATIO = 1.0
"""ζ asked of ``force_damping_for_ratio`` by the fixed gains."""
MIN_SUBSTEPS = 10
"""Fewest plant substeps per control period of a cell (``substeps`` None)."""
MAX_SUBSTEPS = 100
"""Most plant substeps per control period of a cell (``substeps`` None)."""
WALL_STEP = 0.3
"""``substeps`` None: enough that ω dt ≤ this at the smallest planned W_nn, ω = √(k_e / W_nn)."""
CONTROLLER_WATCHDOG = "watchdog" in inspect.signature(HybridImpedanceController).parameters
"""True when the controller takes ``watchdog=``: the cells use its watchdog
(reaction ``"warn"``); otherwise they run one beside it on the same signals."""


@dataclass(frozen=True)
class Planar3Base:
    """The planar3 sweep's base cell; every field may be swept (``--grid NAME=...``).

    Attributes:
        law: ``"model_based"`` or ``"dob"``.
        gains: ``"fixed"`` or ``"scheduled"`` (module docstring).
        arm_seed: The random arm, an int >= 0.
        path: The path's index (:data:`hic.apps.sweep.planar3_setup.PATHS`).
        environment_stiffness: k_e of the floor [N/m], > 0.
        force_desired: λ_d [N], > 0.
        alpha: α of Eq. (10), > 0.
        duration_s: Simulated time [s], > 0 (the slide ends at 2.5 s).
        substeps: Plant substeps per control period, >= 1; None: enough
            for the stiffest contact met (:data:`WALL_STEP`), within
            [:data:`MIN_SUBSTEPS`, :data:`MAX_SUBSTEPS`].

    Raises:
        InvalidParameter: Naming the field that is out of range.
    """

    kind: ClassVar[str] = "planar3"
    law: str = "dob"
    gains: str = "scheduled"
    arm_seed: int = 0
    path: int = 0
    environment_stiffness: float = 1e5
    force_desired: float = 15.0
    alpha: float = 0.8
    duration_s: float = 3.0
    substeps: int | None = None

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise InvalidParameter("law", f"one of {list(LAWS)}", repr(self.law))
        if self.gains not in GAIN_MODES:
            raise InvalidParameter("gains", f"one of {list(GAIN_MODES)}", repr(self.gains))
        random_arm(self.arm_seed)  # checks the seed
        get_path(self.path)
        for name in ("environment_stiffness", "force_desired", "alpha", "duration_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InvalidParameter(name, "a finite number > 0", repr(value))
            if not (math.isfinite(value) and value > 0.0):
                raise InvalidParameter(name, "a finite number > 0", repr(value))
        steps = self.substeps
        if steps is not None and (
            isinstance(steps, bool) or not isinstance(steps, int) or steps < 1
        ):
            raise InvalidParameter("substeps", "an integer >= 1 or None", repr(steps))

    def describe(self) -> dict[str, Any]:
        """JSON form, to recognise the same base when a sweep resumes."""
        return {"kind": self.kind, **dataclasses.asdict(self)}

    def check_values(self, values: dict[str, Sequence[Any]]) -> None:
        """Check every swept value before a sweep starts (each one alone on this base).

        Args:
            values: The values of each swept field, by name.

        Raises:
            InvalidParameter: Naming the field, on the first bad value.
        """
        for name, options in values.items():
            for value in options:
                dataclasses.replace(self, **{name: value})


def schedule_table(law: str, environment_stiffness: float, alpha: float) -> ForceRowTable:
    """The force row's table of ``ScheduledGains(k_e, alpha=α)`` under ``law`` (cached)."""
    observer = ObserverParams()
    schedule = make_gain_schedule(
        scheduled=ScheduledGains(environment_stiffness, alpha=alpha),
        check=True,
        safe_mode=False,
        law_kind=law,
        q_cutoff_hz=observer.cutoff_hz,
        prewarp=observer.prewarp,
        control_period=CONTROL_PERIOD,
        alpha=alpha,
        environment_stiffness=None,
    )
    assert schedule is not None and schedule.force_table is not None  # designed
    return schedule.force_table


def cell_substeps(settings: Planar3Base, smallest_inertia: float) -> int:
    """The plant substeps of a cell (see :attr:`Planar3Base.substeps`)."""
    if settings.substeps is not None:
        return settings.substeps
    omega = math.sqrt(settings.environment_stiffness / smallest_inertia)
    needed = math.ceil(omega * CONTROL_PERIOD / WALL_STEP)
    return int(min(MAX_SUBSTEPS, max(MIN_SUBSTEPS, needed)))


def _gains(
    settings: Planar3Base, start_inertia: float, row: dict[str, Any]
) -> ImpedanceGains | ScheduledGains | None:
    """The cell's gains; None (and the refusal in ``row``) if the fixed design has none."""
    if settings.gains == "scheduled":
        row["gains_used"] = "scheduled"
        return ScheduledGains(settings.environment_stiffness, alpha=settings.alpha)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ContactStabilityWarning)  # ζ not reached: best ζ
            damping = force_damping_for_ratio(
                DAMPING_RATIO, settings.alpha, settings.environment_stiffness, start_inertia
            )
    except UnstableContact as err:
        row["fixed_design_feasible"] = False
        row["refusal"] = f"fixed design: {err}"
        return None
    row["fixed_design_feasible"] = True
    row["design_warned"] = any(issubclass(w.category, ContactStabilityWarning) for w in caught)
    row["damping_force_used"] = damping
    row["gains_used"] = f"B_fd = {damping:.4g} N s/m"
    return ImpedanceGains(alpha=settings.alpha, damping_force=damping)


def _predict(
    settings: Planar3Base, table: ForceRowTable, planned: np.ndarray, row: dict[str, Any]
) -> None:
    """Feasibility, and for fixed gains whether B_fd stays stable over the planned W_nn."""
    in_table = table_feasible(table, float(planned.min()), float(planned.max()))
    row["schedule_unreached"] = table_unreached(table, float(planned.min()), float(planned.max()))
    impact = describe_impact_limit(
        settings.environment_stiffness, float(planned[0]), CONTROL_PERIOD
    )
    feasible = in_table and impact is None
    row.update(feasible=feasible, table_feasible=in_table, impact_feasible=impact is None)
    row["contact_inertia"] = float(planned[0])
    duration = impact_duration(settings.environment_stiffness, float(planned[0]))
    row["impact_ticks"] = duration / CONTROL_PERIOD
    if settings.gains == "scheduled":
        row["predicted_stable"] = feasible
        if not in_table:
            row["refusal"] = (
                f"no stable B_fd in the table over W_nn {planned.min():.3g}-{planned.max():.3g} kg"
            )
        row["refusal"] = row["refusal"] or impact
        return
    damping = row.get("damping_force_used")
    if damping is None:
        row["predicted_stable"] = False
        return
    stable = all(
        low < damping < high for low, high in (interval_at(table, float(w)) for w in planned)
    )
    row["fixed_predicted_stable"] = stable
    row["predicted_stable"] = stable and impact is None
    if not stable:
        row["refusal"] = (
            f"B_fd = {damping:.4g} N s/m leaves the stable interval over W_nn "
            f"{planned.min():.3g}-{planned.max():.3g} kg"
        )
    row["refusal"] = row["refusal"] or impact


def _run(
    settings: Planar3Base,
    robot: RobotModel,
    task: CellTask,
    gains: ImpedanceGains | ScheduledGains,
    substeps: int,
    row: dict[str, Any],
) -> tuple[SimulationLog, TickRecorder]:
    """Simulate the cell; a diverged plant ends the run there (``diverged``)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ContactStabilityWarning)
        options: dict[str, Any] = {"watchdog": WatchdogSettings()} if CONTROLLER_WATCHDOG else {}
        controller = HybridImpedanceController(
            robot,
            task.surface,
            gains,
            settings.law,
            control_period=CONTROL_PERIOD,
            posture=NullSpacePosture(robot, task.start_configuration),
            environment_stiffness=(
                settings.environment_stiffness if settings.gains == "fixed" else None
            ),
            **options,
        )
        del caught[:]  # the schedule's table notes at construction are not run-time warnings
        recorder = TickRecorder(robot.nv, CONTROL_PERIOD, caught, watchdog=not CONTROLLER_WATCHDOG)
        row["watchdog_source"] = "controller" if CONTROLLER_WATCHDOG else "sweep"
        plant = Plant(
            robot,
            SpringEnvironment(task.surface, settings.environment_stiffness),
            task.start_configuration,
            control_period=CONTROL_PERIOD,
            substeps=substeps,
        )
        row["diverged"] = False
        try:
            log = simulate(
                controller, plant, task.trajectory, settings.duration_s, on_tick=recorder
            )
        except PlantDiverged as err:
            partial = getattr(err, "partial_log", None)
            if partial is None:
                raise
            log, row["diverged"] = partial, True
    if CONTROLLER_WATCHDOG:
        recorder.add_events(list(getattr(controller, "instability_events", [])))
    return log, recorder


@functools.lru_cache(maxsize=4)
def _arm_task(
    seed: int, path: int, force_desired: float
) -> tuple[ArmSpec, RobotModel, CellTask, np.ndarray, float]:
    """The arm, its task, the planned W_nn and W_nn at the start pose.

    Cached per process: a grid's cells of one arm and path follow each other.
    """
    spec = random_arm(seed)
    robot = build_arm(spec)
    task = build_task(robot, spec.reach, spec.inner_reach, get_path(path), force_desired)
    planned = planned_inertia(robot, task)
    planned.setflags(write=False)
    start = robot.compute_task_dynamics(task.start_configuration, np.zeros(robot.nv))
    return spec, robot, task, planned, effective_normal_inertia(start.inertia, task.normal)


def run_planar3(
    base: Planar3Base, changes: dict[str, Any], row: dict[str, Any], simulate_refused: bool
) -> tuple[RunMetrics, float] | None:
    """One planar3 cell: ``base`` with ``changes``; columns into ``row``.

    Returns:
        The metrics and λ_d, or None if the cell is refused and not simulated.

    Raises:
        InvalidParameter: Naming the parameter, on a bad cell value.
    """
    settings = dataclasses.replace(base, **changes)
    spec, robot, task, planned, start_inertia = _arm_task(
        settings.arm_seed, settings.path, settings.force_desired
    )
    row.update(
        arm=spec.describe(),
        normal_inertia=start_inertia,
        path_inertia_min=float(planned.min()),
        path_inertia_max=float(planned.max()),
    )
    table = schedule_table(settings.law, settings.environment_stiffness, settings.alpha)
    gains = _gains(settings, start_inertia, row)
    _predict(settings, table, planned, row)
    if gains is None or (row["refusal"] is not None and not simulate_refused):
        return None
    substeps = cell_substeps(settings, float(planned.min()))
    row["substeps_used"] = substeps
    log, recorder = _run(settings, robot, task, gains, substeps, row)
    return record_run(log, recorder, table, row, LINE_START), settings.force_desired


__all__ = [
    "CONTROLLER_WATCHDOG",
    "CONTROL_PERIOD",
    "GAIN_MODES",
    "LAWS",
    "MAX_SUBSTEPS",
    "MIN_SUBSTEPS",
    "PLANAR3_COLUMNS",
    "WALL_STEP",
    "Planar3Base",
    "cell_substeps",
    "run_planar3",
    "schedule_table",
]
