"""Robot model: task-space kinematics and dynamics from Pinocchio, Eq. (9).

A :class:`RobotModel` wraps a Pinocchio model, an end-effector frame and a
choice of task axes. One call of :meth:`RobotModel.compute_task_dynamics` per
control step runs a single Pinocchio pass (``computeAllTerms``) plus the
inverse inertia, and returns every task-space quantity the laws need as a
:class:`TaskDynamics`. Nothing is derived by hand: positions, Jacobians,
``J̇ q̇``, the joint-space inertia and the nonlinear effects all come from
Pinocchio.

Frames: everything is expressed in the world (reference) frame Σ^0 of the
paper; Jacobians use Pinocchio's ``LOCAL_WORLD_ALIGNED`` convention (velocity
of the frame origin and angular velocity, both in world coordinates).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._linalg import inverse_symmetric, inverse_symmetric_clamped
from hic._validation import as_vector, check_positive
from hic.exceptions import (
    FrameNotFound,
    InvalidInput,
    RobotDescriptionError,
    SingularConfiguration,
)
from hic.task_space import TASK_ROWS, TaskAxes, TaskDynamics
from hic.urdf import validate_urdf

DEFAULT_MAX_TASK_INERTIA = 100.0
"""Default cap on the eigenvalues of W = (J M⁻¹ Jᵀ)⁻¹ [kg, or kg m² on rotational axes].

