"""hic.logs.metrics: contact_switches counts S switching off as well as on.

A log with a loss of contact and a re-contact switches on, off and on
again: three switches (one loss, in ``contact_losses``).
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.logs.metrics import compute_metrics
from hic.sim.loop import SimulationLog

PERIOD = 0.01
"""Sample period of the hand-made logs [s]."""


def _log(in_contact, force=None, force_true=None):
    in_contact = np.asarray(in_contact, dtype=bool)
    n = in_contact.size
    force = np.where(in_contact, 20.0, 0.0) if force is None else np.asarray(force, dtype=float)
    normal = np.tile([0.0, 1.0], (n, 1))
    return SimulationLog(
        time=np.arange(n) * PERIOD,
        q=np.zeros((n, 2)),
        v=np.zeros((n, 2)),
        position=np.zeros((n, 3)),
        position_desired=np.zeros((n, 2)),
        error_world=np.zeros((n, 2)),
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
    )


@pytest.mark.parametrize(
    ("pattern", "switches", "losses"),
    [
        ([0, 0, 1, 1, 1, 0, 0, 1, 1, 1], 3, 1),  # on, loss, re-contact
        ([0, 1, 1, 0, 0, 0], 2, 1),  # on and off: ends out of contact
        ([1, 1, 0, 1, 0, 1, 1], 4, 2),  # starts in contact, two losses
        ([0, 0, 1, 1, 1, 1], 1, 0),  # one touch, kept
        ([0, 0, 0, 0], 0, 0),
        ([1, 1, 1], 0, 0),
    ],
)
def test_contact_switches_count_both_directions(pattern, switches, losses):
    metrics = compute_metrics(_log(pattern))
    assert metrics.contact_switches == switches
    assert metrics.contact_losses == losses


def test_contact_switches_follow_s_not_the_true_force():
    # σ chatters while the true force stays on: the switches are S's, the losses the force's.
    contact = [0, 1, 0, 1, 0, 1, 1]
    force = [0.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0]
    metrics = compute_metrics(_log(contact, force, force_true=force))
    assert metrics.contact_switches == 5
    assert metrics.contact_losses == 0
