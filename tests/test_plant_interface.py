"""Every plant behind the plant interface: ``simulate`` with every option on every plant.

hic's plant with RK4 and with semi-implicit Euler, and MuJoCo's, implement
:class:`hic.sim.base.SimulatedPlant`; :func:`hic.simulate` passes them the
same arguments (a jittered period included) and must run each with every
option it has. Short runs of the paper's arm on the paper's plane.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import hic.sim
from hic.control.controller import HybridImpedanceController
from hic.exceptions import (
    InvalidInput,
    InvalidParameter,
    ResourceLimitExceeded,
    StartStateWarning,
)
from hic.logs.io import load_log
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.base import PlantState, SimulatedPlant
from hic.sim.environment import SpringEnvironment
from hic.sim.factory import make_plant
from hic.sim.loop import Tick, simulate
from hic.sim.plant import Plant
from hic.sim.resource_limits import resource_limits
from hic.sim.sensing import FaultySensor, SensorFaults
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
"""The paper's surface, 5x + y − 2 = 0."""

PERIOD = 1.0 / 500.0
"""Control period [s]."""

DURATION = 0.6
"""Simulated time of a run [s]: the approach and the first contact."""

JITTER = 0.2
"""Relative period jitter."""

SEED = 5
"""Seed of the jitter."""

TIME_ATOL = 1e-12
"""Clock agreement [s]: sums of the same held periods."""

PLANTS = ("hic-rk4", "hic-euler", "mujoco")
"""Every plant: hic's with each integrator, MuJoCo's."""

SIM_DIR = Path(__file__).resolve().parents[1] / "hic" / "sim"


def _start(robot):
    return solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])


def _plant(name: str, robot, q0, **options) -> SimulatedPlant:
    environment = SpringEnvironment(PLANE)
    if name == "hic-rk4":
        return Plant(robot, environment, q0, control_period=PERIOD, **options)
    if name == "hic-euler":
        euler = {"integrator": "euler", "substeps": 20}
        return Plant(robot, environment, q0, control_period=PERIOD, **euler, **options)
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the mujoco extra")
    from hic.sim.mujoco_plant import MujocoPlant

    return MujocoPlant(robot, environment, q0, control_period=PERIOD, substeps=20, **options)


def _loop(robot):
    controller = HybridImpedanceController(robot, PLANE, law="dob", control_period=PERIOD)
    trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
    return controller, trajectory


def _held_periods(steps: int) -> np.ndarray:
    """The held times ``simulate`` draws for ``period_jitter=JITTER, seed=SEED`` [s]."""
    rng = np.random.default_rng(SEED)
    return np.array([PERIOD * (1.0 + JITTER * rng.uniform(-1.0, 1.0)) for _ in range(steps)])


@pytest.mark.parametrize("name", PLANTS)
def test_every_plant_implements_the_interface(name, planar_robot):
    plant = _plant(name, planar_robot, _start(planar_robot))
    assert isinstance(plant, SimulatedPlant)
    assert isinstance(plant.state, PlantState)
    assert plant.control_period == PERIOD
    assert isinstance(plant.evaluations_per_period, int) and plant.evaluations_per_period >= 1
    state = plant.state
    state.q[:] = 99.0  # a copy: the plant is not changed through it
    assert not np.any(plant.state.q == 99.0)


@pytest.mark.parametrize("name", ["hic", "mujoco"])
def test_make_plant_returns_the_interface(name, planar_robot):
    if name == "mujoco":
        pytest.importorskip("mujoco", reason="the MuJoCo plant needs the mujoco extra")
    plant = make_plant(
        name,
        planar_robot,
        SpringEnvironment(PLANE),
        _start(planar_robot),
        control_period=PERIOD,
        substeps=None,
    )
    assert isinstance(plant, SimulatedPlant)


@pytest.mark.parametrize("name", PLANTS)
def test_simulate_runs_every_option_on_every_plant(name, planar_robot, tmp_path):
    # Period jitter, a faulty sensor, on_tick, the resource limits asked for,
    # the start check, one tick logged in three, the log streamed to disk.
    controller, trajectory = _loop(planar_robot)
    plant = _plant(name, planar_robot, _start(planar_robot))
    faults = SensorFaults(
        force_noise=0.2,
        force_bias=0.1,
        force_delay_ticks=1,
        force_quantum=0.01,
        dropout_windows_s=((0.30, 0.31),),
        position_noise=1e-6,
        position_quantum=1e-7,
        velocity_noise=1e-4,
        seed=3,
    )
    sensor = FaultySensor(faults, force_dimension=2, control_period=PERIOD)
    ticks: list[Tick] = []
    path = tmp_path / "run.npz"
    log = simulate(
        controller,
        plant,
        trajectory,
        DURATION,
        sensor,
        ticks.append,
        period_jitter=JITTER,
        seed=SEED,
        resource_limits=True,
        check_start=True,
        log_every=3,
        log_to=path,
    )
    steps = round(DURATION / PERIOD)
    clock = np.concatenate([[0.0], np.cumsum(_held_periods(steps))])
    assert [tick.index for tick in ticks] == list(range(steps))
    # Each plant held every torque exactly as long as simulate asked.
    np.testing.assert_allclose([t.state.time for t in ticks], clock[:-1], atol=TIME_ATOL)
    np.testing.assert_allclose(plant.state.time, clock[-1], atol=TIME_ATOL)
    assert log.time.shape == (math.ceil(steps / 3),)
    np.testing.assert_allclose(log.time, clock[:-1:3], atol=TIME_ATOL)
    assert not np.allclose(np.diff(log.time), 3 * PERIOD)  # the jitter is there
    assert log.force_normal_true.max() > 1.0  # the run reached the surface
    assert np.isfinite(log.tau).all()
    streamed = load_log(path)
    np.testing.assert_array_equal(streamed.time, log.time)
    np.testing.assert_array_equal(streamed.tau, log.tau)


