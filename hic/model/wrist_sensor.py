"""A wrist force/torque sensor: its reading turned into the force on the environment.

The controller takes the force that the end effector exerts on the
environment, world frame, shape (k,) [N]. A wrist sensor measures a wrench in
its own frame, between the robot and the tool, and its reading holds the
tool's weight and a bias. :class:`WristSensor` removes both (quasi-statically);
:func:`identify_tool` estimates them from a few static poses.

**Sign conventions.** The sensor sits between the robot side (the flange) and
the tool side; torques are about the sensor frame's origin.

- ``"force_on_sensor"``: the reading is the wrench that the tool side exerts
  on the sensor. A free hanging tool reads its weight (down in the world); a
  tool pressed on a table reads the table's push (up).
- ``"force_on_environment"``: its opposite, the wrench that the sensor (the
  robot side) exerts on the tool side; with no tool, the force on the
  environment. MuJoCo's ``<force>``/``<torque>`` sensors on a site of the
  tool's body read this (XML reference, ``sensor/force``: the force between
  the site's body and its parent "points from the child towards the parent",
  exerted by the parent; site frame, about the site; checked in the tests).

The bias b = (b_f, b_τ) is what the unloaded sensor reads, in the reading's
frame and sign.

**The model.** R, o: the sensor frame's rotation and origin in the world; g:
gravity, ``robot.model.gravity``; m, c: the tool's mass and centre of mass
(sensor frame); s = +1 for ``"force_on_environment"``, −1 otherwise. At rest,
the sensor's wrench on the tool, its weight and the environment's reaction
balance; for a reading (F, T) and τ_env about a point p (the TCP by default)::

    f_env = s R (F − b_f) + m g
    τ_env = s R (T − b_τ) + (R c) × m g − (p − o) × f_env

The tool's inertial forces are not modelled: the force is off by m a_c (a_c:
the acceleration of the tool's centre of mass).

**With the controller's tare.** In the world the weight is the constant m g,
so the world-frame tare of :meth:`hic.HybridImpedanceController.tare` (or the
automatic one) removes it at any orientation. It cannot remove the sensor
bias, which turns with the sensor: after a tare at orientation R₀ the force
is off by s (R − R₀) b_f, up to 2 |b_f|. So:

- orientation constant in contact: ``WristSensor(robot, frame,
  convention=...)`` without a tool (frame and sign) and the tare suffice for
  the force; the tare removes −m g + s R₀ b_f;
- orientation changing: identify the tool once (:func:`identify_tool`,
  :meth:`WristSensor.from_estimate`) and, before each contact, re-zero the
  drifting bias with :meth:`WristSensor.with_bias_from` (free-space readings
  at the current pose: the sensor-frame tare). The controller's tare then
  finds a zero mean and only sets the noise of its contact thresholds;
- the torque (:meth:`WristSensor.world_wrench`, m = 6): the weight's moment
  about the TCP turns with the tool, so it always needs the tool.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence, Sized
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector, check_non_negative, describe
from hic.exceptions import FrameNotFound, InvalidInput, InvalidParameter, InvalidShape
from hic.model.robot import RobotModel

CONVENTIONS = ("force_on_sensor", "force_on_environment")
"""The sign conventions a :class:`WristSensor` reading may follow (see the module)."""

MIN_EXCITATION = 1e-2
"""Smallest ratio of extreme singular values of :func:`identify_tool`'s normalised
regressors: 3 gravity directions 17° apart give 0.01, 45° apart 0.08, 90° apart 0.38."""

NEGATIVE_MASS_TOLERANCE = 0.005
"""An identified mass below −this [kg] (0.05 N of weight): the readings follow the
other sign convention."""


def _sign(convention: str) -> float:
    """The sign s of the module's equations: +1 for ``"force_on_environment"``, −1 otherwise."""
    if convention not in CONVENTIONS:
        raise InvalidInput("convention", f"one of {list(CONVENTIONS)}", describe(convention))
    return 1.0 if convention == "force_on_environment" else -1.0


