"""Each concept function of the compiled step (``hic._core.testing``) against its Python twin.

One test per concept, on random inputs (seeded): the surfaces' δ, n̂ and
ṅ, the constraint frame R and Ṙ, the contact detector, the selection, the
bracket of Eq. (12), the laws of Eq. (14) and Eqs. (16), (18), the
Q-filter of Eq. (19), the posture torque and its null-space projection,
and priority saturation.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic import _core
from hic.control.backends.native import fill, native_params, native_surface
from hic.control.constraint_frame import (
    compute_constraint_rotation,
    compute_constraint_rotation_rate,
    task_normal,
    task_normal_rate,
)
from hic.control.contact import ContactDetection, ContactDetector
from hic.control.impedance import compute_impedance_force
from hic.control.laws.disturbance_observer import compute_disturbance, compute_dob_reference_force
from hic.control.laws.model_based import compute_model_based_force
from hic.control.posture import NullSpacePosture, PostureGains, compute_null_space_torque
from hic.control.qfilter import QFilter
from hic.control.saturation import compute_saturated_torque
from hic.control.selection import compute_selection, desired_force_vector
from hic.model.surfaces import Cylinder, Plane, Sphere
from hic.model.task_space import TaskAxes, TaskDynamics

ATOL = 1e-12
"""The compiled and the readable functions agree to this."""

T = _core.testing
SURFACES = {
    "plane": Plane((0.3, -0.2, 1.0), -0.25),
    "sphere": Sphere((0.5, 0.1, 0.0), 0.28),
    "cylinder": Cylinder((0.4, 0.0, 0.1), (0.2, 0.3, 1.0), 0.15),
}


def _unit(rng: np.random.Generator, size: int) -> np.ndarray:
    vector = rng.normal(size=size)
    return vector / np.linalg.norm(vector)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_surfaces_distance_normal_and_rate(name):
    surface, rng = SURFACES[name], np.random.default_rng(1)
    native = native_surface(surface)
    for _ in range(50):
        x, v = rng.normal(size=3) * 0.5, rng.normal(size=3)
        ok, distance, normal = T.distance_and_normal(native, x)
        assert ok
        assert abs(distance - surface.signed_distance(x)) <= ATOL
        np.testing.assert_allclose(normal, surface.normal(x), rtol=0, atol=ATOL)
        ok, rate = T.normal_rate(native, x, v)
        assert ok
        np.testing.assert_allclose(rate, surface.normal_rate(x, v), rtol=0, atol=ATOL)
    if name != "plane":  # the centre, the axis: no normal
        centre = surface.center if name == "sphere" else surface.point
        assert not T.distance_and_normal(native, np.asarray(centre, dtype=float))[0]


@pytest.mark.parametrize("k", [2, 3])
def test_frame_rotation_and_rate(k):
    rng = np.random.default_rng(2)
    axes = TaskAxes.XY if k == 2 else TaskAxes.XYZ
    for trial in range(50):
        world = _unit(rng, 3)
        normal_world_rate = rng.normal(size=3)
        ok, normal, _ = T.task_normal(world, k)
        assert ok
        np.testing.assert_allclose(normal, task_normal(world, axes), rtol=0, atol=ATOL)
        rate = task_normal_rate(world, normal_world_rate, axes)
        np.testing.assert_allclose(
            T.task_normal_rate(world, normal_world_rate, k), rate, rtol=0, atol=ATOL
        )
        velocity = rng.normal(size=k) * (1e-4 if trial % 5 == 0 else 1.0)  # some held tangents
        acceleration = rng.normal(size=k)
        previous = _unit(rng, k) if trial % 2 else None
        expected = compute_constraint_rotation(normal, velocity, previous, 1e-3)
        rotation, tangent = T.constraint_rotation(normal, velocity, previous, 1e-3)
        np.testing.assert_allclose(rotation, expected.rotation, rtol=0, atol=ATOL)
        np.testing.assert_allclose(tangent, expected.tangent, rtol=0, atol=ATOL)
        np.testing.assert_allclose(
            T.constraint_rotation_rate(rotation, rate, velocity, acceleration, 1e-3),
            compute_constraint_rotation_rate(rotation, rate, velocity, acceleration, 1e-3),
            rtol=0,
            atol=1e-9,  # divides by ‖n̂ × ẋ_d‖
        )


def test_contact_detection():
    rng = np.random.default_rng(3)
    params = ContactDetection(
        on_threshold=1.0, off_threshold=0.5, dwell_s=0.002, distance_gate_m=0.01
    )
    period, k = 1e-3, 3
    detector = ContactDetector(params, period, k)
    native_contact = _contact_params(params, period)
    state = _core.DetectorState()
    for tick in range(300):
        force = rng.normal(size=k) * 2.0 + (5.0 if 100 < tick < 200 else 0.0)
        normal = _unit(rng, k)
        distance = rng.uniform(-0.05, 0.02)
        decision = detector.propose(force, normal, distance)
        in_contact, gated, tared, state = T.propose_contact(
            native_contact, state, force, normal, distance
        )
        detector.commit()
        assert (in_contact, gated) == (decision.in_contact, decision.gated), tick
        np.testing.assert_allclose(tared, decision.force_world, rtol=0, atol=ATOL)
        np.testing.assert_allclose(state.bias[:k], detector.bias, rtol=0, atol=ATOL)
        assert state.samples == detector.tare_samples


def _contact_params(params: ContactDetection, period: float):
    return fill(_core.ContactParams(), params, params.timing(period))


@pytest.mark.parametrize("m", [2, 3, 6])
def test_selection_bracket_and_laws(m):
    rng = np.random.default_rng(4)
    k = 2 if m == 2 else 3
    row = k - 1
    for contact in (False, True):
        selection = compute_selection(m, row, contact)
        s, sf = T.selection(m, row, contact)
        np.testing.assert_array_equal(s, selection.position)
        np.testing.assert_array_equal(sf, selection.force)
        damping, stiffness = rng.uniform(1, 50, m), rng.uniform(10, 500, m)
        vd, v, pe, force = (rng.normal(size=m) for _ in range(4))
        expected = compute_impedance_force(
            damping,
            stiffness,
            0.7,
            selection,
            vd,
            v,
            pe,
            desired_force_vector(m, row, 10.0),
            force,
        )
        imp = T.impedance_force(damping, stiffness, 0.7, s, sf, vd, v, pe, 10.0, row, force)
        np.testing.assert_allclose(imp, expected, rtol=0, atol=ATOL)
        inertia = rng.normal(size=(m, m))
        inertia = inertia @ inertia.T + np.eye(m)
        acc, bias = rng.normal(size=m), rng.normal(size=m)
        np.testing.assert_allclose(
            T.model_based_force(inertia, s, acc, imp, bias, force),
            compute_model_based_force(inertia, s, acc, imp, bias, force),
            rtol=0,
            atol=ATOL,
        )
        np.testing.assert_allclose(
            T.dob_reference_force(inertia, s, acc, imp, force),
            compute_dob_reference_force(inertia, s, acc, imp, force),
            rtol=0,
            atol=ATOL,
        )
        ok, disturbance = T.disturbance(bias, inertia, acc, force)
        assert ok
        np.testing.assert_allclose(
            disturbance, compute_disturbance(bias, inertia, acc, force), rtol=0, atol=ATOL
        )


def test_null_space_projection_and_saturation():
    rng = np.random.default_rng(5)
    m, nv = 3, 7
    for _ in range(30):
        jacobian = rng.normal(size=(m, nv))
        mass_inverse = rng.normal(size=(nv, nv))
        mass_inverse = mass_inverse @ mass_inverse.T + np.eye(nv)
        minv_jt = mass_inverse @ jacobian.T
        inertia = np.linalg.inv(jacobian @ minv_jt)
        torque = rng.normal(size=nv)
        expected = torque - jacobian.T @ (inertia @ (jacobian @ mass_inverse @ torque))
        projected = T.null_space_torque(jacobian, inertia, minv_jt, torque)
        np.testing.assert_allclose(projected, expected, rtol=0, atol=1e-10)
        np.testing.assert_allclose(jacobian @ mass_inverse @ projected, 0.0, atol=1e-9)
        parts = rng.normal(size=(3, nv)) * 20.0
        limit = rng.uniform(5.0, 30.0, nv)
        result = compute_saturated_torque(list(parts), limit)
        tau, scales, saturated = T.saturated_torque(parts, limit)
        assert saturated == result.saturated
        np.testing.assert_allclose(tau, result.tau, rtol=0, atol=ATOL)
        np.testing.assert_allclose(scales, result.scales, rtol=0, atol=ATOL)


@pytest.mark.parametrize("m", [2, 3, 6])
def test_qfilter_output_and_update(m):
    rng = np.random.default_rng(6)
    reference = QFilter(cutoff_hz=rng.uniform(5.0, 60.0), sample_period=0.002, dimension=m)
    reference.reset(rng.normal(size=m))
    numerator, denominator = reference.numerator, reference.denominator
    z1, z2 = reference._z1.copy(), reference._z2.copy()
    for _ in range(50):
        signal = rng.normal(size=m) * 10.0
        output = T.qfilter_output(numerator, signal, z1)
        np.testing.assert_allclose(output, reference.output(signal), rtol=0, atol=ATOL)
        z1, z2 = T.qfilter_update(numerator, denominator, signal, output, z1, z2)
        reference.advance(signal, reference.output(signal))
        np.testing.assert_allclose(z1, reference._z1, rtol=0, atol=ATOL)
        np.testing.assert_allclose(z2, reference._z2, rtol=0, atol=ATOL)


def _random_dynamics(rng: np.random.Generator, robot, m: int) -> TaskDynamics:
    nv = robot.nv
    jacobian = rng.normal(size=(m, nv))
    mass = rng.normal(size=(nv, nv))
    mass = mass @ mass.T + np.eye(nv)
    minv_jt = np.linalg.solve(mass, jacobian.T)
    return TaskDynamics(
        q=rng.uniform(-1.0, 1.0, robot.nq),
        v=rng.normal(size=nv),
        position=rng.normal(size=3),
        rotation=np.eye(3),
        velocity=rng.normal(size=m),
        jacobian=jacobian,
        jacobian_dot_v=rng.normal(size=m),
        mass_matrix=mass,
        nonlinear_effects=rng.normal(size=nv) * 5.0,
        inertia=np.linalg.inv(jacobian @ minv_jt),
        bias_force=rng.normal(size=m),
        mass_matrix_inv_jacobian_t=minv_jt,
    )


def test_posture_torque_and_null_space(panda_robot):
    rng = np.random.default_rng(7)
    for _ in range(30):
        gains = PostureGains(rng.uniform(10.0, 200.0, panda_robot.nv), rng.uniform(0.0, 30.0))
        posture = NullSpacePosture(panda_robot, rng.uniform(-1.0, 1.0, panda_robot.nq), gains)
        dynamics = _random_dynamics(rng, panda_robot, 3)
        torque = T.posture_torque(
            dynamics.mass_matrix,
            dynamics.nonlinear_effects,
            posture.configuration,
            posture.stiffness,
            posture.damping,
            dynamics.q,
            dynamics.v,
        )
        projected = T.null_space_torque(
            dynamics.jacobian, dynamics.inertia, dynamics.mass_matrix_inv_jacobian_t, torque
        )
        np.testing.assert_allclose(
            projected, compute_null_space_torque(dynamics, torque), rtol=0, atol=ATOL
        )
        np.testing.assert_allclose(projected, posture.compute_torque(dynamics), rtol=0, atol=ATOL)


def test_params_come_from_the_description_only():
    import hic

    robot = hic.load_robot("planar_2link")
    controller = hic.HybridImpedanceController(robot, SURFACES["plane"], backend="python")
    params = native_params(controller.description)
    assert (params.m, params.k, params.nv, params.normal_row) == (2, 2, 2, 1)
    np.testing.assert_array_equal(params.stiffness[:2], controller.description.stiffness)


def _random_schedule_case(rng: np.random.Generator, m: int):
    """A random SPD W, a rotation R of Σ^c, fixed gains, and a schedule with a table."""
    from hic.control.gain_schedule import GainSchedule
    from hic.control.stability.schedule_table import ForceRowTable

    a = rng.normal(size=(m, m))
    inertia = a @ a.T + 0.2 * np.eye(m)
    rotation, _ = np.linalg.qr(rng.normal(size=(m, m)))
    n = 13
    table = ForceRowTable(
        log_inertia_start=-2.0,
        log_inertia_step=0.4,
        log_damping=np.log(np.geomspace(5.0, 900.0, n)),
        log_low=np.r_[np.full(4, -700.0), np.log(np.geomspace(1.0, 20.0, n - 4))],
        log_high=np.log(np.geomspace(50.0, 4000.0, n)),
        environment_stiffness=(1e4, 1e5),
        damping_ratio=1.0,
        unreached=(),
        infeasible=(),
    )
    schedule = GainSchedule(bool(rng.integers(2)), float(rng.uniform(0.3, 1.5)), table)
    damping = rng.uniform(1.0, 500.0, m)
    stiffness = rng.uniform(10.0, 3000.0, m)
    return schedule, inertia, rotation, damping, stiffness


@pytest.mark.parametrize("m", [2, 3, 6])
def test_gain_schedule_rows(m):
    """The gains of one tick: row inertias, scheduled B_d, intervals and unstable bits."""
    from hic.control.backends.native_structs import native_schedule
    from hic.control.gain_schedule import interpolate_log, row_inertias, schedule_rows

    rng = np.random.default_rng(40 + m)
    values = rng.normal(size=9)
    for x in (-3.5, -3.0, -1.234, 0.0, 0.2, 0.2 + 1e-13, 1.8, 5.0):
        expected = interpolate_log(values, -3.0, 0.4, x)
        actual = T.interpolate_log(values, -3.0, 0.4, x)
        assert (np.isnan(actual) and np.isnan(expected)) or abs(actual - expected) <= ATOL
    from hic.control.gain_schedule import coupled_damping, inverse_inertia_c

    seen = set()
    for _ in range(60):
        schedule, inertia, rotation, damping, stiffness = _random_schedule_case(rng, m)
        ok, w = T.row_inertias(inertia, rotation)
        assert ok
        np.testing.assert_allclose(w, row_inertias(inertia, rotation), rtol=1e-12)
        native = native_schedule(schedule)
        inverse_c = inverse_inertia_c(inertia, rotation)
        assert abs(
            T.coupled_damping(inverse_c, damping, 0.002)
            - coupled_damping(inverse_c, damping, 0.002)
        ) <= 1e-12 * max(1.0, coupled_damping(inverse_c, damping, 0.002))
        for in_contact in (False, True):
            scheduled = schedule.scheduled
            expected = schedule_rows(
                schedule,
                scheduled,
                inertia,
                rotation,
                damping,
                stiffness,
                0.002,
                m - 1 if m < 6 else 2,
                in_contact,
            )
            actual = T.schedule_rows(
                native,
                scheduled,
                inertia,
                rotation,
                damping,
                stiffness,
                0.002,
                m - 1 if m < 6 else 2,
                in_contact,
            )
            for a, e in zip(actual[:4], expected[:4], strict=True):
                np.testing.assert_allclose(a, e, rtol=1e-12, atol=ATOL)
            assert actual[4] == expected.unstable_rows
            assert abs(actual[5] - expected.coupling) <= 1e-12 * max(1.0, expected.coupling)
            if schedule.scheduled:
                assert expected.coupling <= 1.0 + 1e-12
            seen.add(expected.unstable_rows != 0)
    assert seen == {False, True}  # the random cases include stable and unstable rows


def _random_estimated_surface(rng: np.random.Generator, anchored: bool):
    """An EstimatedSurface on a random prior, with settings that make every clamp reachable."""
    from hic.model.estimated_surface import EstimatedSurface

    normal = _unit(rng, 3)
    prior = Plane(normal * rng.uniform(0.5, 3.0), rng.uniform(-1.0, 1.0))
    return EstimatedSurface(
        prior,
        tilt_uncertainty_deg=rng.uniform(2.0, 30.0),
        offset_uncertainty_m=rng.uniform(0.0, 0.02),
        anchor=rng.normal(size=3) * 0.3 if anchored else None,
        forgetting_factor=rng.uniform(0.8, 0.995),
        min_force_n=rng.uniform(0.5, 3.0),
        min_slip_speed_m_s=rng.uniform(0.002, 0.01),
        max_friction=rng.uniform(0.2, 1.5),
        max_normal_rate_deg_s=rng.choice([5.0, 60.0, 720.0]),
        max_curvature_1_m=rng.choice([0.5, 5.0, 100.0]),
    )


def _random_surface_estimate(rng: np.random.Generator, params):
    """A random estimate near the prior: inside the band or on its edges, flat or curved."""
    from hic.control.surface_estimate import SurfaceEstimate

    n0, tilt = params.prior_normal, np.arccos(params.cos_tilt)
    side = rng.normal(size=3)
    side = side - (side @ n0) * n0
    side = side / np.linalg.norm(side)
    angle = tilt * rng.choice([0.0, 0.5, 0.999, 1.0])  # on the cone's edge too
    normal = np.cos(angle) * n0 + np.sin(angle) * side
    point = params.prior_point + rng.normal(size=3) * 0.05
    point = point + rng.uniform(-2.0, 2.0) * params.offset_uncertainty * n0
    rate = rng.normal(size=3) * rng.choice([0.0, 0.05, 3.0, 30.0])
    rate = rate - (rate @ normal) * normal
    curvature = float(rng.choice([0.0, 1.0, -1.0])) * rng.uniform(0.0, 1.2) * params.max_curvature
    measurements = int(rng.choice([0, 0, params.burn_in, params.burn_in + 3]))
    return SurfaceEstimate(normal, point, rate, curvature, measurements, bool(rng.integers(2)))


def test_surface_estimate_update_band_and_detector_distance():
    """The estimator's tick, its normal at x, the band and the detector's distance."""
    from hic.control.backends.native_structs import native_surface_estimate
    from hic.control.surface_estimate import (
        SurfaceEstimateParams,
        initial_estimate,
        normal_at,
        update_surface_estimate,
    )
    from hic.control.surface_gate import band_distance, detector_distance

    rng = np.random.default_rng(50)
    seen: set[str] = set()
    for trial in range(600):
        surface = _random_estimated_surface(rng, anchored=trial % 2 == 0)
        params = SurfaceEstimateParams.of(surface, float(rng.choice([0.001, 0.002])))
        native = native_surface_estimate(params)
        _assert_same_estimate(T.initial_surface_estimate(native), initial_estimate(params))
        state = _random_surface_estimate(rng, params)
        native_state = fill(_core.EstimateState(), state)
        # x near the estimate's plane, in the band or out of it
        position = state.point + rng.normal(size=3) * rng.choice([0.002, 0.05, 0.3])
        np.testing.assert_allclose(
            T.normal_at(native_state, position), normal_at(state, position), rtol=0, atol=ATOL
        )
        assert abs(T.band_distance(native, position) - band_distance(params, position)) <= ATOL
        for gate in (None, 0.005, 0.05):
            expected = detector_distance(params, state, position, gate)
            actual = T.detector_distance(native, native_state, position, gate)
            assert abs(actual - expected) <= ATOL
            if gate is not None:
                band = band_distance(params, position)
                seen.add("clear" if band < -gate else "gate edge" if expected == -gate else "band")
        # ẋ sliding or not, mostly along the surface or into it (an impact);
        # the path sliding or not; a reaction above min_force or not.
        speed = params.min_slip_speed * rng.choice([0.3, 1.5, 20.0])
        velocity = _unit(rng, 3) * speed
        into = rng.uniform(0.8, 1.0) if trial % 5 else rng.uniform(-3.0, 0.0)
        velocity = velocity - (velocity @ state.normal) * state.normal * into
        velocity_desired = velocity * (0.1 if trial % 11 == 0 else rng.uniform(0.5, 1.5))
        force = (state.normal + rng.normal(size=3) * rng.choice([0.02, 0.4])) * rng.choice(
            [0.3, 2.0, 15.0]
        )
        in_contact = trial % 7 != 0
        args = (position, velocity, velocity_desired, force, in_contact)
        expected_next = update_surface_estimate(params, state, *args)
        _assert_same_estimate(T.update_surface_estimate(native, native_state, *args), expected_next)
        seen |= _estimate_cases(params, state, expected_next, *args)
    assert seen >= {
        "clear",
        "gate edge",
        "band",
        "out of contact",
        "at rest",
        "path at rest",
        "below min_force",
        "beyond max_friction",
        "measured",
        "curvature updated",
        "curvature clamped",
        "curvature held (burn-in)",
        "curvature held",
        "cone",
        "step limit",
        "rate limit",
        "offset clamp",
    }, seen


def test_surface_estimate_params_have_one_field_list():
    """Every constant of SurfaceEstimateParams is a field of the C++ EstimateParams, and back."""
    import dataclasses

    from hic.control import surface_estimate

    python = {field.name for field in dataclasses.fields(surface_estimate.SurfaceEstimateParams)}
    constants = {"enabled", "curvature_reference_speed", "curvature_innovation_max"}
    assert set(_core.EstimateParams.FIELDS) == python | constants
    assert _core.EstimateState.FIELDS == surface_estimate.SurfaceEstimate._fields


def _assert_same_estimate(native, expected) -> None:
    np.testing.assert_allclose(native.normal, expected.normal, rtol=0, atol=ATOL)
    np.testing.assert_allclose(native.point, expected.point, rtol=0, atol=ATOL)
    np.testing.assert_allclose(native.normal_rate, expected.normal_rate, rtol=0, atol=ATOL)
    assert abs(native.curvature - expected.curvature) <= ATOL * max(1.0, abs(expected.curvature))
    assert native.measurements == expected.measurements
    assert native.measured == expected.measured


def _estimate_cases(params, state, after, position, velocity, velocity_desired, force, in_contact):
    """Which branches of update_surface_estimate a tick took (for the coverage check)."""
    if not in_contact:
        return {"out of contact"}
    cases = set()
    speed = np.linalg.norm(velocity)
    if after.measured:
        cases.add("measured")
    elif speed < params.min_slip_speed:
        cases.add("at rest")
    elif np.linalg.norm(velocity_desired) < params.min_slip_speed:
        cases.add("path at rest")
    else:
        slip = velocity / speed
        across = np.linalg.norm(force - (force @ slip) * slip)
        cases.add("below min_force" if across < params.min_force else "beyond max_friction")
    if after.curvature != state.curvature:
        cases.add("curvature updated")
        if abs(after.curvature) == params.max_curvature:
            cases.add("curvature clamped")
    elif after.measured:
        cases.add(
            "curvature held (burn-in)" if state.measurements < params.burn_in else "curvature held"
        )
    tilt = np.arccos(np.clip(after.normal @ params.prior_normal, -1.0, 1.0))
    if abs(tilt - np.arccos(params.cos_tilt)) < 1e-9:
        cases.add("cone")
    turn = np.arccos(np.clip(after.normal @ state.normal, -1.0, 1.0))
    if abs(turn - params.max_step) < 1e-9:
        cases.add("step limit")
    if abs(np.linalg.norm(after.normal_rate) - params.max_rate) < 1e-9 * params.max_rate:
        cases.add("rate limit")
    residual = after.normal @ (position - state.point)
    if not np.array_equal(after.point, position - params.forgetting * residual * after.normal):
        cases.add("offset clamp")
    return cases
