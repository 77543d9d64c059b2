"""A 2-joint arm with a continuous turntable, shared by the tests that need a non-vector q."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hic.model.robot import RobotModel


def continuous_arm() -> RobotModel:
    """A turntable (continuous joint: q = (cos θ, sin θ), not a vector) and an elbow."""
    model = pin.Model()
    base = model.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "turntable")
    model.appendBodyToJoint(base, pin.Inertia.FromSphere(2.0, 0.1), pin.SE3.Identity())
    placement = pin.SE3(np.eye(3), np.array([0.3, 0.0, 0.0]))
    elbow = model.addJoint(base, pin.JointModelRY(), placement, "elbow")
    model.appendBodyToJoint(elbow, pin.Inertia.FromSphere(1.0, 0.05), pin.SE3.Identity())
    tip = pin.SE3(np.eye(3), np.array([0.2, 0.0, 0.0]))
    model.addFrame(pin.Frame("tip", elbow, 0, tip, pin.FrameType.OP_FRAME))
    return RobotModel(model, "tip", "xy")
