"""Interleaved timing: candidates and their floor in one process, round by round.

Each candidate is a :class:`Block`: a loop over the recorded inputs, timed
as a whole, by default in this thread's CPU time (:data:`CLOCKS`; an
optional untimed ``setup`` runs first). :func:`interleave_groups` runs ``rounds`` rounds; in each it
times one block of every candidate of every group (a case), in orders that
rotate by one each round (starting from a seeded shuffle), so that drift of
a shared machine (other processes, clock changes) falls on all candidates
and all cases alike. A block's time
divided by its calls is one sample in µs per call; the report gives the
median over the rounds and the quartiles (:class:`Spread`), and ratios as
the median of the per-round ratios.

The floor of a control step, :func:`floor_block`, is the fastest bare
Pinocchio route to the terms a step needs (J, J̇q̇, M⁻¹, h): the same calls
hic's ``computeAllTerms`` + Cholesky route makes, minus what it does not
need, 5–15 % faster.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hic.apps.bench.recording import StepInput
from hic.control.controller import HybridImpedanceController
from hic.model.robot import RobotModel
from hic.sim.base import SimulatedPlant

CLOCKS: dict[str, Callable[[], float]] = {"cpu": time.thread_time, "wall": time.perf_counter}
"""The clocks a block can be timed with [s].