def _skew(vector: np.ndarray) -> np.ndarray:
    """The matrix [v]× with [v]× u = v × u."""
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _as_wrenches(name: str, value: npt.ArrayLike) -> np.ndarray:
    """Readings as a finite array of shape (N, 6), N >= 1."""
    try:
        array = np.atleast_2d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as err:
        raise InvalidShape(name, "shape (6,) or (N, 6) of numbers", describe(value)) from err
    if array.ndim != 2 or array.shape[1] != 6 or array.shape[0] == 0:
        raise InvalidShape(name, "shape (6,) or (N, 6) with N >= 1", f"shape {array.shape}")
    return np.array([as_vector(name, row, 6) for row in array])  # NonFiniteInput


@dataclass(frozen=True)
class ToolEstimate:
    """A tool and a sensor bias identified by :func:`identify_tool`.

    Attributes:
        mass: Tool mass [kg].
        com: Tool centre of mass, sensor frame, shape (3,) [m] (zeros if mass <= 0).
        bias_force: Force bias b_f, the reading's frame and sign, shape (3,) [N].
        bias_torque: Torque bias b_τ, shape (3,) [N m].
        residual: RMS fit residual of each reading component (Fx, Fy, Fz, Tx,
            Ty, Tz), shape (6,) [N, N m]: about the sensor noise if the model fits.
        excitation: The poses' conditioning, in (0, 1], >= :data:`MIN_EXCITATION`;
            the estimate's noise grows about as 1 / excitation.
    """

    mass: float
    com: np.ndarray
    bias_force: np.ndarray
    bias_torque: np.ndarray
    residual: np.ndarray
    excitation: float

    @property
    def bias(self) -> np.ndarray:
        """(b_f, b_τ), shape (6,) [N, N m], as :class:`WristSensor` takes it."""
        return np.concatenate([self.bias_force, self.bias_torque])


