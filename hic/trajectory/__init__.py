"""Desired trajectories in task space.

Straight lines and circular arcs with minimum-jerk timing, and sequences of
them (an approach move followed by a path on a surface, for instance), and
profiles of the desired force λ_d over any of them.
"""

from hic.trajectory.base import TimeScaling, Trajectory, quintic_time_scaling
from hic.trajectory.circle import CircleTrajectory
from hic.trajectory.force import ForceProfile
from hic.trajectory.line import LineTrajectory
from hic.trajectory.sequence import SequenceTrajectory, approach_then

__all__ = [
    "CircleTrajectory",
    "ForceProfile",
    "LineTrajectory",
    "SequenceTrajectory",
    "TimeScaling",
    "Trajectory",
    "approach_then",
    "quintic_time_scaling",
]
