"""Bad input to the API: resource limits, a diverging plant, the start state.

The old hangs (``Plant(substeps=10**9)``, ``simulate(..., 1e12)``) must be
refused before any work: ``Plant.step`` is replaced by a function that fails
the test if called. A diverging plant must say so (``PlantDiverged``),
blaming the wall's stiffness against the substep, not ``q``.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pinocchio as pin
import pytest

import hic.control.controller
import hic.sim.plant
from hic.control.controller import HybridImpedanceController
from hic.control.reference import TaskReference
from hic.exceptions import (
    DegenerateSurface,
    InvalidInput,
    InvalidParameter,
    PlantDiverged,
    ResourceLimitExceeded,
    StartStateWarning,
)
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.joint_limits import sample_configuration
from hic.model.loading import load_robot
from hic.model.surfaces import Plane, Sphere
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import (
    MAX_LOG_BYTES,
    MAX_PLANT_SUBSTEPS,
    check_run_size,
    log_bytes_per_tick,
    simulate,
)
from hic.sim.plant import (
    MAX_KINETIC_ENERGY_J,
    MAX_SUBSTEPS_PER_PERIOD,
    Plant,
    resource_limits,
    resource_limits_enabled,
)
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
"""The paper's surface, 5x + y − 2 = 0."""

FREE_START = (0.38, -0.03)
"""The paper's start, in free space [m]."""

BEFORE_THE_WALL = (0.39, 0.0)
"""A point 10 mm before the paper's plane [m]."""


@pytest.fixture
def no_steps(monkeypatch):
    """Fail the test if a plant is stepped."""

    def step(*args, **kwargs):
        raise AssertionError("Plant.step was called: the work started before the refusal")

    monkeypatch.setattr(hic.sim.plant.Plant, "step", step)


def _q(robot, point):
    return solve_position_ik(robot, point, [0.0, 1.5])


def _loop(robot, q0, *, substeps=10, stiffness=1e5, check_start=True):
    controller = HybridImpedanceController(robot, PLANE)
    plant = Plant(
        robot, SpringEnvironment(PLANE, stiffness), q0, substeps=substeps, check_start=check_start
    )
    trajectory = LineTrajectory(FREE_START, (0.37, 0.23), 0.5, force_normal=20.0)
    return controller, plant, trajectory


def _mentions_q(message: str) -> bool:
    """True if ``message`` names ``q`` (the old, misleading blame) as a word."""
    return re.search(r"(?<![\w.])q(?![\w(])", message) is not None


# ----------------------------------------------------------- resource limits
def test_a_billion_substeps_per_period_is_refused_when_the_plant_is_built(planar_robot):
    with pytest.raises(ResourceLimitExceeded, match=r"^substeps: .*MAX_SUBSTEPS_PER_PERIOD"):
        Plant(planar_robot, None, [0.1, 1.5], substeps=10**9)


def test_the_substep_cap_is_inclusive(planar_robot):
    Plant(planar_robot, None, [0.1, 1.5], substeps=MAX_SUBSTEPS_PER_PERIOD)
    with pytest.raises(ResourceLimitExceeded, match=r"resource_limits=False"):
        Plant(planar_robot, None, [0.1, 1.5], substeps=MAX_SUBSTEPS_PER_PERIOD + 1)


def test_the_substep_cap_is_lifted_by_the_keyword_or_a_block(planar_robot):
    many = 2 * MAX_SUBSTEPS_PER_PERIOD
    assert Plant(planar_robot, None, [0.1, 1.5], substeps=many, resource_limits=False).substeps
    with resource_limits(False):
        assert Plant(planar_robot, None, [0.1, 1.5], substeps=many).substeps == many
        with pytest.raises(ResourceLimitExceeded):  # the keyword wins over the block
            Plant(planar_robot, None, [0.1, 1.5], substeps=many, resource_limits=True)
    with pytest.raises(ResourceLimitExceeded):  # the block ended
        Plant(planar_robot, None, [0.1, 1.5], substeps=many)


def test_resource_limits_are_on_by_default_and_blocks_nest():
    assert resource_limits_enabled()
    with resource_limits(False):
        assert not resource_limits_enabled()
        with resource_limits(True):
            assert resource_limits_enabled()
        assert not resource_limits_enabled()
    assert resource_limits_enabled()
    assert not resource_limits_enabled(False)


@pytest.mark.parametrize("value", [0, "no", None])
def test_resource_limits_take_a_bool(value, planar_robot):
    with pytest.raises(InvalidInput, match=r"^enabled"), resource_limits(value):
        pass
    if value is not None:
        with pytest.raises(InvalidInput, match=r"^resource_limits"):
            Plant(planar_robot, None, [0.1, 1.5], resource_limits=value)


