"""Metrics at contact events, from hand-made logs that move.

The logs of ``test_metrics.py`` stand still and have no error on the ticks
where contact is lost; here the end effector approaches the surface at a
known speed, contact is lost with a large error, and the windows have
sharp edges:

- the impact speed is the speed along n̂ *at* the first-contact tick, the
  backward difference ``(p[i] − p[i−1]) · n̂ / T``;
- the tangential error counts only ticks in contact (σ(λ) = 1), not the
  ticks after first contact on which contact is lost;
- the steady window is exactly the last 0.5 s (or the given interval, ends
  included);
- the peak torque is the commanded one, before saturation;
- the free-motion RMS error is translational only, before first contact.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hic.logs.metrics import compute_metrics
from hic.sim.loop import SimulationLog

PERIOD = 0.01
"""Control period of the logs [s]."""

ATOL = 1e-12
"""Hand-computed metrics: round-off only."""

NORMAL = np.array([0.6, 0.8])
"""n̂ of the logs, not along a world axis."""

TANGENT = np.array([0.8, -0.6])
"""The tangent ⟂ NORMAL."""


def make_log(
    *,
    position,
    force_normal,
    error=None,
    tau=None,
    tau_unsaturated=None,
    saturated=None,
    force_desired=20.0,
    true_force=False,
) -> SimulationLog:
    """A planar log (k = 2) with n̂ = NORMAL, contact where λ > 0.

    With ``true_force`` the log also carries the true λ (equal to the measured
    one, an ideal sensor), as a simulation's does; the metrics then take the
    contact events from it.
    """
    position = np.asarray(position, dtype=float)
    force_normal = np.asarray(force_normal, dtype=float)
    n = len(force_normal)
    m = 2 if error is None else np.shape(error)[1]
    zeros = np.zeros((n, 2))
    rotation = np.array([TANGENT, NORMAL])
    fields = {
        "time": np.arange(n) * PERIOD,
        "q": zeros.copy(),
        "v": zeros.copy(),
        "position": np.column_stack([position, np.zeros(n)]),
        "position_desired": zeros.copy(),
        "error_world": np.zeros((n, m)) if error is None else np.asarray(error, dtype=float),
        "normal": np.tile(NORMAL, (n, 1)),
        "constraint_rotation": np.tile(rotation, (n, 1, 1)),
        "force": force_normal[:, None] * NORMAL,
        "force_normal": force_normal,
        "force_desired": np.full(n, force_desired),
        "in_contact": force_normal > 0.0,
        "tau": zeros.copy() if tau is None else np.asarray(tau, dtype=float),
        "tau_unsaturated": (
            zeros.copy() if tau_unsaturated is None else np.asarray(tau_unsaturated, dtype=float)
        ),
        "saturated": np.zeros(n, dtype=bool) if saturated is None else np.asarray(saturated),
        "control_period": PERIOD,
    }
    if true_force:  # a simulation's log: the plant's true force, here the measured one
        fields["force_normal_true"] = force_normal.copy()
        fields["force_true"] = fields["force"].copy()
    for field in dataclasses.fields(SimulationLog):
        required = field.default is dataclasses.MISSING
        if required and field.default_factory is dataclasses.MISSING and field.name not in fields:
            # A signal the log requires since these tests were written: an ideal sensor's value.
            kind = next((name for name in ("force_normal", "force") if name in field.name), None)
            fields[field.name] = np.zeros(n) if kind is None else fields[kind].copy()
    return SimulationLog(**fields)


def approach_log(n: int = 40, first: int = 10):
    """Approach at 0.05 m/s along n̂, contact from tick ``first``, then a slower creep."""
    steps = np.where(np.arange(n) <= first, 0.05, 0.004) * PERIOD  # [m] per tick along n̂
    steps[0] = 0.0
    along = np.cumsum(steps)
    position = along[:, None] * NORMAL + 0.3 * np.arange(n)[:, None] * PERIOD * TANGENT
    force = np.where(np.arange(n) >= first, 20.0, 0.0)
    return position, force


@pytest.fixture(params=[False, True], ids=["measured_force", "true_force"])
def true_force(request) -> bool:
    """Each metric from a log without the true force (a user's loop) and with it."""
    return request.param


def test_impact_speed_is_the_normal_speed_at_the_first_contact_tick(true_force):
    position, force = approach_log()
    metrics = compute_metrics(
        make_log(true_force=true_force, position=position, force_normal=force)
    )
    assert metrics.first_contact_time_s == pytest.approx(10 * PERIOD)
    # The step into tick 10 is 0.05 m/s along n̂ (the tangential 0.3 m/s does not count);
    # the next tick creeps at 0.004 m/s.
    np.testing.assert_allclose(metrics.impact_speed_m_s, 0.05, atol=ATOL)


def test_impact_speed_away_from_the_surface_is_negative(true_force):
    position, force = approach_log()
    position = position.copy()
    position[10] = position[9] - 0.02 * PERIOD * NORMAL  # contact reported while moving out
    metrics = compute_metrics(
        make_log(true_force=true_force, position=position, force_normal=force)
    )
    np.testing.assert_allclose(metrics.impact_speed_m_s, -0.02, atol=ATOL)


def test_tangential_error_ignores_the_ticks_where_contact_is_lost(true_force):
    n = 60
    position = np.zeros((n, 2))
    force = np.zeros(n)
    force[10:] = 20.0
    force[30:33] = 0.0  # contact lost for three ticks, then regained
    force[50:] = 0.0  # and lost for good
    error = np.zeros((n, 2))
    error[:10] = 0.01 * TANGENT  # before contact: free-motion error, not counted
    error[15] = 0.002 * TANGENT + 0.4 * NORMAL  # in contact: 2 mm tangential
    error[31] = 0.05 * TANGENT  # lost contact: not counted
    error[55] = 0.07 * TANGENT  # lost for good: not counted
    metrics = compute_metrics(
        make_log(true_force=true_force, position=position, force_normal=force, error=error)
    )
    np.testing.assert_allclose(metrics.max_tangential_error_contact_m, 0.002, atol=ATOL)
    assert metrics.contact_losses == 2  # the final loss, never regained, counts too
    np.testing.assert_allclose(metrics.rms_tracking_error_free_m, 0.01, atol=ATOL)


def test_free_motion_error_is_translational_before_first_contact(true_force):
    """Pose logs (m = 6): the rotational rows do not enter the free-motion RMS [m]."""
    n = 20
    force = np.zeros(n)
    force[8:] = 20.0
    error = np.zeros((n, 6))
    error[:8, :2] = [0.003, 0.004]  # 5 mm
    error[:8, 3:] = 0.2  # [rad]
    error[8:, :2] = [0.03, 0.04]  # in contact: not free motion
    metrics = compute_metrics(
        make_log(true_force=true_force, position=np.zeros((n, 2)), force_normal=force, error=error)
    )
    np.testing.assert_allclose(metrics.rms_tracking_error_free_m, 0.005, atol=ATOL)


def test_steady_window_is_exactly_the_last_half_second(true_force):
    n = 100  # 0.99 s: the window is ticks 50 to 99
    force = np.full(n, 20.0)
    force[0] = 0.0
    force[49] = 26.0  # 0.49 s: just outside the window
    force[50] = 21.5  # 0.50 s: its first tick
    metrics = compute_metrics(
        make_log(true_force=true_force, position=np.zeros((n, 2)), force_normal=force)
    )
    np.testing.assert_allclose(metrics.steady_force_error_n, 1.5, atol=ATOL)
    assert metrics.peak_force_n == pytest.approx(26.0)


def test_steady_interval_includes_both_ends(true_force):
    n = 100
    force = np.full(n, 20.0)
    force[0] = 0.0
    force[[19, 41]] = 30.0  # just outside [0.2, 0.4] s
    force[20] = 20.5
    force[40] = 19.0
    metrics = compute_metrics(
        make_log(true_force=true_force, position=np.zeros((n, 2)), force_normal=force),
        steady_interval_s=(0.2, 0.4),
    )
    np.testing.assert_allclose(metrics.steady_force_error_n, 1.0, atol=ATOL)


def test_peak_torque_is_the_commanded_torque_before_saturation(true_force):
    tau_unsaturated = np.array([[60.0, -4.0], [10.0, 22.0], [-3.0, 1.0]])
    tau = np.clip(tau_unsaturated, [-45.0, -15.0], [45.0, 15.0])  # what the arm got
    metrics = compute_metrics(
        make_log(
            true_force=true_force,
            position=np.zeros((3, 2)),
            force_normal=np.zeros(3),
            tau=tau,
            tau_unsaturated=tau_unsaturated,
            saturated=[True, True, False],
        )
    )
    assert metrics.peak_torque_nm == [60.0, 22.0]
    assert metrics.saturated
