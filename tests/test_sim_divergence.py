"""hic.sim.divergence: the substeps that PlantDiverged suggests are enough, at any substep count.

tests/test_bad_input_resources.py checks this at ``substeps=2``; a
suggestion computed from the substep dt instead of the held period, or
scaled by 2 instead of the substeps, would pass there. Here the plant
diverges at other substep counts, with both integrators, and the plant
rebuilt with the suggested substeps holds the same wall twice as long.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from hic.exceptions import PlantDiverged
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import STABLE_OMEGA_DT, SUGGESTED_OMEGA_DT
from hic.sim.plant import Plant

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
"""The paper's surface, 5x + y − 2 = 0."""
BEFORE_THE_WALL = (0.39, 0.0)
"""A point 10 mm before the paper's plane [m]."""
PUSH = [5.0, 0.0]
"""Joint torque that drives the arm into the wall [N m]."""
NEAR_M = 1e-3
"""Distance to the wall within which a sampled state counts as at the wall [m]."""
MAX_PERIODS = 500
"""Control periods within which the under-resolved plant must diverge."""


def _plant(robot, stiffness, substeps, integrator):
    q0 = solve_position_ik(robot, BEFORE_THE_WALL, [0.0, 1.5])
    return Plant(
        robot, SpringEnvironment(PLANE, stiffness), q0, substeps=substeps, integrator=integrator
    )


def _diverge(plant) -> PlantDiverged:
    with pytest.raises(PlantDiverged) as info:
        for _ in range(MAX_PERIODS):
            plant.step(PUSH)
    return info.value


def _suggested(message: str) -> int:
    match = re.search(r"use at least ([\d,]+) substeps", message)
    assert match, message
    return int(match[1].replace(",", ""))


@pytest.mark.parametrize(
    ("integrator", "substeps", "stiffness"),
    [("rk4", 5, 1e9), ("rk4", 8, 3e9), ("euler", 7, 1e9)],
)
def test_the_suggested_substeps_hold_the_wall(planar_robot, integrator, substeps, stiffness):
    error = _diverge(_plant(planar_robot, stiffness, substeps, integrator))
    message = str(error)
    assert f"with {substeps} substeps per control period" in message
    suggested = _suggested(message)
    assert suggested > substeps
    stable = _plant(planar_robot, stiffness, suggested, integrator)
    periods = round(error.time_s / stable.control_period)
    peak = -np.inf
    for _ in range(2 * periods):  # twice as long as the other lasted: no PlantDiverged
        state = stable.step(PUSH)
        peak = max(peak, PLANE.signed_distance(state.position))
    assert np.isfinite(state.v).all()
    assert peak > -NEAR_M  # it came back to the wall (a bounce lasts less than a period)


@pytest.mark.parametrize(("integrator", "substeps"), [("rk4", 5), ("euler", 20)])
def test_the_suggestion_is_the_suggested_omega_dt_over_the_held_period(
    planar_robot, integrator, substeps
):
    # ω dt at the suggested substeps is about SUGGESTED_OMEGA_DT: not a few times more or less.
    error = _diverge(_plant(planar_robot, 1e9, substeps, integrator))
    message = str(error)
    omega_dt = float(re.search(r"× [0-9.e+-]+ s = ([0-9.e+-]+) with", message)[1])
    omega_held = omega_dt * substeps  # ω × the held period
    assert omega_dt >= STABLE_OMEGA_DT[integrator]
    suggested = _suggested(message)
    assert suggested == pytest.approx(
        math.ceil(omega_held / SUGGESTED_OMEGA_DT[integrator]), rel=0.01
    )
    assert omega_held / suggested <= SUGGESTED_OMEGA_DT[integrator] * 1.01


def test_a_softer_wall_as_suggested_holds_at_the_same_substeps(planar_robot):
    error = _diverge(_plant(planar_robot, 1e9, 5, "rk4"))
    softer = float(re.search(r"softer wall, k_e <= ([0-9.e+-]+) N/m", str(error))[1])
    assert softer < 1e9
    stable = _plant(planar_robot, softer, 5, "rk4")
    peak = -np.inf
    for _ in range(2 * round(error.time_s / stable.control_period)):
        state = stable.step(PUSH)
        peak = max(peak, PLANE.signed_distance(state.position))
    assert np.isfinite(state.v).all() and peak > -NEAR_M


@pytest.mark.parametrize(("integrator", "substeps"), [("rk4", 5), ("euler", 20)])
def test_the_suggested_softer_wall_has_the_suggested_omega_dt(planar_robot, integrator, substeps):
    message = str(_diverge(_plant(planar_robot, 1e9, substeps, integrator)))
    inertia, dt = (
        float(x) for x in re.search(r"N/m / ([0-9.e+-]+) kg\) × ([0-9.e+-]+) s", message).groups()
    )
    softer = float(re.search(r"softer wall, k_e <= ([0-9.e+-]+) N/m", message)[1])
    # √(k_e / W_nn) dt = SUGGESTED_OMEGA_DT at the softer wall (3 printed digits each).
    assert math.sqrt(softer / inertia) * dt == pytest.approx(
        SUGGESTED_OMEGA_DT[integrator], rel=0.01
    )
    assert dt == pytest.approx(0.002 / substeps, rel=0.01)
