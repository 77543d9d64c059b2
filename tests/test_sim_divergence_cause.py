"""hic.sim.divergence.likely_cause: its numbers, computed independently, for each cause.

The wall too stiff for the substep (ω dt beyond the integrator's limit),
stick friction too stiff (c dt / W beyond it), free space, and neither:
each message states the quantities and the remedy, checked here against
W_nn = 1/(n̂ᵀ J M⁻¹ Jᵀ n̂) and the lightest 1/λ_max(J M⁻¹ Jᵀ) from Pinocchio.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.surfaces import Plane, Sphere
from hic.sim.divergence import likely_cause
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import (
    STABLE_DECAY_DT,
    STABLE_OMEGA_DT,
    SUGGESTED_DECAY_DT,
    SUGGESTED_OMEGA_DT,
)

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
"""The paper's surface, 5x + y − 2 = 0."""
HELD = 0.002
"""The held control period [s]."""


@pytest.fixture(scope="module")
def arm():
    """(model, frame, q, position, W_nn, lightest inertia) of the 2-link arm at the plane."""
    robot = load_robot("planar_2link")
    model, frame = robot.model, robot.frame_id
    q = solve_position_ik(robot, (0.39, 0.0), [0.0, 1.5])
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    position = data.oMf[frame].translation.copy()
    jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    mobility = jacobian @ np.linalg.inv(pin.crba(model, data, q)) @ jacobian.T
    mobility = 0.5 * (mobility + mobility.T)
    normal = PLANE.normal(position)
    inertia = 1.0 / float(normal @ mobility @ normal)
    lightest = 1.0 / max(float(np.linalg.eigvalsh(mobility)[-1]), 1.0 / inertia)
    return model, frame, q, position, inertia, lightest


def _cause(arm, environment, integrator, substeps, q=None):
    model, frame, q0, position, _, _ = arm
    return likely_cause(
        model,
        model.createData(),
        frame,
        environment,
        q0 if q is None else q,
        position,
        integrator=integrator,
        substeps=substeps,
        held=HELD,
        dt=HELD / substeps,
    )


@pytest.mark.parametrize(("integrator", "name"), [("rk4", "RK4"), ("euler", "semi-implicit Euler")])
@pytest.mark.parametrize("substeps", [3, 10])
def test_a_wall_too_stiff_states_omega_dt_and_the_remedies(arm, integrator, name, substeps):
    inertia, stiffness = arm[4], 1e10
    dt = HELD / substeps
    omega = math.sqrt(stiffness / inertia)
    message = _cause(arm, SpringEnvironment(PLANE, stiffness), integrator, substeps)
    needed = math.ceil(omega * HELD / SUGGESTED_OMEGA_DT[integrator])
    softer = inertia * (SUGGESTED_OMEGA_DT[integrator] / dt) ** 2
    assert message == (
        f"likely cause: the wall is too stiff for the substep: ω dt = √(k_e/W_nn)·dt = "
        f"√({stiffness:.3g} N/m / {inertia:.3g} kg) × {dt:.3g} s = {omega * dt:.3g} "
        f"with {substeps} substeps per control period ({name} needs ω dt < "
        f"{STABLE_OMEGA_DT[integrator]:.3g}); use at least {needed:,} substeps (ω dt <= "
        f"{SUGGESTED_OMEGA_DT[integrator]:g}) or a softer wall, k_e <= {softer:.3g} N/m"
    )


def test_the_wall_at_exactly_the_limit_is_too_stiff(arm):
    inertia, substeps = arm[4], 4
    dt = HELD / substeps
    at_limit = inertia * (STABLE_OMEGA_DT["euler"] / dt) ** 2 * (1 + 1e-12)
    assert _cause(arm, SpringEnvironment(PLANE, at_limit), "euler", substeps).startswith(
        "likely cause: the wall is too stiff"
    )
    below = inertia * (STABLE_OMEGA_DT["euler"] / dt) ** 2 * 0.99
    assert "within the semi-implicit Euler stability limit" in _cause(
        arm, SpringEnvironment(PLANE, below), "euler", substeps
    )


