"""The compiled control step against the readable reference, tick by tick.

Every closed-loop run below drives the plant with the reference controller
(``backend="python"``, :class:`hic.control.backends.python.PythonStep`) and
feeds the very same inputs to a twin controller with ``backend="native"``
(the compiled step): the torques and the
log-relevant outputs must agree to 1e-12 at every tick, in free motion and
in contact, saturated and not, for both laws and every scenario.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import ClassVar

import numpy as np
import pytest

import hic
import hic.control
import hic.exceptions
import hic.trajectory
from hic.apps.scenarios import SCENARIOS, prepare_scenario, run_scenario, scenario_cases
from hic.apps.scenarios import running as scenarios_module

ATOL = 1e-12
"""Torques and outputs of the two paths agree to this [N m, N, m]."""


class _Lockstep(hic.HybridImpedanceController):
    """The reference controller with a compiled twin fed the same inputs."""

    instances: ClassVar[list[_Lockstep]] = []

    def __init__(self, *args, **kwargs) -> None:
        kwargs.pop("backend", None)  # run_scenario / run_case pass "auto": the reference here
        super().__init__(*args, backend="python", **kwargs)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.twin = hic.HybridImpedanceController(*args, backend="native", **kwargs)
        self.ticks = self.contact_ticks = self.saturated_ticks = self.unstable_ticks = 0
        _Lockstep.instances.append(self)

    def compute(self, q, v, force, reference):  # type: ignore[no-untyped-def]
        expected = super().compute(q, v, force, reference)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            actual = self.twin.compute(q, v, force, reference)
        tick = self.ticks
        # Ṙ divides by ‖n̂ × ẋ_d‖, which is small on the approach: rounding
        # grows there (relative 1e-11), without reaching the torque.
        np.testing.assert_allclose(
            actual.rotation_rate, expected.rotation_rate, rtol=1e-9, atol=ATOL
        )
        for name in (
            "tau",
            "tau_unsaturated",
            "tau_null",
            "error_world",
            "rotation",
            "task_force_c",
        ):
            scale = (
                1.0 if name.startswith("tau") else max(1.0, np.abs(getattr(expected, name)).max())
            )
            np.testing.assert_allclose(
                getattr(actual, name),
                getattr(expected, name),
                rtol=0,
                atol=ATOL * scale,
                err_msg=f"{name} at tick {tick}",
            )
        for name in ("in_contact", "saturated", "force_held", "contact_gated"):
            assert getattr(actual, name) == getattr(expected, name), f"{name} at tick {tick}"
        assert abs(actual.force_normal - expected.force_normal) <= ATOL
        assert abs(actual.task_scale - expected.task_scale) <= 1e-9
        if expected.disturbance_estimate is not None:
            np.testing.assert_allclose(
                actual.disturbance_estimate, expected.disturbance_estimate, rtol=0, atol=ATOL
            )
        assert actual.unstable_rows == expected.unstable_rows, f"unstable_rows at tick {tick}"
        assert (actual.gains is None) == (expected.gains is None)
        if expected.gains is not None:
            for a, e in zip(actual.gains[:4], expected.gains[:4], strict=True):
                np.testing.assert_allclose(a, e, rtol=1e-12, atol=ATOL, err_msg=f"gains {tick}")
            assert abs(actual.gains.coupling - expected.gains.coupling) <= 1e-12
            self.unstable_ticks += expected.unstable_rows != 0
        _assert_same_estimate(actual.surface_estimate, expected.surface_estimate, f"tick {tick}")
        _assert_same_state(self.twin.state, self.state, tick)
        self.ticks += 1
        self.contact_ticks += expected.in_contact
        self.saturated_ticks += expected.saturated
        return expected


def _assert_same_state(actual, expected, tick):
    """controller.state reads the same under both backends (hic.control.step.StepState)."""
    for name in ("in_contact", "tare_samples", "tared", "force_held_ticks", "safe_mode"):
        assert getattr(actual, name) == getattr(expected, name), f"state.{name} at tick {tick}"
    assert abs(actual.noise_std - expected.noise_std) <= ATOL, f"state.noise_std at tick {tick}"
    np.testing.assert_allclose(actual.force_bias, expected.force_bias, rtol=0, atol=ATOL)
    for name in ("tangent", "disturbance_estimate"):
        a, e = getattr(actual, name), getattr(expected, name)
        assert (a is None) == (e is None), f"state.{name} at tick {tick}"
        if e is not None:
            np.testing.assert_allclose(a, e, rtol=0, atol=ATOL, err_msg=f"state.{name} {tick}")
    _assert_same_estimate(actual.surface_estimate, expected.surface_estimate, f"state {tick}")


def _assert_same_estimate(actual, expected, where: str) -> None:
    """Two surface estimates (hic.control.surface_estimate.SurfaceEstimate) agree, or both None."""
    assert (actual is None) == (expected is None), f"surface_estimate at {where}"
    if expected is None:
        return
    for name in ("normal", "point", "normal_rate"):
        np.testing.assert_allclose(
            getattr(actual, name),
            getattr(expected, name),
            rtol=0,
            atol=ATOL,
            err_msg=f"surface_estimate.{name} at {where}",
        )
    assert abs(actual.curvature - expected.curvature) <= ATOL * max(1.0, abs(expected.curvature))
    assert actual.measurements == expected.measurements, f"measurements at {where}"
    assert actual.measured == expected.measured, f"measured at {where}"


@pytest.fixture
def lockstep(monkeypatch):
    _Lockstep.instances = []
    monkeypatch.setattr(scenarios_module, "HybridImpedanceController", _Lockstep)
    return _Lockstep.instances


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_every_scenario_both_laws_in_lockstep(name, lockstep):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prepared = prepare_scenario(SCENARIOS[name])
        for case in scenario_cases(prepared.scenario):
            run_scenario(prepared, case, substeps=10, duration_s=2.4)
    assert len(lockstep) == 2
    for controller in lockstep:
        assert controller.contact_ticks > 50  # in contact, and in free motion before it
        assert controller.ticks - controller.contact_ticks > 50


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_saturated_force_step_in_lockstep(law, lockstep):
    """A λ_d step to 400 N the Panda cannot follow: priority saturation, DOB anti-windup."""
    prepared = prepare_scenario(SCENARIOS["panda_sphere_circle"])
    stepped = dataclasses.replace(
        prepared,
        trajectory=hic.trajectory.ForceProfile(prepared.trajectory, [(1.9, 20.0), (1.95, 400.0)]),
    )
    case = scenario_cases(prepared.scenario)[0 if law == "model_based" else 1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run_scenario(stepped, case, substeps=10, duration_s=2.3)
    assert lockstep[0].saturated_ticks > 10


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_planar_paper_case_in_lockstep(law):
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    controller = _Lockstep(robot, plane, law=law)
    plant = hic.Plant(robot, hic.SpringEnvironment(plane, 1e4), q0, substeps=10)
    start = robot.frame_position(q0)[:2]
    trajectory = hic.LineTrajectory(start, start + np.array([-0.02, 0.1]), 1.0, force_normal=10.0)
    hic.simulate(controller, plant, trajectory, 1.0)
    assert controller.ticks == 500


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_planar_paper_case_scheduled_in_lockstep(law):
    """Scheduled gains: the same B_d from the table and the same checks, tick by tick."""
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    gains = hic.ScheduledGains(environment_stiffness=(3e3, 3e4), stiffness=400.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hic.exceptions.ContactStabilityWarning)
        controller = _Lockstep(robot, plane, gains, law=law)
    plant = hic.Plant(robot, hic.SpringEnvironment(plane, 1e4), q0, substeps=10)
    start = robot.frame_position(q0)[:2]
    trajectory = hic.LineTrajectory(start, start + np.array([-0.02, 0.1]), 1.0, force_normal=10.0)
    hic.simulate(controller, plant, trajectory, 1.0)
    assert controller.contact_ticks > 100


class _ScheduledLockstep(_Lockstep):
    """The lockstep pair with the scenario's fixed gains replaced by scheduled ones."""

    gains: ClassVar[hic.ScheduledGains]

    def __init__(self, robot, surface, gains, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        super().__init__(robot, surface, type(self).gains, *args, **kwargs)


@pytest.mark.parametrize(
    ("name", "law"), [("panda_sphere_circle", "dob"), ("ur5_tilted_plane", "model_based")]
)
def test_scenario_scheduled_in_lockstep(name, law, monkeypatch):
    """m = 3 and m = 6 with gains scheduled on W(q), in free motion and in contact."""
    _Lockstep.instances = []
    prepared = prepare_scenario(SCENARIOS[name])
    stiffness = prepared.scenario.environment_stiffness
    monkeypatch.setattr(_ScheduledLockstep, "gains", hic.ScheduledGains(stiffness), raising=False)
    monkeypatch.setattr(scenarios_module, "HybridImpedanceController", _ScheduledLockstep)
    case = scenario_cases(prepared.scenario)[0 if law == "model_based" else 1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run_scenario(prepared, case, substeps=10, duration_s=2.4)
    (controller,) = _Lockstep.instances
    assert isinstance(controller.gains, hic.ScheduledGains)
    assert controller.contact_ticks > 50


def test_fast_refused_where_unsupported():
    robot = hic.load_robot("planar_2link")
    with pytest.raises(hic.exceptions.InvalidInput, match=r"backend.*_OtherLaw"):
        hic.HybridImpedanceController(
            robot, hic.Plane((1.0, 0.0, 0.0), -1.0), law=_OtherLaw(), backend="native"
        )


class _OtherLaw(hic.control.ModelBasedLaw):
    pass


def test_fast_reset_tare_and_bad_input_like_reference():
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    fast = hic.HybridImpedanceController(robot, plane, backend="native")
    fast.tare([[0.5, -0.2], [0.7, 0.0]])
    np.testing.assert_allclose(fast.force_bias, [0.6, -0.1])
    q = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    reference = hic.TaskReference(np.array([0.39, 0.08]), np.zeros(2), np.zeros(2), 5.0)
    with pytest.raises(hic.exceptions.NonFiniteInput):
        fast.compute(np.array([np.nan, 0.0]), np.zeros(2), np.zeros(2), reference)
    with pytest.raises(hic.exceptions.InvalidShape):
        fast.compute(q, np.zeros(3), np.zeros(2), reference)
    fast.compute(q, np.zeros(2), np.zeros(2), reference)
    fast.reset()
    np.testing.assert_allclose(fast.force_bias, [0.0, 0.0])


def _planar_fast_pair():
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    fast = hic.HybridImpedanceController(robot, plane, law="dob", backend="native")
    reference = hic.TaskReference(
        position=robot.frame_position(q0)[:2] + np.array([0.0, 0.01]),
        velocity=np.array([0.0, 0.05]),
        acceleration=np.zeros(2),
        force_normal=10.0,
    )
    return robot, fast, q0, reference


def test_lazy_output_is_a_snapshot_of_its_step():
    """A later step must not change an earlier output, built lazily or not."""
    robot, fast, q0, reference = _planar_fast_pair()
    v = np.zeros(robot.nv)
    first = fast.compute(q0, v, np.zeros(2), reference)
    assert isinstance(first, hic.ControlOutput)
    tau_first = np.array(first.tau)
    dynamics_q = np.array(first.dynamics.q)
    q_moved = q0 + 0.05
    second = fast.compute(q_moved, v + 0.3, np.zeros(2), reference)
    np.testing.assert_array_equal(first.tau, tau_first)  # read after the second step
    np.testing.assert_array_equal(first.dynamics.q, dynamics_q)
    np.testing.assert_array_equal(second.dynamics.q, q_moved)
    assert not np.array_equal(second.tau, tau_first)


def test_lazy_output_supports_dataclass_tools():
    robot, fast, q0, reference = _planar_fast_pair()
    output = fast.compute(q0, np.zeros(robot.nv), np.zeros(2), reference)
    as_dict = dataclasses.asdict(output)
    assert set(as_dict) == {field.name for field in dataclasses.fields(hic.ControlOutput)}
    np.testing.assert_array_equal(as_dict["tau"], output.tau)
    replaced = dataclasses.replace(output, saturated=True)
    assert replaced.saturated and not output.saturated
    np.testing.assert_array_equal(replaced.rotation, output.rotation)
    with pytest.raises(AttributeError):
        output.no_such_field  # noqa: B018
    with pytest.raises(dataclasses.FrozenInstanceError):
        output.tau = np.zeros(2)  # type: ignore[misc]


def test_pose_reference_that_is_not_a_rotation_is_refused_as_the_reference_path_does():
    prepared = prepare_scenario(SCENARIOS["panda_tilted_plane"])
    robot = prepared.robot
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fast = hic.HybridImpedanceController(
            robot, prepared.scenario.surface, prepared.gains, backend="native"
        )
    reference = prepared.trajectory.sample(0.0)
    bad = dataclasses.replace(reference, rotation=2.0 * np.asarray(reference.rotation))
    with pytest.raises(hic.exceptions.InvalidInput, match=r"reference\.rotation"):
        fast.compute(prepared.q_start, np.zeros(robot.nv), np.zeros(3), bad)
    output = fast.compute(prepared.q_start, np.zeros(robot.nv), np.zeros(3), reference)
    assert np.isfinite(output.tau).all()


@pytest.mark.parametrize("feedback", ["measured", "normal_only"])
def test_friction_and_tangential_feedback_in_lockstep(feedback, lockstep):
    """Stiff Coulomb friction on the surface: the sensor measures a tangential force."""
    prepared = prepare_scenario(SCENARIOS["panda_tilted_plane"])
    case = scenario_cases(prepared.scenario)[1]  # the DOB, where the two modes differ most
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        log = run_scenario(
            prepared,
            case,
            substeps=10,
            duration_s=2.4,
            friction=0.3,
            tangential_force_feedback=feedback,
        ).log
    assert lockstep[0].contact_ticks > 50
    tangential = log.force - log.force_normal[:, None] * log.normal
    assert np.abs(tangential[log.in_contact]).max() > 1.0  # friction was measured


def _bad_inputs(robot, q0, reference):
    """(label, q, v, force, reference) of inputs the reference path refuses."""
    nan_ref = dataclasses.replace(reference, position=np.array([np.nan, 0.0]))
    v = np.zeros(robot.nv)
    force = np.zeros(2)
    return [
        ("nan q", np.array([np.nan, 0.0]), v, force, reference),
        ("inf v", q0, np.array([0.0, np.inf]), force, reference),
        ("short q", q0[:1], v, force, reference),
        ("nan force, no last valid", q0, v, np.array([np.nan, 0.0]), reference),
        ("force above MAX_FORCE", q0, v, np.array([2e6, 0.0]), reference),
        ("force of shape (3,)", q0, v, np.zeros(3), reference),
        ("force None, no last valid", q0, v, None, reference),
        ("reference not a TaskReference", q0, v, force, (1.0, 2.0)),
        ("nan reference position", q0, v, force, nan_ref),
        ("nan q and nan force", np.array([np.nan, 0.0]), v, np.array([np.nan, 0.0]), reference),
        (
            "negative force_normal",
            q0,
            v,
            force,
            dataclasses.replace(reference, force_normal=-1.0),
        ),
        (
            "velocity of shape (3,)",
            q0,
            v,
            force,
            dataclasses.replace(reference, velocity=np.zeros(3)),
        ),
    ]


@pytest.mark.parametrize("case", range(12))
def test_bad_input_raises_the_reference_paths_error(case):
    robot, fast, q0, reference = _planar_fast_pair()
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    slow = hic.HybridImpedanceController(robot, plane, law="dob", backend="python")
    label, q, v, force, ref = _bad_inputs(robot, q0, reference)[case]
    with pytest.raises(hic.HicError) as expected:
        slow.compute(q, v, force, ref)
    with pytest.raises(type(expected.value)) as actual:
        fast.compute(q, v, force, ref)
    assert str(actual.value) == str(expected.value), label
    good_slow = slow.compute(q0, np.zeros(robot.nv), np.zeros(2), reference)
    good_fast = fast.compute(q0, np.zeros(robot.nv), np.zeros(2), reference)  # state untouched
    np.testing.assert_allclose(good_fast.tau, good_slow.tau, rtol=0, atol=ATOL)


def test_held_force_and_converted_inputs_like_reference():
    """A NaN force after a valid one is held (with a warning); lists are converted."""
    robot, fast, q0, reference = _planar_fast_pair()
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    slow = hic.HybridImpedanceController(robot, plane, law="dob", backend="python")
    v = np.array([0.01, -0.02])
    inputs = [
        (q0, v, np.array([3.0, -40.0]), reference),
        (q0, v, np.array([np.nan, 0.0]), reference),
        (q0.tolist(), v.tolist(), None, reference),
        (q0, v, [2.0, -38.0], dataclasses.replace(reference, position=[0.39, 0.09])),
        (q0, v, np.array([2.5, -39.0]), reference),
    ]
    for q, vel, force, ref in inputs:
        with warnings.catch_warnings(record=True) as slow_warnings:
            warnings.simplefilter("always")
            expected = slow.compute(q, vel, force, ref)
        with warnings.catch_warnings(record=True) as fast_warnings:
            warnings.simplefilter("always")
            actual = fast.compute(q, vel, force, ref)
        assert [type(w.message) for w in fast_warnings] == [type(w.message) for w in slow_warnings]
        assert [w.filename for w in fast_warnings] == [w.filename for w in slow_warnings]
        assert actual.force_held == expected.force_held
        np.testing.assert_allclose(actual.tau, expected.tau, rtol=0, atol=ATOL)
    assert fast.state.force_held_ticks == slow.state.force_held_ticks == 0


def test_first_contact_warning_points_at_the_caller_of_compute():
    from hic.apps.study import PAPER_SURFACE, StudyConfig

    config = StudyConfig(substeps=10, duration_s=1.8)
    robot = hic.load_robot("planar_2link")
    controller = hic.HybridImpedanceController(
        robot,
        PAPER_SURFACE,
        hic.ImpedanceGains(alpha=1.5, damping_force=100.0),
        environment_stiffness=2e5,
        backend="native",
    )
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    plant = hic.Plant(robot, hic.SpringEnvironment(PAPER_SURFACE, 1e5), q0, substeps=10)
    with pytest.warns(hic.exceptions.ContactStabilityWarning, match="at first contact") as record:
        hic.simulate(controller, plant, config.trajectory(), config.duration_s)
    first = [r for r in record if "first contact" in str(r.message)]
    assert len(first) == 1
    assert first[0].filename.endswith("loop.py")  # the caller of compute (hic/sim/loop.py)


def test_a_copied_fast_controller_steps_on_its_own_buffers():
    import copy

    robot, fast, q0, reference = _planar_fast_pair()
    v = np.zeros(robot.nv)
    fast.compute(q0, v, np.zeros(2), reference)
    twin = copy.deepcopy(fast)
    expected = fast.compute(q0 + 0.01, v, np.array([1.0, -20.0]), reference)
    actual = twin.compute(q0 + 0.01, v, np.array([1.0, -20.0]), reference)
    np.testing.assert_array_equal(actual.tau, expected.tau)
    assert twin._step._native is not fast._step._native
    twin.reset()
    assert twin._step.state.tangent is None
    assert fast._step.state.tangent is not None  # the original keeps its state


def _tilted_plane(plane: hic.Plane, pivot: np.ndarray, axis: np.ndarray, degrees: float):
    """``plane`` turned by ``degrees`` about ``axis`` (unit) through ``pivot`` (on it)."""
    normal, angle = plane.unit_normal, np.radians(degrees)
    turned = (
        np.cos(angle) * normal
        + np.sin(angle) * np.cross(axis, normal)
        + (1.0 - np.cos(angle)) * (axis @ normal) * axis
    )
    return hic.Plane(turned, -float(turned @ pivot))


def _estimated(prior: hic.Plane, anchor: np.ndarray, tilt_deg: float):
    from hic.model.estimated_surface import EstimatedSurface

    return EstimatedSurface(prior, tilt_deg, 0.01, anchor=anchor)


FORCE_NOISE_N = 0.3
"""σ of the simulated force sensor's noise in the estimated-surface runs [N]."""


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_planar_estimated_surface_in_lockstep(law):
    """m = 2: the paper's plane as the prior of a surface tilted 10°, friction and noise."""
    from hic.sim.sensing import FaultySensor, SensorFaults

    robot = hic.load_robot("planar_2link")
    prior = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    start = robot.frame_position(q0)
    pivot = start - prior.signed_distance(start) * prior.unit_normal
    true = _tilted_plane(prior, pivot, np.array([0.0, 0.0, 1.0]), 10.0)
    controller = _Lockstep(robot, _estimated(prior, pivot, 15.0), law=law)
    assert controller.twin.backend == "native"
    plant = hic.Plant(robot, hic.SpringEnvironment(true, 1e4, friction=0.3), q0, substeps=10)
    trajectory = hic.LineTrajectory(
        start[:2], start[:2] + np.array([-0.02, 0.1]), 1.0, force_normal=10.0
    )
    sensor = FaultySensor(SensorFaults(force_noise=FORCE_NOISE_N, seed=4), 2, 0.002)
    hic.simulate(controller, plant, trajectory, 1.0, sensor)
    assert controller.contact_ticks > 300
    estimate = controller.twin.state.surface_estimate
    assert estimate.measurements > 100  # it learned, and turned off the prior towards the truth
    assert estimate.normal @ true.unit_normal > prior.unit_normal @ true.unit_normal


class _EstimatingLockstep(_Lockstep):
    """The lockstep pair told only a prior of the scenario's surface (an EstimatedSurface)."""

    surface: ClassVar[object]

    def __init__(self, robot, surface, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        super().__init__(robot, type(self).surface, *args, **kwargs)


def _scenario_prior(prepared) -> tuple[hic.Plane, np.ndarray, float]:
    """A prior plane for the scenario's surface, its anchor and the tilt it needs [deg]."""
    surface = prepared.scenario.surface
    start = prepared.path.sample(getattr(prepared.path, "start_time", 0.0)).position[:3]
    if isinstance(surface, hic.Plane):  # the plane tilted 10° about its path's start
        pivot = start - surface.signed_distance(start) * surface.unit_normal
        axis = np.cross(surface.unit_normal, [1.0, 0.0, 0.0])
        return _tilted_plane(surface, pivot, axis / np.linalg.norm(axis), 10.0), pivot, 15.0
    # the cylinder's tangent plane at its top; the arc runs ±30° from it
    top = np.array([surface.point[0], surface.point[1], surface.point[2] + surface.radius])
    return hic.Plane((0.0, 0.0, -1.0), float(top[2])), top, 40.0


@pytest.mark.parametrize(
    ("name", "law", "duration_s"),
    [  # the arc's arm sticks under friction until about 3.1 s
        ("panda_cylinder_arc", "model_based", 3.4),
        ("panda_cylinder_arc", "dob", 3.4),
        ("panda_tilted_plane", "model_based", 2.6),
        ("ur5_tilted_plane", "dob", 2.6),
    ],
)
def test_scenario_estimated_surface_in_lockstep(name, law, duration_s, monkeypatch):
    """m = 3 (a cylinder's tangent plane) and m = 6 (a plane tilted 10°) as the prior.

    With friction 0.3 and force noise, in free motion and in contact; the
    estimate learns (on the cylinder, its curvature too).
    """
    from hic.sim.sensing import SensorFaults

    _Lockstep.instances = []
    prepared = prepare_scenario(SCENARIOS[name])
    prior, anchor, tilt = _scenario_prior(prepared)
    monkeypatch.setattr(
        _EstimatingLockstep, "surface", _estimated(prior, anchor, tilt), raising=False
    )
    monkeypatch.setattr(scenarios_module, "HybridImpedanceController", _EstimatingLockstep)
    case = scenario_cases(prepared.scenario)[0 if law == "model_based" else 1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run_scenario(
            prepared,
            case,
            substeps=10,
            duration_s=duration_s,
            friction=0.3,
            sensor_faults=SensorFaults(force_noise=FORCE_NOISE_N, seed=5),
        )
    (controller,) = _Lockstep.instances
    assert controller.twin.backend == "native"
    assert controller.contact_ticks > 50
    estimate = controller.twin.state.surface_estimate
    assert estimate.measurements > 20
    if name == "panda_cylinder_arc":
        assert estimate.curvature != 0.0  # the local sphere adapted too


def test_known_surface_has_no_surface_estimate():
    """A plain Plane: no estimate in the native output nor in its state."""
    robot, fast, q0, reference = _planar_fast_pair()
    output = fast.compute(q0, np.zeros(robot.nv), np.array([1.0, -20.0]), reference)
    assert output.surface_estimate is None
    assert fast.state.surface_estimate is None
    assert dataclasses.asdict(output)["surface_estimate"] is None


def test_estimated_surface_reset_and_copy_in_lockstep():
    """reset() restarts the estimate at the prior; a copied native controller keeps its own."""
    import copy

    robot = hic.load_robot("planar_2link")
    prior = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    start = robot.frame_position(q0)
    pivot = start - prior.signed_distance(start) * prior.unit_normal
    true = _tilted_plane(prior, pivot, np.array([0.0, 0.0, 1.0]), 10.0)
    controller = _Lockstep(robot, _estimated(prior, pivot, 15.0), law="dob")
    plant = hic.Plant(robot, hic.SpringEnvironment(true, 1e4, friction=0.3), q0, substeps=10)
    trajectory = hic.LineTrajectory(
        start[:2], start[:2] + np.array([-0.02, 0.1]), 1.0, force_normal=10.0
    )
    hic.simulate(controller, plant, trajectory, 0.4)
    fast = controller.twin
    assert fast.state.surface_estimate.measurements > 0
    twin = copy.deepcopy(fast)
    _assert_same_estimate(twin.state.surface_estimate, fast.state.surface_estimate, "copy")
    now = plant.state
    reference = trajectory.sample(now.time)
    expected = fast.compute(now.q, now.v, now.contact_force[:2], reference)
    actual = twin.compute(now.q, now.v, now.contact_force[:2], reference)
    np.testing.assert_array_equal(actual.tau, expected.tau)
    _assert_same_estimate(actual.surface_estimate, expected.surface_estimate, "copy step")
    controller.reset()
    fast.reset()
    _assert_same_estimate(fast.state.surface_estimate, controller.state.surface_estimate, "reset")
    assert fast.state.surface_estimate.measurements == 0
    np.testing.assert_array_equal(fast.state.surface_estimate.normal, prior.unit_normal)
    assert twin.state.surface_estimate.measurements > 0  # the copy keeps its own


def test_scheduled_dob_holds_its_estimate_through_touchdown_in_lockstep():
    """ScheduledGains turn on the DOB's hold at the switch of σ, the same in both backends.

    The paper's arm lands on a 1e6 N/m wall: on the tick σ changes, Eq. (16)
    would read the impact as a disturbance; the held Q f_dist is the last
    tick's (``ObserverParams.hold_at_switch``).
    """
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])
    gains = hic.ScheduledGains(environment_stiffness=(1e5, 1e6), stiffness=400.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hic.exceptions.ContactStabilityWarning)
        controller = _Lockstep(robot, plane, gains, law="dob")
    assert controller.law.params.hold_at_switch
    outputs = []
    plant = hic.Plant(robot, hic.SpringEnvironment(plane, 1e6), q0, substeps=40)
    trajectory = hic.LineTrajectory([0.38, -0.03], [0.37, 0.23], 1.0, force_normal=20.0)
    hic.simulate(
        controller, plant, trajectory, 1.2, on_tick=lambda tick: outputs.append(tick.output)
    )
    switches = [
        i for i in range(1, len(outputs)) if outputs[i].in_contact != outputs[i - 1].in_contact
    ]
    assert switches and controller.contact_ticks > 100
    for i in switches:
        np.testing.assert_array_equal(
            outputs[i].disturbance_estimate, outputs[i - 1].disturbance_estimate
        )
    # Fixed gains keep the paper's observer: the estimate moves on the switch tick.
    assert not hic.HybridImpedanceController(robot, plane, law="dob").law.params.hold_at_switch


def test_the_observer_hold_is_decided_for_a_law_object_too_and_can_be_forced():
    from hic.control.laws import DisturbanceObserverLaw

    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    gains = hic.ScheduledGains(environment_stiffness=(1e4, 1e5), stiffness=400.0)

    def hold(law, gains=None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hic.exceptions.ContactStabilityWarning)
            controller = hic.HybridImpedanceController(robot, plane, gains, law=law)
        return controller.law.params.hold_at_switch, controller.description.law.hold_at_switch

    assert hold(DisturbanceObserverLaw(), gains) == (True, True)
    assert hold(DisturbanceObserverLaw()) == (False, False)
    off = DisturbanceObserverLaw(hic.ObserverParams(hold_at_switch=False))
    assert hold(off, gains) == (False, False)
    on = DisturbanceObserverLaw(hic.ObserverParams(hold_at_switch=True))
    assert hold(on) == (True, True)
    with pytest.raises(hic.exceptions.InvalidGains) as info:
        hic.ObserverParams(hold_at_switch=1)
    assert info.value.argument == "hold_at_switch"
