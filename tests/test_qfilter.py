"""Tests of hic.control.qfilter: Q(s) = a²/(s + a)² of Eq. (19), discretised by Tustin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hic.control.qfilter import QFilter, continuous_response, pole_from_cutoff
from hic.exceptions import InvalidGains, InvalidInput, InvalidParameter, InvalidShape

PAPER_PERIOD = 1.0 / 500.0
"""The paper's control period [s]."""

PAPER_CUTOFF_HZ = 60.0
"""The paper's Q-filter cut-off [Hz]."""

ATOL = 1e-12
"""Tolerance of exact identities of the difference equation."""

HALF_POWER_ATOL = 1e-9
"""Tolerance on |Q| = 1/√2 at the pre-warped cut-off."""

LOW_FREQUENCY_RTOL = 0.01
"""Relative mismatch allowed between Q(z) and Q(s) a decade below the cut-off."""

UNWARPED_CUTOFF_RTOL = 0.05
"""Without pre-warp the −3 dB point moves by a few percent at 60 Hz / 500 Hz."""

STEP_ATOL = 1e-6
"""Discrete vs analytic step response at 100 kHz, O((aT)²) with aT ≈ 1e-3."""

HALF_POWER = 1.0 / math.sqrt(2.0)


def impulse_response(qfilter: QFilter, length: int) -> np.ndarray:
    signal = np.zeros(length)
    signal[0] = 1.0
    return np.array([qfilter.step(np.array([x]))[0] for x in signal])


def step_response(qfilter: QFilter, length: int) -> np.ndarray:
    return np.array([qfilter.step(np.ones(1))[0] for _ in range(length)])


def half_power_frequency(qfilter: QFilter) -> float:
    """The −3 dB frequency of |Q(e^{jωT})| by bisection [Hz] (|Q| is monotone)."""
    low, high = 0.0, 0.5 / qfilter.sample_period * (1 - 1e-9)
    for _ in range(200):
        middle = 0.5 * (low + high)
        if abs(qfilter.frequency_response(middle)) > HALF_POWER:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


@pytest.mark.parametrize("prewarp", [True, False])
def test_dc_gain_is_one(prewarp):
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1, prewarp=prewarp)
    np.testing.assert_allclose(qfilter.frequency_response(0.0), 1.0, atol=ATOL)
    np.testing.assert_allclose(qfilter.numerator.sum(), qfilter.denominator.sum(), atol=ATOL)
    response = step_response(qfilter, 200)
    np.testing.assert_allclose(response[-20:], 1.0, atol=ATOL)
    # Critically damped: no overshoot.
    assert np.all(response <= 1.0 + ATOL)


def test_prewarped_half_power_frequency_is_the_cutoff():
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1, prewarp=True)
    np.testing.assert_allclose(
        abs(qfilter.frequency_response(PAPER_CUTOFF_HZ)), HALF_POWER, atol=HALF_POWER_ATOL
    )
    np.testing.assert_allclose(half_power_frequency(qfilter), PAPER_CUTOFF_HZ, rtol=1e-9)


def test_unwarped_half_power_frequency_is_the_warped_cutoff():
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1, prewarp=False)
    measured = half_power_frequency(qfilter)
    np.testing.assert_allclose(measured, PAPER_CUTOFF_HZ, rtol=UNWARPED_CUTOFF_RTOL)
    assert measured < PAPER_CUTOFF_HZ  # Tustin compresses frequencies
    # Exactly: ω_d = (2/T) atan(ω_c T / 2).
    expected = math.atan(math.pi * PAPER_CUTOFF_HZ * PAPER_PERIOD) / (math.pi * PAPER_PERIOD)
    np.testing.assert_allclose(measured, expected, rtol=1e-9)
    np.testing.assert_allclose(qfilter.pole, pole_from_cutoff(PAPER_CUTOFF_HZ), rtol=1e-12)


def test_pole_from_cutoff_gives_half_power_at_cutoff():
    for cutoff in (1.0, 60.0, 1000.0):
        pole = pole_from_cutoff(cutoff)
        np.testing.assert_allclose(abs(continuous_response(pole, cutoff)), HALF_POWER, atol=ATOL)
        np.testing.assert_allclose(continuous_response(pole, 0.0), 1.0, atol=ATOL)


@pytest.mark.parametrize("prewarp", [True, False])
def test_discrete_response_matches_continuous_well_below_cutoff(prewarp):
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1, prewarp=prewarp)
    for frequency in (0.1, 1.0, PAPER_CUTOFF_HZ / 10):
        discrete = qfilter.frequency_response(frequency)
        continuous = continuous_response(qfilter.pole, frequency)
        assert abs(discrete - continuous) <= LOW_FREQUENCY_RTOL * abs(continuous)


