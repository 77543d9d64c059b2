"""Robot model: a Pinocchio model, an end-effector frame and task axes.

A :class:`RobotModel` is checked when it is built (the model:
:mod:`hic.model.physical_checks`; the task: :mod:`hic.model.task_rank`),
reads a URDF (:mod:`hic.model.urdf_model`) and gives the task-space state.
One call of :meth:`RobotModel.compute_task_dynamics` per control step runs a
single Pinocchio pass (``computeAllTerms``) plus the inverse inertia, and
returns every task-space quantity the laws need as a :class:`TaskDynamics`
(Eq. (9), :mod:`hic.model.operational_space`).

Frames: everything is expressed in the world (reference) frame Σ^0 of the
paper; Jacobians use Pinocchio's ``LOCAL_WORLD_ALIGNED`` convention (velocity
of the frame origin and angular velocity, both in world coordinates).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector, check_positive
from hic.exceptions import FrameNotFound, InvalidInput, InvalidParameter
from hic.model import mjcf_loading, tooling
from hic.model.operational_space import compute_task_dynamics
from hic.model.physical_checks import find_model_problem
from hic.model.task_rank import TASK_COORDINATE_NAMES, TASK_RANK_RTOL, check_task_rank
from hic.model.task_space import TASK_ROWS, TaskAxes, TaskDynamics
from hic.model.urdf_model import read_urdf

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
            used only by :mod:`hic.apps.visualization`; None if unknown; or a
            function that builds it (or returns None), called on the first
            read of :attr:`visual_model`.
        max_task_inertia: Cap on the eigenvalues of W of Eq. (9) [kg, kg m²]
            (the singularity regularisation); ``math.inf`` disables it, and a
            singular pose then raises :class:`~hic.exceptions.SingularConfiguration`.

    The model is checked when the robot is built (see :mod:`hic.model.physical_checks` for the
    policy): fixed base with revolute and prismatic joints, physical masses
    and inertias, effort limits > 0, finite placements, and a joint-space
    inertia M(q) that is positive definite at a generic configuration. The
    task must fit the robot: m <= nv, and the joints must move the end
    effector along every task coordinate (the task Jacobian has rank m at
    generic configurations; the planar arm cannot do ``"xyz"``).

    Raises:
        FrameNotFound: If ``end_effector_frame`` is not in the model.
        InvalidInput: If ``task_axes`` is unknown, has more coordinates than
            the robot has joints, or includes a direction the joints cannot
            move (naming ``task_axes``).
        InvalidParameter: If the model breaks a physical check (naming
            ``model`` and the joint).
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
        visual_model: pin.GeometryModel | Callable[[], pin.GeometryModel | None] | None = None,
        max_task_inertia: float = DEFAULT_MAX_TASK_INERTIA,
    ) -> None:
        if not isinstance(model, pin.Model):
            raise InvalidInput("model", "a pinocchio.Model", type(model).__name__)
        problem = find_model_problem(model)
        if problem is not None:
            raise InvalidParameter("model", problem.expected, f"{problem.got} ({problem.subject})")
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
        if visual_model is not None and not (
            isinstance(visual_model, pin.GeometryModel) or callable(visual_model)
        ):
            raise InvalidInput(
                "visual_model",
                "a pinocchio.GeometryModel, a function building one, or None",
                type(visual_model).__name__,
            )
        self._visual_model = visual_model
        self.max_task_inertia = check_positive("max_task_inertia", max_task_inertia, allow_inf=True)
        self._rows = TASK_ROWS[self.task_axes]
        self._lower = np.tril_indices(model.nv, -1)
        self._check_task_axes()

    def _check_task_axes(self) -> None:
        """Refuse a task that does not fit the robot (:func:`~hic.model.task_rank.check_task_rank`).

        Raises:
            InvalidInput: Naming ``task_axes``.
        """
        check_task_rank(
            self._model,
            self._data,
            self.frame_id,
            self.task_axes,
            self.name,
            self.end_effector_frame,
        )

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
        check_urdf: bool = True,
    ) -> RobotModel:
        """Build a robot model from a URDF file.

        The file is first validated with yourdfpy (unless ``check_urdf`` is
        False), then parsed by Pinocchio, whose model is always checked
        (:func:`hic.model.physical_checks.find_model_problem`).

        Args:
            urdf_path: Path to the URDF file.
            end_effector_frame: Name of the end-effector frame.
            task_axes: Task coordinates (see :class:`TaskAxes`).
            gravity: Gravity in the world frame, shape (3,) [m/s²]; None keeps
                Pinocchio's default (0, 0, -9.81).
            name: Human-readable name; defaults to the URDF robot name.
            check_urdf: Validate the file with yourdfpy first (every URDF a
                user brings). :func:`hic.load_robot` passes False for the
                files hic ships and those of example-robot-data, which the
                test suite validates: yourdfpy imports trimesh and scipy,
                some 0.7 s that ``hic paper`` would otherwise spend on every
                start.

        Returns:
            The robot model.

        Raises:
            RobotDescriptionError: If the file is missing or invalid, or breaks
                a physical check of :mod:`hic.model.physical_checks` (the message names the
                link or joint).
            FrameNotFound: If the frame is not in the model.
            InvalidInput: If the task does not fit the robot (see the class).

        Warns:
            MissingMeshWarning: Naming the visual mesh files that are not
                found; the visual model then lacks them.
        """
        urdf = read_urdf(urdf_path, check_urdf, stacklevel=2)
        return cls(
            urdf.model,
            end_effector_frame,
            task_axes,
            gravity=gravity,
            urdf_path=urdf.path,
            name=name,
            visual_model=urdf.visual_model,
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
        for index in range(len(model.frames)):  # the links' inertias on their frames
            frame = model.frames[index]  # (with_tool removes them by name)
            inertia = frame.inertia
            frame.inertia = pin.Inertia(
                inertia.mass * scale, inertia.lever.copy(), inertia.inertia * scale
            )
            model.frames[index] = frame
        return RobotModel(
            model,
            self.end_effector_frame,
            self.task_axes,
            urdf_path=self.urdf_path,
            name=f"{self.name} (mass x{scale:g})",
            visual_model=self._visual_model,  # still lazy if not built yet
            max_task_inertia=self.max_task_inertia,
        )

    @classmethod
    def from_mjcf(
        cls,
        source: str | Path,
        end_effector_frame: str,
        task_axes: TaskAxes | str = TaskAxes.XYZ,
        *,
        root_body: str | None = None,
        joints: Sequence[str] | None = None,
        mujoco_model: Any = None,
        **options: Any,
    ) -> RobotModel:
        """A robot from an MJCF file or XML, or a whole scene (the ``mujoco`` extra).

        :func:`hic.model.mjcf_loading.model_from_mjcf` (its arguments, what
        it keeps of the MJCF: base placement, armature, effort limits from
        the actuators, MuJoCo's joint order) and ``options`` for the robot
        (``name``, ``gravity``, ``max_task_inertia``).
        """
        model, name = mjcf_loading.model_from_mjcf(
            source,
            end_effector_frame,
            root_body=root_body,
            joints=joints,
            mujoco_model=mujoco_model,
        )
        options.setdefault("name", name)
        return cls(model, end_effector_frame, task_axes, **options)

    with_base = tooling.with_base  # the robot mounted at a placement in the world
    with_tool = tooling.with_tool  # a TCP frame, and the tool's inertia for the hand's

    def with_task_axes(self, task_axes: TaskAxes | str) -> RobotModel:
        """Return a model of the same robot with other task axes."""
        return RobotModel(
            self._model,
            self.end_effector_frame,
            task_axes,
            urdf_path=self.urdf_path,
            name=self.name,
            visual_model=self._visual_model,  # still lazy if not built yet
            max_task_inertia=self.max_task_inertia,
        )

    @property
    def visual_model(self) -> pin.GeometryModel | None:
        """The visual geometry (meshes, primitives), built on first use if given as a function.

        Loading meshes is slow (0.5 s for the Panda) and only a viewer needs
        them, so :func:`hic.load_robot` passes a function for
        example-robot-data arms.
        """
        if callable(self._visual_model) and not isinstance(self._visual_model, pin.GeometryModel):
            built = self._visual_model()
            if built is not None and not isinstance(built, pin.GeometryModel):
                raise InvalidInput(
                    "visual_model",
                    "a function returning a pinocchio.GeometryModel or None",
                    type(built).__name__,
                )
            self._visual_model = built
        return self._visual_model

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

        See :func:`hic.model.operational_space.compute_task_dynamics` (Eq. (9)).

        Args:
            q: Joint configuration, shape (nq,), float64, finite.
            v: Joint velocity, shape (nv,), float64, finite.

        Raises:
            SingularConfiguration: If J M⁻¹ Jᵀ is numerically singular and
                the cap is off (``max_task_inertia = inf``).
        """
        return compute_task_dynamics(
            self._model,
            self._data,
            self.frame_id,
            self._rows,
            self._lower,
            self.max_task_inertia,
            q,
            v,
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


__all__ = [
    "DEFAULT_MAX_TASK_INERTIA",
    "TASK_COORDINATE_NAMES",
    "TASK_RANK_RTOL",
    "JointState",
    "RobotModel",
]
