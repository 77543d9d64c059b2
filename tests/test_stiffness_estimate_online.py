"""The online contact-stiffness estimator (hic.control.stiffness_estimator) on synthetic touches.

A touch is a loading ramp of δ into a spring λ = k δ (a critically damped
approach to δ_d), then a plateau, with white noise on both signals; the
closed-loop checks on both plants are in tests/test_stiffness_estimate*.py.
"""

from __future__ import annotations

import math
import timeit

import numpy as np
import pytest

from hic.control.stiffness_estimator import OnlineStiffness, deming_slope
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.surfaces import Plane, Sphere

TABLE = Plane.table(0.4)  # n̂ = (0, 0, −1): δ = 0.4 − z


def touch(
    stiffness: float,
    *,
    force: float = 20.0,
    ticks: int = 400,
    loading_ticks: float = 10.0,
    force_noise: float = 0.0,
    depth_noise: float = 0.0,
    offset: float = 0.0,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Positions, shape (ticks, 3) [m], and measured λ [N] of one touch of the table."""
    rng = np.random.default_rng(seed)
    n = np.arange(ticks)
    depth = force / stiffness * (1.0 - (1.0 + n / loading_ticks) * np.exp(-n / loading_ticks))
    measured = (
        stiffness * depth + rng.normal(0.0, force_noise, ticks)
        if force_noise
        else stiffness * depth
    )
    seen = depth + offset + (rng.normal(0.0, depth_noise, ticks) if depth_noise else 0.0)
    positions = np.column_stack([np.full(ticks, 0.5), np.zeros(ticks), 0.4 - seen])
    return positions, measured


def feed(estimator: OnlineStiffness, positions, forces, in_contact=True) -> list[float | None]:
    return [estimator.update(p, f, in_contact) for p, f in zip(positions, forces, strict=True)]


@pytest.mark.parametrize("stiffness", [1e3, 1e4, 1e5, 1e6])
def test_it_converges_on_a_noisy_touch_at_every_stiffness(stiffness):
    # encoder noise of 0.5 µm on δ, force noise of 0.05 N
    positions, forces = touch(stiffness, force_noise=0.05, depth_noise=0.5e-6, seed=1)
    estimator = OnlineStiffness(TABLE)
    trace = feed(estimator, positions, forces)
    first = next(i for i, value in enumerate(trace) if value is not None)
    assert first < 60
    assert abs(estimator.stiffness / stiffness - 1.0) < 0.05
    assert 0.0 < estimator.standard_error < 0.05 * estimator.stiffness
    assert estimator.samples == len(forces) - int(np.sum(forces <= 0.5))


def test_exact_samples_give_the_exact_slope_and_an_offset_does_not_matter():
    positions, forces = touch(3e4, offset=0.003)  # the table is 3 mm off
    estimator = OnlineStiffness(TABLE)
    feed(estimator, positions, forces)
    np.testing.assert_allclose(estimator.stiffness, 3e4, rtol=1e-6)


def test_nothing_before_min_samples_and_nothing_out_of_contact():
    positions, forces = touch(1e5)
    estimator = OnlineStiffness(TABLE, min_samples=25)
    assert feed(estimator, positions, forces, in_contact=False) == [None] * len(forces)
    assert estimator.samples == 0
    trace = feed(estimator, positions[:40], forces[:40])
    in_contact = np.flatnonzero(forces[:40] > 0.5)
    assert all(value is None for value in trace[: in_contact[0] + 24])
    assert trace[in_contact[0] + 24] is not None
    estimator.reset()
    assert estimator.stiffness is None and estimator.samples == 0


def test_non_finite_forces_are_skipped():
    positions, forces = touch(1e4, force_noise=0.05, depth_noise=1e-6)
    forces = forces.copy()
    forces[50:60] = np.nan
    forces[70] = np.inf
    estimator = OnlineStiffness(TABLE)
    feed(estimator, positions, forces)
    assert abs(estimator.stiffness / 1e4 - 1.0) < 0.05


def test_the_estimate_is_held_once_delta_stops_moving():
    """A long plateau: the forgotten spread shrinks, the gate closes, the estimate stays."""
    positions, forces = touch(1e5, ticks=6000, force_noise=0.05, depth_noise=1e-6, seed=2)
    estimator = OnlineStiffness(TABLE, forgetting=0.99)  # a memory of 100 ticks
    trace = np.array([np.nan if v is None else v for v in feed(estimator, positions, forces)])
    assert np.all(np.abs(trace[60:] / 1e5 - 1.0) < 0.05)
    assert np.ptp(trace[2000:]) == 0.0  # the loading forgotten: held, not re-fitted to noise


def test_forgetting_follows_a_change_of_material():
    soft_positions, soft_forces = touch(1e4, ticks=300, force_noise=0.02, seed=3)
    estimator = OnlineStiffness(TABLE, forgetting=0.98)
    feed(estimator, soft_positions, soft_forces)
    np.testing.assert_allclose(estimator.stiffness, 1e4, rtol=0.02)
    estimator.update(soft_positions[0], 0.0, False)  # lift off
    # A second touch, ten times stiffer, in which the arm moves down and up again
    # by 0.1 mm (200 ticks): the soft touch's 2 mm are forgotten after 1000 ticks.
    positions, forces = touch(1e5, ticks=1200, force_noise=0.02, seed=4)
    wave = 1e-4 * np.sin(np.linspace(0.0, 6.0 * np.pi, len(forces))) ** 2
    positions[:, 2] -= wave
    forces = forces + 1e5 * wave
    trace = feed(estimator, positions, forces)
    np.testing.assert_allclose(trace[-1], 1e5, rtol=0.02)


def test_planar_positions_and_curved_surfaces():
    plane = Plane((5.0, 1.0, 0.0), -2.0)
    estimator = OnlineStiffness(plane)
    point = np.array([0.38, 0.1, 0.0])
    np.testing.assert_allclose(estimator.penetration(point[:2]), plane.signed_distance(point))
    sphere = Sphere((0.0, 0.0, 0.0), 0.3)
    on_sphere = OnlineStiffness(sphere)
    np.testing.assert_allclose(on_sphere.penetration([0.0, 0.0, 0.29]), 0.01)
    np.testing.assert_allclose(on_sphere.penetration((0.29, 0.0)), 0.01)


def test_deming_slope_limits():
    sxx, sxy, syy = 2.0, 6.0, 20.0  # least squares 3, inverse 10/3
    assert deming_slope(sxx, sxy, syy, 1.0, 0.0) == 3.0  # δ exact
    np.testing.assert_allclose(deming_slope(sxx, sxy, syy, 0.0, 1.0), 20.0 / 6.0)  # λ exact
    middle = deming_slope(sxx, sxy, syy, 1.0, 1.0)
    assert 3.0 < middle < 20.0 / 6.0
    # The same for either sign of Syy − r Sxx, and no overflow at a huge ratio.
    assert math.isfinite(deming_slope(1e-12, 1e-7, 1e-2, 1.0, 1e-300))


def test_bad_parameters_are_named():
    with pytest.raises(InvalidParameter, match="surface"):
        OnlineStiffness("table")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameter, match="forgetting"):
        OnlineStiffness(TABLE, forgetting=1.5)
    with pytest.raises(InvalidParameter, match="forgetting"):
        OnlineStiffness(TABLE, forgetting=0.0)
    with pytest.raises(InvalidParameter, match="force_threshold"):
        OnlineStiffness(TABLE, force_threshold=-1.0)
    with pytest.raises(InvalidInput, match="min_samples"):
        OnlineStiffness(TABLE, min_samples=2)
    with pytest.raises(InvalidParameter, match="max_relative_uncertainty"):
        OnlineStiffness(TABLE, max_relative_uncertainty=0.0)


def test_an_update_costs_a_few_microseconds():
    positions, forces = touch(1e5, ticks=2000, force_noise=0.05, depth_noise=1e-6)
    estimator = OnlineStiffness(TABLE)
    pairs = list(zip(positions, forces.tolist(), strict=True))
    index = iter(range(10**9))

    def one() -> None:
        position, force = pairs[next(index) % len(pairs)]
        estimator.update(position, force, True)

    seconds = min(timeit.repeat(one, number=2000, repeat=3)) / 2000
    assert seconds < 30e-6  # about 5 µs on a laptop; loose for CI machines


def test_the_controller_reports_its_online_estimate_in_the_output():
    """``stiffness_estimator=``: the paper's arm on a 1e5 N/m wall, both backends."""
    import hic
    from hic.apps.study import PAPER_SURFACE, StudyConfig
    from hic.control import OnlineStiffness

    config = StudyConfig(substeps=10, duration_s=2.0)
    robot = hic.load_robot("planar_2link")
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    for backend in ("python", "native"):
        controller = hic.HybridImpedanceController(
            robot,
            PAPER_SURFACE,
            config.gains(),
            stiffness_estimator=OnlineStiffness(PAPER_SURFACE),
            backend=backend,
        )
        plant = hic.Plant(robot, config.environment(), q0, substeps=10)
        seen: list[float | None] = []
        hic.simulate(
            controller,
            plant,
            config.trajectory(),
            config.duration_s,
            on_tick=lambda tick, seen=seen: seen.append(tick.output.stiffness_estimate),
        )
        values = [value for value in seen if value is not None]
        assert values and abs(values[-1] / 1e5 - 1.0) < 0.2, backend
        assert seen[0] is None  # none before contact