def test_discrete_response_is_the_frequency_warped_continuous_one():
    """Tustin maps Q(jΩ) to Q(e^{jωT}) exactly with Ω = (2/T) tan(ωT/2)."""
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1)
    frequencies = np.linspace(0.0, 240.0, 97)
    warped = np.tan(np.pi * frequencies * PAPER_PERIOD) / (np.pi * PAPER_PERIOD)
    np.testing.assert_allclose(
        qfilter.frequency_response(frequencies),
        continuous_response(qfilter.pole, warped),
        atol=1e-12,
    )


def test_impulse_response_of_recursion_matches_frequency_response():
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1)
    length = 512  # the poles are at z ≈ 0.26: the tail is far below round-off
    response = impulse_response(qfilter, length)
    spectrum = np.fft.rfft(response)
    frequencies = np.fft.rfftfreq(length, d=PAPER_PERIOD)
    np.testing.assert_allclose(spectrum, qfilter.frequency_response(frequencies), atol=1e-12)
    # The first samples follow the coefficients: y0 = b0, y1 = b1 − a1 b0.
    b0, b1, _ = qfilter.numerator
    _, a1, _ = qfilter.denominator
    np.testing.assert_allclose(response[:2], [b0, b1 - a1 * b0], atol=ATOL)


def test_step_response_matches_the_analytic_continuous_one():
    """At 100 kHz the discrete step response is 1 − (1 + a t) e^{−a t}.

    Tustin treats the first input sample as the average over the preceding
    period, which advances the response by half a sample, so the samples are
    compared at t = (n + ½) T.
    """
    period = 1e-5
    qfilter = QFilter(10.0, period, 1)
    pole = qfilter.pole
    count = 20000  # 0.2 s, about 20 time constants
    time = (np.arange(count) + 0.5) * period
    expected = 1.0 - (1.0 + pole * time) * np.exp(-pole * time)
    np.testing.assert_allclose(step_response(qfilter, count), expected, atol=STEP_ATOL)


@pytest.mark.parametrize("value", [0.0, 1.0, -3.5, 1e4])
def test_reset_to_value_gives_steady_output(value):
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 2)
    qfilter.step(np.array([5.0, -7.0]))  # leave some state behind
    level = np.array([value, -2.0 * value])
    qfilter.reset(level)
    for _ in range(50):
        np.testing.assert_allclose(qfilter.step(level), level, atol=ATOL * max(1.0, abs(value)))


def test_reset_without_value_is_rest_at_zero():
    qfilter = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 3)
    qfilter.step(np.ones(3))
    qfilter.reset()
    np.testing.assert_allclose(qfilter.step(np.zeros(3)), np.zeros(3), atol=0.0)
    fresh = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 3)
    np.testing.assert_allclose(qfilter.step(np.ones(3)), fresh.step(np.ones(3)), atol=0.0)


def test_vector_channels_are_independent():
    vector = QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 3)
    scalars = [QFilter(PAPER_CUTOFF_HZ, PAPER_PERIOD, 1) for _ in range(3)]
    rng = np.random.default_rng(3)
    inputs = np.zeros((100, 3))
    inputs[0, 0] = 1.0  # impulse on channel 0
    inputs[:, 1] = rng.normal(size=100)  # noise on channel 1; channel 2 stays zero
    for sample in inputs:
        output = vector.step(sample)
        expected = [scalars[i].step(sample[i : i + 1])[0] for i in range(3)]
        np.testing.assert_allclose(output, expected, atol=ATOL)
        assert output[2] == 0.0


@pytest.mark.parametrize("cutoff", [250.0, 300.0, 1e4])
def test_cutoff_at_or_above_nyquist_raises(cutoff):
    with pytest.raises(InvalidGains, match=r"^cutoff_hz.*Nyquist"):
        QFilter(cutoff, PAPER_PERIOD, 1)


def test_cutoff_just_below_nyquist_is_accepted():
    qfilter = QFilter(249.0, PAPER_PERIOD, 1)
    assert np.all(np.isfinite(qfilter.denominator))


@pytest.mark.parametrize(
    ("cutoff", "period", "error", "argument"),
    [
        (0.0, PAPER_PERIOD, InvalidGains, "cutoff_hz"),
        (-1.0, PAPER_PERIOD, InvalidGains, "cutoff_hz"),
        (60.0, 0.0, InvalidParameter, "sample_period"),
    ],
)
def test_non_positive_parameters_raise(cutoff, period, error, argument):
    with pytest.raises(error, match=rf"^{argument}"):
        QFilter(cutoff, period, 1)


def test_reset_and_dimension_are_validated():
    with pytest.raises(InvalidInput, match=r"^dimension"):
        QFilter(60.0, PAPER_PERIOD, 0)
    qfilter = QFilter(60.0, PAPER_PERIOD, 3)
    with pytest.raises(InvalidShape, match=r"^value"):
        qfilter.reset([1.0])
