"""The compiled RK4 plant (hic._core.PlantRk4, cpp/plant.cpp) in lockstep with the NumPy one.

The same RK4 steps, the same contact force, friction and joint damping at
every stage; only the order of some sums differs, so the two agree to
round-off, here over 300 ticks pressing into and pulling off each
closed-form surface (and in free space), with and without friction and
joint damping, and on the Panda against oblique surfaces. Then the paths
where the contact is undefined (a sphere's centre, a non-finite state) and
the plants the compiled RK4 refuses.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _continuous_arm import continuous_arm

from hic import _core
from hic.control.backends.native import model_description, native_surface
from hic.exceptions import DegenerateSurface, InvalidInput, PlantDiverged
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, ImplicitSurface, Plane, Sphere
from hic.sim.compiled_rk4 import CompiledRk4, supports
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import Plant

ATOL = 1e-10
"""q [rad], v [rad/s] and force/k_e [m] of the two paths, tick by tick (seen: 4e-11)."""

STIFFNESS = 1e5
"""k_e [N/m], the paper's."""

SURFACES = {
    "none": None,
    "plane": Plane((1.0, 0.0, 0.0), -0.4),
    "sphere": Sphere((0.6, 0.0, 0.0), 0.2),
    "cylinder": Cylinder((0.6, 0.0, 0.0), (0.0, 0.0, 1.0), 0.2),
}
"""Surfaces the planar arm's tip (1 mm off, at x = 0.399 m) is pushed into along +x."""


def _assert_same_contact(compiled: Plant, numpy_plant: Plant) -> None:
    """The plants' contacts at the current state: λ, f, δ, position and Jacobian."""
    got, expected = compiled._contact, numpy_plant._contact
    np.testing.assert_allclose(got.force_normal, expected.force_normal, atol=STIFFNESS * ATOL)
    np.testing.assert_allclose(got.force, expected.force, atol=STIFFNESS * ATOL)
    np.testing.assert_allclose(got.penetration, expected.penetration, atol=ATOL)
    np.testing.assert_allclose(got.position, expected.position, atol=ATOL)
    assert (got.jacobian is None) == (expected.jacobian is None)
    if got.jacobian is not None:
        np.testing.assert_allclose(got.jacobian, expected.jacobian, atol=ATOL)


def _lockstep(robot, environment, q0, damping, torque, ticks) -> tuple[int, int]:
    """Step both plants with ``torque(tick)``; returns the ticks in and out of contact."""
    numpy_plant = Plant(robot, environment, q0, backend="python", joint_damping=damping)
    compiled = Plant(robot, environment, q0, backend="native", joint_damping=damping)
    assert isinstance(compiled._compiled, CompiledRk4) and numpy_plant._compiled is None
    assert (compiled.backend, numpy_plant.backend) == ("native", "python")
    _assert_same_contact(compiled, numpy_plant)
    in_contact = 0
    for tick in range(ticks):
        tau = torque(tick)
        expected, state = numpy_plant.step(tau), compiled.step(tau)
        np.testing.assert_allclose(state.q, expected.q, atol=ATOL)
        np.testing.assert_allclose(state.v, expected.v, atol=ATOL)
        np.testing.assert_allclose(
            state.contact_force, expected.contact_force, atol=STIFFNESS * ATOL
        )
        np.testing.assert_allclose(state.penetration, expected.penetration, atol=ATOL)
        np.testing.assert_allclose(state.position, expected.position, atol=ATOL)
        _assert_same_contact(compiled, numpy_plant)
        in_contact += state.force_normal > 0.0
    return in_contact, ticks - in_contact


_SURFACE_FRICTION = [
    (name, friction)
    for name in SURFACES
    for friction in (0.0, 0.3)
    if SURFACES[name] is not None or friction == 0.0  # no friction without a surface
]


