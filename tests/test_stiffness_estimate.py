"""The contact stiffness measured from a touch on hic's plant (hic.logs.stiffness).

Closed-loop runs of the paper's arm (hic.apps.study, ζ = 1 gains for the true
k_e) with a noisy force sensor and noisy encoders; the estimators read what a
user has: the measured λ and the position of the controller's model from the
measured q. Then the edge cases on logs edited from those runs.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from hic.apps.study import StudyConfig, first_contact_inertia, run_case, single_case
from hic.apps.study_config import PAPER_SURFACE
from hic.control.stiffness_estimator import OnlineStiffness
from hic.exceptions import InvalidInput
from hic.logs.log import SimulationLog
from hic.logs.stiffness import (
    StiffnessEstimateFailed,
    compute_penetration,
    estimate_contact_stiffness,
)
from hic.model.surfaces import Plane
from hic.sim.sensing import SensorFaults

TOLERANCE = 0.2
"""The issue's target: within 20 % of the true k_e."""
REALISTIC = SensorFaults(force_noise=0.05, position_noise=1e-6, seed=3)
"""σ 0.05 N on each force axis, 1e-6 rad on each joint."""
LAW_MASS_SCALE = {"model_based": 1.0, "dob": 0.5}


def touch(
    stiffness: float,
    law: str = "model_based",
    *,
    sensor: SensorFaults = REALISTIC,
    damping_ratio: float = 1.0,
    duration: float = 1.5,
    plant: str = "hic",
) -> tuple[SimulationLog, OnlineStiffness, StudyConfig]:
    """One touch of the paper's plane; the log carries the controller's positions."""
    rate = 500.0 if stiffness <= 1e5 else 5000.0  # 1e6 N/m rebounds at 500 Hz
    config = StudyConfig(
        environment_stiffness=stiffness,
        damping_ratio=damping_ratio,
        control_rate_hz=rate,
        duration_s=duration,
        plant=plant,
        substeps=10 if plant == "mujoco" and rate > 1000.0 else None,
        sensor_faults=sensor,
    )
    online = OnlineStiffness(PAPER_SURFACE)
    positions = []

    def on_tick(tick):
        position = tick.output.dynamics.position
        positions.append(np.array(position))
        online.update(position, tick.output.force_normal, tick.output.in_contact)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the design's "ζ not reachable" for the DOB
        result = run_case(config, single_case(law, LAW_MASS_SCALE[law]), on_tick=on_tick)
    return dataclasses.replace(result.log, position=np.array(positions)), online, config


@pytest.fixture(scope="module")
def touch_1e5():
    """The paper's wall, ideal sensors."""
    return touch(1e5, sensor=SensorFaults())[0]


@pytest.mark.parametrize("law", ["model_based", "dob"])
@pytest.mark.parametrize("stiffness", [1e3, 1e4, 1e5, 1e6])
def test_offline_and_online_estimates_are_within_20_percent_on_hics_plant(stiffness, law):
    log, online, _ = touch(stiffness, law)
    estimate = estimate_contact_stiffness(log, PAPER_SURFACE)
    assert estimate.method == "fit"
    assert abs(estimate.stiffness / stiffness - 1.0) < TOLERANCE
    assert estimate.low < estimate.stiffness < estimate.high
    assert estimate.relative_uncertainty < 0.1
    assert estimate.samples >= 50  # 0.17 s of contact in the 1.5 s run
    assert online.stiffness is not None
    assert abs(online.stiffness / stiffness - 1.0) < TOLERANCE
    assert 0.0 <= online.standard_error < 0.05 * online.stiffness


def test_the_slope_does_not_see_a_surface_placed_3_mm_off(touch_1e5):
    exact = estimate_contact_stiffness(touch_1e5, PAPER_SURFACE)
    norm = np.linalg.norm(PAPER_SURFACE.coefficients)
    deeper = Plane(PAPER_SURFACE.coefficients, PAPER_SURFACE.offset - 0.003 * norm)
    shifted = estimate_contact_stiffness(touch_1e5, deeper)
    np.testing.assert_allclose(shifted.stiffness, exact.stiffness, rtol=1e-9)
    np.testing.assert_allclose(exact.contact_offset, 0.0, atol=1e-9)
    # The given surface is 3 mm short of the true one: contact starts at δ = −3 mm.
    np.testing.assert_allclose(shifted.contact_offset, -0.003, atol=1e-9)


def test_deming_keeps_the_slope_that_noise_on_delta_flattens():
    """1e6 N/m: 20 µm of δ against encoder noise of σ 5e-6 rad (about 1 µm on δ)."""
    noisy = SensorFaults(force_noise=0.2, position_noise=5e-6, seed=1)
    log, _, _ = touch(1e6, "dob", sensor=noisy)
    estimate = estimate_contact_stiffness(log, PAPER_SURFACE)
    depth = compute_penetration(PAPER_SURFACE, log.position)
    used = (log.force_normal > estimate.force_threshold) & (log.time <= estimate.end_time)
    least_squares = np.polyfit(depth[used], log.force_normal[used], 1)[0]
    assert least_squares < 0.6e6
    assert abs(estimate.stiffness / 1e6 - 1.0) < 0.1
    assert estimate.low < 1e6 < estimate.high
    assert 0.3e-6 < estimate.penetration_noise < 3e-6


