"""Joint limits of a model: reading them, and configurations within and outside them.

:func:`joint_limits` reads the position limits of a Pinocchio model as hic
uses them: a bounded revolute or prismatic coordinate has its limits; a
continuous joint (Pinocchio's (cos θ, sin θ) coordinates, nq = 2) has none
(Pinocchio's ±1.01 bounds on those coordinates are ignored), and neither has
a one-angle revolute joint whose limits are infinite or beyond
±:data:`UNBOUNDED_ANGLE`.

On those limits: seeded configurations within them
(:func:`sample_configuration`, :func:`generic_configurations`, for the model
checks and the inverse-kinematics restarts), a start configuration moved
into them (:func:`wrap_to_limits`, :func:`project_to_limits`), and a start
outside them reported in words (:func:`joint_limit_violation`) or as a
:class:`~hic.exceptions.StartStateWarning` (:func:`warn_outside_joint_limits`).
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hic.exceptions import StartStateWarning
from hic.model.joint_types import (
    CONTINUOUS_JOINTS,
    PRISMATIC_JOINTS,
    REVOLUTE_JOINTS,
    SUPPORTED_JOINTS,
)

TWO_PI = 2.0 * math.pi

UNBOUNDED_ANGLE = 100.0
"""Revolute limits beyond ±this [rad] (16 turns) count as none: the joint is continuous."""

GENERIC_SEED = 20240607
"""Seed of the generic configurations at which models are checked."""

JOINT_LIMIT_TOLERANCE = 1e-9
"""How far a start configuration may lie outside a joint limit [rad or m] (round-off)."""


class JointLimits(NamedTuple):
    """Position limits of a model's configuration coordinates, as hic uses them.

    Attributes:
        lower: Lower limits, shape (nq,); ``-inf`` where unbounded: the
            (cos θ, sin θ) coordinates of continuous joints, and revolute
            joints whose limits are infinite or beyond ±:data:`UNBOUNDED_ANGLE`.
        upper: Upper limits, shape (nq,); ``+inf`` where unbounded.
        angle: True for the coordinate of a bounded revolute joint, shape (nq,).
        turn: True for the coordinate of an unbounded revolute joint (one
            angle, no limit), shape (nq,).
        q_index: Configuration index of each bounded one-coordinate joint
            (revolute or prismatic), shape (n1,).
        v_index: Its velocity index, shape (n1,).
        names: Name of the joint of each configuration coordinate, length nq.
    """

    lower: np.ndarray
    upper: np.ndarray
    angle: np.ndarray
    turn: np.ndarray
    q_index: np.ndarray
    v_index: np.ndarray
    names: tuple[str, ...]


def joint_limits(model: pin.Model) -> JointLimits:
    """The joint limits of ``model`` (see :class:`JointLimits`).

    NaN limits, which :func:`hic.model.physical_checks.find_model_problem`
    refuses, count as unbounded.
    """
    lower = np.full(model.nq, -np.inf)
    upper = np.full(model.nq, np.inf)
    angle = np.zeros(model.nq, dtype=bool)
    turn = np.zeros(model.nq, dtype=bool)
    names = [""] * model.nq
    q_index, v_index = [], []
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        start, size = int(joint.idx_q), int(joint.nq)
        names[start : start + size] = [str(model.names[joint_id])] * size
        kind = joint.shortname()
        if size != 1 or kind not in REVOLUTE_JOINTS | PRISMATIC_JOINTS:
            continue
        low = float(model.lowerPositionLimit[start])
        high = float(model.upperPositionLimit[start])
        low = -np.inf if math.isnan(low) else low
        high = np.inf if math.isnan(high) else high
        if kind in REVOLUTE_JOINTS and low <= -UNBOUNDED_ANGLE and high >= UNBOUNDED_ANGLE:
            turn[start] = True
            continue
        lower[start], upper[start] = low, high
        angle[start] = kind in REVOLUTE_JOINTS
        q_index.append(start)
        v_index.append(int(joint.idx_v))
    return JointLimits(
        lower,
        upper,
        angle,
        turn,
        np.array(q_index, dtype=int),
        np.array(v_index, dtype=int),
        tuple(names),
    )


# ------------------------------------------------ configurations within them
def sample_configuration(
    model: pin.Model, rng: np.random.Generator, limits: JointLimits | None = None
) -> np.ndarray:
    """A random configuration within the joint limits, shape (nq,).

    Bounded angles are drawn within their limits intersected with [−π, π]
    (or the first 2π of the range when that is empty), prismatic coordinates
    within their limits intersected with [−1, 1] m, continuous joints over
    the full turn.

    Args:
        model: Pinocchio model.
        rng: Random generator, e.g. ``np.random.default_rng(seed)``.
        limits: ``joint_limits(model)``, if already computed.
    """
    limits = joint_limits(model) if limits is None else limits
    q = np.array(pin.neutral(model), dtype=float)
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        start = int(joint.idx_q)
        kind = joint.shortname()
        if kind in CONTINUOUS_JOINTS:
            theta = rng.uniform(-math.pi, math.pi)
            q[start : start + 2] = (math.cos(theta), math.sin(theta))
        elif int(joint.nq) == 1 and kind in SUPPORTED_JOINTS:
            span = math.pi if kind in REVOLUTE_JOINTS else 1.0
            low = max(limits.lower[start], -span)
            high = min(limits.upper[start], span)
            if low > high:  # the range lies outside [-span, span]
                if math.isfinite(limits.lower[start]):
                    low = limits.lower[start]
                    high = min(limits.upper[start], low + 2.0 * span)
                else:
                    high = limits.upper[start]
                    low = high - 2.0 * span
            q[start] = rng.uniform(low, high)
    return q


def generic_configurations(model: pin.Model, count: int = 2) -> list[np.ndarray]:
    """``count`` configurations drawn with :data:`GENERIC_SEED`.

    Used instead of the neutral pose, which is often singular (a stretched arm).
    """
    rng = np.random.default_rng(GENERIC_SEED)
    limits = joint_limits(model)
    return [sample_configuration(model, rng, limits) for _ in range(count)]


# ------------------------------------------------- a start moved into them
def wrap_to_limits(q: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Bounded angles outside their limits replaced by an equivalent inside, shape (nq,).

    Each such angle becomes the equivalent θ ± 2π k inside its limits closest
    to it; angles with no equivalent inside, and every other coordinate, are
    left as they are. Used on a start configuration, never while iterating.
    """
    result = q.copy()
    for index in np.flatnonzero(limits.angle):
        theta, low, high = result[index], limits.lower[index], limits.upper[index]
        if low <= theta <= high:
            continue
        k_low = math.ceil((low - theta) / TWO_PI) if math.isfinite(low) else -math.inf
        k_high = math.floor((high - theta) / TWO_PI) if math.isfinite(high) else math.inf
        if k_low <= k_high:
            result[index] = theta + TWO_PI * min(max(0.0, k_low), k_high)
    return result


