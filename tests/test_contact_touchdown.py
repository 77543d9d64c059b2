"""hic.control.contact: the release (one clean switch at touchdown), its compiled twin, the ticks.

The switch rule of S (``compute_switch``): contact starts at the first tick
above the on-threshold and ends only after λ has stayed below the
off-threshold for ``release_s``, or, clear of the surface (farther than the
distance gate), after the dwell alone. Its C++ twin (``contact::
compute_switch``, ``contact::release_ticks``) and the whole detector with a
release (``contact::propose``) agree with the Python at 1e-12 on random
inputs, in the style of tests/test_native_concepts.py. The metrics give
the tick of each switch (``RunMetrics.contact_switch_ticks``).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hic import _core
from hic.control.backends.native import fill
from hic.control.contact import (
    TOUCHDOWN_RELEASE_S,
    ContactDetection,
    ContactDetector,
    compute_switch,
    release_ticks,
)
from hic.exceptions import InvalidParameter
from hic.logs.metrics import compute_metrics
from hic.sim.loop import SimulationLog

ATOL = 1e-12
"""The compiled and the readable detectors agree to this."""
PERIOD = 0.002
"""Control period [s]."""
NORMAL = np.array([0.0, 0.0, 1.0])
GATE = 0.005
"""The default distance gate [m]."""
T = _core.testing


def _push(detector: ContactDetector, force: float, distance: float) -> bool:
    """σ after one committed step with a normal force [N] at a signed distance [m]."""
    decision = detector.propose(force * NORMAL, NORMAL, distance)
    detector.commit()
    return decision.in_contact


def test_the_touchdown_preset_is_the_defaults_with_a_release():
    preset = ContactDetection.touchdown()
    assert preset.release_s == TOUCHDOWN_RELEASE_S
    assert preset.dwell_s == 0.0  # no delay on the way in
    assert preset.distance_gate_m == ContactDetection().distance_gate_m
    assert ContactDetection.touchdown(0.02, on_threshold=1.0, off_threshold=0.5).release_s == 0.02
    assert ContactDetection().release_s == 0.0  # off by default: the paper's symmetric test


def test_contact_starts_at_once_and_ends_after_the_release():
    ticks = release_ticks(0.01, PERIOD)
    assert ticks == 5
    detector = ContactDetector(ContactDetection.touchdown(0.01), PERIOD, 3)
    assert _push(detector, 20.0, 0.0)  # on at the first tick
    # λ drops out for 5 ticks (the release), comes back: no switch.
    assert all(_push(detector, 0.0, 0.0) for _ in range(ticks))
    assert _push(detector, 20.0, 0.0)
    # A drop-out of 6 ticks ends contact at the 6th.
    states = [_push(detector, 0.0, 0.0) for _ in range(ticks + 1)]
    assert states == [True] * ticks + [False]
    assert _push(detector, 20.0, 0.0)  # and it starts again at once


def test_clear_of_the_surface_ends_contact_without_the_release():
    detector = ContactDetector(ContactDetection.touchdown(0.1), PERIOD, 3)
    assert _push(detector, 20.0, 0.0)
    assert _push(detector, 0.0, -GATE)  # at the gate: contact possible, the release holds σ
    assert not _push(detector, 0.0, -GATE - 1e-4)  # beyond it: off at once
    # A force beyond the gate is a fault, not a contact (gated), also under the release.
    detector = ContactDetector(ContactDetection.touchdown(0.1, auto_tare=False), PERIOD, 3)
    assert _push(detector, 20.0, 0.0)
    decision = detector.propose(20.0 * NORMAL, NORMAL, -GATE - 1e-4)
    assert not decision.in_contact and decision.gated


def test_without_a_gate_only_the_release_ends_contact():
    detector = ContactDetector(
        ContactDetection.touchdown(0.004, distance_gate_m=None, auto_tare=False), PERIOD, 3
    )
    assert _push(detector, 20.0, -1.0)
    assert [_push(detector, 0.0, -1.0) for _ in range(3)] == [True, True, False]


def test_the_release_counts_ticks_in_a_row():
    detector = ContactDetector(ContactDetection.touchdown(0.006), PERIOD, 3)  # 3 ticks
    assert _push(detector, 20.0, 0.0)
    for _ in range(10):  # two ticks out, one in: never 4 in a row
        assert _push(detector, 0.0, 0.0) and _push(detector, 0.0, 0.0)
        assert _push(detector, 20.0, 0.0)


def test_a_dwell_longer_than_the_release_applies_both_ways():
    detector = ContactDetector(ContactDetection(dwell_s=3 * PERIOD, release_s=PERIOD), PERIOD, 3)
    assert [_push(detector, 20.0, 0.0) for _ in range(4)] == [False, False, False, True]
    assert [_push(detector, 0.0, 0.0) for _ in range(4)] == [True, True, True, False]


def test_the_release_is_a_non_negative_time():
    with pytest.raises(InvalidParameter, match=r"^release_s"):
        ContactDetection(release_s=-0.01)


@pytest.mark.parametrize("period", [1e-3, 2e-3, 1.0 / 3.0e3])
def test_release_ticks_twin(period):
    rng = np.random.default_rng(11)
    halves = [(n + 0.5) * period for n in range(6)]  # round half to even in both
    for release in [0.0, *halves, *rng.uniform(0.0, 0.2, 50)]:
        assert T.release_ticks(release, period) == release_ticks(release, period), release


def test_compute_switch_twin():
    for in_contact, wanted, clear in itertools.product((False, True), repeat=3):
        for candidate, dwell, release in itertools.product(range(5), range(4), range(6)):
            args = (in_contact, wanted, candidate, dwell, release, clear)
            assert T.compute_switch(*args) == tuple(compute_switch(*args)), args


@pytest.mark.parametrize("dwell_s", [0.0, 0.002])
def test_the_detector_with_a_release_against_its_compiled_twin(dwell_s):
    rng = np.random.default_rng(12)
    params = ContactDetection(
        on_threshold=1.0,
        off_threshold=0.5,
        dwell_s=dwell_s,
        release_s=0.005,
        distance_gate_m=0.01,
        auto_tare=False,  # (the tare's twin: tests/test_native_concepts.py)
    )
    period, k = 1e-3, 3
    detector = ContactDetector(params, period, k)
    native = fill(_core.ContactParams(), params, params.timing(period))
    assert native.release_s == params.release_s and native.control_period == period
    state = _core.DetectorState()
    switches, pressing = 0, False
    for tick in range(1000):
        # Contact in bursts, drop-outs of a few ticks, one tick in 20 beyond the gate.
        if rng.random() < (0.3 if pressing else 0.15):
            pressing = not pressing
        force = rng.normal(size=k) * 0.3 + (6.0 * NORMAL if pressing else 0.0)
        normal = NORMAL + rng.normal(size=k) * 0.05
        normal /= np.linalg.norm(normal)
        distance = rng.uniform(-0.02, -0.0101) if rng.random() < 0.05 else rng.uniform(-0.01, 0.002)
        decision = detector.propose(force, normal, distance)
        in_contact, gated, tared, state = T.propose_contact(native, state, force, normal, distance)
        switches += in_contact != detector.in_contact
        detector.commit()
        assert (in_contact, gated) == (decision.in_contact, decision.gated), tick
        np.testing.assert_allclose(tared, decision.force_world, rtol=0, atol=ATOL)
        assert state.candidate_ticks == detector._state.candidate_ticks, tick
    assert switches > 30  # the random inputs did exercise the rule


def _log(in_contact: list[int], record_every: int = 1) -> SimulationLog:
    contact = np.asarray(in_contact, dtype=bool)
    n = contact.size
    force = np.where(contact, 10.0, 0.0)
    normal = np.tile([0.0, 1.0], (n, 1))
    return SimulationLog(
        time=np.arange(n) * PERIOD * record_every,
        q=np.zeros((n, 2)),
        v=np.zeros((n, 2)),
        position=np.zeros((n, 3)),
        position_desired=np.zeros((n, 2)),
        error_world=np.zeros((n, 2)),
        normal=normal,
        constraint_rotation=np.tile(np.eye(2), (n, 1, 1)),
        force=normal * force[:, None],
        force_normal=force,
        force_desired=np.full(n, 10.0),
        in_contact=contact,
        tau=np.zeros((n, 2)),
        tau_unsaturated=np.zeros((n, 2)),
        saturated=np.zeros(n, dtype=bool),
        control_period=PERIOD,
        record_every=record_every,
    )


@pytest.mark.parametrize(
    ("pattern", "ticks"),
    [
        ([0, 0, 1, 1, 0, 1, 1], [2, 4, 5]),
        ([1, 1, 0, 0], [2]),
        ([0, 0, 0], []),
        ([1, 1, 1], []),
    ],
)
def test_the_metrics_give_the_tick_of_each_switch(pattern, ticks):
    metrics = compute_metrics(_log(pattern))
    assert metrics.contact_switch_ticks == ticks
    assert metrics.contact_switches == len(ticks)
    assert metrics.to_dict()["contact_switch_ticks"] == ticks


def test_the_switch_ticks_of_a_decimated_log_are_control_ticks():
    metrics = compute_metrics(_log([0, 0, 1, 1, 0], record_every=5))
    assert metrics.contact_switch_ticks == [10, 20]
