"""The contact detector: tare, hysteresis, dwell, low-pass and distance gate."""

from __future__ import annotations

import numpy as np
import pytest

from hic.control.contact import ContactDetection, ContactDetector
from hic.exceptions import InvalidParameter

PERIOD = 0.002
NORMAL = np.array([0.0, 0.0, 1.0])
ATOL = 1e-12


def _run(detector, forces, distances):
    decisions = []
    for force, distance in zip(forces, distances, strict=True):
        decisions.append(detector.propose(np.asarray(force, dtype=float), NORMAL, distance))
        detector.commit()
    return decisions


def _normal_forces(values):
    return [(0.0, 0.0, value) for value in values]


def test_paper_detection_is_the_bare_sign_test():
    detector = ContactDetector(ContactDetection.paper(), PERIOD, 3)
    decisions = _run(detector, _normal_forces([0.0, 1e-9, -1e-9, 5.0, 0.0]), [-1.0] * 5)
    assert [d.in_contact for d in decisions] == [False, True, False, True, False]
    # The paper feeds the measured force also in free motion.
    np.testing.assert_allclose(decisions[2].force_world, [0.0, 0.0, -1e-9])


def test_default_with_an_ideal_sensor_switches_at_first_touch():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    decisions = _run(
        detector, _normal_forces([0.0, 0.0, 0.5, 20.0, 0.0]), [-0.1, -0.01, 0.0, 0.0, 0.0]
    )
    assert [d.in_contact for d in decisions] == [False, False, True, True, False]


def test_distance_gate_refuses_contact_far_from_the_surface():
    detector = ContactDetector(ContactDetection(distance_gate_m=0.005, auto_tare=False), PERIOD, 3)
    far = detector.propose(np.array([0.0, 0.0, 30.0]), NORMAL, -0.0051)
    assert not far.in_contact and far.gated
    near = detector.propose(np.array([0.0, 0.0, 30.0]), NORMAL, -0.0049)
    assert near.in_contact and not near.gated


def test_propose_does_not_change_the_detector_until_commit():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    detector.propose(np.array([0.0, 0.0, 30.0]), NORMAL, 0.0)
    assert not detector.in_contact
    detector.commit()
    assert detector.in_contact


def test_auto_tare_learns_the_bias_and_noise_in_free_motion():
    rng = np.random.default_rng(0)
    bias = np.array([0.5, -1.0, 3.0])
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    forces = bias + rng.normal(0.0, 0.5, (600, 3))
    decisions = _run(detector, forces, [-0.1] * 600)
    np.testing.assert_allclose(detector.bias, bias, atol=0.1)
    assert detector.noise_std == pytest.approx(0.5, rel=0.1)
    assert not any(d.in_contact for d in decisions)
    on, off = detector.thresholds()
    assert on == pytest.approx(5 * detector.noise_std)
    assert off == pytest.approx(detector.noise_std)
    assert detector.thresholds(behind_surface=True)[0] == pytest.approx(2 * detector.noise_std)
    # Near the surface, the tared noise does not trigger contact; a real force does.
    near = _run(detector, bias + rng.normal(0.0, 0.5, (200, 3)), [-0.001] * 200)
    assert not any(d.in_contact for d in near)
    touch = _run(detector, [bias + np.array([0.0, 0.0, 20.0])], [0.0])
    assert touch[0].in_contact
    np.testing.assert_allclose(touch[0].force_world, [0.0, 0.0, 20.0], atol=0.1)


def test_no_tare_inside_the_gate():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    _run(detector, [(0.0, 0.0, 3.0)] * 50, [-0.001] * 50)
    np.testing.assert_allclose(detector.bias, 0.0, atol=ATOL)


def test_explicit_tare_fixes_the_bias():
    detector = ContactDetector(ContactDetection(auto_tare=True), PERIOD, 3)
    detector.tare(np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 5.0]]))
    np.testing.assert_allclose(detector.bias, [1.0, 2.0, 4.0])
    _run(detector, [(0.0, 0.0, 0.0)] * 20, [-0.1] * 20)  # the auto-tare does not move it
    np.testing.assert_allclose(detector.bias, [1.0, 2.0, 4.0])
    assert detector.noise_std == pytest.approx(np.sqrt(1.0 / 3.0))
    detector.reset()
    np.testing.assert_allclose(detector.bias, 0.0)


def test_hysteresis_with_fixed_thresholds():
    params = ContactDetection(on_threshold=5.0, off_threshold=2.0, noise_factor=0.0)
    detector = ContactDetector(params, PERIOD, 3)
    values = [4.0, 6.0, 3.0, 2.5, 1.9, 4.0, 5.1]
    decisions = _run(detector, _normal_forces(values), [0.0] * len(values))
    assert [d.in_contact for d in decisions] == [False, True, True, True, False, False, True]


def test_dwell_delays_the_switch():
    params = ContactDetection(on_threshold=1.0, off_threshold=1.0, noise_factor=0.0, dwell_s=0.004)
    detector = ContactDetector(params, PERIOD, 3)
    values = [5.0, 5.0, 5.0, 0.0, 5.0, 0.0, 0.0, 0.0]
    decisions = _run(detector, _normal_forces(values), [0.0] * len(values))
    # Two ticks (4 ms) of dwell: a state must be wanted three ticks in a row.
    assert [d.in_contact for d in decisions] == [False, False, True, True, True, True, True, False]


def test_low_pass_smooths_the_decision_only():
    params = ContactDetection(
        on_threshold=10.0, off_threshold=5.0, noise_factor=0.0, filter_cutoff_hz=20.0
    )
    detector = ContactDetector(params, PERIOD, 3)
    decisions = _run(detector, _normal_forces([20.0] * 3), [0.0] * 3)
    # One 20 N sample: the filtered λ is 20 (1 − e^(−2π·20·T)) ≈ 4.9 N, below 10 N.
    assert not decisions[0].in_contact
    assert decisions[2].in_contact
    # The force loop gets the raw (tared) force once in contact.
    np.testing.assert_allclose(decisions[2].force_world, [0.0, 0.0, 20.0])


def test_free_motion_feeds_no_force_to_the_loop():
    detector = ContactDetector(ContactDetection(on_threshold=5.0, off_threshold=1.0), PERIOD, 3)
    decision = detector.propose(np.array([1.0, 2.0, 3.0]), NORMAL, 0.0)
    assert not decision.in_contact
    np.testing.assert_allclose(decision.force_world, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"on_threshold": -1.0}, "on_threshold"),
        ({"on_threshold": True}, "on_threshold"),
        ({"off_threshold": 2.0, "on_threshold": 1.0}, "off_threshold"),
        ({"noise_factor": float("nan")}, "noise_factor"),
        ({"noise_std": -0.1}, "noise_std"),
        ({"dwell_s": "0.1"}, "dwell_s"),
        ({"filter_cutoff_hz": 0.0}, "filter_cutoff_hz"),
        ({"distance_gate_m": -0.01}, "distance_gate_m"),
        ({"auto_tare": 1}, "auto_tare"),
        ({"tare_time_constant_s": 0.0}, "tare_time_constant_s"),
        ({"max_force_hold_s": float("inf")}, "max_force_hold_s"),
        ({"force_in_free_motion": None}, "force_in_free_motion"),
    ],
)
def test_bad_parameters_name_the_field(kwargs, name):
    with pytest.raises(InvalidParameter, match=f"^{name}"):
        ContactDetection(**kwargs)
