"""A surface known only roughly, closed loop: the paper's arm with its prior 10° and 2 cm off.

The same runs with the plane known, its prior taken as exact, and the prior
estimated online (hic.apps.surface_study), with friction μ = 0.3 and force
noise σ = 0.5 N, measured against the true plane.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from hic.apps.study_config import PAPER_SURFACE, StudyConfig
from hic.apps.surface_error import RoughSurface, SurfaceError, project_onto
from hic.apps.surface_study import run_surface_target
from hic.model.estimated_surface import EstimatedSurface
from hic.model.surfaces import Plane, Sphere


@pytest.fixture(scope="module")
def paper_runs():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        runs = run_surface_target("paper", backend="python")
    return {(run.case.law, run.mode): run for run in runs}


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_the_estimate_holds_the_known_surface_force(paper_runs, law):
    known, estimate = paper_runs[(law, "true")], paper_runs[(law, "estimate")]
    assert estimate.metrics.contact_losses == 0
    assert estimate.metrics.steady_force_error_n <= known.metrics.steady_force_error_n + 0.5
    assert estimate.surface.normal_error_after_deg < 1.0
    assert estimate.surface.tangential_error_m <= known.surface.tangential_error_m + 1e-3
    # No impact faster than with the surface known.
    assert estimate.surface.impact_speed_m_s <= known.surface.impact_speed_m_s + 1e-3


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_the_prior_taken_as_exact_does_not(paper_runs, law):
    prior = paper_runs[(law, "prior")]
    assert prior.surface.normal_error_after_deg == pytest.approx(10.0, abs=0.1)
    assert prior.metrics.steady_force_error_n > 2.0


def test_the_estimate_learns_from_a_wrong_prior_only(paper_runs):
    """Before contact the controller's normal is the prior's; after the slide the truth."""
    run = paper_runs[("model_based", "estimate")]
    errors = run.surface.normal_error_deg
    assert errors[0] == pytest.approx(10.0, abs=1e-6)
    assert errors[-1] < 1.0


def test_the_prior_is_the_tilted_moved_tangent_plane():
    config = StudyConfig()
    rough = RoughSurface.of(PAPER_SURFACE, config.trajectory(), SurfaceError(10.0, 0.02), 2)
    normal = PAPER_SURFACE.unit_normal
    angle = np.degrees(np.arccos(rough.prior.unit_normal @ normal))
    assert angle == pytest.approx(10.0)
    assert rough.prior.unit_normal[2] == 0.0  # planar: tilted about z
    assert PAPER_SURFACE.signed_distance(rough.pivot) == pytest.approx(0.0, abs=1e-12)
    # The prior passes 2 cm into the material at the pivot.
    foot = rough.pivot + 0.02 * normal
    assert rough.prior.signed_distance(foot) == pytest.approx(0.0, abs=1e-12)
    surface = rough.controller_surface("estimate")
    assert isinstance(surface, EstimatedSurface)
    assert surface.tilt_uncertainty_deg == pytest.approx(15.0)
    assert surface.offset_uncertainty_m == pytest.approx(0.025)
    assert rough.controller_surface("true") is PAPER_SURFACE
    assert isinstance(rough.controller_surface("prior"), Plane)


def test_a_sphere_prior_is_its_tangent_plane_at_the_path_centre():
    from hic.trajectory import CircleTrajectory

    sphere = Sphere((0.45, 0.0, 0.2), 0.15)
    circle = CircleTrajectory.on_sphere(sphere.center, sphere.radius, np.radians(40.0), 4.0)
    rough = RoughSurface.of(sphere, circle, SurfaceError(), 3)
    np.testing.assert_allclose(rough.pivot, [0.45, 0.0, 0.35], atol=1e-5)  # 401 samples
    assert rough.spread_deg == pytest.approx(40.0, abs=0.1)
    np.testing.assert_allclose(project_onto(sphere, [0.45, 0.0, 1.0]), [0.45, 0.0, 0.35])


def test_a_start_inside_the_band_without_a_known_noise_warns():
    """The tare runs only clear of the band: say so when the arm starts inside it."""
    import hic
    from hic.exceptions import SurfaceBandWarning

    robot = hic.load_robot("planar_2link")
    q0 = hic.solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])  # 2.5 cm from the plane
    wide = EstimatedSurface(PAPER_SURFACE.__class__((5.0, 1.0, 0.0), -2.0), 10.0, 0.05)
    reference = hic.TaskReference(robot.frame_position(q0)[:2], np.zeros(2), np.zeros(2))
    controller = hic.HybridImpedanceController(robot, wide)
    with pytest.warns(SurfaceBandWarning, match="noise_std"):
        controller.compute(q0, np.zeros(2), np.zeros(2), reference)
    told = hic.HybridImpedanceController(
        robot, wide, contact_detection=hic.ContactDetection(noise_std=0.5)
    )
    narrow = hic.HybridImpedanceController(robot, EstimatedSurface(PAPER_SURFACE, 5.0, 0.01))
    with warnings.catch_warnings():
        warnings.simplefilter("error", SurfaceBandWarning)
        told.compute(q0, np.zeros(2), np.zeros(2), reference)
        narrow.compute(q0, np.zeros(2), np.zeros(2), reference)


@pytest.mark.parametrize("backend", ["python", "native"])
def test_the_gate_admits_the_band_and_refuses_a_spike_far_from_it(backend):
    """A force spike far from every plausible plane is gated; inside the band it is contact."""
    import hic

    robot = hic.load_robot("planar_2link")
    surface = EstimatedSurface(PAPER_SURFACE, 5.0, 0.02)  # the band: 2 cm around the plane
    normal = PAPER_SURFACE.unit_normal[:2]
    spike = 30.0 * normal  # pressing along n̂
    outcomes = {}
    for depth in (-0.06, -0.015):  # 6 cm in front of the plane, and 1.5 cm
        foot = np.array([0.38, 0.1])
        foot = foot - PAPER_SURFACE.signed_distance(np.append(foot, 0.0)) * normal
        point = foot + depth * normal
        q = hic.solve_position_ik(robot, point, [0.0, 1.5])
        controller = hic.HybridImpedanceController(
            robot, surface, contact_detection=hic.ContactDetection(noise_std=0.5), backend=backend
        )
        reference = hic.TaskReference(point, np.zeros(2), np.zeros(2))
        for _ in range(50):  # at rest, no force: the tare (where it may run)
            controller.compute(q, np.zeros(2), np.zeros(2), reference)
        output = controller.compute(q, np.zeros(2), spike, reference)
        outcomes[depth] = (output.in_contact, output.contact_gated)
    assert outcomes[-0.06] == (False, True)  # farther than the gate from the whole band
    assert outcomes[-0.015] == (True, False)  # a plausible plane lies there
