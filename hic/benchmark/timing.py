"""Interleaved timing: candidates and their floor in one process, round by round.

Each candidate is a :class:`Block`: a loop over the recorded inputs, timed
as a whole with :func:`time.perf_counter` (an optional untimed ``setup``
runs first). :func:`interleave` runs ``rounds`` rounds; in each it times one
block of every candidate, in an order that rotates by one each round
(starting from a seeded shuffle), so that drift of a shared machine (other
processes, clock changes) falls on all candidates alike. A block's time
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

from hic.benchmark.recording import StepInput
from hic.controller import HybridImpedanceController
from hic.robot import RobotModel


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


def interleave(blocks: dict[str, Block], rounds: int, seed: int = 0) -> dict[str, list[float]]:
    """Time every block once per round, in a rotating order; µs per call per round.

    Args:
        blocks: The candidates by name.
        rounds: Rounds to run.
        seed: Seeds the first round's order (then it rotates by one per round).

    Returns:
        For each candidate, one sample per round [µs per call].
    """
    names = list(blocks)
    order = [names[i] for i in np.random.default_rng(seed).permutation(len(names))]
    samples: dict[str, list[float]] = {name: [] for name in names}
    for index in range(rounds):
        shift = index % len(order)
        for name in order[shift:] + order[:shift]:
            block = blocks[name]
            if block.setup is not None:
                block.setup()
            start = time.perf_counter()
            block.run()
            elapsed = time.perf_counter() - start
            samples[name].append(1e6 * elapsed / block.calls)
    return samples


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
    """Bare ``pin.aba`` on the window's states and torques: the plant substep's baseline."""
    model, data = robot.model, robot.model.createData()
    aba = pin.aba
    states = [(tick.q, tick.v, tick.tau) for tick in window]

    def run() -> None:
        for q, v, tau in states:
            aba(model, data, q, v, tau)

    return Block(run, len(states))


def plant_block(make_plant: Callable[[], object], window: Sequence[StepInput]) -> Block:
    """``plant.step(τ)`` of a plant started at the window's first state, with the run's torques.

    Hic's plant is deterministic, so from the recorded state and with the
    recorded torques it retraces the recorded run: in contact throughout.
    A new plant is built (untimed) before each block. The calls are the
    substeps: periods × ``plant.substeps``.
    """
    torques = [tick.tau for tick in window]
    plants: list[object] = [make_plant()]
    substeps = int(getattr(plants[0], "substeps", 1))

    def setup() -> None:
        plants[0] = make_plant()

    def run() -> None:
        step = plants[0].step  # type: ignore[attr-defined]
        for tau in torques:
            step(tau)

    return Block(run, len(torques) * substeps, setup)


__all__ = [
    "Block",
    "Spread",
    "aba_block",
    "floor_block",
    "interleave",
    "median_ratio",
    "plant_block",
    "step_block",
]
