"""The compiled RK4 plant (hic._plant_kernel) in lockstep with the NumPy one.

The same RK4 steps, the same contact force, friction and joint damping at
every stage; only the order of some sums differs, so the two agree to
round-off, here over 300 ticks pressed into each closed-form surface.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic import _plant_kernel
from hic.environment import SpringEnvironment
from hic.exceptions import InvalidInput
from hic.kinematics import solve_position_ik
from hic.plant import Plant
from hic.surfaces import Cylinder, ImplicitSurface, Plane, Sphere

pytestmark = pytest.mark.skipif(not _plant_kernel.AVAILABLE, reason="numba not installed")

ATOL = 1e-9
"""q [rad], v [rad/s] and force/k_e [m] of the two paths after 300 ticks of bouncing contact."""

SURFACES = {
    "plane": Plane((1.0, 0.0, 0.0), -0.4),
    "sphere": Sphere((0.6, 0.0, 0.0), 0.2),
    "cylinder": Cylinder((0.6, 0.0, 0.0), (0.0, 0.0, 1.0), 0.2),
}
"""Surfaces the tip (1 mm off, at x = 0.399 m) is pushed into along +x."""


@pytest.mark.parametrize("friction", [0.0, 0.3])
@pytest.mark.parametrize("name", list(SURFACES))
def test_compiled_rk4_follows_the_numpy_rk4(planar_robot, name, friction):
    environment = SpringEnvironment(SURFACES[name], 1e5, friction=friction, friction_slope=300.0)
    q0 = solve_position_ik(planar_robot, np.array([0.399, 0.0]), np.array([0.0, 1.5]))
    model, data = planar_robot.model, planar_robot.model.createData()
    jacobian = pin.computeFrameJacobian(
        model, data, q0, planar_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    gravity = pin.computeGeneralizedGravity(model, data, q0)
    damping = [0.3, 0.1]
    numpy_plant = Plant(planar_robot, environment, q0, compiled=False, joint_damping=damping)
    compiled = Plant(planar_robot, environment, q0, compiled=True, joint_damping=damping)
    assert compiled._compiled is not None and numpy_plant._compiled is None
    ticks_in_contact = 0
    for tick in range(300):
        tau = gravity + jacobian.T @ np.array([30.0, 15.0 * np.sin(0.05 * tick), 0.0])
        expected, state = numpy_plant.step(tau), compiled.step(tau)
        np.testing.assert_allclose(state.q, expected.q, atol=ATOL)
        np.testing.assert_allclose(state.v, expected.v, atol=ATOL)
        np.testing.assert_allclose(state.contact_force, expected.contact_force, atol=1e5 * ATOL)
        np.testing.assert_allclose(state.penetration, expected.penetration, atol=ATOL)
        ticks_in_contact += state.force_normal > 0.0
    assert ticks_in_contact > 50


def test_compiled_is_used_only_where_it_applies(planar_robot):
    q0 = np.array([0.1, 1.5])
    assert Plant(planar_robot, None, q0)._compiled is not None  # numba installed: the default
    assert Plant(planar_robot, None, q0, integrator="euler")._compiled is None
    implicit = SpringEnvironment(ImplicitSurface(lambda x: x[0] - 0.5))
    assert Plant(planar_robot, implicit, q0)._compiled is None  # a user's φ: the NumPy path
    with pytest.raises(InvalidInput, match=r"^compiled"):
        Plant(planar_robot, implicit, q0, compiled=True)
    with pytest.raises(InvalidInput, match=r"^compiled"):
        Plant(planar_robot, None, q0, compiled="yes")