def test_simulating_1e12_seconds_is_refused_before_the_first_tick(planar_robot, no_steps):
    controller, plant, trajectory = _loop(planar_robot, _q(planar_robot, FREE_START))
    with pytest.raises(ResourceLimitExceeded, match=r"^duration: .*MAX_PLANT_SUBSTEPS") as info:
        simulate(controller, plant, trajectory, 1e12)
    assert "years" in str(info.value)  # the estimate, in words


def test_a_log_beyond_the_memory_limit_is_refused(planar_robot, no_steps):
    controller, plant, trajectory = _loop(planar_robot, _q(planar_robot, FREE_START), substeps=1)
    duration = 2e4  # 1e7 ticks and substeps: within MAX_PLANT_SUBSTEPS, but ~2.3 GB of log
    assert duration * 500 <= MAX_PLANT_SUBSTEPS
    with pytest.raises(ResourceLimitExceeded, match=r"^duration: .*MAX_LOG_BYTES.*GB"):
        simulate(controller, plant, trajectory, duration)


def test_simulate_goes_past_the_limits_on_purpose(planar_robot):
    controller, plant, trajectory = _loop(planar_robot, _q(planar_robot, FREE_START))

    class Stop(Exception):
        pass

    def stop_after_two(tick):
        if tick.index == 2:
            raise Stop

    for kwargs, block in (({"resource_limits": False}, True), ({}, False)):
        with resource_limits(block), pytest.raises(Stop) as info:
            simulate(controller, plant, trajectory, 1e12, on_tick=stop_after_two, **kwargs)
        assert len(info.value.partial_log.time) == 3  # it ran
        controller, plant, trajectory = _loop(planar_robot, _q(planar_robot, FREE_START))


