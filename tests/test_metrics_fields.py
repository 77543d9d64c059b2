"""hic.logs.metrics: the fields the other metrics tests leave out, from hand-made logs.

False contacts against the true force (at exactly 0 N too), bridged force
samples, the free-motion error of a run that starts in contact, the RMS of
the steady error, the steady interval's error, and ``to_dict``.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.exceptions import InvalidParameter
from hic.logs.metrics import RunMetrics, compute_metrics
from hic.sim.loop import SimulationLog

PERIOD = 0.01
"""Sample period of the hand-made logs [s]."""
ATOL = 1e-12


def _log(in_contact, force, *, force_true=None, force_held=None, error=None):
    in_contact = np.asarray(in_contact, dtype=bool)
    n = in_contact.size
    force = np.asarray(force, dtype=float)
    normal = np.tile([0.0, 1.0], (n, 1))
    return SimulationLog(
        time=np.arange(n) * PERIOD,
        q=np.zeros((n, 2)),
        v=np.zeros((n, 2)),
        position=np.zeros((n, 3)),
        position_desired=np.zeros((n, 2)),
        error_world=np.zeros((n, 2)) if error is None else np.asarray(error, dtype=float),
        normal=normal,
        constraint_rotation=np.tile(np.eye(2), (n, 1, 1)),
        force=normal * force[:, None],
        force_normal=force,
        force_desired=np.full(n, 20.0),
        in_contact=in_contact,
        tau=np.zeros((n, 2)),
        tau_unsaturated=np.zeros((n, 2)),
        saturated=np.zeros(n, dtype=bool),
        control_period=PERIOD,
        force_normal_true=None if force_true is None else np.asarray(force_true, dtype=float),
        force_held=None if force_held is None else np.asarray(force_held, dtype=bool),
    )


def test_false_contacts_are_ticks_of_sigma_1_without_a_true_force():
    contact = [0, 1, 1, 1, 1, 0, 1]
    true = [0.0, 0.0, -1.0, 0.5, 20.0, 20.0, 0.0]  # σ = 1 at 0, −1 and 0 N: three
    metrics = compute_metrics(_log(contact, np.full(7, 20.0), force_true=true))
    assert metrics.false_contact_ticks == 3
    # Contact and peak come from the true force when it is logged.
    assert metrics.first_contact_time_s == pytest.approx(3 * PERIOD)
    assert metrics.peak_force_n == 20.0
    assert metrics.contact_losses == 1


def test_without_a_true_force_there_are_no_false_contacts_and_sigma_is_contact():
    metrics = compute_metrics(_log([0, 1, 1, 0, 1], [0.0, -5.0, 3.0, 0.0, 1.0]))
    assert metrics.false_contact_ticks == 0
    assert metrics.first_contact_time_s == pytest.approx(PERIOD)
    assert metrics.contact_losses == 1
    assert metrics.peak_force_n == 3.0


def test_a_true_force_of_exactly_zero_is_no_contact():
    metrics = compute_metrics(_log([0, 0, 0], [0.0, 0.0, 0.0], force_true=[0.0, 0.0, 0.5]))
    assert metrics.first_contact_time_s == pytest.approx(2 * PERIOD)
    assert (
        compute_metrics(_log([0, 0], [0.0, 0.0], force_true=[0.0, 0.0])).first_contact_time_s
        is None
    )


def test_bridged_force_samples_are_counted():
    metrics = compute_metrics(_log([0] * 5, np.zeros(5), force_held=[0, 1, 1, 0, 1]))
    assert metrics.force_held_ticks == 3
    assert compute_metrics(_log([0] * 5, np.zeros(5))).force_held_ticks == 0


def test_a_run_in_contact_from_its_first_tick_has_no_free_motion_error():
    error = np.tile([0.3, 0.4], (4, 1))
    metrics = compute_metrics(_log([1, 1, 1, 1], np.full(4, 20.0), error=error))
    assert metrics.rms_tracking_error_free_m == 0.0
    assert metrics.impact_speed_m_s == 0.0


def test_the_steady_rms_error_is_the_root_mean_square():
    force = np.array([0.0, 20.0, 21.0, 17.0, 20.0, 24.0])  # errors 1, −3, 0, 4 at the end
    metrics = compute_metrics(_log(force > 0.0, force), steady_window_s=4 * PERIOD)
    assert metrics.steady_force_rms_error_n == pytest.approx(np.sqrt((1 + 9 + 0 + 16) / 4))
    assert metrics.steady_force_error_n == pytest.approx(4.0)


def test_a_steady_interval_outside_the_run_names_the_run():
    log = _log([0, 1, 1, 1], [0.0, 20.0, 20.0, 20.0])
    with pytest.raises(
        InvalidParameter,
        match=r"^steady_interval_s: expected an interval inside the run \[0, 0\.03\] s, "
        r"got \(1\.0, 2\.0\)",
    ):
        compute_metrics(log, steady_interval_s=(1.0, 2.0))


def test_to_dict_is_the_fields():
    metrics = compute_metrics(_log([0, 1, 1], [0.0, 20.0, 20.0]))
    data = metrics.to_dict()
    assert set(data) == set(RunMetrics.__dataclass_fields__)
    assert data["contact_switches"] == 1 and data["peak_force_n"] == 20.0


def test_the_impact_speed_at_a_contact_on_the_second_tick():
    log = _log([0, 1, 1], [0.0, 20.0, 20.0])
    log.position[1, 1] = 0.004  # 4 mm along n̂ in one period
    assert compute_metrics(log).impact_speed_m_s == pytest.approx(0.004 / PERIOD)


def test_the_tangential_error_is_the_largest_of_the_ticks_not_their_sum():
    error = np.zeros((4, 2))
    error[1] = [0.003, 0.0]  # tangential (t̂ is x here)
    error[2] = [0.004, 0.1]  # the normal part is ignored
    metrics = compute_metrics(_log([0, 1, 1, 1], [0.0, 20.0, 20.0, 20.0], error=error))
    assert metrics.max_tangential_error_contact_m == pytest.approx(0.004)


def test_a_steady_interval_includes_a_tick_at_its_start():
    force = np.array([0.0, 20.0, 26.0, 20.0, 20.0, 20.0])
    log = _log(force > 0.0, force)
    metrics = compute_metrics(log, steady_interval_s=(float(log.time[2]), float(log.time[4])))
    assert metrics.steady_force_error_n == pytest.approx(6.0)
