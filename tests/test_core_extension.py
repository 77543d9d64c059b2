"""hic._core, the compiled step: its layout constants and its copy of the robot's model."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic import _core
from hic.control.backends import native_layout as _kernel
from hic.control.backends.native import _JOINT_KINDS as _FAST_JOINTS
from hic.control.backends.native import model_description
from hic.model.loading import load_robot


def test_every_kernel_constant_equals_the_python_layout():
    assert _core.CONSTANTS  # cpp/kernel.hpp's constants, by name
    for name, value in _core.CONSTANTS.items():
        expected = getattr(_kernel, name)
        assert value == expected, name
    assert _kernel.AVAILABLE


def _upper_to_full(matrix: np.ndarray) -> np.ndarray:
    return np.triu(matrix) + np.triu(matrix, 1).T


@pytest.mark.parametrize("name", ["planar_2link", "ur5", "panda"])
def test_the_rebuilt_model_gives_pinocchio_s_terms(name):
    """The model rebuilt joint by joint in C++ gives the Python model's J, J̇q̇, M⁻¹, h, M, pose."""
    robot = load_robot(name)
    model, frame = robot.model, robot.frame_id
    mem = np.zeros(_kernel.mem_layout(3, model.nv, model.nq)[2])
    mem[_kernel.P_M], mem[_kernel.P_K] = 3, 3
    mem[_kernel.P_NV], mem[_kernel.P_NQ] = model.nv, model.nq
    step = _core.Step(mem, *model_description(model, frame), True)
    assert (step.nq, step.nv) == (model.nq, model.nv)
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        _terms_agree(model, frame, q, rng.normal(size=model.nv), step)


def test_a_model_mem_disagrees_with_is_refused():
    robot = load_robot("planar_2link")
    mem = np.zeros(_kernel.mem_layout(2, 2, 2)[2])
    mem[_kernel.P_NV], mem[_kernel.P_NQ] = 3, 3  # not the planar arm's
    with pytest.raises(ValueError, match="nq, nv"):
        _core.Step(mem, *model_description(robot.model, robot.frame_id), False)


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
    mem = np.zeros(_kernel.mem_layout(3, model.nv, model.nq)[2])
    mem[_kernel.P_M], mem[_kernel.P_K] = 3, 3
    mem[_kernel.P_NV], mem[_kernel.P_NQ] = model.nv, model.nq
    step = _core.Step(mem, *model_description(model, tip), True)
    for _ in range(10):
        _terms_agree(
            model,
            tip,
            pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)),
            rng.normal(size=model.nv),
            step,
        )