def project_to_limits(q: np.ndarray, limits: JointLimits) -> np.ndarray:
    """A start configuration moved into the joint limits, shape (nq,).

    Angles are wrapped (:func:`wrap_to_limits`) where possible, else set to
    the limit nearer on the circle; other coordinates are clamped.
    """
    result = wrap_to_limits(q, limits)
    for index in np.flatnonzero(limits.angle):
        theta, low, high = result[index], limits.lower[index], limits.upper[index]
        if low <= theta <= high:
            continue
        to_low = (low - theta) % TWO_PI  # turning up to reach the lower limit
        to_high = (theta - high) % TWO_PI  # turning down to reach the upper limit
        result[index] = low if to_low < to_high else high
    return np.clip(result, limits.lower, limits.upper)


# ------------------------------------------------- a start outside them
def joint_limit_violation(model: pin.Model, q: np.ndarray) -> str | None:
    """The first joint of ``q`` outside ``model``'s position limits, in words, or None.

    Uses :func:`joint_limits`, so continuous joints (two coordinates cos θ,
    sin θ, nq ≠ nv) and revolute joints with limits beyond
    ±:data:`UNBOUNDED_ANGLE` count as unbounded. A bounded angle outside its
    limits that has an equivalent θ ± 2πk inside them is reported as such
    (the hint says so). Not for a hot path: it reads the model's joints each
    call.

    Args:
        model: Pinocchio model.
        q: Configuration, shape (nq,), already checked finite.

    Returns:
        E.g. ``"joint 'elbow' at 3.5 rad, outside [-3.14, 3.14] rad"``, or None.
    """
    limits = joint_limits(model)
    below = q < limits.lower - JOINT_LIMIT_TOLERANCE
    above = q > limits.upper + JOINT_LIMIT_TOLERANCE
    outside = np.flatnonzero(below | above)
    if outside.size == 0:
        return None
    index = int(outside[0])
    unit = "rad" if limits.angle[index] else "m"
    text = (
        f"joint {limits.names[index]!r} at {q[index]:.6g} {unit}, outside "
        f"[{limits.lower[index]:.6g}, {limits.upper[index]:.6g}] {unit}"
    )
    if limits.angle[index]:
        wrapped = float(wrap_to_limits(q, limits)[index])
        if limits.lower[index] <= wrapped <= limits.upper[index]:
            text += f" (the same angle {wrapped:.6g} rad is inside: wrap it by a multiple of 2π)"
    if outside.size > 1:
        others = ", ".join(repr(limits.names[int(i)]) for i in outside[1:])
        text += f"; also {others}"
    return text


def warn_outside_joint_limits(model: pin.Model, q: np.ndarray, what: str, stacklevel: int) -> None:
    """Warn (:class:`~hic.exceptions.StartStateWarning`) if ``q`` is outside the joint limits.

    Args:
        model: Pinocchio model.
        q: Configuration, shape (nq,), already checked finite.
        what: Who sees it, for the message (e.g. ``"the controller's first step"``).
        stacklevel: Passed to :func:`warnings.warn`.
    """
    violation = joint_limit_violation(model, q)
    if violation is not None:
        warnings.warn(
            f"{what}: q is outside the model's joint limits: {violation}",
            StartStateWarning,
            stacklevel=stacklevel + 1,
        )


__all__ = [
    "GENERIC_SEED",
    "JOINT_LIMIT_TOLERANCE",
    "UNBOUNDED_ANGLE",
    "JointLimits",
    "generic_configurations",
    "joint_limit_violation",
    "joint_limits",
    "project_to_limits",
    "sample_configuration",
    "warn_outside_joint_limits",
    "wrap_to_limits",
]