@pytest.mark.parametrize("name", PLANTS)
def test_a_held_period_of_one_control_period_is_the_plain_step(name, planar_robot):
    q0 = _start(planar_robot)
    plain, timed = (_plant(name, planar_robot, q0) for _ in range(2))
    tau = np.array([3.0, -1.0])
    for _ in range(5):
        expected = plain.step(tau)
        got = timed.step(tau, duration=PERIOD)
        np.testing.assert_array_equal(got.q, expected.q)
        np.testing.assert_array_equal(got.v, expected.v)
        assert got.time == expected.time
    longer = timed.step(tau, duration=1.5 * PERIOD)
    assert longer.time == pytest.approx(6.5 * PERIOD, abs=TIME_ATOL)
    if name == "mujoco":  # MuJoCo's timestep is back to the nominal one
        assert timed.mj_model.opt.timestep == timed.dt


@pytest.mark.parametrize("name", PLANTS)
@pytest.mark.parametrize("duration", [0.0, -1e-3, math.nan, "2 ms"])
def test_a_bad_held_period_names_duration(name, duration, planar_robot):
    plant = _plant(name, planar_robot, _start(planar_robot))
    with pytest.raises((InvalidParameter, InvalidInput), match=r"^duration"):
        plant.step(np.zeros(2), duration=duration)


@pytest.mark.parametrize("name", PLANTS)
def test_the_run_size_counts_each_plant_s_evaluations(name, planar_robot):
    controller, trajectory = _loop(planar_robot)
    plant = _plant(name, planar_robot, _start(planar_robot))
    with pytest.raises(ResourceLimitExceeded, match=r"^duration") as info:
        simulate(controller, plant, trajectory, 1e9, period_jitter=JITTER)
    assert f"{plant.evaluations_per_period:,} substeps per tick" in str(info.value)
    assert plant.state.time == 0.0  # refused before the first tick
    with resource_limits(False):  # the block turns the limits off; a short run passes
        log = simulate(controller, plant, trajectory, 5 * PERIOD, period_jitter=JITTER)
    assert log.time.shape == (5,)


@pytest.mark.parametrize("name", PLANTS)
def test_the_start_check_on_every_plant(name, planar_robot):
    controller, trajectory = _loop(planar_robot)
    outside = np.array([3.5, 1.5])  # beyond the first joint's limit of π
    options = {} if name == "mujoco" else {"check_start": False}
    plant = _plant(name, planar_robot, outside, **options)
    with pytest.raises(InvalidParameter, match=r"^plant: .*joint limits"):
        simulate(controller, plant, trajectory, 2 * PERIOD)
    with pytest.warns(StartStateWarning, match="joint limits"):  # the controller says so too
        log = simulate(controller, plant, trajectory, 2 * PERIOD, check_start=False)
    assert log.time.shape == (2,)


def test_simulate_refuses_what_is_not_a_plant(planar_robot):
    controller, trajectory = _loop(planar_robot)
    with pytest.raises(InvalidInput, match=r"^plant: .*SimulatedPlant"):
        simulate(controller, "a plant", trajectory, 0.1)


def test_the_interface_is_exported():
    assert hic.sim.SimulatedPlant is SimulatedPlant
    assert hic.sim.PlantState is PlantState


def _imports(path: Path) -> set[str]:
    modules = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            modules.add(node.module)
        elif isinstance(node, ast.Import):
            modules.update(alias.name for alias in node.names)
    return modules


def test_divergence_does_not_import_the_plant():
    # Not even under TYPE_CHECKING: the plant imports divergence, not back.
    imported = _imports(SIM_DIR / "divergence.py")
    assert not {"hic.sim.plant", "hic.sim.mujoco_plant"} & imported


def test_no_type_ignore_in_hic_sim():
    for path in sorted(SIM_DIR.glob("*.py")):
        assert "type: ignore" not in path.read_text(encoding="utf-8"), path.name
