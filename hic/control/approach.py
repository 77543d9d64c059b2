"""A guarded approach: keep going along n̂ until contact when the path ends inside the surface.

The normal of Eq. (11) is under position control until σ = 1. With a model
error (gravity 30 % off, say) the position loop settles short of where it
is sent: a path that lies a few millimetres into the surface is then never
reached, the selection never switches and λ stays 0. :class:`ApproachGuard`
watches for it, before each step:

- the reference has been inside the surface (``signed_distance(x_d) > 0``)
  for ``GuardedApproach.engage_after_s`` with σ = 0, and the end effector
  approaches slower than half the guard's speed (it has stalled short of
  the surface, or crawls towards it): from then on the reference moves on
  along n̂ at ``speed_m_s`` (position and velocity) until contact, by at
  most ``max_travel_m`` beyond the path;
- once in contact the extra travel is held (the normal is force-controlled,
  it only matters if contact is lost); it is dropped when the path leaves
  the surface;
- at ``max_travel_m`` without contact it warns once and holds
  (``at_limit="warn"``) or raises :class:`~hic.exceptions.WorkspaceError`
  (``"raise"``).

A path that reaches the surface anyway (the paper's study, even its arm
with half the masses, which arrives late) is never touched: the arm
approaches faster than that. With
the guard off (``approach=None``) the controller still warns
(:class:`~hic.exceptions.NoContactWarning`) once the reference has been
inside the surface for ``inside_warning_s`` without contact.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from hic._validation import check_positive
from hic.control.reference import TaskReference
from hic.exceptions import InvalidParameter, NoContactWarning, WorkspaceError
from hic.model.estimated_surface import EstimatedSurface
from hic.model.surfaces import Surface

ENGAGE_FRACTION = 0.5
"""After ``engage_after_s`` inside, the guard engages if the end effector approaches slower
than this fraction of ``speed_m_s`` (the paper's arm with half its masses, which arrives
late but arrives, approaches faster: its study keeps its numbers)."""
REST_FRACTION = 0.1
"""On an estimated surface the guard also waits for the path's own approach along n̂ to fall
below this fraction of ``speed_m_s`` (:meth:`ApproachGuard._path_ended`)."""
ADVANCE_M = 0.001
"""... and for the path to have moved this far into the prior since it entered [m]."""
AT_LIMIT = ("warn", "raise")
"""What the guard does when ``max_travel_m`` is used up without contact."""


@dataclass(frozen=True)
class GuardedApproach:
    """The guarded approach's parameters (the module docstring).

    Attributes:
        speed_m_s: Speed at which the reference moves on along n̂ [m/s], > 0;
            about the impact speed it gives.
        max_travel_m: Most extra travel beyond the path [m], > 0. On an
            :class:`~hic.model.estimated_surface.EstimatedSurface` the band's
            reach beyond the prior is added (a plausible surface may lie
            that much farther).
        engage_after_s: The guard engages once the reference has been inside
            the surface this long without contact and the end effector
            approaches slower than :data:`ENGAGE_FRACTION` × ``speed_m_s``
            [s], > 0.
        at_limit: ``"warn"`` (a :class:`~hic.exceptions.NoContactWarning`,
            then hold) or ``"raise"`` (a :class:`~hic.exceptions.WorkspaceError`).
        inside_warning_s: With the guard off, warn once the reference has been
            inside the surface this long without contact [s], > 0.
    """

    speed_m_s: float = 0.04
    max_travel_m: float = 0.02
    engage_after_s: float = 0.1
    at_limit: str = "warn"
    inside_warning_s: float = 0.25

    def __post_init__(self) -> None:
        for name in ("speed_m_s", "max_travel_m", "inside_warning_s", "engage_after_s"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        if self.at_limit not in AT_LIMIT:
            raise InvalidParameter("at_limit", f"one of {list(AT_LIMIT)}", repr(self.at_limit))


class ApproachGuard:
    """The guard of one controller (or, with ``settings=None``, only its warning).

    Args:
        settings: The guard's parameters, or None (off: the warning only).
        surface: The contact surface.
        translation_dimension: k.
        control_period: T [s].
    """

    def __init__(
        self,
        settings: GuardedApproach | None,
        surface: Surface,
        translation_dimension: int,
        control_period: float,
    ) -> None:
        self.settings = settings
        self.surface = surface
        self.k = translation_dimension
        self.period = control_period
        defaults = settings or GuardedApproach()
        self.warning_ticks = math.ceil(defaults.inside_warning_s / control_period)
        self.engage_ticks = math.ceil(defaults.engage_after_s / control_period)
        self.reset()

    def reset(self) -> None:
        """Forget the extra travel and the time inside."""
        self.extra_m = 0.0
        self.inside_ticks = 0
        self.warned = False
        self.engaged = False
        self.entry_depth = 0.0

    def apply(
        self,
        reference: TaskReference,
        in_contact: bool,
        approach_speed: Callable[[], float | None],
        stacklevel: int,
    ) -> TaskReference:
        """The reference to step on: the path's, or moved on along n̂.

        Args:
            reference: The path's reference (validated by the step later).
            in_contact: σ at the last step.
            approach_speed: Gives the end effector's speed along n̂ at the last
                step [m/s] (> 0 towards the surface), or None before the first
                (called only while the guard watches).
            stacklevel: For the warnings.

        Raises:
            WorkspaceError: ``at_limit="raise"`` and the travel is used up.
        """
        if in_contact and self.extra_m == 0.0:  # the usual tick in contact: nothing to do
            self.inside_ticks = 0
            self.engaged = False
            return reference
        if type(reference) is not TaskReference:
            return reference  # the step's validation reports what is wrong with it
        position = reference.position
        try:
            point = position if self.k == 3 else np.array([position[0], position[1], 0.0])
            depth = self.surface.signed_distance(point)
        except (TypeError, ValueError, IndexError):  # bad shapes: the step's validation names them
            return reference
        if not depth > 0.0:  # the path is in free space (or not finite): nothing to guard
            self.reset()
            return reference
        if in_contact:
            self.inside_ticks = 0
            self.engaged = False
            return self._moved(reference, point, advancing=False)
        if self.inside_ticks == 0:
            self.entry_depth = depth
        self.inside_ticks += 1
        settings = self.settings
        if settings is None:
            if self.inside_ticks >= self.warning_ticks and not self.warned:
                self.warned = True
                warnings.warn(
                    f"the reference has been {depth * 1e3:.1f} mm inside the surface for "
                    f"{self.inside_ticks * self.period * 1e3:.0f} ms without contact (the "
                    "position loop may settle short of it: pass approach=hic.GuardedApproach())",
                    NoContactWarning,
                    stacklevel=stacklevel + 1,
                )
            return reference
        if not self.engaged:  # once engaged, it goes on until contact (not stop-and-go)
            speed = approach_speed()
            self.engaged = (
                self.inside_ticks >= self.engage_ticks
                and speed is not None
                and speed < ENGAGE_FRACTION * settings.speed_m_s
                and self._path_ended(reference, point, depth, settings.speed_m_s)
            )
        max_travel = settings.max_travel_m + self._band_reach(point, depth)
        advancing = self.engaged and self.extra_m < max_travel
        if advancing:
            self.extra_m = min(self.extra_m + settings.speed_m_s * self.period, max_travel)
        elif self.engaged and not self.warned:  # the travel is used up
            self.warned = True
            message = (
                f"guarded approach: {max_travel * 1e3:.1f} mm beyond the path, "
                f"{(depth + self.extra_m) * 1e3:.1f} mm into the surface, and no contact"
            )
            if settings.at_limit == "raise":
                raise WorkspaceError("approach", message)
            warnings.warn(message + "; holding there", NoContactWarning, stacklevel=stacklevel + 1)
        return self._moved(reference, point, advancing)

    def _path_ended(
        self, reference: TaskReference, point: np.ndarray, depth: float, speed: float
    ) -> bool:
        """True unless the surface is only estimated and the path has not ended inside it.

        Inside an :class:`~hic.model.estimated_surface.EstimatedSurface`'s
        prior the reference proves nothing: the true surface may lie anywhere
        in the band, and the run may start inside the prior. The guard then
        waits until the path has moved in at least :data:`ADVANCE_M` since it
        entered and its own speed along n̂ has fallen below
        :data:`REST_FRACTION` × ``speed_m_s``: the path ended short of the
        surface. A known surface: no wait.
        """
        if not isinstance(self.surface, EstimatedSurface):
            return True
        if depth - self.entry_depth < ADVANCE_M:
            return False
        normal = self.surface.normal(point)[: self.k]
        try:
            along = float(np.asarray(reference.velocity, dtype=float)[: self.k] @ normal)
        except (TypeError, ValueError):
            return True
        return along < REST_FRACTION * speed

    def _band_reach(self, point: np.ndarray, depth: float) -> float:
        """How much farther than the prior a plausible surface may lie at ``point`` [m].

        Zero for a known surface; for an
        :class:`~hic.model.estimated_surface.EstimatedSurface` the band's
        reach beyond the prior (its offset, widened by the tilt), which the
        travel gets on top of ``max_travel_m``.
        """
        if not isinstance(self.surface, EstimatedSurface):
            return 0.0
        return self.surface.band_distance(point) - depth

    def _moved(self, reference: TaskReference, point: np.ndarray, advancing: bool) -> TaskReference:
        """The reference moved by the extra travel along n̂ (and moving on, if advancing)."""
        if self.extra_m == 0.0:
            return reference
        normal = self.surface.normal(np.asarray(point, dtype=float))[: self.k]
        try:
            velocity = np.array(reference.velocity, dtype=float)
            position = np.asarray(reference.position, dtype=float) + self.extra_m * normal
        except (TypeError, ValueError):
            return reference
        if velocity.ndim != 1 or velocity.shape[0] < self.k:
            return reference
        if advancing:
            assert self.settings is not None
            velocity[: self.k] += self.settings.speed_m_s * normal
        return replace(reference, position=position, velocity=velocity)


__all__ = [
    "ADVANCE_M",
    "AT_LIMIT",
    "ENGAGE_FRACTION",
    "REST_FRACTION",
    "ApproachGuard",
    "GuardedApproach",
]
