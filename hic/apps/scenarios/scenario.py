"""A spatial-arm scenario: robot, surface, contact path and the gains that suit the arm."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hic._validation import check_count, check_positive
from hic.control.gains import Gain
from hic.control.posture import PostureGains
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.surfaces import Surface
from hic.model.task_space import TaskAxes
from hic.trajectory import Trajectory

PathFactory = Callable[[np.ndarray | None], Trajectory]
"""Builds a scenario's contact path, given the desired orientation (pose tasks) or None."""
CONTROL_PERIOD_S = 1.0 / 500.0
"""Default control period of the scenarios [s] (``Scenario.control_rate_hz``)."""


@dataclass(frozen=True)
class Scenario:
    """A spatial-arm task: robot, surface, contact path and gains.

    Attributes:
        name: Identifier used by ``hic run``.
        description: One line for ``hic list``.
        robot: Robot name for :func:`hic.model.loading.load_robot`.
        task_axes: ``"xyz"`` (m = 3) or ``"pose"`` (m = 6).
        surface: The contact surface (also the plant's spring environment).
        make_path: The contact path, given the desired orientation (the start
            pose's, for pose tasks) or None. It must start at or after
            ``approach_start_s + approach_duration_s``.
        q_guess: Initial guess of the inverse kinematics, shape (nq,) [rad];
            it selects the arm's branch.
        approach_distance_m: The run starts this far from the path's first
            point, along −n̂ (in free space) [m].
        approach_duration_s: Time of the approach [s].
        approach_start_s: Time the approach begins [s].
        alpha: α of Eq. (10).
        damping_position: B_pd, scalar or per Σ^c row [N s/m, N m s/rad].
        stiffness: K_d, scalar or per Σ^c row [N/m, N m/rad].
        force_damping_ratio: ζ of the contact mode, which sets B_fd.
        posture: Gains of the null-space posture (m < nv).
        environment_stiffness: k_e [N/m].
        settle_s: The steady (sliding) window starts this long after the
            path starts [s]; it ends when the path ends.
        hold_s: Simulated time after the path ends [s].
        dob_mass_scale: Mass scale of the DOB case's nominal model.
        q_cutoff_hz: Q-filter −3 dB frequency [Hz].
        substeps: Plant integration steps per control period; None
            (default) for the plant integrator's (:class:`hic.Plant`: RK4 4,
            more for a stiff wall or friction; Euler 100).
        control_rate_hz: Control rate [Hz]; B_fd is designed for it.
    """

    name: str
    description: str
    robot: str
    task_axes: str
    surface: Surface
    make_path: PathFactory
    q_guess: tuple[float, ...]
    approach_distance_m: float = 0.04
    approach_duration_s: float = 1.5
    approach_start_s: float = 0.2
    alpha: float = 0.8
    damping_position: Gain = 80.0
    stiffness: Gain = 1600.0
    force_damping_ratio: float = 1.0
    posture: PostureGains = field(default_factory=PostureGains)
    environment_stiffness: float = 1.0e5
    settle_s: float = 0.3
    hold_s: float = 0.5
    dob_mass_scale: float = 0.7
    q_cutoff_hz: float = 60.0
    substeps: int | None = None
    control_rate_hz: float = 1.0 / CONTROL_PERIOD_S

    @property
    def control_period(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate_hz

    def __post_init__(self) -> None:
        if not isinstance(self.surface, Surface):
            raise InvalidInput("surface", "a hic.Surface", type(self.surface).__name__)
        if not callable(self.make_path):
            raise InvalidInput(
                "make_path", "a callable rotation -> Trajectory", repr(self.make_path)
            )
        axes = TaskAxes.parse(self.task_axes)
        if axes is TaskAxes.XY:
            raise InvalidInput("task_axes", "'xyz' or 'pose' (a spatial arm)", repr(self.task_axes))
        guess = np.asarray(self.q_guess, dtype=float)
        if guess.ndim != 1 or not np.isfinite(guess).all():
            raise InvalidInput("q_guess", "finite joint angles [rad]", repr(self.q_guess))
        for name in (
            "approach_distance_m",
            "approach_duration_s",
            "alpha",
            "force_damping_ratio",
            "environment_stiffness",
            "dob_mass_scale",
            "q_cutoff_hz",
            "control_rate_hz",
        ):
            check_positive(name, getattr(self, name))
        for name in ("approach_start_s", "settle_s", "hold_s"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0.0:
                raise InvalidParameter(name, "a finite time >= 0 [s]", repr(value))
        if self.substeps is not None:
            check_count("substeps", self.substeps)
        if not isinstance(self.posture, PostureGains):
            raise InvalidInput("posture", "a hic.PostureGains", type(self.posture).__name__)


__all__ = ["CONTROL_PERIOD_S", "PathFactory", "Scenario"]