@pytest.mark.parametrize("damping", [None, [0.3, 0.1]], ids=["undamped", "damped"])
@pytest.mark.parametrize(("name", "friction"), _SURFACE_FRICTION)
def test_compiled_rk4_follows_the_numpy_rk4(planar_robot, name, friction, damping):
    surface = SURFACES[name]
    environment = None
    if surface is not None:
        environment = SpringEnvironment(surface, STIFFNESS, friction=friction, friction_slope=300.0)
    q0 = solve_position_ik(planar_robot, np.array([0.399, 0.0]), np.array([0.0, 1.5]))
    model, data = planar_robot.model, planar_robot.model.createData()
    jacobian = pin.computeFrameJacobian(
        model, data, q0, planar_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    gravity = pin.computeGeneralizedGravity(model, data, q0)

    def torque(tick: int) -> np.ndarray:
        # Pressed along +x with a tangential sway: the tip bounces in and out.
        return gravity + jacobian.T @ np.array([30.0, 15.0 * np.sin(0.05 * tick), 0.0])

    in_contact, off = _lockstep(planar_robot, environment, q0, damping, torque, 300)
    if environment is not None:
        assert in_contact > 50 and off > 15
    else:
        assert in_contact == 0


@pytest.mark.parametrize(
    "surface",
    [
        Plane((0.3, -0.2, 1.0), -0.25),
        Sphere((0.5, 0.1, 0.0), 0.28),
        Cylinder((0.5, 0.0, 0.0), (1.0, 0.5, 0.2), 0.28),
    ],
    ids=["tilted-plane", "sphere", "oblique-cylinder"],
)
def test_compiled_rk4_follows_the_numpy_rk4_on_the_panda(panda_robot, surface):
    environment = SpringEnvironment(surface, STIFFNESS, friction=0.4, friction_slope=500.0)
    guess = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    start = np.array([0.5, 0.05, 0.3])
    target = start - surface.signed_distance(start) * surface.normal(start)
    outside = target - 0.001 * surface.normal(target)
    q0 = solve_position_ik(panda_robot, outside, guess)
    model, data = panda_robot.model, panda_robot.model.createData()
    jacobian = pin.computeFrameJacobian(
        model, data, q0, panda_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    gravity = pin.computeGeneralizedGravity(model, data, q0)
    inward = surface.normal(target)
    across = np.cross(inward, [0.0, 0.0, 1.0])

    def torque(tick: int) -> np.ndarray:
        push = 25.0 if tick % 60 < 40 else -15.0
        return gravity + jacobian.T @ (push * inward + 10.0 * np.sin(0.1 * tick) * across)

    damping = np.linspace(0.5, 0.1, panda_robot.nv)
    in_contact, off = _lockstep(panda_robot, environment, q0, damping, torque, 120)
    assert in_contact > 20 and off > 5


def test_compiled_rk4_follows_a_moved_environment(planar_robot):
    # A wall assigned between steps: both plants evaluate the contact there again.
    q0 = solve_position_ik(planar_robot, np.array([0.399, 0.0]), np.array([0.0, 1.5]))
    plants = [Plant(planar_robot, None, q0, backend=b) for b in ("native", "python")]
    model, data = planar_robot.model, planar_robot.model.createData()
    jacobian = pin.computeFrameJacobian(
        model, data, q0, planar_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    push = pin.computeGeneralizedGravity(model, data, q0) + jacobian.T @ [20.0, 0.0, 0.0]
    in_contact = 0
    for offset in (-0.4, -0.3995, -0.3985):  # 1 mm off, then 0.5 and 0.5 mm in
        for plant in plants:
            plant.environment = SpringEnvironment(Plane((1.0, 0.0, 0.0), offset), STIFFNESS)
        _assert_same_contact(*plants)
        for _ in range(20):
            got, expected = (plant.step(push) for plant in plants)
            np.testing.assert_allclose(got.q, expected.q, atol=ATOL)
            np.testing.assert_allclose(got.v, expected.v, atol=ATOL)
            _assert_same_contact(*plants)
            in_contact += got.force_normal > 0.0
    assert plants[0].backend == "native" and in_contact > 5


def _tip(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    return np.asarray(robot.frame_position(q), dtype=float)


@pytest.mark.parametrize("backend", ["native", "python"])
def test_a_sphere_centre_raises_the_surface_error(planar_robot, backend):
    # At a sphere's centre (a cylinder's axis) the normal is undefined: both
    # paths raise the surface's DegenerateSurface there, when the contact is
    # evaluated at the start and inside the RK4 steps.
    q0 = np.array([0.1, 1.5])
    centre = _tip(planar_robot, q0)
    sphere = SpringEnvironment(Sphere(centre, 0.05), STIFFNESS)
    with pytest.raises(DegenerateSurface) as info:
        Plant(planar_robot, sphere, q0, backend=backend)
    np.testing.assert_allclose(info.value.point, centre, atol=ATOL)
    plant = Plant(planar_robot, None, q0, backend=backend)
    with pytest.raises(DegenerateSurface):
        plant.environment = sphere
    gravity = pin.computeGeneralizedGravity(planar_robot.model, planar_robot.model.createData(), q0)
    with pytest.raises(DegenerateSurface) as info:
        plant.step(gravity)  # held still: every stage is at the centre
    np.testing.assert_allclose(info.value.point, centre, atol=ATOL)
    np.testing.assert_array_equal(plant.state.q, q0)  # back at the start of the period
    assert plant.backend == backend


def _native(robot: RobotModel, surface, damping=()):
    """A bare ``hic._core.PlantRk4`` of ``robot`` on ``surface``, k_e = STIFFNESS, no friction."""
    return _core.PlantRk4(
        *model_description(robot.model, robot.frame_id),
        surface=native_surface(surface),
        stiffness=STIFFNESS,
        friction=0.0,
        slope=0.0,
        damping=list(damping),
    )


def test_the_native_plant_reports_a_nan_depth(planar_robot):
    # The C++ class itself: a degenerate point is a status and a position;
    # a non-finite state is a NaN δ (the plant's divergence check reports it).
    q0 = np.array([0.1, 1.5])
    centre = _tip(planar_robot, q0)
    sphere = _native(planar_robot, Sphere(centre, 0.05))
    assert sphere.load(q0, np.zeros(2)) == _core.PLANT_STATUS_DEGENERATE
    np.testing.assert_allclose(sphere.degenerate_position, centre, atol=ATOL)
    assert sphere.load(q0 + 0.5, np.zeros(2)) == _core.PLANT_STATUS_OK
    assert np.isnan(sphere.degenerate_position).all()
    plane = _native(planar_robot, Plane((1.0, 0.0, 0.0), -0.4))
    assert plane.load(np.array([np.nan, 1.5]), np.zeros(2)) == _core.PLANT_STATUS_OK
    assert np.isnan(plane.depth) and plane.force_normal == 0.0 and not plane.in_contact
    assert plane.steps(np.zeros(2), 1e-3, 2) == _core.PLANT_STATUS_OK
    assert np.isnan(plane.q).all()
    with pytest.raises(ValueError, match="nv"):
        plane.steps(np.zeros(3), 1e-3, 1)
    with pytest.raises(ValueError, match="damping"):
        _native(planar_robot, None, damping=[0.1])


@pytest.mark.parametrize("backend", ["native", "python"])
def test_a_non_finite_state_is_plant_diverged(planar_robot, backend):
    plane = SpringEnvironment(Plane((1.0, 0.0, 0.0), -0.4), STIFFNESS)
    plant = Plant(planar_robot, plane, [0.1, 1.5], effort_limit=np.inf, backend=backend)
    with pytest.raises(PlantDiverged, match=r"no longer finite"):
        plant.step([1e300, -1e300])
    np.testing.assert_array_equal(plant.state.q, [0.1, 1.5])


def test_compiled_is_used_only_where_it_applies(planar_robot):
    q0 = np.array([0.1, 1.5])
    assert Plant(planar_robot, None, q0).backend == "native"  # the default where supported
    plane = SpringEnvironment(Plane((1.0, 0.0, 0.0), -0.5))
    assert Plant(planar_robot, plane, q0).backend == "native"
    assert Plant(planar_robot, None, q0, integrator="euler").backend == "python"
    assert Plant(planar_robot, None, q0, backend="python").backend == "python"
    implicit = SpringEnvironment(ImplicitSurface(lambda x: x[0] - 0.5))
    assert not supports(planar_robot.model, implicit)
    assert Plant(planar_robot, implicit, q0).backend == "python"  # a user's φ: the NumPy path
    with pytest.raises(InvalidInput, match=r"^backend.*plane, sphere or cylinder"):
        Plant(planar_robot, implicit, q0, backend="native")
    arm = continuous_arm()  # not a vector space: the NumPy path
    q_arm = np.array([1.0, 0.0, 0.3])
    assert not supports(arm.model, None)
    assert Plant(arm, None, q_arm).backend == "python"
    with pytest.raises(InvalidInput, match=r"^backend.*vector-space") as info:
        Plant(arm, None, q_arm, backend="native")
    assert "numba" not in str(info.value) and "hic[fast]" not in str(info.value)
    with pytest.raises(InvalidInput, match=r"^backend"):
        Plant(planar_robot, None, q0, backend="yes")


def test_supports_requires_the_joint_kinds_the_extension_rebuilds(planar_robot):
    # A 3-dof translation joint is a vector space, but hic._core does not
    # rebuild it (hic.control.backends.native._JOINT_KINDS): the NumPy path.
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "slider")
    model.appendBodyToJoint(joint, pin.Inertia.FromSphere(1.0, 0.05), pin.SE3.Identity())
    model.addFrame(pin.Frame("tip", joint, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    assert model.nq == model.nv == 3
    assert not supports(model, None)
    assert supports(planar_robot.model, None)