class WristSensor:
    """Turns a wrist F/T reading into the force and torque on the environment, world frame.

    Equations and conventions: :mod:`hic.model.wrist_sensor`. The sensor keeps
    its own ``pinocchio.Data`` (the robot's is not shared): one per thread.
    Every method raises :class:`~hic.exceptions.InvalidShape` or
    :class:`~hic.exceptions.NonFiniteInput` on a malformed ``q`` or reading.

    Args:
        robot: The robot. Its end-effector frame is the TCP of
            :meth:`world_wrench`; its model's gravity acts on the tool.
        frame: Name of the frame of ``robot.model`` the sensor is fixed to.
        convention: ``"force_on_sensor"`` or ``"force_on_environment"`` (see
            the module; MuJoCo's site sensors read ``"force_on_environment"``).
        tool_mass: Mass of everything beyond the sensor [kg], >= 0.
        tool_com: Its centre of mass, sensor frame, shape (3,) [m].
        bias: What the unloaded sensor reads, (b_f, b_τ), the reading's frame
            and sign, shape (6,) [N, N m]; None for zero.
        placement: The sensor frame in ``frame`` (its origin is the point the
            torques are about); None if they coincide.

    Attributes:
        robot: The robot.
        frame: The frame the sensor is fixed to.
        convention: The sign convention of the readings.
        tool_mass: Tool mass [kg].

    Raises:
        FrameNotFound: If ``frame`` is not in the model (listing the frames).
        InvalidInput: If ``convention`` is unknown, or an argument has the
            wrong type, shape or a non-finite value.
    """

    def __init__(
        self,
        robot: RobotModel,
        frame: str,
        *,
        convention: str,
        tool_mass: float = 0.0,
        tool_com: npt.ArrayLike = (0.0, 0.0, 0.0),
        bias: npt.ArrayLike | None = None,
        placement: pin.SE3 | None = None,
    ) -> None:
        self._sign = _sign(convention)
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic RobotModel", type(robot).__name__)
        if not isinstance(frame, str) or not robot.model.existFrame(frame):
            raise FrameNotFound(str(frame), robot.frame_names, "frame")
        if placement is not None and not (
            isinstance(placement, pin.SE3) and np.isfinite(placement.homogeneous).all()
        ):
            raise InvalidInput("placement", "a finite pinocchio.SE3 or None", describe(placement))
        self.robot, self.frame, self.convention = robot, frame, convention
        self.tool_mass = check_non_negative("tool_mass", tool_mass, unit="[kg]")
        self._com = as_vector("tool_com", tool_com, 3).copy()
        self._bias = np.zeros(6) if bias is None else as_vector("bias", bias, 6).copy()
        self._placement = pin.SE3.Identity() if placement is None else pin.SE3(placement)
        self._frame_id = int(robot.model.getFrameId(frame))
        self._gravity = np.array(robot.model.gravity.linear, dtype=float)
        self._data = robot.model.createData()
        self._dimension = robot.task_axes.translation_dimension

    @classmethod
    def from_estimate(
        cls,
        robot: RobotModel,
        frame: str,
        estimate: ToolEstimate,
        *,
        convention: str,
        placement: pin.SE3 | None = None,
    ) -> WristSensor:
        """The sensor with the tool and bias of an :func:`identify_tool` estimate."""
        return cls(
            robot,
            frame,
            convention=convention,
            tool_mass=max(estimate.mass, 0.0),
            tool_com=estimate.com,
            bias=estimate.bias,
            placement=placement,
        )

    @property
    def placement(self) -> pin.SE3:
        """The sensor frame in :attr:`frame` (a copy)."""
        return pin.SE3(self._placement)

    @property
    def tool_com(self) -> np.ndarray:
        """Tool centre of mass, sensor frame, shape (3,) [m] (a copy)."""
        return self._com.copy()

    @property
    def bias(self) -> np.ndarray:
        """Sensor bias (b_f, b_τ), shape (6,) [N, N m] (a copy)."""
        return self._bias.copy()

    def sensor_placement(self, q: npt.ArrayLike) -> pin.SE3:
        """The sensor frame's placement in the world at ``q``."""
        return self._poses(q)[0]

    def _poses(self, q: npt.ArrayLike) -> tuple[pin.SE3, np.ndarray]:
        """The sensor frame's placement in the world and the TCP's position, shape (3,) [m]."""
        model, data, tcp = self.robot.model, self._data, self.robot.frame_id
        pin.forwardKinematics(model, data, as_vector("q", q, self.robot.nq))
        pin.updateFramePlacement(model, data, self._frame_id)
        pin.updateFramePlacement(model, data, tcp)
        return data.oMf[self._frame_id] * self._placement, np.array(data.oMf[tcp].translation)

    def world_force(self, q: npt.ArrayLike, wrench_sensor: npt.ArrayLike) -> np.ndarray:
        """The force the end effector exerts on the environment, as the controller takes it.

        ``f_env = s R (F − b_f) + m g`` (see the module).

        Args:
            q: Joint configuration, shape (nq,).
            wrench_sensor: The reading, sensor frame: (F, T), shape (6,)
                [N, N m], or the force F alone, shape (3,) [N].

        Returns:
            f_env, world frame, shape (k,) [N] (k = 2 for a planar task: x, y).
        """
        size = 3 if isinstance(wrench_sensor, Sized) and len(wrench_sensor) == 3 else 6
        force = as_vector("wrench_sensor", wrench_sensor, size)[:3]
        sensor, _ = self._poses(q)
        world = self._sign * (sensor.rotation @ (force - self._bias[:3]))
        world += self.tool_mass * self._gravity
        return world[: self._dimension]

    def world_wrench(
        self, q: npt.ArrayLike, wrench_sensor: npt.ArrayLike, point: npt.ArrayLike | None = None
    ) -> np.ndarray:
        """The force and torque the end effector exerts on the environment, world frame.

        ``τ_env = s R (T − b_τ) + (R c) × m g − (p − o) × f_env`` (see the module).

        Args:
            q: Joint configuration, shape (nq,).
            wrench_sensor: The reading (F, T), sensor frame, shape (6,) [N, N m].
            point: The point p the torque is about, world frame, shape (3,)
                [m]; None for the TCP (the robot's end-effector frame).

        Returns:
            (f_env, τ_env), world frame, shape (6,) [N, N m], for any task axes.
        """
        reading = as_vector("wrench_sensor", wrench_sensor, 6)
        sensor, tcp = self._poses(q)
        p = tcp if point is None else as_vector("point", point, 3)
        rotation, weight = sensor.rotation, self.tool_mass * self._gravity
        force = self._sign * (rotation @ (reading[:3] - self._bias[:3])) + weight
        torque = self._sign * (rotation @ (reading[3:] - self._bias[3:]))
        torque += np.cross(rotation @ self._com, weight)
        torque -= np.cross(p - sensor.translation, force)
        return np.concatenate([force, torque])

    def free_reading(self, q: npt.ArrayLike, *, biased: bool = True) -> np.ndarray:
        """The reading (F, T) with the tool free and at rest at ``q``, shape (6,) [N, N m]."""
        weight = self.tool_mass * (self._poses(q)[0].rotation.T @ self._gravity)
        reading = self._sign * np.concatenate([-weight, -np.cross(self._com, weight)])
        return reading + self._bias if biased else reading

    def with_bias_from(self, q: npt.ArrayLike, free_wrenches: npt.ArrayLike) -> WristSensor:
        """The same sensor and tool, the bias re-zeroed from readings in free space.

        The sensor-frame tare: with the tool known, b = mean(readings) − (the
        tool's weight in the reading at ``q``), which then holds at every
        orientation, unlike a world-frame tare.

        Args:
            q: The (static) configuration of the readings, shape (nq,).
            free_wrenches: Readings with the tool touching nothing, shape
                (N, 6) or (6,) [N, N m].

        Returns:
            A new :class:`WristSensor`.
        """
        readings = _as_wrenches("free_wrenches", free_wrenches)
        rebiased = copy.copy(self)  # shares only what no method writes
        rebiased._bias = readings.mean(axis=0) - self.free_reading(q, biased=False)
        rebiased._data = self.robot.model.createData()
        return rebiased