``"cpu"`` (the default) is this thread's CPU time (``CLOCK_THREAD_CPUTIME_ID``):
on a machine shared with other work it leaves out the time the process
waits while preempted, which otherwise falls unevenly on long blocks (a
step's 400 calls take 100 ms, the floor's 2 ms) and biases the ratios.
``"wall"`` is :func:`time.perf_counter`: what a loop on an idle machine sees.
"""


@dataclass(frozen=True)
class Spread:
    """Median and quartiles of a timing over the rounds [µs per call].

    Attributes:
        median: Median over the rounds [µs].
        p25: 25th percentile [µs].
        p75: 75th percentile [µs].
    """

    median: float
    p25: float
    p75: float

    @classmethod
    def of(cls, samples: Sequence[float]) -> Spread:
        """The spread of per-round samples [µs]."""
        p25, median, p75 = np.percentile(np.asarray(samples, dtype=float), [25.0, 50.0, 75.0])
        return cls(float(median), float(p25), float(p75))

    def format(self, digits: int = 1) -> str:
        """``median [p25–p75]``."""
        return f"{self.median:.{digits}f} [{self.p25:.{digits}f}–{self.p75:.{digits}f}]"


@dataclass(frozen=True)
class Block:
    """One timed block of a candidate.

    Attributes:
        run: The calls, timed as a whole.
        calls: How many calls ``run`` makes (the divisor of its time).
        setup: Untimed preparation before each block, or None.
    """

    run: Callable[[], None]
    calls: int
    setup: Callable[[], None] | None = None


def _rotated(items: list[str], shift: int) -> list[str]:
    shift %= len(items)
    return items[shift:] + items[:shift]


def interleave_groups(
    groups: dict[str, dict[str, Block]],
    rounds: int,
    seed: int = 0,
    clock: str = "cpu",
) -> dict[str, dict[str, list[float]]]:
    """Time every block of every group once per round; µs per call per round.

    In each round the groups come in an order that rotates by one each
    round, and within a group its blocks do too (both orders start from a
    seeded shuffle): a group's candidates (a case's step, floor, plant) are
    timed next to each other, and every group is sampled in every round, so
    that groups are compared under the same drift of a shared machine.

    Args:
        groups: Blocks by name, by group name.
        rounds: Rounds to run.
        seed: Seeds the first round's orders.
        clock: ``"cpu"`` (this thread's CPU time) or ``"wall"`` (see :data:`CLOCKS`).

    Returns:
        For each group and block, one sample per round [µs per call].
    """
    now = CLOCKS[clock]
    rng = np.random.default_rng(seed)
    names = list(groups)
    group_order = [names[i] for i in rng.permutation(len(names))]
    orders = {}
    for group in names:
        members = list(groups[group])
        orders[group] = [members[i] for i in rng.permutation(len(members))]
    samples: dict[str, dict[str, list[float]]] = {
        group: {name: [] for name in blocks} for group, blocks in groups.items()
    }
    for index in range(rounds):
        for group in _rotated(group_order, index):
            for name in _rotated(orders[group], index):
                block = groups[group][name]
                if block.setup is not None:
                    block.setup()
                start = now()
                block.run()
                elapsed = now() - start
                samples[group][name].append(1e6 * elapsed / block.calls)
    return samples


def interleave(
    blocks: dict[str, Block], rounds: int, seed: int = 0, clock: str = "cpu"
) -> dict[str, list[float]]:
    """:func:`interleave_groups` for one group: the blocks' samples [µs per call]."""
    return interleave_groups({"": blocks}, rounds, seed, clock)[""]


def median_ratio(numerator: Sequence[float], denominator: Sequence[float]) -> float:
    """Median over the rounds of the per-round ratio."""
    return float(np.median(np.asarray(numerator) / np.asarray(denominator)))


def step_block(controller: HybridImpedanceController, window: Sequence[StepInput]) -> Block:
    """``controller.compute(q, v, force, reference)`` over the window, as a user calls it."""
    compute = controller.compute
    inputs = [(tick.q, tick.v, tick.force, tick.reference) for tick in window]

    def run() -> None:
        for q, v, force, reference in inputs:
            compute(q, v, force, reference)

    return Block(run, len(inputs))


def floor_block(robot: RobotModel, window: Sequence[StepInput]) -> Block:
    """The bare Pinocchio floor on the window's states (module docstring)."""
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id
    zero = np.zeros(robot.nv)
    world = pin.LOCAL_WORLD_ALIGNED
    kinematics, jacobians = pin.forwardKinematics, pin.computeJointJacobians
    jacobian, drift = pin.getFrameJacobian, pin.getFrameClassicalAcceleration
    inverse, bias = pin.computeMinverse, pin.nonLinearEffects
    states = [(tick.q, tick.v) for tick in window]

    def run() -> None:
        for q, v in states:
            kinematics(model, data, q, v, zero)
            jacobians(model, data)
            jacobian(model, data, frame, world)
            drift(model, data, frame, world)
            inverse(model, data, q)
            bias(model, data, q, v)

    return Block(run, len(states))


def aba_block(robot: RobotModel, window: Sequence[StepInput]) -> Block:
    """The floor of one plant evaluation in contact: bare ``pin.aba`` plus the contact kinematics.

    One RK4 stage (or Euler substep) in contact needs the forward dynamics
    and, for the spring and Jᵀ f, the frame's placement and Jacobian:
    ``aba`` + ``computeJointJacobians(q)`` + ``updateFramePlacement`` +
    ``getFrameJacobian``, on the window's states and torques.
    """
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id
    aba, jacobians = pin.aba, pin.computeJointJacobians
    placement, jacobian = pin.updateFramePlacement, pin.getFrameJacobian
    world = pin.LOCAL_WORLD_ALIGNED
    states = [(tick.q, tick.v, tick.tau) for tick in window]

    def run() -> None:
        for q, v, tau in states:
            jacobians(model, data, q)
            placement(model, data, frame)
            jacobian(model, data, frame, world)
            aba(model, data, q, v, tau)

    return Block(run, len(states))


def plant_block(make_plant: Callable[[], SimulatedPlant], window: Sequence[StepInput]) -> Block:
    """``plant.step(τ)`` of a plant started at the window's first state, with the run's torques.

    Hic's plant is deterministic, so from the recorded state and with the
    recorded torques it retraces the recorded run: in contact throughout.
    A new plant is built (untimed) before each block. The calls counted are
    the dynamics evaluations (``plant.evaluations_per_period`` each: the
    substeps × 4 stages for RK4, × 1 for Euler), so the figure compares with
    :func:`aba_block`.
    """
    torques = [tick.tau for tick in window]
    plants: list[SimulatedPlant] = [make_plant()]
    evaluations = plants[0].evaluations_per_period

    def setup() -> None:
        plants[0] = make_plant()

    def run() -> None:
        step = plants[0].step
        for tau in torques:
            step(tau)

    return Block(run, len(torques) * evaluations, setup)


__all__ = [
    "CLOCKS",
    "Block",
    "Spread",
    "aba_block",
    "floor_block",
    "interleave",
    "interleave_groups",
    "median_ratio",
    "plant_block",
    "step_block",
]
