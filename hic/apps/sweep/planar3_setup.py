"""The task of one planar3 cell: a floor in reach, a 10 cm line on it, and the W_nn it meets.

Every random arm (:mod:`hic.apps.sweep.random_arms`) gets the same task,
scaled to its reach R and inner reach r (the annulus the tip can be in): the
line's middle lies at the radius ``r + CENTRE_FRACTION (R − r)``, at the
path's angle below the horizontal (:data:`PATHS`); the floor is the
horizontal plane through it (material below, n̂ = (0, −1) into it), and the
line runs :data:`LINE_LENGTH` along it, the path's way, :data:`DEPTH` into
the floor. The arm starts at rest :data:`APPROACH_HEIGHT` above the line's
first point (IK from an elbow-bent guess), comes down in
``approach_then`` and slides. The annulus is at least 0.3 m wide for links of
0.1-0.5 m, so the line and the approach stay at least 0.04 m inside it.

:func:`planned_inertia` is the analysis' W_nn: the inertia the floor meets,
``1 / (n̂ᵀ W⁻¹ n̂)``, at :data:`PATH_SAMPLES` points of the line, each a pose
that the null-space posture holds still (:func:`posture_pose`), so the
redundancy is resolved as in the loop, not by the IK's choice.
:func:`table_feasible` says whether the schedule's table has a stable B_fd
over a W_nn range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hic.control.stability import effective_normal_inertia
from hic.control.stability.schedule_table import ForceRowTable
from hic.exceptions import InvalidParameter, InverseKinematicsFailed, WorkspaceError
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.trajectory import LineTrajectory, Trajectory, approach_then

LINE_LENGTH = 0.10
"""Length of the slide along the floor [m]."""
DEPTH = 0.003
"""The desired line lies this far into the floor [m]."""
APPROACH_HEIGHT = 0.03
"""The start pose is this far above the line's first point [m]."""
APPROACH_START = 0.1
"""Time the approach begins [s]."""
APPROACH_DURATION = 0.6
"""Travel time of the approach [s]."""
LINE_START = 1.0
"""Time the slide begins [s] (0.3 s after the approach arrives)."""
LINE_DURATION = 1.5
"""Travel time of the slide [s]."""
CENTRE_FRACTION = 0.55
"""Where in the annulus [r, R] the line's middle lies [1]."""
PATH_SAMPLES = 41
"""Line points at which :func:`planned_inertia` evaluates W_nn."""


@dataclass(frozen=True)
class PathSpec:
    """One path of the sweep.

    Attributes:
        angle_deg: Direction of the line's middle from the base, below the horizontal [deg].
        direction: +1 slides away from the base (+x), −1 towards it.
    """

    angle_deg: float
    direction: int


PATHS = (PathSpec(30.0, 1), PathSpec(55.0, -1))
"""The paths, by index: 0 a shallow floor slid outwards, 1 a deep floor slid inwards."""


@dataclass(frozen=True)
class CellTask:
    """The floor, the line, the trajectory and the start pose of a cell.

    Attributes:
        surface: The floor.
        normal: n̂ into the floor, shape (2,).
        line: The slide at λ_d.
        trajectory: The approach from above, then ``line``.
        start_configuration: The start pose, at rest above the line, shape (3,) [rad].
    """

    surface: Plane
    normal: np.ndarray
    line: LineTrajectory
    trajectory: Trajectory
    start_configuration: np.ndarray


def get_path(index: int) -> PathSpec:
    """The path of ``index``.

    Raises:
        InvalidParameter: Naming ``path`` if there is no such path.
    """
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
        raise InvalidParameter("path", f"an index in 0..{len(PATHS) - 1}", repr(index))
    if not 0 <= index < len(PATHS):
        raise InvalidParameter("path", f"an index in 0..{len(PATHS) - 1}", repr(index))
    return PATHS[int(index)]


def line_points(reach: float, inner_reach: float, path: PathSpec) -> tuple[np.ndarray, np.ndarray]:
    """First and last point of the line, on the floor, shape (2,) each [m]."""
    radius = inner_reach + CENTRE_FRACTION * (reach - inner_reach)
    angle = math.radians(path.angle_deg)
    middle = radius * np.array([math.cos(angle), -math.sin(angle)])
    half = 0.5 * LINE_LENGTH * path.direction * np.array([1.0, 0.0])
    return middle - half, middle + half


