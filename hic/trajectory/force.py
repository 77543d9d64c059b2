"""A desired-force profile λ_d(t) over any trajectory (steps and ramps of λ_d)."""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence

from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput, InvalidParameter
from hic.trajectory.base import Trajectory


class ForceProfile(Trajectory):
    """``trajectory`` with its λ_d replaced by a piecewise-linear profile.

    Between the first and the last breakpoint λ_d is interpolated linearly;
    two breakpoints at the same time make a step. Outside that span the
    trajectory's own λ_d is kept, so a profile can describe one episode
    (e.g. a step to a force the actuators cannot deliver, then a ramp back).

    Args:
        trajectory: The motion (and λ_d outside the profile).
        points: Breakpoints ``((t, λ_d), ...)`` in non-decreasing time [s, N],
            at least two; λ_d ≥ 0 (a unilateral contact cannot pull).

    Raises:
        InvalidInput: If ``trajectory`` is not a Trajectory.
        InvalidParameter: On fewer than two points, decreasing times or a
            negative or non-finite value.
    """

    def __init__(self, trajectory: Trajectory, points: Sequence[tuple[float, float]]) -> None:
        if not isinstance(trajectory, Trajectory):
            raise InvalidInput(
                "trajectory", "a hic.trajectory.Trajectory", type(trajectory).__name__
            )
        checked: list[tuple[float, float]] = []
        for point in points:
            try:
                time, force = (float(x) for x in point)
            except (TypeError, ValueError) as err:
                raise InvalidParameter("points", "pairs (t [s], λ_d [N])", repr(point)) from err
            if not (math.isfinite(time) and math.isfinite(force)) or force < 0.0:
                raise InvalidParameter("points", "finite t and λ_d >= 0", repr(point))
            if checked and time < checked[-1][0]:
                raise InvalidParameter("points", "non-decreasing times", repr(point))
            checked.append((time, force))
        if len(checked) < 2:
            raise InvalidParameter("points", "at least two breakpoints", repr(points))
        self.trajectory = trajectory
        self.points = tuple(checked)

    def force_at(self, time: float) -> float | None:
        """λ_d of the profile at ``time`` [N], or None outside its span."""
        points = self.points
        if time < points[0][0] or time >= points[-1][0]:
            return None
        for (t0, f0), (t1, f1) in itertools.pairwise(points):
            if t0 <= time < t1:
                return f0 + (f1 - f0) * (time - t0) / (t1 - t0)
        return None  # pragma: no cover - the span check above covers every time

    def sample(self, time: float) -> TaskReference:
        """The trajectory's reference at ``time`` with the profile's λ_d."""
        reference = self.trajectory.sample(time)
        force = self.force_at(time)
        return reference if force is None else dataclasses.replace(reference, force_normal=force)


__all__ = ["ForceProfile"]
