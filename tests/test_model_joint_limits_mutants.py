"""hic.model.joint_limits on small Pinocchio models built in code (no URDF, no simulation).

What the mutation run of the module needs pinned, each with exact values:
the limits read per joint kind (NaN, ±UNBOUNDED_ANGLE, prismatic, continuous),
the seeded draws of :func:`sample_configuration` (one uniform draw per joint,
in order, over the ranges its docstring gives), :func:`generic_configurations`,
the words of :func:`joint_limit_violation` and the warning of
:func:`warn_outside_joint_limits`.
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np
import pinocchio as pin
import pytest

from hic.exceptions import StartStateWarning
from hic.model import joint_limits as joint_limits_module
from hic.model.joint_limits import (
    GENERIC_SEED,
    JOINT_LIMIT_TOLERANCE,
    UNBOUNDED_ANGLE,
    generic_configurations,
    joint_limit_violation,
    joint_limits,
    project_to_limits,
    sample_configuration,
    warn_outside_joint_limits,
    wrap_to_limits,
)

SEED = 7
"""Seed of the sampled configurations."""


def chain(*joints) -> pin.Model:
    """A serial chain of ``(name, joint model, lower, upper)``; limits None for none given."""
    model = pin.Model()
    parent = 0
    for name, joint, lower, upper in joints:
        if lower is None:
            parent = model.addJoint(parent, joint, pin.SE3.Identity(), name)
        else:
            one = np.array([1.0])
            parent = model.addJoint(
                parent,
                joint,
                pin.SE3.Identity(),
                name,
                one,
                one,
                np.array([float(lower)]),
                np.array([float(upper)]),
            )
    return model


def rz(name, lower, upper):
    return (name, pin.JointModelRZ(), lower, upper)


def px(name, lower, upper):
    return (name, pin.JointModelPX(), lower, upper)


def continuous(name):
    return (name, pin.JointModelRUBZ(), None, None)


# --------------------------------------------------------------- joint_limits
def test_the_limits_of_each_kind_of_joint():
    model = chain(
        rz("r", -1.0, 2.0),
        continuous("c"),
        px("p", -0.5, 0.25),
        rz("big", -UNBOUNDED_ANGLE, UNBOUNDED_ANGLE),  # exactly ±100: unbounded
        rz("almost", -99.0, 99.0),  # inside ±100: bounded
        ("u", pin.JointModelRevoluteUnaligned(np.array([0.0, 0.0, 1.0])), -0.5, 0.5),
        px("wide", -1e3, 1e3),  # a prismatic joint is never a turn
    )
    limits = joint_limits(model)
    inf = np.inf
    np.testing.assert_array_equal(limits.lower, [-1.0, -inf, -inf, -0.5, -inf, -99.0, -0.5, -1e3])
    np.testing.assert_array_equal(limits.upper, [2.0, inf, inf, 0.25, inf, 99.0, 0.5, 1e3])
    np.testing.assert_array_equal(limits.angle, [1, 0, 0, 0, 0, 1, 1, 0])
    np.testing.assert_array_equal(limits.turn, [0, 0, 0, 0, 1, 0, 0, 0])
    np.testing.assert_array_equal(limits.q_index, [0, 3, 5, 6, 7])
    np.testing.assert_array_equal(limits.v_index, [0, 2, 4, 5, 6])
    assert limits.q_index.dtype.kind == limits.v_index.dtype.kind == "i"
    assert limits.angle.dtype == limits.turn.dtype == np.bool_
    assert limits.names == ("r", "c", "c", "p", "big", "almost", "u", "wide")


def test_one_side_beyond_the_unbounded_angle_is_not_enough():
    limits = joint_limits(chain(rz("a", -200.0, 1.0), rz("b", -1.0, 200.0)))
    np.testing.assert_array_equal(limits.lower, [-200.0, -1.0])
    np.testing.assert_array_equal(limits.upper, [1.0, 200.0])
    np.testing.assert_array_equal(limits.turn, [False, False])
    np.testing.assert_array_equal(limits.angle, [True, True])


def test_nan_limits_count_as_unbounded():
    model = chain(rz("a", -1.0, 1.0), rz("b", -1.0, 1.0))
    model.lowerPositionLimit = np.array([np.nan, -1.0])
    model.upperPositionLimit = np.array([1.0, np.nan])
    limits = joint_limits(model)
    np.testing.assert_array_equal(limits.lower, [-np.inf, -1.0])
    np.testing.assert_array_equal(limits.upper, [1.0, np.inf])
    np.testing.assert_array_equal(limits.angle, [True, True])
    np.testing.assert_array_equal(limits.turn, [False, False])
    # both NaN: unbounded on both sides, which is a turn
    model.lowerPositionLimit = np.array([np.nan, -1.0])
    model.upperPositionLimit = np.array([np.nan, 1.0])
    limits = joint_limits(model)
    np.testing.assert_array_equal(limits.turn, [True, False])
    np.testing.assert_array_equal(limits.q_index, [1])


# ------------------------------------------------------ sample_configuration
def expected_draws(ranges, seed=SEED):
    """One ``uniform(low, high)`` per range, from ``default_rng(seed)``, in order."""
    rng = np.random.default_rng(seed)
    return [rng.uniform(low, high) for low, high in ranges]


@pytest.mark.parametrize(
    ("joint", "expected_range"),
    [
        (rz("r", -1.0, 2.0), (-1.0, 2.0)),  # inside [-π, π]: its limits
        (rz("r", -5.0, 5.0), (-math.pi, math.pi)),  # intersected with [-π, π]
        (rz("r", -5.0, 1.0), (-math.pi, 1.0)),
        (rz("r", -1.0, 5.0), (-1.0, math.pi)),
        (rz("r", 4.0, 20.0), (4.0, 4.0 + 2.0 * math.pi)),  # beyond π: the first 2π
        (rz("r", 4.0, 6.0), (4.0, 6.0)),
        (rz("r", -20.0, -4.0), (-20.0, -20.0 + 2.0 * math.pi)),
        (rz("r", -UNBOUNDED_ANGLE, UNBOUNDED_ANGLE), (-math.pi, math.pi)),  # a turn
        (rz("r", math.pi, 5.0), (math.pi, math.pi)),  # touching π: that one point
        (rz("r", -5.0, -math.pi), (-math.pi, -math.pi)),
        (px("p", -5.0, 5.0), (-1.0, 1.0)),  # intersected with [-1, 1] m
        (px("p", -0.5, 0.25), (-0.5, 0.25)),
        (px("p", 2.0, 10.0), (2.0, 4.0)),  # beyond 1 m: the first 2 m
        (px("p", 2.0, 3.0), (2.0, 3.0)),
        (px("p", -10.0, -2.0), (-10.0, -8.0)),
        (px("p", 1.0, 3.0), (1.0, 1.0)),
    ],
)
def test_a_joint_is_drawn_uniformly_over_its_range(joint, expected_range):
    model = chain(joint)
    q = sample_configuration(model, np.random.default_rng(SEED))
    assert q.shape == (1,)
    assert q.dtype == np.float64
    assert q[0] == expected_draws([expected_range])[0]


def test_a_range_below_the_span_with_no_lower_limit_ends_at_its_upper_limit():
    model = chain(rz("r", -1.0, -5.0), px("p", -1.0, -3.0))
    model.lowerPositionLimit = np.array([np.nan, np.nan])
    q = sample_configuration(model, np.random.default_rng(SEED))
    expected = expected_draws([(-5.0 - 2.0 * math.pi, -5.0), (-5.0, -3.0)])
    np.testing.assert_array_equal(q, expected)


def test_a_continuous_joint_is_drawn_over_the_full_turn():
    model = chain(rz("r", -1.0, 2.0), continuous("c"), px("p", -0.5, 0.25))
    q = sample_configuration(model, np.random.default_rng(SEED))
    r, theta, p = expected_draws([(-1.0, 2.0), (-math.pi, math.pi), (-0.5, 0.25)])
    np.testing.assert_array_equal(q, [r, math.cos(theta), math.sin(theta), p])


def test_the_limits_given_are_used():
    model = chain(rz("r", -1.0, 2.0), px("p", -0.5, 0.25))
    limits = joint_limits(model)._replace(lower=np.array([0.5, 0.1]), upper=np.array([0.75, 0.2]))
    q = sample_configuration(model, np.random.default_rng(SEED), limits)
    np.testing.assert_array_equal(q, expected_draws([(0.5, 0.75), (0.1, 0.2)]))


def test_draws_are_seeded_and_within_the_limits():
    model = chain(rz("a", -2.0, 0.5), continuous("c"), px("p", 0.1, 0.3), rz("b", 3.5, 4.0))
    limits = joint_limits(model)
    first = [sample_configuration(model, np.random.default_rng(3)) for _ in range(2)]
    np.testing.assert_array_equal(first[0], first[1])
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = sample_configuration(model, rng)
        assert np.all(q >= limits.lower) and np.all(q <= limits.upper)
        assert math.hypot(q[1], q[2]) == pytest.approx(1.0, abs=1e-15)


def test_generic_configurations_are_seeded_draws():
    model = chain(rz("a", -2.0, 0.5), continuous("c"), px("p", 0.1, 0.3))
    rng = np.random.default_rng(GENERIC_SEED)
    expected = [sample_configuration(model, rng) for _ in range(3)]
    configurations = generic_configurations(model)
    assert len(configurations) == 2
    np.testing.assert_array_equal(configurations[0], expected[0])
    np.testing.assert_array_equal(configurations[1], expected[1])
    three = generic_configurations(model, 3)
    assert len(three) == 3
    np.testing.assert_array_equal(three[2], expected[2])
    assert GENERIC_SEED == 20240607


def test_a_single_coordinate_joint_hic_does_not_support_has_no_limits_and_is_not_drawn():
    """A helical joint (nq = 1, neither revolute nor prismatic) keeps its neutral value."""
    model = chain(("h", pin.JointModelHZ(0.1), -0.5, 0.5), rz("r", -1.0, 2.0))
    limits = joint_limits(model)
    np.testing.assert_array_equal(limits.lower, [-np.inf, -1.0])
    np.testing.assert_array_equal(limits.upper, [np.inf, 2.0])
    np.testing.assert_array_equal(limits.angle, [False, True])
    np.testing.assert_array_equal(limits.q_index, [1])
    q = sample_configuration(model, np.random.default_rng(SEED))
    np.testing.assert_array_equal(q, [0.0, expected_draws([(-1.0, 2.0)])[0]])


# ------------------------------------------------ wrap and project (exact edges)
def test_wrapping_with_one_side_unbounded():
    model = chain(rz("a", -math.inf, 1.0), rz("b", -1.0, math.inf))
    model.lowerPositionLimit = np.array([np.nan, -1.0])
    model.upperPositionLimit = np.array([1.0, np.nan])
    limits = joint_limits(model)
    wrapped = wrap_to_limits(np.array([0.5 + 2.0 * math.pi, -1.0 - 0.5]), limits)
    np.testing.assert_allclose(wrapped, [0.5, 2.0 * math.pi - 1.5], atol=1e-12)


def test_an_angle_on_its_limit_is_left_as_it_is():
    limits = joint_limits(chain(rz("a", -1.0, 2.0)))
    for theta in (-1.0, 2.0):
        np.testing.assert_array_equal(wrap_to_limits(np.array([theta]), limits), [theta])
        np.testing.assert_array_equal(project_to_limits(np.array([theta]), limits), [theta])
    # on [-π, π] the two limits are the same angle: -π stays -π, π stays π
    limits = joint_limits(chain(rz("a", -math.pi, math.pi)))
    for theta in (-math.pi, math.pi):
        np.testing.assert_array_equal(project_to_limits(np.array([theta]), limits), [theta])


def test_projection_picks_the_limit_nearer_on_the_circle():
    limits = joint_limits(chain(rz("a", -1.0, 1.0)))
    # 2.0 is 1.0 above the upper limit and 2π - 3 = 3.28 below the lower one
    np.testing.assert_array_equal(project_to_limits(np.array([2.0]), limits), [1.0])
    np.testing.assert_array_equal(project_to_limits(np.array([-2.0]), limits), [-1.0])
    # 3.0: 2.0 above 1.0, 2π - 4 = 2.28 up to -1: the upper limit still
    np.testing.assert_array_equal(project_to_limits(np.array([3.0]), limits), [1.0])
    np.testing.assert_array_equal(project_to_limits(np.array([-3.0]), limits), [-1.0])
    # equally far both ways (θ = π on [-1, 1]: π - 1 each, exactly): the upper limit
    np.testing.assert_array_equal(project_to_limits(np.array([math.pi]), limits), [1.0])
    # each angle is projected, not only the first one outside
    two = joint_limits(chain(rz("a", -1.0, 1.0), rz("b", -1.0, 1.0)))
    np.testing.assert_array_equal(project_to_limits(np.array([0.0, 4.0]), two), [0.0, -1.0])
    np.testing.assert_array_equal(project_to_limits(np.array([4.0, 4.0]), two), [-1.0, -1.0])
    # prismatic coordinates are clamped
    limits = joint_limits(chain(px("p", -0.5, 0.25)))
    np.testing.assert_array_equal(project_to_limits(np.array([3.0]), limits), [0.25])
    np.testing.assert_array_equal(project_to_limits(np.array([-3.0]), limits), [-0.5])


# ------------------------------------------------------ joint_limit_violation
@pytest.fixture(scope="module")
def arm() -> pin.Model:
    return chain(rz("shoulder", -1.0, 2.0), px("slide", -0.5, 0.25), rz("elbow", -3.0, 3.0))


def test_inside_and_on_the_limits_is_no_violation(arm):
    assert joint_limit_violation(arm, np.array([0.0, 0.0, 0.0])) is None
    assert joint_limit_violation(arm, np.array([-1.0, 0.25, 3.0])) is None
    within = 0.5 * JOINT_LIMIT_TOLERANCE
    # exactly the tolerance outside is still allowed
    tol = JOINT_LIMIT_TOLERANCE
    assert joint_limit_violation(arm, np.array([2.0 + tol, -0.5 - tol, 0.0])) is None
    assert joint_limit_violation(arm, np.array([-1.0 - tol, 0.25 + tol, 0.0])) is None
    assert joint_limit_violation(arm, np.array([2.0 + within, -0.5 - within, -3.0])) is None


@pytest.mark.parametrize(
    ("q", "message"),
    [
        ([2.5, 0.0, 0.0], "joint 'shoulder' at 2.5 rad, outside [-1, 2] rad"),
        ([-1.5, 0.0, 0.0], "joint 'shoulder' at -1.5 rad, outside [-1, 2] rad"),
        ([0.0, 0.3, 0.0], "joint 'slide' at 0.3 m, outside [-0.5, 0.25] m"),
        ([0.0, -0.75, 0.0], "joint 'slide' at -0.75 m, outside [-0.5, 0.25] m"),
        (
            [0.0, 0.0, 3.5],
            "joint 'elbow' at 3.5 rad, outside [-3, 3] rad"
            " (the same angle -2.78319 rad is inside: wrap it by a multiple of 2π)",
        ),
        (
            [0.0, 0.0, -3.5],
            "joint 'elbow' at -3.5 rad, outside [-3, 3] rad"
            " (the same angle 2.78319 rad is inside: wrap it by a multiple of 2π)",
        ),
        ([2.0 + 2e-9, 0.0, 0.0], "joint 'shoulder' at 2 rad, outside [-1, 2] rad"),
        ([0.0, -0.5 - 2e-9, 0.0], "joint 'slide' at -0.5 m, outside [-0.5, 0.25] m"),
        (
            [2.5, 0.3, 3.5],
            "joint 'shoulder' at 2.5 rad, outside [-1, 2] rad; also 'slide', 'elbow'",
        ),
        ([0.0, 0.3, -3.5], "joint 'slide' at 0.3 m, outside [-0.5, 0.25] m; also 'elbow'"),
        # 4.78 - 2π = -1.5 is outside too: no hint
        ([-1.5 + 2 * math.pi, 0.0, 0.0], "joint 'shoulder' at 4.78319 rad, outside [-1, 2] rad"),
    ],
)
def test_the_violation_in_words(arm, q, message):
    assert joint_limit_violation(arm, np.array(q)) == message


def test_an_angle_whose_equivalent_is_inside_gets_the_hint_at_an_exact_limit():
    model = chain(rz("a", -1.0, 1.0))
    # 1 - 2π wraps to 1.0, the upper limit exactly (inside: the hint is given)
    text = joint_limit_violation(model, np.array([1.0 - 2.0 * math.pi]))
    assert text is not None and "(the same angle 1 rad is inside" in text
    text = joint_limit_violation(model, np.array([-1.0 + 2.0 * math.pi]))
    assert text is not None and "(the same angle -1 rad is inside" in text


def test_unbounded_joints_are_never_violated():
    model = chain(rz("turn", -UNBOUNDED_ANGLE, UNBOUNDED_ANGLE), continuous("c"))
    assert joint_limit_violation(model, np.array([1e3, -1.0, 0.0])) is None


# ------------------------------------------------- warn_outside_joint_limits
def test_a_start_outside_warns_naming_who_sees_it(arm):
    with pytest.warns(StartStateWarning) as record:
        warn_outside_joint_limits(arm, np.array([0.0, 0.3, 0.0]), "the first step", 1)
    assert len(record) == 1
    assert str(record[0].message) == (
        "the first step: q is outside the model's joint limits: "
        "joint 'slide' at 0.3 m, outside [-0.5, 0.25] m"
    )


def test_a_start_inside_does_not_warn(arm):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_outside_joint_limits(arm, np.array([0.0, 0.0, 0.0]), "the first step", 1)


def test_the_warning_points_at_the_frame_stacklevel_names(arm, monkeypatch):
    """stacklevel=1 is the caller of warn_outside_joint_limits, as for warnings.warn.

    The frames between the function's body and this test are counted first (one
    without a wrapper; a decorator, such as mutmut's trampoline, adds its own), so
    the stacklevel that names this test is known either way.
    """
    bodies = []

    def probe(model, q):  # stands in for joint_limit_violation, called from the body
        bodies.append(sys._getframe(1))
        return "probe"

    monkeypatch.setattr(joint_limits_module, "joint_limit_violation", probe)
    here = sys._getframe(0).f_code
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        warn_outside_joint_limits(arm, np.zeros(3), "first", 1)
    frame, depth = bodies[0], 0
    while frame is not None and frame.f_code is not here:
        frame, depth = frame.f_back, depth + 1
    assert frame is not None and depth >= 1
    with pytest.warns(StartStateWarning) as record:
        line = sys._getframe(0).f_lineno + 1
        warn_outside_joint_limits(arm, np.zeros(3), "second", depth)
    assert str(record[0].message) == "second: q is outside the model's joint limits: probe"
    assert (record[0].filename, record[0].lineno) == (__file__, line)