def build_task(
    robot: RobotModel, reach: float, inner_reach: float, path: PathSpec, force_desired: float
) -> CellTask:
    """The task of an arm of ``reach`` and ``inner_reach`` [m] on ``path`` at λ_d [N].

    Raises:
        WorkspaceError: If the start pose is out of reach (it is not, for
            the arms of :mod:`hic.apps.sweep.random_arms`).
    """
    first, last = line_points(reach, inner_reach, path)
    floor = Plane.from_point_normal((0.0, float(first[1]), 0.0), (0.0, 1.0, 0.0))
    normal = np.asarray(floor.normal(np.array([*first, 0.0])), dtype=float)[:2]
    start, end = first + DEPTH * normal, last + DEPTH * normal
    line = LineTrajectory(
        start, end, LINE_DURATION, start_time=LINE_START, force_normal=force_desired
    )
    above = first - APPROACH_HEIGHT * normal
    trajectory = approach_then(line, above, APPROACH_DURATION, start_time=APPROACH_START)
    angle = math.atan2(float(above[1]), float(above[0]))
    guess = np.array([angle + 0.9, -1.2, -0.8])  # elbow bent, tip below the base
    try:
        q_start = solve_position_ik(robot, above, guess, restarts=8)
    except InverseKinematicsFailed as err:  # pragma: no cover - the annulus keeps it in reach
        raise WorkspaceError("start pose", f"out of reach: {err}") from err
    return CellTask(floor, normal, line, trajectory, q_start)


def _rest_residual(
    robot: RobotModel, q: np.ndarray, target: np.ndarray, posture: np.ndarray
) -> np.ndarray:
    """(fk(q) − target, zᵀ M (q_0 − q)) with z spanning the null space of J (nv = m + 1)."""
    dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
    jacobian = dynamics.jacobian
    z = np.cross(jacobian[0], jacobian[1])
    z = z / max(float(np.linalg.norm(z)), 1e-300)
    rest = float(z @ dynamics.mass_matrix @ (posture - q))
    return np.concatenate([dynamics.position[: target.size] - target, [rest]])


def posture_pose(
    robot: RobotModel,
    target: np.ndarray,
    posture: np.ndarray,
    q_guess: np.ndarray,
    *,
    tolerance: float = 1e-10,
    max_iterations: int = 50,
) -> np.ndarray:
    """The pose with the tip at ``target`` that the null-space posture holds still.

    The posture's torque gives the null-space acceleration ``N K_q (q_0 − q)``
    (:mod:`hic.control.posture`, ``N = I − M⁻¹ Jᵀ W J``, K_q one value for
    every joint), so it is at rest where ``fk(q) = target`` and
    ``N (q_0 − q) = 0``, that is ``q_0 − q`` in the range of ``M⁻¹ Jᵀ``,
    M-orthogonal to the null space of J: ``zᵀ M (q_0 − q) = 0`` with
    ``J z = 0``. For a 3-joint planar arm that is three equations in q,
    solved by Newton's method (finite-difference Jacobian).

    Args:
        robot: The arm (3 joints, task "xy").
        target: Tip position, shape (2,) [m].
        posture: q_0, shape (3,) [rad].
        q_guess: Start of the iteration, shape (3,) [rad].
        tolerance: On the Newton step [rad].
        max_iterations: Newton steps.

    Raises:
        WorkspaceError: If it does not converge.
    """
    q = np.array(q_guess, dtype=float)
    h = 1e-7
    step_size = math.inf
    for _ in range(max_iterations):
        residual = _rest_residual(robot, q, target, posture)
        jacobian = np.empty((3, 3))
        for j in range(3):
            dq = np.zeros(3)
            dq[j] = h
            jacobian[:, j] = (_rest_residual(robot, q + dq, target, posture) - residual) / h
        try:
            step = -np.linalg.solve(jacobian, residual)
        except np.linalg.LinAlgError:
            break
        step_size = float(np.linalg.norm(step))
        q = q + (step if step_size <= 0.2 else 0.2 / step_size * step)
        if step_size < tolerance:
            return q
    raise WorkspaceError(
        f"line point {np.round(target, 4).tolist()} m",
        f"no pose the posture holds there (last Newton step {step_size:.2g} rad)",
    )


