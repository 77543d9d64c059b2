"""ForceProfile: steps and ramps of λ_d over a trajectory."""

from __future__ import annotations

import pytest

import hic
import hic.trajectory
from hic.exceptions import InvalidInput, InvalidParameter

LINE = hic.LineTrajectory([0.0, 0.0], [0.1, 0.0], 1.0, force_normal=20.0)


def test_step_then_ramp_and_the_trajectory_outside():
    profile = hic.trajectory.ForceProfile(LINE, [(0.2, 100.0), (0.5, 100.0), (0.7, 20.0)])
    assert profile.sample(0.1).force_normal == 20.0
    assert profile.sample(0.2).force_normal == 100.0
    assert profile.sample(0.49).force_normal == 100.0
    assert profile.sample(0.6).force_normal == pytest.approx(60.0)
    assert profile.sample(0.7).force_normal == 20.0
    # The motion is the trajectory's.
    assert (profile.sample(0.6).position == LINE.sample(0.6).position).all()


def test_two_points_at_one_time_make_a_step():
    profile = hic.trajectory.ForceProfile(LINE, [(0.2, 5.0), (0.4, 5.0), (0.4, 50.0), (0.6, 50.0)])
    assert profile.sample(0.399).force_normal == 5.0
    assert profile.sample(0.4).force_normal == 50.0


@pytest.mark.parametrize(
    "points",
    [
        [(0.0, 1.0)],
        [(0.5, 1.0), (0.2, 1.0)],
        [(0.0, -1.0), (1.0, 1.0)],
        [(0.0, float("nan")), (1, 1)],
        [(0.0,)],
    ],
)
def test_bad_points(points):
    with pytest.raises(InvalidParameter, match=r"^points"):
        hic.trajectory.ForceProfile(LINE, points)


def test_bad_trajectory():
    with pytest.raises(InvalidInput, match=r"^trajectory"):
        hic.trajectory.ForceProfile(lambda t: None, [(0.0, 1.0), (1.0, 1.0)])  # type: ignore[arg-type]