@pytest.mark.parametrize(("integrator", "name"), [("rk4", "RK4"), ("euler", "semi-implicit Euler")])
def test_a_stiff_friction_states_c_dt_over_w_and_the_substeps(arm, integrator, name):
    lightest, slope, substeps = arm[5], 1e5, 4
    dt = HELD / substeps
    environment = SpringEnvironment(PLANE, 1e3, friction=0.5, friction_slope=slope)
    decay = slope / lightest
    assert decay * dt >= STABLE_DECAY_DT[integrator]  # the premise
    needed = math.ceil(decay * HELD / SUGGESTED_DECAY_DT[integrator])
    assert _cause(arm, environment, integrator, substeps) == (
        f"likely cause: the stick friction is too stiff for the substep: c dt / W = "
        f"{slope:.3g} N s/m × {dt:.3g} s / {lightest:.3g} kg = {decay * dt:.3g} with "
        f"{substeps} substeps per control period ({name} needs c dt / W < "
        f"{STABLE_DECAY_DT[integrator]:.4g}); use at least {needed:,} substeps (c dt / W <= "
        f"{SUGGESTED_DECAY_DT[integrator]:g}) or a softer friction slope"
    )


def test_a_stiff_slope_without_friction_is_not_blamed(arm):
    environment = SpringEnvironment(PLANE, 1e3, friction=0.0, friction_slope=1e5)
    assert "within the RK4 stability limit" in _cause(arm, environment, "rk4", 4)


def test_the_friction_just_within_its_limit_is_not_blamed(arm):
    lightest, substeps = arm[5], 4
    dt = HELD / substeps
    slope = STABLE_DECAY_DT["euler"] * lightest / dt * 0.99
    environment = SpringEnvironment(PLANE, 1e3, friction=0.5, friction_slope=slope)
    assert "within the semi-implicit Euler stability limit" in _cause(
        arm, environment, "euler", substeps
    )


def test_within_both_limits_the_closed_loop_is_blamed(arm):
    inertia, substeps, stiffness = arm[4], 4, 1e5
    dt = HELD / substeps
    message = _cause(arm, SpringEnvironment(PLANE, stiffness), "rk4", substeps)
    assert message == (
        f"the wall (k_e = {stiffness:.3g} N/m) gives ω dt = √(k_e/W_nn)·dt = "
        f"{math.sqrt(stiffness / inertia) * dt:.3g} at the substep dt = {dt:.3g} s "
        f"({substeps} substeps), within the RK4 stability limit ({STABLE_OMEGA_DT['rk4']:.3g}): "
        "the likely cause is the closed loop (gains, a control period too slow for this wall) "
        "or torques beyond the actuators; more substeps or a softer wall may still help"
    )


def test_free_space_blames_the_substep(arm):
    assert _cause(arm, None, "euler", 7) == (
        f"in free space, so the likely cause is a substep dt = {HELD / 7:.3g} s too coarse for "
        "the arm's dynamics or torques far beyond its actuators: use more substeps than 7"
    )


def test_an_unknown_inertia_says_so(arm):
    q = np.full_like(arm[2], np.nan)
    message = _cause(arm, SpringEnvironment(PLANE, 1e12), "rk4", 2, q=q)
    assert "gives ω dt = √(k_e/W_nn)·dt = unknown at the substep" in message


def test_a_curved_wall_uses_its_normal_at_the_end_effector(arm):
    # On a sphere the normal depends on the point: W_nn is taken along it.
    model, frame, q, position, _, _ = arm
    center = position + 0.2 * np.array([1.0, 0.2, 0.0]) / np.linalg.norm([1.0, 0.2, 0.0])
    sphere = Sphere(center, 0.2)
    data = model.createData()
    jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    mobility = jacobian @ np.linalg.inv(pin.crba(model, data, q)) @ jacobian.T
    normal = sphere.normal(position)
    inertia = 1.0 / float(normal @ mobility @ normal)
    message = _cause(arm, SpringEnvironment(sphere, 1e10), "rk4", 4)
    assert f"√(1e+10 N/m / {inertia:.3g} kg)" in message


def test_a_heavy_contact_mode_is_still_known(arm):
    # Nearly stretched, pushing along the arm: W_nn is many kg (mobility well below 1/kg).
    model, frame = arm[0], arm[1]
    q = np.array([0.0, 0.15])
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    position = data.oMf[frame].translation.copy()
    along = position / np.linalg.norm(position)
    wall = Plane(along, -float(along @ position))
    jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
    mobility = float(
        along @ jacobian @ np.linalg.inv(pin.crba(model, data, q)) @ jacobian.T @ along
    )
    assert mobility < 1.0  # the premise: W_nn > 1 kg
    message = likely_cause(
        model,
        data,
        frame,
        SpringEnvironment(wall, 1e12),
        q,
        position,
        integrator="rk4",
        substeps=2,
        held=HELD,
        dt=HELD / 2,
    )
    assert f"/ {1.0 / mobility:.3g} kg)" in message
