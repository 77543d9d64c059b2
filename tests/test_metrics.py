"""Metrics computed from a hand-made log."""

from __future__ import annotations

import numpy as np
import pytest

from hic.logs.metrics import compute_metrics, tangential_error
from hic.sim.loop import SimulationLog

PERIOD = 0.01


def _log(force, contact, error=None, tau=None, saturated=None):
    n = len(force)
    normal = np.tile([0.0, 1.0], (n, 1))
    return SimulationLog(
        time=np.arange(n) * PERIOD,
        q=np.zeros((n, 2)),
        v=np.zeros((n, 2)),
        position=np.zeros((n, 3)),
        position_desired=np.zeros((n, 2)),
        error_world=np.zeros((n, 2)) if error is None else np.asarray(error, dtype=float),
        normal=normal,
        constraint_rotation=np.tile([[1.0, 0.0], [0.0, 1.0]], (n, 1, 1)),
        force=normal * np.asarray(force, dtype=float)[:, None],
        force_normal=np.asarray(force, dtype=float),
        force_desired=np.full(n, 20.0),
        in_contact=np.asarray(contact, dtype=bool),
        tau=np.zeros((n, 2)) if tau is None else np.asarray(tau, dtype=float),
        tau_unsaturated=np.zeros((n, 2)) if tau is None else np.asarray(tau, dtype=float),
        saturated=np.zeros(n, dtype=bool) if saturated is None else np.asarray(saturated),
        control_period=PERIOD,
    )


def test_contact_metrics_from_a_known_log():
    n = 100
    force = np.zeros(n)
    force[20:] = 20.0
    force[30] = 35.0
    force[40:42] = 0.0  # one loss of contact
    force[-10] = 20.05
    contact = force > 0.0
    error = np.zeros((n, 2))
    error[:20] = [0.003, 0.004]  # 5 mm in free motion
    error[50] = [0.001, 0.5]  # normal error is ignored in contact
    metrics = compute_metrics(_log(force, contact, error))
    assert metrics.first_contact_time_s == pytest.approx(0.2)
    assert metrics.peak_force_n == pytest.approx(35.0)
    assert metrics.contact_losses == 1
    assert metrics.steady_force_error_n == pytest.approx(0.05)
    assert metrics.max_tangential_error_contact_m == pytest.approx(0.001)
    assert metrics.rms_tracking_error_free_m == pytest.approx(0.005)


def test_no_contact():
    metrics = compute_metrics(_log(np.zeros(10), np.zeros(10)))
    assert metrics.first_contact_time_s is None
    assert metrics.steady_force_error_n is None
    assert metrics.max_tangential_error_contact_m is None
    assert metrics.contact_losses == 0


def test_peak_torque_per_joint_and_saturation():
    tau = np.array([[1.0, -3.0], [-2.0, 0.5]])
    metrics = compute_metrics(_log(np.zeros(2), np.zeros(2), tau=tau, saturated=[False, True]))
    assert metrics.peak_torque_nm == [2.0, 3.0]
    assert metrics.saturated


def test_tangential_error_removes_the_normal_part():
    log = _log(np.zeros(1), np.zeros(1), error=[[0.2, 0.7]])
    np.testing.assert_allclose(tangential_error(log), [[0.2, 0.0]])