Well above the task inertia of the shipped and example-robot-data arms away
from singularities (the 2-link arm: 1–4 kg along the study's path; the UR5
and the Panda: 2–10 kg translational), so the cap is inactive there and
bounds the torque near singular poses (see :meth:`RobotModel._compute_task_dynamics`).
"""


class JointState(NamedTuple):
    """A validated joint state."""

    q: np.ndarray
    """Joint configuration, shape (nq,)."""
    v: np.ndarray
    """Joint velocity, shape (nv,) [rad/s or m/s]."""


class RobotModel:
    """A Pinocchio model with an end-effector frame and task axes.

    The wrapped ``pinocchio.Model`` is never modified; the model keeps its own
    ``pinocchio.Data``. Use one :class:`RobotModel` per thread.

    Args:
        model: Pinocchio model. Copied when ``gravity`` is given.
        end_effector_frame: Name of the end-effector frame.
        task_axes: Task coordinates, a :class:`TaskAxes` or ``"xy"``, ``"xyz"``,
            ``"pose"``.
        gravity: Gravity vector in the world frame, shape (3,) [m/s²]; None keeps
            the model's.
        urdf_path: The URDF the model was built from, if any (for
            visualisation and cross-checks).
        name: Human-readable robot name.
        visual_model: Visual geometry of the robot (meshes and primitives),
            used only by :mod:`hic.visualization`; None if unknown.
        max_task_inertia: Cap on the eigenvalues of W of Eq. (9) [kg, kg m²]
            (the singularity regularisation); ``math.inf`` disables it, and a
            singular pose then raises :class:`~hic.exceptions.SingularConfiguration`.

    Raises:
        FrameNotFound: If ``end_effector_frame`` is not in the model.
        InvalidInput: If ``task_axes`` is unknown.
    """

    def __init__(
        self,
        model: pin.Model,
        end_effector_frame: str,
        task_axes: TaskAxes | str = TaskAxes.XYZ,
        *,
        gravity: npt.ArrayLike | None = None,
        urdf_path: str | Path | None = None,
        name: str | None = None,
        visual_model: pin.GeometryModel | None = None,
        max_task_inertia: float = DEFAULT_MAX_TASK_INERTIA,
    ) -> None:
        if not isinstance(model, pin.Model):
            raise InvalidInput("model", "a pinocchio.Model", type(model).__name__)
        self.task_axes = TaskAxes.parse(task_axes)
        frame_names = [frame.name for frame in model.frames]
        if not isinstance(end_effector_frame, str) or not model.existFrame(end_effector_frame):
            raise FrameNotFound(str(end_effector_frame), frame_names)
        if gravity is not None:
            model = pin.Model(model)
            model.gravity.linear = as_vector("gravity", gravity, 3)
        self._model = model
        self._data = model.createData()
        self.end_effector_frame = end_effector_frame
        self.frame_id = int(model.getFrameId(end_effector_frame))
        self.urdf_path = None if urdf_path is None else Path(urdf_path)
        self.name = name or model.name
        if visual_model is not None and not isinstance(visual_model, pin.GeometryModel):
            raise InvalidInput(
                "visual_model", "a pinocchio.GeometryModel or None", type(visual_model).__name__
            )
        self.visual_model = visual_model
        self.max_task_inertia = check_positive("max_task_inertia", max_task_inertia, allow_inf=True)
        self._rows = TASK_ROWS[self.task_axes]
        self._lower = np.tril_indices(model.nv, -1)

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_urdf(
        cls,
        urdf_path: str | Path,
        end_effector_frame: str,
        task_axes: TaskAxes | str = TaskAxes.XYZ,
        *,
        gravity: npt.ArrayLike | None = None,
        name: str | None = None,
    ) -> RobotModel:
        """Build a robot model from a URDF file.

        The file is first validated with yourdfpy, then parsed by Pinocchio.

        Args:
            urdf_path: Path to the URDF file.
            end_effector_frame: Name of the end-effector frame.
            task_axes: Task coordinates (see :class:`TaskAxes`).
            gravity: Gravity in the world frame, shape (3,) [m/s²]; None keeps
                Pinocchio's default (0, 0, -9.81).
            name: Human-readable name; defaults to the URDF robot name.

        Returns:
            The robot model.

        Raises:
            RobotDescriptionError: If the file is missing or invalid.
            FrameNotFound: If the frame is not in the model.
        """
        if not isinstance(urdf_path, (str, Path)):
            raise InvalidInput("urdf_path", "a path (str or pathlib.Path)", repr(urdf_path))
        path = Path(urdf_path)
        if not path.is_file():
            raise RobotDescriptionError(str(path), "file not found")
        validate_urdf(path)
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as err:
            raise RobotDescriptionError(str(path), f"Pinocchio cannot parse it: {err}") from err
        try:
            visual_model = pin.buildGeomFromUrdf(
                model, str(path), pin.GeometryType.VISUAL, package_dirs=[str(path.parent)]
            )
        except (RuntimeError, ValueError):  # meshes missing: the robot still works
            visual_model = None
        return cls(
            model,
            end_effector_frame,
            task_axes,
            gravity=gravity,
            urdf_path=path,
            name=name,
            visual_model=visual_model,
        )

    # --------------------------------------------------------------- properties
    @property
    def model(self) -> pin.Model:
        """The wrapped Pinocchio model (treat as read-only)."""
        return self._model

    @property
    def nq(self) -> int:
        """Size of the configuration vector."""
        return int(self._model.nq)

    @property
    def nv(self) -> int:
        """Number of joint velocities (degrees of freedom)."""
        return int(self._model.nv)

    @property
    def task_dimension(self) -> int:
        """Task-space dimension m."""
        return self.task_axes.dimension

    @property
    def effort_limit(self) -> np.ndarray:
        """Actuator torque limits from the URDF, shape (nv,) [N m]."""
        return np.array(self._model.effortLimit, dtype=float)

    @property
    def frame_names(self) -> list[str]:
        """Names of all frames in the model."""
        return [frame.name for frame in self._model.frames]

    # ----------------------------------------------------------------- variants
    def with_mass_scale(self, mass_scale: float) -> RobotModel:
        """Return a copy whose link masses and inertias are scaled.

        Used to build a controller's nominal model with a known model error:
        every body's mass and rotational inertia are multiplied by
        ``mass_scale``; the centres of mass and the kinematics are unchanged.

        Args:
            mass_scale: Factor on every mass and inertia, > 0.

        Returns:
            A new :class:`RobotModel` sharing nothing mutable with this one.
        """
        scale = check_positive("mass_scale", mass_scale)
        model = pin.Model(self._model)
        for index in range(len(model.inertias)):
            inertia = model.inertias[index]
            model.inertias[index] = pin.Inertia(
                inertia.mass * scale, inertia.lever.copy(), inertia.inertia * scale
            )
        return RobotModel(
            model,
            self.end_effector_frame,
            self.task_axes,
            urdf_path=self.urdf_path,
            name=f"{self.name} (mass x{scale:g})",
            visual_model=self.visual_model,
            max_task_inertia=self.max_task_inertia,
        )

    def with_task_axes(self, task_axes: TaskAxes | str) -> RobotModel:
        """Return a model of the same robot with other task axes."""
        return RobotModel(
            self._model,
            self.end_effector_frame,
            task_axes,
            urdf_path=self.urdf_path,
            name=self.name,
            visual_model=self.visual_model,
            max_task_inertia=self.max_task_inertia,
        )

    # ------------------------------------------------------------------ compute
    def validate_state(self, q: npt.ArrayLike, v: npt.ArrayLike) -> JointState:
        """Check and convert a joint state.

        Returns:
            ``q`` and ``v`` as float arrays of shape (nq,) and (nv,).

        Raises:
            InvalidShape: On a wrong shape.
            NonFiniteInput: On NaN or Inf.
        """
        return JointState(as_vector("q", q, self.nq), as_vector("v", v, self.nv))

    def compute_task_dynamics(self, q: npt.ArrayLike, v: npt.ArrayLike) -> TaskDynamics:
        """Compute every task-space quantity at ``(q, v)`` in one Pinocchio pass.

        See :meth:`_compute_task_dynamics` (Eq. (9)); this public entry point
        validates its inputs first.

        Args:
            q: Joint configuration, shape (nq,).
            v: Joint velocity, shape (nv,).

        Returns:
            The task dynamics.

        Raises:
            InvalidShape: On a wrong shape.
            NonFiniteInput: On NaN or Inf.
            SingularConfiguration: If J M⁻¹ Jᵀ is numerically singular and
                the singularity cap is off.
        """
        state = self.validate_state(q, v)
        return self._compute_task_dynamics(state.q, state.v)

    def _compute_task_dynamics(self, q: np.ndarray, v: np.ndarray) -> TaskDynamics:
        """Task dynamics at an already validated ``(q, v)``: the control step's path.

        Implements the operational-space model of Eq. (9) in the world frame:
        ``W = (J M⁻¹ Jᵀ)⁻¹`` and ``η = W (J M⁻¹ h − J̇ q̇)`` with ``h`` the
        nonlinear effects, so that ``Jᵀ f = M q̈ + h`` gives
        ``f = W ẍ + η``. The constraint-frame quantities of Eq. (9) follow
        as ``W_c = R W Rᵀ`` and ``η_c = R η``.

        Args:
            q: Joint configuration, shape (nq,), float64, finite.
            v: Joint velocity, shape (nv,), float64, finite.

        Returns:
            The task dynamics.

        Raises:
            SingularConfiguration: If J M⁻¹ Jᵀ is numerically singular and
                the cap is off (``max_task_inertia = inf``).
        """
        model, data, frame_id = self._model, self._data, self.frame_id
        pin.computeAllTerms(model, data, q, v)
        pin.updateFramePlacement(model, data, frame_id)
        rows = self._rows
        jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)[rows]
        drift = pin.getFrameClassicalAcceleration(
            model, data, frame_id, pin.LOCAL_WORLD_ALIGNED
        ).vector[rows]
        mass_matrix = data.M.copy()  # Pinocchio fills the upper triangle only
        mass_matrix[self._lower] = mass_matrix.T[self._lower]
        # M⁻¹ from the sparse Cholesky factor of the M just computed: no second pass.
        pin.cholesky.decompose(model, data)
        mass_inv = pin.cholesky.computeMinv(model, data)
        minv_jt = mass_inv @ jacobian.T
        inverse_inertia = jacobian @ minv_jt
        regularized = False
        if self.max_task_inertia == np.inf:
            inertia = inverse_symmetric(inverse_inertia)
            if inertia is None:
                raise SingularConfiguration(q.tolist(), "J M⁻¹ Jᵀ is not invertible")
        else:
            inertia, regularized = inverse_symmetric_clamped(inverse_inertia, self.max_task_inertia)
        nle = data.nle.copy()
        bias_force = inertia @ (minv_jt.T @ nle - drift)
        placement = data.oMf[frame_id]
        return TaskDynamics(
            q=q.copy(),
            v=v.copy(),
            position=placement.translation.copy(),
            rotation=placement.rotation.copy(),
            velocity=jacobian @ v,
            jacobian=jacobian,
            jacobian_dot_v=drift,
            mass_matrix=mass_matrix,
            nonlinear_effects=nle,
            inertia=inertia,
            bias_force=bias_force,
            mass_matrix_inv_jacobian_t=minv_jt,
            inertia_regularized=regularized,
        )

    def frame_position(self, q: npt.ArrayLike) -> np.ndarray:
        """End-effector frame origin in the world frame, shape (3,) [m]."""
        q_checked = as_vector("q", q, self.nq)
        pin.forwardKinematics(self._model, self._data, q_checked)
        pin.updateFramePlacement(self._model, self._data, self.frame_id)
        return np.array(self._data.oMf[self.frame_id].translation)

    def frame_placement(self, q: npt.ArrayLike) -> pin.SE3:
        """End-effector frame placement in the world frame."""
        q_checked = as_vector("q", q, self.nq)
        pin.forwardKinematics(self._model, self._data, q_checked)
        pin.updateFramePlacement(self._model, self._data, self.frame_id)
        return pin.SE3(self._data.oMf[self.frame_id])

    def neutral_configuration(self) -> np.ndarray:
        """Pinocchio's neutral configuration, shape (nq,)."""
        return np.array(pin.neutral(self._model))

    def __repr__(self) -> str:
        return (
            f"RobotModel(name={self.name!r}, nv={self.nv}, "
            f"end_effector_frame={self.end_effector_frame!r}, task_axes={self.task_axes.value!r})"
        )


__all__ = ["DEFAULT_MAX_TASK_INERTIA", "JointState", "RobotModel"]
