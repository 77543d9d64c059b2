"""hic.control.contact: the detector's parameters, its boundaries and its transactional state.

The thresholds in front of and behind the surface, the distance gate at
exactly −gate, a known noise, the dwell counter after a switch, the low-pass
starting at rest, propose/commit/reset, and the parameters' errors.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hic.control.contact import ContactDetection, ContactDetector
from hic.exceptions import InvalidParameter

PERIOD = 0.002
"""Control period [s]."""
NORMAL = np.array([0.0, 0.0, 1.0])
GATE = 0.005
"""The default distance gate [m]."""
ATOL = 1e-12


def _push(detector, force, distance):
    """One committed step with a normal force [N] at a signed distance [m]."""
    decision = detector.propose(force * NORMAL, NORMAL, distance)
    detector.commit()
    return decision


def test_the_paper_detection_is_the_bare_sign_test_and_nothing_else():
    paper = ContactDetection.paper(threshold=3.0)
    assert (paper.on_threshold, paper.off_threshold) == (3.0, 3.0)
    assert paper.noise_factor == 0.0
    assert paper.distance_gate_m is None
    assert paper.auto_tare is False
    assert paper.force_in_free_motion is True
    assert ContactDetection.paper().on_threshold == 0.0


def test_timing_in_ticks():
    detection = ContactDetection(dwell_s=0.01, filter_cutoff_hz=20.0, tare_time_constant_s=0.5)
    timing = detection.timing(PERIOD)
    assert timing.dwell_ticks == 5
    assert timing.smoothing == pytest.approx(1.0 - math.exp(-2.0 * math.pi * 20.0 * PERIOD))
    assert timing.tare_max_samples == 250
    assert ContactDetection().timing(PERIOD).smoothing == 1.0
    # A memory shorter than half a period still keeps one sample.
    assert ContactDetection(tare_time_constant_s=0.0009).timing(PERIOD).tare_max_samples == 1


def test_the_detector_keeps_its_period_and_size():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    assert detector.control_period == PERIOD
    assert detector.force_dimension == 3
    assert detector.noise_std == 0.0
    assert detector.tare_samples == 0 and not detector.tared


def test_commit_without_a_proposal_keeps_the_state():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    detector.commit()  # nothing proposed yet
    assert not detector.in_contact
    assert _push(detector, 20.0, 0.0).in_contact
    detector.commit()  # the proposal is committed once
    assert detector.in_contact
    detector.reset()
    detector.commit()
    assert not detector.in_contact
    np.testing.assert_allclose(detector.bias, 0.0)


def test_a_known_noise_sets_the_thresholds_in_propose():
    detector = ContactDetector(ContactDetection(noise_std=1.0), PERIOD, 3)
    assert not _push(detector, 4.0, -0.001).in_contact  # in front: on at 5σ = 5 N
    detector.reset()
    assert _push(detector, 6.0, -0.001).in_contact


def test_the_threshold_is_lower_at_and_behind_the_surface():
    # σ = 1 N: 5 N in front, 2 N at or behind the surface (signed distance >= 0).
    for distance, expected in ((-0.001, False), (0.0, True), (0.0005, True), (1.5, True)):
        detector = ContactDetector(ContactDetection(noise_std=1.0), PERIOD, 3)
        assert _push(detector, 3.0, distance).in_contact is expected, distance


def test_the_gate_is_inclusive_at_minus_gate():
    # At exactly −gate a contact is possible and the automatic tare does not run.
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    decision = _push(detector, 20.0, -GATE)
    assert decision.in_contact and decision.gated is False
    assert detector.tare_samples == 0
    beyond = ContactDetector(ContactDetection(auto_tare=False), PERIOD, 3)
    decision = _push(beyond, 20.0, -GATE - 1e-6)
    assert not decision.in_contact and decision.gated is True


def test_no_decision_is_gated_without_a_force():
    decision = _push(ContactDetector(ContactDetection(), PERIOD, 3), 0.0, -0.1)
    assert decision.gated is False and decision.in_contact is False


def test_the_dwell_counter_restarts_after_a_switch():
    detector = ContactDetector(ContactDetection(dwell_s=2 * PERIOD), PERIOD, 3)
    states = [_push(detector, 20.0, 0.0).in_contact for _ in range(3)]
    assert states == [False, False, True]  # on after more than 2 ticks
    states = [_push(detector, 0.0, 0.0).in_contact for _ in range(3)]
    assert states == [True, True, False]  # and off after more than 2 ticks again


def test_the_low_pass_starts_at_rest():
    detector = ContactDetector(ContactDetection(filter_cutoff_hz=10.0), PERIOD, 3)
    assert not _push(detector, 0.0, 0.0).in_contact  # a filtered λ of 0 at the start
    smoothing = ContactDetection(filter_cutoff_hz=10.0).timing(PERIOD).smoothing
    decisions = [_push(detector, 20.0, 0.0) for _ in range(2)]
    assert all(d.in_contact for d in decisions)  # 20 N s > 0 N: on at the first step
    assert smoothing < 1.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            {"on_threshold": 1.0, "off_threshold": 2.0},
            r"^off_threshold: expected a value <= on_threshold = 1\.0 N \(hysteresis\), got 2\.0",
        ),
        ({"auto_tare": 1}, r"^auto_tare: expected True or False, got 1"),
        (
            {"force_in_free_motion": "no"},
            r"^force_in_free_motion: expected True or False, got 'no'",
        ),
    ],
)
def test_parameter_errors_name_the_field_and_the_value(kwargs, match):
    with pytest.raises(InvalidParameter, match=match):
        ContactDetection(**kwargs)