def test_check_run_size_bounds_are_inclusive():
    check_run_size("duration", MAX_PLANT_SUBSTEPS // 100, 100, 0)
    with pytest.raises(ResourceLimitExceeded, match=r"^duration"):
        check_run_size("duration", MAX_PLANT_SUBSTEPS // 100 + 1, 100, 0)
    check_run_size("duration", 1000, 1, MAX_LOG_BYTES // 1000)
    with pytest.raises(ResourceLimitExceeded, match=r"^rate: .*GB"):
        check_run_size("duration", 1000, 1, MAX_LOG_BYTES // 1000 + 1, memory_argument="rate")


def test_log_estimate_covers_a_measured_log():
    # The recorder's arrays hold 219 bytes per tick (2-link arm) and 475 bytes
    # (Panda pose task); tracemalloc measures them (tests/test_simulation_memory.py).
    assert 219 <= log_bytes_per_tick(2, 2, 2, 2) <= 1.2 * 219
    assert 475 <= log_bytes_per_tick(7, 7, 3, 6) <= 1.2 * 475


# --------------------------------------------------------------- divergence
def test_a_wall_too_stiff_for_the_substeps_raises_plant_diverged(planar_robot):
    q0 = _q(planar_robot, BEFORE_THE_WALL)
    plant = Plant(planar_robot, SpringEnvironment(PLANE, 1e12), q0, substeps=2)
    state = plant.state
    with pytest.raises(PlantDiverged) as info:
        for _ in range(500):
            state = plant.step([5.0, 0.0])  # push towards the wall
    message = str(info.value)
    assert message.startswith("plant diverged at t = ")
    assert "k_e" in message and "1e+12 N/m" in message and "2 substeps" in message
    assert "ω dt" in message and "softer wall" in message
    assert not _mentions_q(message)
    # The plant is back at the start of the failed period, finite, and time did not advance.
    assert np.isfinite(plant.state.q).all() and np.isfinite(plant.state.v).all()
    assert plant.state.time == pytest.approx(state.time)
    assert info.value.time_s == pytest.approx(state.time + plant.control_period)


def test_the_suggested_substeps_hold_the_same_wall(planar_robot):
    q0 = _q(planar_robot, BEFORE_THE_WALL)
    plant = Plant(planar_robot, SpringEnvironment(PLANE, 1e9), q0, substeps=2)
    with pytest.raises(PlantDiverged) as info:
        for _ in range(500):
            plant.step([5.0, 0.0])
    suggested = int(
        re.search(r"use at least ([\d,]+) substeps", str(info.value))[1].replace(",", "")
    )
    stable = Plant(planar_robot, SpringEnvironment(PLANE, 1e9), q0, substeps=suggested)
    periods = round(info.value.time_s / stable.control_period)
    for _ in range(2 * periods):  # twice as long as the other lasted: no PlantDiverged
        state = stable.step([5.0, 0.0])
    assert np.isfinite(state.v).all()


def test_a_curved_wall_that_ends_the_run_stiff_is_plant_diverged(planar_robot):
    sphere = Sphere((0.6, 0.0, 0.0), 0.2)
    q0 = _q(planar_robot, (0.39, 0.0))  # 10 mm off the sphere
    plant = Plant(planar_robot, SpringEnvironment(sphere, 1e14), q0, substeps=100)
    with pytest.raises(PlantDiverged, match=r"k_e") as info:
        for _ in range(500):
            plant.step([5.0, 0.0])
    assert not _mentions_q(str(info.value))


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_a_non_finite_state_inside_the_substeps_is_plant_diverged(
    planar_robot, monkeypatch, integrator
):
    # A NaN state makes the sphere's normal undefined inside the substep loop
    # (DegenerateSurface there, Euler; RK4 sees the NaN distance first): it is
    # reported as the divergence it is. pin.aba is patched, so RK4 takes the
    # NumPy stage (the compiled one calls Pinocchio in C++; its non-finite
    # state: tests/test_plant_kernel.py).
    sphere = Sphere((0.6, 0.0, 0.0), 0.2)
    plant = Plant(
        planar_robot,
        SpringEnvironment(sphere),
        _q(planar_robot, (0.39, 0.0)),
        integrator=integrator,
        backend="python",
    )
    original, calls = pin.aba, []

    def aba(*args):
        calls.append(1)
        result = original(*args)
        return result * np.nan if len(calls) > 3 else result

    monkeypatch.setattr(pin, "aba", aba)
    with pytest.raises(PlantDiverged, match=r"no longer finite") as info:
        plant.step([0.0, 0.0])
    assert not _mentions_q(str(info.value))
    if integrator == "euler":
        assert isinstance(info.value.__cause__, DegenerateSurface)
    assert np.isfinite(plant.state.q).all()  # back at the start of the period


def test_runaway_energy_in_free_space_is_plant_diverged(planar_robot):
    plant = Plant(planar_robot, None, [0.1, 1.5], substeps=1, effort_limit=np.inf)
    with pytest.raises(PlantDiverged, match=r"kinetic energy .* J.*free space"):
        plant.step([1e9, 1e9])


def test_simulate_passes_plant_diverged_on_with_the_log_so_far(planar_robot):
    q0 = _q(planar_robot, FREE_START)
    controller, plant, trajectory = _loop(planar_robot, q0, substeps=2, stiffness=1e12)
    with pytest.raises(PlantDiverged) as info:
        simulate(controller, plant, trajectory, 2.0)
    assert len(info.value.partial_log.time) > 10
    assert "substeps" in str(info.value) and not _mentions_q(str(info.value))


def test_the_divergence_check_runs_once_per_control_period(planar_robot, monkeypatch):
    calls = []
    original = pin.computeKineticEnergy

    def counted(*args):
        calls.append(1)
        return original(*args)

    plant = Plant(planar_robot, None, [0.1, 1.5], substeps=50)
    monkeypatch.setattr(pin, "computeKineticEnergy", counted)
    for _ in range(3):
        plant.step([0.0, 0.0])
    assert len(calls) == 3


# --------------------------------------------------------------- start state
def test_a_start_outside_the_joint_limits_names_the_joint(planar_robot, panda_robot):
    with pytest.raises(InvalidParameter, match=r"^q0: .*joint limits.*'joint1'") as info:
        Plant(planar_robot, None, [4.0, 0.5])  # limits ±π
    assert "wrap" in str(info.value)  # 4 − 2π is inside
    with pytest.raises(InvalidParameter, match=r"^q0: .*'panda_joint4'"):
        Plant(panda_robot, None, np.zeros(7))  # joint 4 lies in [-3.07, -0.07]
    Plant(planar_robot, None, [4.0, 0.5], check_start=False)


def test_continuous_joints_are_not_limited():
    kinova = load_robot("kinova", end_effector_frame="j2s6s200_end_effector")
    model = kinova.model
    assert kinova.nq != kinova.nv  # (cos θ, sin θ) coordinates
    q = sample_configuration(model, np.random.default_rng(3))
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        if joint.nq == 2:  # any angle, though Pinocchio's limits on cos and sin are ±1.01
            q[joint.idx_q : joint.idx_q + 2] = (np.cos(3.0), np.sin(3.0))
    Plant(kinova, None, q)  # no error
    bounded = next(j for j in range(1, model.njoints) if model.joints[j].nq == 1)
    index = model.joints[bounded].idx_q
    q[index] = model.upperPositionLimit[index] + 0.2
    with pytest.raises(InvalidParameter, match=rf"^q0: .*'{model.names[bounded]}'"):
        Plant(kinova, None, q)


def test_a_start_deep_in_the_wall_names_the_depth(planar_robot):
    q0 = _q(planar_robot, (0.45, 0.0))  # 49 mm in: a pressed start the spring can hold
    Plant(planar_robot, SpringEnvironment(PLANE), q0)
    deep = _q(planar_robot, (0.5, 0.1))  # 118 mm in
    with pytest.raises(InvalidParameter, match=r"^q0: .*MAX_PENETRATION_M.*0\.11\d* m inside"):
        Plant(planar_robot, SpringEnvironment(PLANE), deep)
    Plant(planar_robot, SpringEnvironment(PLANE), deep, check_start=False)


def test_a_start_too_fast_names_the_energy(planar_robot):
    with pytest.raises(InvalidParameter, match=r"^v0: .*MAX_KINETIC_ENERGY_J"):
        Plant(planar_robot, None, [0.1, 1.5], [1e5, 1e5])
    assert MAX_KINETIC_ENERGY_J == 1e6


def test_simulate_refuses_a_start_pressed_harder_than_the_arm_holds(planar_robot, no_steps):
    pressed = _q(planar_robot, (0.405, 0.0))  # 4.9 mm into the plane: λ = 490 N
    controller, plant, trajectory = _loop(planar_robot, pressed)
    with pytest.raises(InvalidParameter, match=r"^plant: .*4\.9\d* mm inside.*'joint2'"):
        simulate(controller, plant, trajectory, 0.1)


def test_simulate_accepts_a_start_resting_on_the_surface(planar_robot):
    normal = PLANE.normal(np.zeros(3))[:2]
    resting = _q(planar_robot, np.array([0.38, 0.1]) + 5.0 / 1e5 * normal)  # λ = 5 N
    controller, plant, trajectory = _loop(planar_robot, resting)
    assert plant.state.force_normal == pytest.approx(5.0)
    assert len(simulate(controller, plant, trajectory, 0.02).time) == 10


def test_simulate_starts_in_contact_on_purpose(planar_robot):
    pressed = _q(planar_robot, (0.405, 0.0))
    controller, plant, trajectory = _loop(planar_robot, pressed)
    log = simulate(controller, plant, trajectory, 0.02, check_start=False)
    assert len(log.time) == 10


def test_simulate_refuses_a_start_outside_the_joint_limits(planar_robot, no_steps):
    controller, plant, trajectory = _loop(planar_robot, [4.0, 0.5], check_start=False)
    with pytest.raises(InvalidParameter, match=r"^plant: .*'joint1'"):
        simulate(controller, plant, trajectory, 0.1)


def test_simulate_does_not_recheck_a_continued_run(planar_robot):
    controller = HybridImpedanceController(planar_robot, PLANE)
    plant = Plant(planar_robot, None, [3.1, 0.5], [20.0, 0.0])  # about to pass joint1's π
    trajectory = LineTrajectory(FREE_START, (0.37, 0.23), 0.5)
    simulate(controller, plant, trajectory, 0.02)
    assert plant.state.q[0] > np.pi  # outside the limits now (the plant has no end stops)
    simulate(controller, plant, trajectory, 0.02)  # a continued run goes on from there


def _reference(robot, q):
    return TaskReference(robot.frame_position(q)[:2], np.zeros(2), np.zeros(2))


def test_the_controller_warns_once_when_its_first_step_is_outside_the_limits(planar_robot):
    controller = HybridImpedanceController(planar_robot, PLANE)
    q = np.array([4.0, 0.5])
    with pytest.warns(StartStateWarning, match=r"joint limits: joint 'joint1' at 4 rad"):
        controller.compute(q, np.zeros(2), np.zeros(2), _reference(planar_robot, q))
    with warnings.catch_warnings():
        warnings.simplefilter("error", StartStateWarning)
        controller.compute(q, np.zeros(2), np.zeros(2), _reference(planar_robot, q))


def test_the_controller_does_not_warn_inside_the_limits(planar_robot, monkeypatch):
    calls = []
    original = hic.control.controller.warn_outside_joint_limits
    monkeypatch.setattr(
        hic.control.controller,
        "warn_outside_joint_limits",
        lambda *args: calls.append(args) or original(*args),
    )
    controller = HybridImpedanceController(planar_robot, PLANE)
    q = _q(planar_robot, FREE_START)
    with warnings.catch_warnings():
        warnings.simplefilter("error", StartStateWarning)
        for _ in range(3):
            controller.compute(q, np.zeros(2), np.zeros(2), _reference(planar_robot, q))
    assert len(calls) == 1  # the first call only: no cost per step after it
