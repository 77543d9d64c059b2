"""The controller's checks: its arguments, and the contact mode at a given W_nn.

:class:`~hic.control.controller.HybridImpedanceController` calls
:func:`check_arguments` first thing at construction (a clear error that
names the argument, before anything is built) and
:func:`contact_stability_messages` at construction (with ``normal_inertia``)
and at first contact.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from hic.control.approach import GuardedApproach
from hic.control.gains import ImpedanceGains, ObserverParams
from hic.control.laws import ControlLaw
from hic.control.laws.disturbance_observer import DisturbanceObserverLaw
from hic.control.posture import NullSpacePosture
from hic.control.scheduled_gains import ScheduledGains
from hic.control.stability import check_step_contact, describe_impact_limit
from hic.control.stability.impact import DOB_MIN_IMPACT_TICKS, MIN_IMPACT_TICKS
from hic.control.step import StepDescription
from hic.control.stiffness_estimator import OnlineStiffness
from hic.control.watchdog import WatchdogSettings
from hic.exceptions import InvalidInput
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface

TANGENTIAL_FORCE_FEEDBACK = ("measured", "normal_only")
"""What force the tangential rows feed back: the measured one (the paper) or
its normal component only (see :class:`~hic.control.controller.HybridImpedanceController`)."""


def check_arguments(
    *,
    robot: Any,
    surface: Any,
    gains: Any,
    stability_check: Any,
    stiffness_estimator: Any,
    approach: Any,
    watchdog: Any,
    posture: Any,
    rotating_frame_terms: Any,
    tangential_force_feedback: Any,
) -> None:
    """Raise :class:`~hic.exceptions.InvalidInput`, naming the argument, on a wrong one."""
    if not isinstance(robot, RobotModel):
        raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
    if not isinstance(surface, Surface):
        raise InvalidInput("surface", "a hic.Surface", type(surface).__name__)
    if gains is not None and not isinstance(gains, (ImpedanceGains, ScheduledGains)):
        raise InvalidInput(
            "gains", "a hic.ImpedanceGains, a hic.ScheduledGains or None", type(gains).__name__
        )
    if not isinstance(stability_check, bool):
        raise InvalidInput("stability_check", "True or False", repr(stability_check))
    if stiffness_estimator is not None and not isinstance(stiffness_estimator, OnlineStiffness):
        raise InvalidInput(
            "stiffness_estimator",
            "a hic.control.OnlineStiffness or None",
            type(stiffness_estimator).__name__,
        )
    if approach is not None and not isinstance(approach, GuardedApproach):
        raise InvalidInput("approach", "a hic.GuardedApproach or None", type(approach).__name__)
    if watchdog is not None and not isinstance(watchdog, WatchdogSettings):
        raise InvalidInput("watchdog", "a hic.WatchdogSettings or None", type(watchdog).__name__)
    if posture is not None:
        if not isinstance(posture, NullSpacePosture):
            raise InvalidInput("posture", "a hic.NullSpacePosture or None", type(posture).__name__)
        if (posture.nq, posture.nv) != (robot.nq, robot.nv):
            raise InvalidInput(
                "posture",
                f"a posture of this robot (nq = {robot.nq}, nv = {robot.nv})",
                f"one with nq = {posture.nq}, nv = {posture.nv}",
            )
    if not isinstance(rotating_frame_terms, bool):
        raise InvalidInput("rotating_frame_terms", "True or False", repr(rotating_frame_terms))
    if tangential_force_feedback not in TANGENTIAL_FORCE_FEEDBACK:
        raise InvalidInput(
            "tangential_force_feedback",
            f"one of {list(TANGENTIAL_FORCE_FEEDBACK)}",
            repr(tangential_force_feedback),
        )


def resolve_observer_hold(law: ControlLaw, scheduled: bool) -> ControlLaw:
    """The law with the DOB's ``hold_at_switch`` decided: as given, else on with scheduled gains.

    A built-in :class:`~hic.control.laws.DisturbanceObserverLaw` whose
    :attr:`~hic.control.gains.ObserverParams.hold_at_switch` is None is
    replaced by one with it set (``scheduled``); any other law is returned
    as it is.
    """
    if type(law) is not DisturbanceObserverLaw or law.params.hold_at_switch is not None:
        return law
    return DisturbanceObserverLaw(dataclasses.replace(law.params, hold_at_switch=scheduled))


def contact_stability_messages(
    gains: ImpedanceGains | ScheduledGains,
    law: ControlLaw,
    environment_stiffness: tuple[float, float] | None,
    description: StepDescription,
    normal_inertia: float,
    control_period: float,
) -> list[str]:
    """Why the contact mode at W_nn = ``normal_inertia`` [kg] may not hold, in sentences.

    Fixed gains: the sampled contact loop over the k_e estimate
    (:func:`~hic.control.stability.check_step_contact`). Any gains: a first
    impact on the stiffest k_e too short for the loop to act
    (:func:`~hic.control.stability.describe_impact_limit`): two control
    periods, three for a DOB that does not hold its estimate at the switch
    (:attr:`~hic.control.gains.ObserverParams.hold_at_switch`).
    """
    scheduled = isinstance(gains, ScheduledGains)
    stiffness = environment_stiffness
    if isinstance(gains, ScheduledGains):
        stiffness = stiffness or gains.environment_stiffness  # type: ignore[assignment]
    messages = [] if scheduled else [check_step_contact(description, stiffness, normal_inertia)]
    if stiffness is not None:
        params = getattr(law, "params", None)
        unheld_dob = isinstance(law, DisturbanceObserverLaw) and not (
            isinstance(params, ObserverParams) and params.hold_at_switch
        )
        ticks = DOB_MIN_IMPACT_TICKS if unheld_dob else MIN_IMPACT_TICKS
        messages.append(
            describe_impact_limit(max(stiffness), normal_inertia, control_period, ticks)
        )
    return [message for message in messages if message is not None]


__all__ = ["TANGENTIAL_FORCE_FEEDBACK", "check_arguments", "contact_stability_messages"]
