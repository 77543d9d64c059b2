"""One closed loop that ``hic bench`` records and times (:class:`BenchCase`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from hic.control.controller import HybridImpedanceController
from hic.model.robot import RobotModel
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import TickCallback

RunLoop = Callable[[str, "float | None", "TickCallback | None"], None]
"""Runs a case's closed loop: ``(plant name, duration [s] or None, on_tick)``."""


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
        substeps: Plant steps per control period of the run; None for the
            plant's own default (:func:`hic.sim.plant.default_substeps`).
        control_period: Control period [s].
        true_robot: The plant's robot.
        environment: The plant's spring environment.
        make_controller: A fresh controller built as the run builds its own;
            the argument is the backend, ``"python"`` or ``"native"``.
        run: Runs the real closed loop (:data:`RunLoop`).
    """

    name: str
    group: str
    robot: str
    law: str
    mass_scale: float
    duration_s: float
    substeps: int | None
    control_period: float
    true_robot: RobotModel
    environment: SpringEnvironment
    make_controller: Callable[[str], HybridImpedanceController]
    run: RunLoop

    @property
    def reference_case(self) -> bool:
        """Whether this is the growth table's row of its robot (model-based, perfect model)."""
        return self.law == "model_based" and self.mass_scale == 1.0


def rebuild_controller(
    controller: HybridImpedanceController, **changes: object
) -> HybridImpedanceController:
    """A fresh controller with ``controller``'s arguments, ``changes`` replacing some.

    The arguments copied: robot, surface, gains, law, control period, effort
    limit, posture, rotating-frame terms, contact detection, tangential force
    feedback and backend; ``changes`` are any keywords of
    :class:`~hic.control.controller.HybridImpedanceController`. For the
    benchmarks that time a variant of a case's own controller.
    """
    arguments: dict[str, object] = {
        "robot": controller.robot,
        "surface": controller.surface,
        "gains": controller.gains,
        "law": controller.law,
        "control_period": controller.control_period,
        "effort_limit": controller.effort_limit,
        "posture": controller.posture,
        "rotating_frame_terms": controller.rotating_frame_terms,
        "contact_detection": controller.contact_detection,
        "tangential_force_feedback": controller.tangential_force_feedback,
        "backend": controller.backend,
    }
    return HybridImpedanceController(**(arguments | changes))  # type: ignore[arg-type]


__all__ = ["BenchCase", "RunLoop", "rebuild_controller"]
