"""hic._core, the compiled step: its typed structs and its copy of the robot's model."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

from hic import _core
from hic.control.backends.native import _JOINT_KINDS as _FAST_JOINTS
from hic.control.backends.native import model_description
from hic.control.backends.native_available import AVAILABLE
from hic.control.contact import BEHIND_SURFACE_FACTOR, OFF_FACTOR
from hic.model.loading import load_robot


def test_the_extension_s_constants_are_the_python_ones():
    assert AVAILABLE
    assert (_core.BEHIND_SURFACE_FACTOR, _core.OFF_FACTOR) == (BEHIND_SURFACE_FACTOR, OFF_FACTOR)


def _params(m: int, k: int, nv: int, nq: int):
    params = _core.Params()
    params.m, params.k, params.nv, params.nq, params.normal_row = m, k, nv, nq, k - 1
    return params


def test_the_structs_arrays_are_views_of_their_storage():
    params = _params(3, 3, 2, 2)
    params.stiffness[:3] = (1.0, 2.0, 3.0)
    np.testing.assert_array_equal(params.stiffness[:3], (1.0, 2.0, 3.0))
    state = _core.State()
    state.detector.bias[:] = 4.0
    state.tangent[0] = 1.0
    again = _core.State()
    again.restore(state.snapshot())  # plain data: its bytes
    assert pickle.loads(pickle.dumps(state)).tangent[0] == 1.0
    np.testing.assert_array_equal(again.detector.bias, 4.0)
    assert again.tangent[0] == 1.0
    state.reset()
    assert not state.tangent.any() and not state.detector.bias.any()


def _upper_to_full(matrix: np.ndarray) -> np.ndarray:
    return np.triu(matrix) + np.triu(matrix, 1).T


@pytest.mark.parametrize("name", ["planar_2link", "ur5", "panda"])
def test_the_rebuilt_model_gives_pinocchio_s_terms(name):
    """The model rebuilt joint by joint in C++ gives the Python model's J, J̇q̇, M⁻¹, h, M, pose."""
    robot = load_robot(name)
    model, frame = robot.model, robot.frame_id
    step = _core.Step(_params(3, 3, model.nv, model.nq), *model_description(model, frame))
    assert (step.nq, step.nv) == (model.nq, model.nv)
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        _terms_agree(model, frame, q, rng.normal(size=model.nv), step)


def test_params_the_model_disagrees_with_are_refused():
    robot = load_robot("planar_2link")
    with pytest.raises(ValueError, match="nq, nv"):  # not the planar arm's
        _core.Step(_params(2, 2, 3, 3), *model_description(robot.model, robot.frame_id))


def _terms_agree(model: pin.Model, frame: int, q: np.ndarray, v: np.ndarray, step) -> None:
    data = model.createData()
    jacobian, drift, minv, nle, mass, placement = step.terms(q, v)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data)
    world = pin.LOCAL_WORLD_ALIGNED
    expected = (
        pin.getFrameJacobian(model, data, frame, world),
        pin.getFrameClassicalAcceleration(model, data, frame, world).vector,
        _upper_to_full(pin.computeMinverse(model, data, q)),
        pin.nonLinearEffects(model, data, q, v),
        _upper_to_full(pin.crba(model, data, q)),
        data.oMf[frame].homogeneous,
    )
    for actual, wanted in zip((jacobian, drift, minv, nle, mass, placement), expected, strict=True):
        scale = max(1.0, float(np.abs(wanted).max()))
        np.testing.assert_allclose(actual, wanted, rtol=0, atol=1e-11 * scale)


def test_every_joint_kind_a_robot_model_accepts_is_rebuilt_exactly():
    """A chain of the eleven 1-dof kinds it rebuilds (bounded, continuous, prismatic)."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    joints = [
        pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ(),
        pin.JointModelRevoluteUnaligned(axis),
        pin.JointModelRUBX(), pin.JointModelRUBY(), pin.JointModelRUBZ(),
        pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
        pin.JointModelPrismaticUnaligned(axis),
    ]  # fmt: skip
    model, parent = pin.Model(), 0
    rng = np.random.default_rng(5)
    for index, joint in enumerate(joints):
        placement = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3) * 0.2)
        parent = model.addJoint(parent, joint, placement, f"j{index}")
        model.appendBodyToJoint(
            parent, pin.Inertia.FromBox(0.5 + index, 0.1, 0.2, 0.3), pin.SE3.Random()
        )
    model.armature = rng.uniform(0.0, 0.1, model.nv)
    tip = model.addFrame(pin.Frame("tip", parent, 0, pin.SE3.Random(), pin.OP_FRAME))
    assert {joint.shortname() for joint in model.joints[1:]} == _FAST_JOINTS
    step = _core.Step(_params(3, 3, model.nv, model.nq), *model_description(model, tip))
    for _ in range(10):
        _terms_agree(
            model,
            tip,
            pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)),
            rng.normal(size=model.nv),
            step,
        )