def _least_squares(
    matrix: np.ndarray, rhs: np.ndarray, scale: list[float]
) -> tuple[np.ndarray, float]:
    """Solve ``matrix x = rhs`` (rhs raveled) by least squares; also the excitation.

    ``scale`` divides the first columns (those multiplied by g), so that the
    conditioning measures the poses' geometry, not the units.
    """
    scale_array = np.ones(matrix.shape[1])
    scale_array[: len(scale)] = scale
    normalised = matrix / scale_array
    singular = np.linalg.svd(normalised, compute_uv=False)
    excitation = 0.0
    if matrix.shape[0] >= matrix.shape[1] and singular[0] > 0.0:
        excitation = float(singular[-1] / singular[0])
    solution = np.linalg.lstsq(normalised, rhs.ravel(), rcond=None)[0] / scale_array
    return solution, excitation


def _spread_deg(directions: np.ndarray) -> tuple[int, float]:
    """How many unit ``directions`` are more than 1° apart, and the largest angle [°]."""
    angles = np.degrees(np.arccos(np.clip(directions @ directions.T, -1.0, 1.0)))
    distinct = sum(1 for i in range(len(angles)) if np.all(angles[i, :i] > 1.0))
    return distinct, float(angles.max())


def identify_tool(
    robot: RobotModel,
    frame: str,
    samples: Sequence[tuple[npt.ArrayLike, npt.ArrayLike]],
    *,
    convention: str,
    placement: pin.SE3 | None = None,
) -> ToolEstimate:
    """Identify the tool's mass and COM and the sensor bias from static poses.

    The standard F/T payload identification. With g_s = Rᵀ g, gravity in the
    sensor frame, a free tool at rest reads::

        F = −s m g_s + b_f,        T = s [g_s]× (m c) + b_τ

    linear in (m, b_f) and (m c, b_τ), solved by least squares. (m, b_f) need
    2 distinct g_s, (m c, b_τ) 3 (three points of a sphere are never on a
    line): at least 3 orientations that turn gravity in the sensor frame (a
    turn about the vertical does not), well apart (:data:`MIN_EXCITATION`).

    Args:
        robot: The robot (its model's gravity acts on the tool).
        frame: Name of the frame the sensor is fixed to.
        samples: (q, reading) pairs with the tool free and at rest: q of
            shape (nq,), the reading (F, T), sensor frame, shape (6,) [N, N m].
        convention: The sensor's sign convention (see the module).
        placement: The sensor frame in ``frame``; None if they coincide.

    Returns:
        The estimate; :meth:`WristSensor.from_estimate` builds the sensor.

    Raises:
        InvalidInput: If the poses do not excite every unknown (fewer than 3
            distinct gravity directions in the sensor frame, or too close),
            or a sample is malformed.
        InvalidParameter: Naming ``convention``, if the mass comes out below
            −:data:`NEGATIVE_MASS_TOLERANCE`: the readings follow the other one.
        FrameNotFound: If ``frame`` is not in the model.
    """
    sign = _sign(convention)
    sensor = WristSensor(robot, frame, convention=convention, placement=placement)
    gravity = np.array(robot.model.gravity.linear, dtype=float)
    g = float(np.linalg.norm(gravity))
    if g == 0.0:
        raise InvalidParameter("robot", "a model with gravity", "robot.model.gravity = 0")
    pairs = list(samples)
    if not pairs:
        raise InvalidInput("samples", "at least 3 static poses", "none")
    gravity_sensor, readings = [], []
    for index, pair in enumerate(pairs):
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise InvalidInput(f"samples[{index}]", "a pair (q, wrench_sensor)", describe(pair))
        gravity_sensor.append(sensor.sensor_placement(pair[0]).rotation.T @ gravity)
        readings.append(as_vector(f"samples[{index}] wrench", pair[1], 6))
    g_s, measured, n = np.array(gravity_sensor), np.array(readings), len(pairs)
    eye = np.tile(np.eye(3), (n, 1))
    force_matrix = np.hstack([(-sign * g_s).reshape(-1, 1), eye])
    torque_matrix = np.hstack([np.vstack([sign * _skew(v) for v in g_s]), eye])
    force_solution, force_excitation = _least_squares(force_matrix, measured[:, :3], [g, 1, 1, 1])
    torque_solution, torque_excitation = _least_squares(torque_matrix, measured[:, 3:], [g] * 3)
    excitation = min(force_excitation, torque_excitation)
    if excitation < MIN_EXCITATION:
        distinct, spread = _spread_deg(g_s / g)
        raise InvalidInput(
            "samples",
            "static poses with at least 3 distinct directions of gravity in the sensor frame "
            f"(excitation >= {MIN_EXCITATION:g}; a turn about the vertical does not count)",
            f"{n} samples with {distinct} direction(s) more than 1 deg apart, at most "
            f"{spread:.3g} deg apart, excitation {excitation:.3g}",
        )
    mass = float(force_solution[0])
    if mass < -NEGATIVE_MASS_TOLERANCE:
        other = CONVENTIONS[1 - CONVENTIONS.index(convention)]
        raise InvalidParameter(
            "convention",
            f"the sign convention of the readings, which fit {other!r} (mass {-mass:.4g} kg)",
            f"{convention!r}, which gives a mass of {mass:.4g} kg",
        )
    fitted_force = (force_matrix @ force_solution).reshape(n, 3)
    fitted = np.hstack([fitted_force, (torque_matrix @ torque_solution).reshape(n, 3)])
    return ToolEstimate(
        mass=mass,
        com=torque_solution[:3] / mass if mass > 0.0 else np.zeros(3),
        bias_force=force_solution[1:].copy(),
        bias_torque=torque_solution[3:].copy(),
        residual=np.sqrt(np.mean((measured - fitted) ** 2, axis=0)),
        excitation=excitation,
    )


__all__ = [
    "CONVENTIONS",
    "MIN_EXCITATION",
    "NEGATIVE_MASS_TOLERANCE",
    "ToolEstimate",
    "WristSensor",
    "identify_tool",
]