def test_spikes_and_nan_samples_do_not_pull_the_fit(touch_1e5):
    force = touch_1e5.force_normal.copy()
    first = int(np.argmax(force > 2.0))
    force[first + 20 : first + 120 : 10] += 15.0  # ten spikes of 15 N
    force[first + 5 : first + 8] = np.nan  # a NaN dropout
    estimate = estimate_contact_stiffness(
        dataclasses.replace(touch_1e5, force_normal=force), PAPER_SURFACE
    )
    np.testing.assert_allclose(estimate.stiffness, 1e5, rtol=0.02)


def test_ringing_cross_checks_the_model_based_law_on_a_soft_wall():
    log, _, config = touch(1e3, damping_ratio=0.5, sensor=SensorFaults())
    inertia = first_contact_inertia(config)
    estimate = estimate_contact_stiffness(
        log, PAPER_SURFACE, normal_inertia=inertia, alpha=config.alpha
    )
    assert estimate.method == "fit"
    assert estimate.natural_frequency * config.control_period < 0.15
    np.testing.assert_allclose(estimate.ringing_stiffness, 1e3, rtol=0.1)
    ringing = estimate_contact_stiffness(
        log, PAPER_SURFACE, method="ringing", normal_inertia=inertia, alpha=config.alpha
    )
    assert ringing.method == "ringing"
    assert ringing.stiffness == estimate.ringing_stiffness
    # Positions too poor to fit (a frozen encoder): "auto" falls back on the ringing.
    frozen = dataclasses.replace(log, position=np.broadcast_to(log.position[0], log.position.shape))
    fallback = estimate_contact_stiffness(
        frozen, PAPER_SURFACE, normal_inertia=inertia, alpha=config.alpha
    )
    assert fallback.method == "ringing"
    with pytest.raises(StiffnessEstimateFailed, match="no_excitation") as caught:
        estimate_contact_stiffness(frozen, PAPER_SURFACE)
    assert caught.value.condition == "no_excitation"


def test_a_critically_damped_stiff_contact_gives_no_ringing(touch_1e5):
    estimate = estimate_contact_stiffness(touch_1e5, PAPER_SURFACE, normal_inertia=0.37, alpha=0.8)
    assert estimate.ringing_stiffness is None
    with pytest.raises(StiffnessEstimateFailed, match="no ringing"):
        estimate_contact_stiffness(
            touch_1e5, PAPER_SURFACE, method="ringing", normal_inertia=0.37, alpha=0.8
        )


def test_a_log_without_contact_is_refused(touch_1e5):
    before = touch_1e5.time < 1.0  # contact comes at 1.33 s
    fields = ("time", "position", "force_normal")
    free = dataclasses.replace(
        touch_1e5, **{name: getattr(touch_1e5, name)[before] for name in fields}
    )
    with pytest.raises(StiffnessEstimateFailed, match="no_contact") as caught:
        estimate_contact_stiffness(free, PAPER_SURFACE)
    assert caught.value.condition == "no_contact"
    with pytest.raises(StiffnessEstimateFailed, match="never above 50 N"):
        estimate_contact_stiffness(touch_1e5, PAPER_SURFACE, force_threshold=50.0)


def test_too_few_contact_rows_are_refused(touch_1e5):
    with pytest.raises(StiffnessEstimateFailed, match=r"too_few_samples.*fewer than min_samples"):
        estimate_contact_stiffness(touch_1e5, PAPER_SURFACE, window=0.01)  # 5 rows


def test_the_surface_the_wrong_way_round_gives_a_negative_slope(touch_1e5):
    flipped = Plane(-PAPER_SURFACE.coefficients, -PAPER_SURFACE.offset)
    with pytest.raises(StiffnessEstimateFailed, match=r"negative_slope.*the right way round"):
        estimate_contact_stiffness(touch_1e5, flipped)


def test_bad_arguments_are_named(touch_1e5):
    with pytest.raises(InvalidInput, match="method"):
        estimate_contact_stiffness(touch_1e5, PAPER_SURFACE, method="guess")
    with pytest.raises(InvalidInput, match="surface"):
        estimate_contact_stiffness(touch_1e5, "table")
    with pytest.raises(InvalidInput, match="log"):
        estimate_contact_stiffness({"force_normal": []}, PAPER_SURFACE)
    with pytest.raises(InvalidInput, match="window"):
        estimate_contact_stiffness(touch_1e5, PAPER_SURFACE, window=0.0)
    with pytest.raises(InvalidInput, match="normal_inertia"):
        estimate_contact_stiffness(touch_1e5, PAPER_SURFACE, method="ringing")