def planned_inertia(robot: RobotModel, task: CellTask, samples: int = PATH_SAMPLES) -> np.ndarray:
    """W_nn [kg] at ``samples`` points of the line, each at its posture pose.

    The points are on the floor (the tip stops there, not ``DEPTH`` inside),
    the posture is the start pose, and each pose warm-starts the next.
    """
    line = task.line
    q = task.start_configuration
    inertias = []
    for time in np.linspace(line.start_time, line.start_time + line.duration, samples):
        point = np.asarray(line.sample(float(time)).position, dtype=float) - DEPTH * task.normal
        q = posture_pose(robot, point, task.start_configuration, q)
        dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
        inertias.append(effective_normal_inertia(dynamics.inertia, task.normal))
    return np.array(inertias)


def table_samples(table: ForceRowTable) -> np.ndarray:
    """The W_nn of each sample of ``table`` [kg]."""
    return np.exp(table.log_inertia_start + table.log_inertia_step * np.arange(table.size))


def stable_samples(table: ForceRowTable) -> np.ndarray:
    """Per sample of ``table``: True where it holds a stable B_fd (not in ``infeasible``)."""
    samples = np.log(table_samples(table))
    bad = np.log(np.array(table.infeasible)) if table.infeasible else np.zeros(0)
    listed = np.array([bool(np.any(np.abs(bad - s) < 1e-9)) for s in samples], dtype=bool)
    return (table.log_low < table.log_high) & ~listed


def bracket(table: ForceRowTable, low: float, high: float) -> slice | None:
    """The samples the schedule interpolates between over [low, high] [kg]; None outside.

    From the last sample at or below ``low`` to the first at or above ``high``.
    """
    first, last = table.inertia_range
    if not (first * (1.0 - 1e-12) <= low <= high <= last * (1.0 + 1e-12)):
        return None
    start, step = table.log_inertia_start, table.log_inertia_step
    below = max(0, math.floor((math.log(low) - start) / step + 1e-9))
    above = min(table.size - 1, math.ceil((math.log(high) - start) / step - 1e-9))
    return slice(below, above + 1)


def table_feasible(table: ForceRowTable, low: float, high: float) -> bool:
    """True if the table has a stable B_fd over the W_nn range [low, high] [kg].

    Precisely: the range lies within the table's, and every sample the
    schedule interpolates between there (:func:`bracket`) holds a stable B_fd.
    """
    samples = bracket(table, low, high)
    return samples is not None and bool(stable_samples(table)[samples].all())


def table_unreached(table: ForceRowTable, low: float, high: float) -> bool:
    """True if ζ_f is not reached (the best ζ is used) at a sample of :func:`bracket`."""
    samples = bracket(table, low, high)
    if samples is None or not table.unreached:
        return False
    logs = np.log(table_samples(table)[samples])
    return any(bool(np.any(np.abs(logs - math.log(w)) < 1e-9)) for w in table.unreached)


def interval_at(table: ForceRowTable, inertia: float) -> tuple[float, float]:
    """The table's stable B_fd interval at W_nn = ``inertia``, interpolated in ln [N s/m].

    Returns ``(nan, nan)`` outside the table; ``(inf, 0)`` where none is stable.
    """
    u = (math.log(inertia) - table.log_inertia_start) / table.log_inertia_step
    if not 0.0 <= u <= table.size - 1:
        return math.nan, math.nan
    i = min(int(u), table.size - 2)
    f = u - i
    low = (1 - f) * table.log_low[i] + f * table.log_low[i + 1]
    high = (1 - f) * table.log_high[i] + f * table.log_high[i + 1]
    return math.exp(low), math.exp(high)


__all__ = [
    "APPROACH_DURATION",
    "APPROACH_HEIGHT",
    "APPROACH_START",
    "CENTRE_FRACTION",
    "DEPTH",
    "LINE_DURATION",
    "LINE_LENGTH",
    "LINE_START",
    "PATHS",
    "PATH_SAMPLES",
    "CellTask",
    "PathSpec",
    "bracket",
    "build_task",
    "get_path",
    "interval_at",
    "line_points",
    "planned_inertia",
    "posture_pose",
    "stable_samples",
    "table_feasible",
    "table_samples",
    "table_unreached",
]
