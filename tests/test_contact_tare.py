"""hic.control.contact: the tare's bias b̂ and noise σ̂, on samples whose spread is neither 0 nor 1.

With a spread of 0 or 1, σ̂ and σ̂² are the same number, and a σ̂ that is
really a variance (or a variance that is really a σ̂) passes; here the
spread is 3 N, so σ̂ = 3 N and σ̂² = 9 N² differ, and the thresholds
(5σ̂ on, σ̂ off) tell them apart too.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import hic
from hic.apps.study import PAPER_SURFACE
from hic.control.contact import ContactDetection, ContactDetector
from hic.model.inverse_kinematics import solve_position_ik
from hic.trajectory import LineTrajectory

PERIOD = 0.002
"""Control period [s]."""
NORMAL = np.array([0.0, 0.0, 1.0])
ATOL = 1e-12
"""Exact arithmetic (a mean and a variance of a few numbers) [N]."""
SPREAD = 3.0
"""The noise σ of the samples [N]: σ ≠ σ²."""
BIAS = np.array([0.5, -1.0, 2.0])
"""The sensor's bias [N]."""
CLEAR = -0.1
"""A signed distance well beyond the distance gate: the automatic tare runs [m]."""
BACKENDS = [
    "python",
    pytest.param(
        "native",
        marks=pytest.mark.skipif(
            importlib.util.find_spec("hic._core") is None, reason="hic._core is not built"
        ),
    ),
]
"""Both step backends (the compiled one where the extension is built)."""


def _samples(n: int = 400, dimension: int = 3, seed: int = 0) -> np.ndarray:
    """Samples of exactly mean ``BIAS`` and per-axis standard deviation ``SPREAD``."""
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=(n, dimension))
    noise = (noise - noise.mean(axis=0)) / noise.std(axis=0)
    return BIAS[:dimension] + SPREAD * noise


def test_tare_sets_the_noise_to_the_spread_not_its_square():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    detector.tare(_samples())
    np.testing.assert_allclose(detector.bias, BIAS, atol=ATOL)
    assert detector.noise_std == pytest.approx(SPREAD, abs=1e-9)
    assert detector.tare_samples == 400
    assert detector.tared


def test_tare_averages_the_variances_of_the_axes():
    # Per-axis spreads 1, 2 and 4 N: σ̂ = √((1 + 4 + 16) / 3), not their mean 7/3.
    samples = np.array([[1.0, 2.0, 4.0], [-1.0, -2.0, -4.0]])
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    detector.tare(samples)
    assert detector.noise_std == pytest.approx(np.sqrt(7.0), abs=ATOL)
    detector.tare(samples[:1])  # one sample: no spread
    assert detector.noise_std == 0.0
    np.testing.assert_allclose(detector.bias, samples[0], atol=ATOL)


def test_the_thresholds_scale_with_the_tared_noise():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    detector.tare(_samples())
    on, off = detector.thresholds()
    assert on == pytest.approx(5.0 * SPREAD, abs=1e-9)
    assert off == pytest.approx(SPREAD, abs=1e-9)
    assert detector.thresholds(behind_surface=True)[0] == pytest.approx(2.0 * SPREAD, abs=1e-9)
    # 20 N above the bias is past 5σ̂ = 15 N (and below 5σ̂² = 45 N): contact.
    decision = detector.propose(BIAS + 20.0 * NORMAL, NORMAL, -0.001)
    assert decision.in_contact
    np.testing.assert_allclose(decision.force_world, 20.0 * NORMAL, atol=1e-9)
    # 12 N is below 5σ̂: no contact.
    assert not detector.propose(BIAS + 12.0 * NORMAL, NORMAL, -0.001).in_contact


def test_a_known_noise_overrides_the_tared_one():
    detector = ContactDetector(ContactDetection(noise_std=0.5), PERIOD, 3)
    detector.tare(_samples())
    assert detector.noise_std == 0.5
    assert detector.thresholds() == pytest.approx((2.5, 0.5))


def test_auto_tare_is_the_population_mean_and_variance_of_the_samples():
    samples = _samples(300, seed=1)
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    for sample in samples:
        detector.propose(sample, NORMAL, CLEAR)
        detector.commit()
    assert detector.tare_samples == 300
    np.testing.assert_allclose(detector.bias, BIAS, atol=1e-9)
    assert detector.noise_std == pytest.approx(SPREAD, abs=1e-9)
    assert not detector.tared


def test_auto_tare_after_a_few_samples_is_exact():
    samples = np.array([[1.0, 0.0, 2.0], [4.0, 0.0, -2.0], [-2.0, 3.0, 0.0]])
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    for sample in samples:
        detector.propose(sample, NORMAL, CLEAR)
        detector.commit()
    np.testing.assert_allclose(detector.bias, samples.mean(axis=0), atol=ATOL)
    expected = np.sqrt(np.mean(samples.var(axis=0)))
    assert detector.noise_std == pytest.approx(expected, abs=ATOL)


def test_auto_tare_forgets_beyond_its_time_constant():
    # A memory of 10 samples: after a step of the bias, the estimate follows it.
    detection = ContactDetection(tare_time_constant_s=10 * PERIOD)
    detector = ContactDetector(detection, PERIOD, 3)
    for _ in range(200):
        detector.propose(np.zeros(3), NORMAL, CLEAR)
        detector.commit()
    for _ in range(200):
        detector.propose(BIAS, NORMAL, CLEAR)
        detector.commit()
    assert detector.tare_samples == 10
    np.testing.assert_allclose(detector.bias, BIAS, atol=1e-6)


def test_proposing_without_commit_changes_nothing():
    detector = ContactDetector(ContactDetection(), PERIOD, 3)
    detector.propose(BIAS, NORMAL, CLEAR)
    assert detector.tare_samples == 0
    np.testing.assert_allclose(detector.bias, 0.0)


# ------------------------------------------------ the controller's tare, both backends
@pytest.mark.parametrize("backend", BACKENDS)
def test_controller_tare_noise_is_the_spread(backend):
    robot = hic.load_robot("planar_2link")
    controller = hic.HybridImpedanceController(robot, PAPER_SURFACE, backend=backend)
    controller.tare(_samples(dimension=2))
    state = controller.state
    assert state.tared and state.tare_samples == 400
    np.testing.assert_allclose(state.force_bias, BIAS[:2], atol=ATOL)
    assert state.noise_std == pytest.approx(SPREAD, abs=1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_controller_auto_tare_noise_is_the_spread(backend):
    robot = hic.load_robot("planar_2link")
    controller = hic.HybridImpedanceController(robot, PAPER_SURFACE, backend=backend)
    start = (0.38, -0.03)  # the paper's start, 10 cm off its plane
    q = solve_position_ik(robot, start, [0.0, 1.5])
    reference = LineTrajectory(start, (0.37, 0.23), 0.5).sample(0.0)
    samples = _samples(50, dimension=2, seed=2)
    for force in samples:
        controller.compute(q, np.zeros(2), force, reference)
    state = controller.state
    assert state.tare_samples == 50 and not state.tared
    np.testing.assert_allclose(state.force_bias, BIAS[:2], atol=1e-9)
    assert state.noise_std == pytest.approx(SPREAD, abs=1e-9)
