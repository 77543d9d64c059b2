"""The physical bounds of a simulated plant, and the checks against them.

The spring environment and the arm's dynamics are models with a range:
an end effector deep inside the wall, or an arm with the kinetic energy of
a truck, is a simulation that has left its model. :class:`hic.Plant`
checks its state against :data:`MAX_PENETRATION_M`,
:data:`MAX_KINETIC_ENERGY_J` and :data:`~hic._validation.MAX_FORCE` when it
is built (:func:`check_plant_start`) and once per control period
(:func:`exceeded_bound`, reported as :class:`~hic.exceptions.PlantDiverged`);
:func:`hic.simulate` asks more of a closed-loop start
(:func:`check_closed_loop_start`): within the controller's joint limits and
pressed no harder than its actuators hold.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from hic._validation import MAX_FORCE
from hic.exceptions import InvalidParameter
from hic.model.joint_limits import joint_limit_violation

if TYPE_CHECKING:
    from hic.control.controller import HybridImpedanceController
    from hic.sim.base import PlantState

MAX_PENETRATION_M = 0.1
"""Deepest penetration of the spring environment before the plant is said to diverge [m].

The spring λ = k_e δ models a stiff environment deflecting a little; an end
effector 10 cm inside the surface is a simulation that has left its model
(the paper's 20 N on 1e5 N/m is 0.2 mm). Also the deepest start accepted.
"""

MAX_KINETIC_ENERGY_J = 1.0e6
"""Largest kinetic energy ½ vᵀ M(q) v before the plant is said to diverge [J].

A megajoule is a tonne at 160 km/h, far beyond any arm hic drives (the
Panda at full speed has tens of joules); the state is also checked finite.
"""

_START_HINT = "; pass check_start=False to start there on purpose"


def within_bounds(energy: float, penetration: float, force_normal: float) -> bool:
    """True if a state is within the bounds (False for NaN).

    Args:
        energy: Kinetic energy ½ vᵀ M v [J].
        penetration: δ [m].
        force_normal: λ [N].
    """
    return (
        energy <= MAX_KINETIC_ENERGY_J
        and penetration <= MAX_PENETRATION_M
        and force_normal <= MAX_FORCE
    )


def exceeded_bound(finite: bool, energy: float, penetration: float, force_normal: float) -> str:
    """Which bound a state that is not :func:`within_bounds` left, in words.

    Args:
        finite: Whether the joint state (q, v) is finite.
        energy: Kinetic energy [J], NaN if it could not be evaluated.
        penetration: δ [m].
        force_normal: λ [N].
    """
    if not finite or math.isnan(energy):
        return "the joint state (positions, velocities) is no longer finite"
    if not energy <= MAX_KINETIC_ENERGY_J:
        return (
            f"kinetic energy {energy:.3g} J above {MAX_KINETIC_ENERGY_J:g} J "
            "(hic.sim.bounds.MAX_KINETIC_ENERGY_J)"
        )
    if not penetration <= MAX_PENETRATION_M:
        return (
            f"penetration {penetration:.3g} m deeper than {MAX_PENETRATION_M:g} m "
            "(hic.sim.bounds.MAX_PENETRATION_M)"
        )
    return (
        f"contact force λ = {force_normal:.3g} N above {MAX_FORCE:g} N (hic._validation.MAX_FORCE)"
    )


def check_plant_start(
    model: pin.Model,
    data: pin.Data,
    q: np.ndarray,
    v: np.ndarray,
    force_normal: float,
    penetration: float,
) -> None:
    """Refuse a plant's start outside the joint limits, too deep in the wall, or too fast.

    Args:
        model: The true robot's model.
        data: A workspace of it (overwritten).
        q: Start configuration, shape (nq,).
        v: Start velocity, shape (nv,) [rad/s].
        force_normal: λ at the start [N].
        penetration: δ at the start [m].

    Raises:
        InvalidParameter: ``q0`` naming the joint outside its limits or the
            depth; ``v0`` naming the kinetic energy.
    """
    violation = joint_limit_violation(model, q)
    if violation is not None:
        raise InvalidParameter(
            "q0", f"a configuration within the joint limits{_START_HINT}", violation
        )
    if not (penetration <= MAX_PENETRATION_M and force_normal <= MAX_FORCE):
        raise InvalidParameter(
            "q0",
            f"a start the spring environment can hold: penetration <= {MAX_PENETRATION_M:g} m "
            f"(hic.sim.bounds.MAX_PENETRATION_M) and λ <= {MAX_FORCE:g} N{_START_HINT}",
            f"the end effector {penetration:.4g} m inside the surface "
            f"(λ = k_e δ = {force_normal:.4g} N)",
        )
    energy = pin.computeKineticEnergy(model, data, q, v)
    if not energy <= MAX_KINETIC_ENERGY_J:
        raise InvalidParameter(
            "v0",
            f"a start with kinetic energy <= {MAX_KINETIC_ENERGY_J:g} J "
            f"(hic.sim.bounds.MAX_KINETIC_ENERGY_J){_START_HINT}",
            f"{energy:.4g} J",
        )


def check_closed_loop_start(controller: HybridImpedanceController, state: PlantState) -> None:
    """Refuse a run that starts outside the joint limits or pressed harder than it can hold.

    Args:
        controller: The controller (its nominal model, joint and effort limits).
        state: The plant's state at t = 0.

    Raises:
        InvalidParameter: ``plant``, naming the joint outside its limits,
            the depth, or the joint whose torque cannot hold the start's
            contact force.
    """
    robot = controller.robot
    q = np.asarray(state.q, dtype=float)
    violation = joint_limit_violation(robot.model, q)
    if violation is not None:
        raise InvalidParameter("plant", f"a start within the joint limits{_START_HINT}", violation)
    penetration = float(state.penetration)
    force_normal = float(state.force_normal)
    if penetration <= 0.0 and force_normal <= 0.0:
        return  # free space: the usual start
    inside = (
        f"the end effector starts {penetration * 1e3:.4g} mm inside the surface "
        f"(λ = {force_normal:.4g} N)"
    )
    if not (penetration <= MAX_PENETRATION_M and force_normal <= MAX_FORCE):
        raise InvalidParameter(
            "plant",
            f"a start the spring environment can hold: penetration <= {MAX_PENETRATION_M:g} m "
            f"(hic.sim.bounds.MAX_PENETRATION_M) and λ <= {MAX_FORCE:g} N{_START_HINT}",
            inside,
        )
    # Holding the start's contact force f0 takes J^T f0; beyond the actuators the
    # spring throws the arm off the surface at t = 0.
    data = robot.model.createData()
    jacobian = pin.computeFrameJacobian(
        robot.model, data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    holding = np.abs(jacobian.T @ np.asarray(state.contact_force, dtype=float)[:3])
    limit = controller.effort_limit
    over = np.flatnonzero(holding > limit)
    if over.size:
        index = int(over[0])
        model = robot.model
        names = [str(model.names[j]) for j in range(1, model.njoints) for _ in range(model.nvs[j])]
        raise InvalidParameter(
            "plant",
            "a start in free space, or pressed no harder than the actuators hold "
            f"(|Jᵀ f0| <= the effort limit on every joint){_START_HINT}",
            f"{inside}: holding it takes {holding[index]:.4g} N m on joint "
            f"{names[index]!r}, beyond its {limit[index]:.4g} N m",
        )


__all__ = [
    "MAX_KINETIC_ENERGY_J",
    "MAX_PENETRATION_M",
    "check_closed_loop_start",
    "check_plant_start",
    "exceeded_bound",
    "within_bounds",
]
