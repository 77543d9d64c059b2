"""Desired trajectories in task space.

Straight lines, circular arcs and C² waypoint splines, under minimum-jerk,
trapezoidal (constant-speed) or S-curve time profiles, with slerped
orientations for pose tasks; paths that start where the arm is
(``from_current``, :func:`approach_from_current`); sequences of them (an
approach move followed by a path on a surface, for instance), and profiles
of the desired force λ_d over any of them.
"""

from hic.trajectory.base import TimeScaling, Trajectory, quintic_time_scaling
from hic.trajectory.circle import CircleTrajectory
from hic.trajectory.current import CurrentPose, current_pose
from hic.trajectory.force import ForceProfile
from hic.trajectory.line import LineTrajectory
from hic.trajectory.profiles import (
    PROFILES,
    TimeProfile,
    s_curve_time_scaling,
    trapezoid_time_scaling,
)
from hic.trajectory.rotation import slerp
from hic.trajectory.sequence import SequenceTrajectory, approach_from_current, approach_then
from hic.trajectory.spline import SplineTrajectory

__all__ = [
    "PROFILES",
    "CircleTrajectory",
    "CurrentPose",
    "ForceProfile",
    "LineTrajectory",
    "SequenceTrajectory",
    "SplineTrajectory",
    "TimeProfile",
    "TimeScaling",
    "Trajectory",
    "approach_from_current",
    "approach_then",
    "current_pose",
    "quintic_time_scaling",
    "s_curve_time_scaling",
    "slerp",
    "trapezoid_time_scaling",
]
