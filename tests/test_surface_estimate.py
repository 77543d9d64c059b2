"""The online surface estimate (hic.control.surface_estimate): one tick at a time, no robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hic.control.surface_estimate import (
    SurfaceEstimateParams,
    initial_estimate,
    normal_at,
    update_surface_estimate,
)
from hic.control.surface_gate import band_distance, detector_distance
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.estimated_surface import EstimatedSurface
from hic.model.surfaces import Plane

PERIOD = 0.002
TABLE = Plane.table(0.0)  # n̂ = (0, 0, −1), into the table


def _params(**options: object) -> SurfaceEstimateParams:
    settings = {"tilt_uncertainty_deg": 20.0, "offset_uncertainty_m": 0.02} | options
    return SurfaceEstimateParams.of(EstimatedSurface(TABLE, **settings), PERIOD)  # type: ignore[arg-type]


def _tilted(angle_deg: float) -> np.ndarray:
    angle = math.radians(angle_deg)
    return np.array([math.sin(angle), 0.0, -math.cos(angle)])


def _slide(params, normal, ticks, *, speed=0.1, friction=0.3, noise=0.0, seed=0, state=None):
    """Slide along x on the plane of ``normal`` under 20 N, friction along the slip."""
    rng = np.random.default_rng(seed)
    state = initial_estimate(params) if state is None else state
    slip = np.array([normal[2], 0.0, -normal[0]])  # along the plane, +x mostly
    slip = slip / np.linalg.norm(slip) * np.sign(slip[0])
    for tick in range(ticks):
        position = tick * speed * PERIOD * slip
        force = 20.0 * normal + friction * 20.0 * slip + noise * rng.standard_normal(3)
        state = update_surface_estimate(
            params, state, position, speed * slip, speed * slip, force, True
        )
    return state


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.acos(min(1.0, float(a @ b) / np.linalg.norm(a) / np.linalg.norm(b))))


def test_sliding_under_friction_finds_the_tilted_normal():
    """Friction along the slip is removed: the normal converges to the true one, not to f."""
    params = _params()
    truth = _tilted(10.0)
    state = _slide(params, truth, 500)
    assert state.observed and state.measured
    assert _angle_deg(state.normal, truth) < 0.01
    # The raw force direction is 16.7° off (μ = 0.3): the estimate is not the force.
    force = 20.0 * truth + 6.0 * np.array([truth[2], 0.0, -truth[0]]) * -1.0
    assert _angle_deg(force, truth) > 10.0


def test_noise_is_filtered_below_a_degree():
    params = _params()
    truth = _tilted(10.0)
    state = _slide(params, truth, 400, noise=0.5)
    errors = []
    for seed in range(1, 6):
        state = _slide(params, truth, 100, noise=0.5, seed=seed, state=state)
        errors.append(_angle_deg(state.normal, truth))
    assert max(errors) < 1.0


def test_at_rest_the_estimate_holds():
    """No slip (or no path motion): static friction hides the normal, nothing is learned."""
    params = _params()
    state = initial_estimate(params)
    force = 20.0 * _tilted(10.0)
    for velocity, desired in ((np.zeros(3), np.zeros(3)), (np.array([0.004, 0, 0]), np.zeros(3))):
        after = update_surface_estimate(params, state, np.zeros(3), velocity, desired, force, True)
        assert not after.measured and after.measurements == 0
        np.testing.assert_array_equal(after.normal, state.normal)


def test_out_of_contact_nothing_changes():
    params = _params()
    state = _slide(params, _tilted(5.0), 200)
    after = update_surface_estimate(
        params,
        state,
        np.ones(3),
        np.array([0.1, 0, 0]),
        np.array([0.1, 0, 0]),
        20.0 * _tilted(15.0),
        False,
    )
    assert not after.measured
    np.testing.assert_array_equal(after.normal, state.normal)
    np.testing.assert_array_equal(after.point, state.point)


def test_an_impact_along_the_reaction_is_refused():
    """Moving into the surface along the force is no slip (Coulomb's cone)."""
    params = _params()
    state = initial_estimate(params)
    truth = _tilted(10.0)
    after = update_surface_estimate(
        params, state, np.zeros(3), 0.05 * truth, np.array([0.05, 0, 0]), 20.0 * truth, True
    )
    assert not after.measured


def test_the_estimate_stays_in_the_band_and_never_flips():
    params = _params(tilt_uncertainty_deg=5.0)
    state = _slide(params, _tilted(30.0), 2000)
    assert _angle_deg(state.normal, TABLE.unit_normal) == pytest.approx(5.0, abs=1e-9)
    assert float(state.normal @ TABLE.unit_normal) > 0.0


def test_the_normal_turns_at_most_the_rate_limit():
    params = _params(max_normal_rate_deg_s=10.0, tilt_uncertainty_deg=40.0)
    state = _slide(params, _tilted(30.0), 100)  # 0.2 s: at most 2°
    assert _angle_deg(state.normal, TABLE.unit_normal) <= 2.0 + 1e-9


def test_a_circle_on_a_sphere_is_tracked_with_its_curvature():
    """The local sphere's κ is learned: the normal follows a circle at 0.3 m/s without lag."""
    params = _params(tilt_uncertainty_deg=60.0, offset_uncertainty_m=0.1)
    radius, polar, speed = 0.15, math.radians(40.0), 0.3
    rate = speed / (radius * math.sin(polar))
    state = initial_estimate(params)
    center = np.array([0.0, 0.0, -radius])  # the ball under the table's plane
    for tick in range(1500):
        azimuth = rate * tick * PERIOD
        outward = np.array(
            [
                math.sin(polar) * math.cos(azimuth),
                math.sin(polar) * math.sin(azimuth),
                math.cos(polar),
            ]
        )
        position = center + radius * outward
        velocity = speed * np.array([-math.sin(azimuth), math.cos(azimuth), 0.0])
        force = -20.0 * outward + 6.0 * velocity / speed
        state = update_surface_estimate(params, state, position, velocity, velocity, force, True)
    assert state.curvature == pytest.approx(1.0 / radius, rel=0.02)
    assert _angle_deg(normal_at(state, position), -outward) < 0.2


def test_the_offset_follows_the_contact_points():
    params = _params()
    state = initial_estimate(params)
    depth = 0.01  # the true table is 1 cm lower than the prior
    for tick in range(700):
        position = np.array([tick * 2e-4, 0.0, -depth])
        state = update_surface_estimate(
            params,
            state,
            position,
            np.array([0.1, 0, 0]),
            np.array([0.1, 0, 0]),
            np.array([6.0, 0.0, -20.0]),
            True,
        )
    assert state.signed_distance(np.array([0.0, 0.0, -depth])) == pytest.approx(0.0, abs=1e-6)


def test_the_gate_admits_the_band_and_thresholds_on_the_estimate():
    surface = EstimatedSurface(TABLE, 10.0, 0.02, anchor=(0.0, 0.0, 0.0))
    params = SurfaceEstimateParams.of(surface, PERIOD)
    state = initial_estimate(params)
    assert band_distance(params, np.array([0.0, 0.0, 0.05])) == pytest.approx(-0.03)
    far = np.array([0.3, 0.0, 0.05])  # the tilt widens the band 0.3 tan 10° away
    assert band_distance(params, far) == pytest.approx(
        -0.05 + 0.02 + 0.3 * math.tan(0.1745329), rel=1e-6
    )
    assert surface.band_distance(far) == pytest.approx(band_distance(params, far))
    gate = 0.005
    assert detector_distance(params, state, np.array([0.0, 0.0, 0.1]), gate) < -gate  # clear
    # Inside the band, in front of the prior: the gate's edge until something is observed.
    assert detector_distance(params, state, np.array([0.0, 0.0, 0.01]), gate) == -gate
    assert detector_distance(params, state, np.array([0.0, 0.0, -0.01]), gate) == -gate
    observed = state._replace(measurements=1)
    assert detector_distance(params, observed, np.array([0.0, 0.0, -0.01]), gate) == pytest.approx(
        0.01
    )
    assert detector_distance(params, state, np.zeros(3), None) == 0.0


@pytest.mark.parametrize(
    ("options", "argument"),
    [
        ({"tilt_uncertainty_deg": 0.0}, "tilt_uncertainty_deg"),
        ({"tilt_uncertainty_deg": 85.0}, "tilt_uncertainty_deg"),
        ({"offset_uncertainty_m": -0.01}, "offset_uncertainty_m"),
        ({"forgetting_factor": 1.0}, "forgetting_factor"),
        ({"forgetting_factor": 0.0}, "forgetting_factor"),
        ({"forgetting_factor": True}, "forgetting_factor"),
        ({"min_force_n": 0.0}, "min_force_n"),
        ({"min_slip_speed_m_s": -1.0}, "min_slip_speed_m_s"),
        ({"max_friction": float("nan")}, "max_friction"),
        ({"max_normal_rate_deg_s": 0.0}, "max_normal_rate_deg_s"),
        ({"max_curvature_1_m": float("inf")}, "max_curvature_1_m"),
        ({"anchor": (0.0, float("nan"), 0.0)}, "anchor"),
        ({"anchor": (1.0, 2.0, 3.0, 4.0)}, "anchor"),
    ],
)
def test_bad_settings_name_the_argument(options, argument):
    with pytest.raises(InvalidParameter if "anchor" not in options else InvalidInput) as info:
        EstimatedSurface(TABLE, **options)
    assert info.value.argument == argument


def test_the_prior_must_be_a_plane():
    from hic.model.surfaces import Sphere

    with pytest.raises(InvalidInput) as info:
        EstimatedSurface(Sphere((0, 0, 0), 0.1))
    assert info.value.argument == "prior"


def test_as_a_surface_it_is_the_prior():
    surface = EstimatedSurface(TABLE, 5.0, 0.01)
    point = np.array([0.1, 0.2, 0.03])
    assert surface.signed_distance(point) == TABLE.signed_distance(point)
    np.testing.assert_array_equal(surface.normal(point), TABLE.normal(point))
    assert surface.phi(point) == TABLE.phi(point)
    assert not surface.flat
