"""The viewer's camera frames the robot, the path and the surface at the start of a run.

Checked through the commands MeshCat stores for a browser (decoded from the
static HTML, no browser needed): MeshCat's camera faces the origin of its
scene, so the viewer translates the ``/meshcat`` tree, grid and axes by
−target and sets the camera's offset, in MeshCat's y-up frame, on
``/Cameras/default/rotated/<object>``.
"""

from __future__ import annotations

import base64
import math
import re
import types
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from hic.apps.visualization import Viewer, export_html
from hic.exceptions import InvalidInput, InvalidShape
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.loop import SimulationLog, Tick

umsgpack = pytest.importorskip("umsgpack")
pytest.importorskip("meshcat")

ATOL = 1e-9
HALF_FOV = math.radians(75.0) / 2.0  # MeshCat's default camera, vertical
MESHCAT_DEFAULT_DISTANCE = math.hypot(3.0, 1.0)  # its camera at (3, 1, 0), y-up [m]
CAMERA = "/Cameras/default/rotated/<object>"


# ------------------------------------------------------------------ helpers
def decode_commands(html: str) -> list[dict]:
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]+)"\)', html)
    return [umsgpack.unpackb(base64.b64decode(blob)) for blob in blobs]


def last_transform(commands: list[dict], path: str) -> np.ndarray | None:
    matrices = [c["matrix"] for c in commands if c["type"] == "set_transform" and c["path"] == path]
    return np.array(matrices[-1], dtype=float).reshape(4, 4).T if matrices else None


def camera_of(commands: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(target, camera position), world frame [m], from the commands sent."""
    shift = last_transform(commands, "/meshcat")
    assert shift is not None, "the scene was not moved under the camera"
    np.testing.assert_allclose(shift[:3, :3], np.eye(3))
    for other in ("/Grid", "/Axes"):
        np.testing.assert_allclose(last_transform(commands, other), shift)
    (value,) = [
        c["value"]
        for c in commands
        if c["type"] == "set_property" and c["path"] == CAMERA and c["property"] == "position"
    ][-1:]
    x, y, z = value  # y-up: world (x, y, z) is (x, z, -y) there
    target = -shift[:3, 3]
    return target, target + np.array([x, -z, y])


def frame_points(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """Origins of every frame of the model at ``q``, world frame, shape (F, 3) [m]."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    return np.array([placement.translation for placement in data.oMf])


def assert_in_view(points: np.ndarray, target: np.ndarray, eye: np.ndarray) -> None:
    """Every point within the camera's (vertical) half field of view around its axis."""
    axis = (target - eye) / np.linalg.norm(target - eye)
    rays = points - eye
    angles = np.arccos(np.clip(rays @ axis / np.linalg.norm(rays, axis=1), -1.0, 1.0))
    assert angles.max() < HALF_FOV, f"{np.degrees(angles.max()):.1f} deg off the axis"


def assert_within_bounds(target: np.ndarray, points: np.ndarray) -> None:
    assert np.all(target >= points.min(axis=0) - ATOL), (target, points.min(axis=0))
    assert np.all(target <= points.max(axis=0) + ATOL), (target, points.max(axis=0))


def sweep_log(robot: RobotModel, count: int = 10, period: float = 0.05) -> SimulationLog:
    """A spatial log starting far from the neutral configuration."""
    rng = np.random.default_rng(11)
    q0 = robot.neutral_configuration() + 0.6 * rng.standard_normal(robot.nq)
    q = q0 + np.linspace(0.0, 0.3, count)[:, None]
    position = np.array([robot.frame_position(row) for row in q])
    zeros = np.zeros((count, robot.nv))
    return SimulationLog(
        time=period * np.arange(count),
        q=q,
        v=zeros,
        position=position,
        position_desired=position,
        error_world=np.zeros((count, robot.task_dimension)),
        normal=np.tile([0.0, 0.0, -1.0], (count, 1)),
        constraint_rotation=np.tile(np.diag([1.0, -1.0, -1.0]), (count, 1, 1)),
        force=np.zeros((count, 3)),
        force_normal=np.zeros(count),
        force_desired=np.full(count, 10.0),
        in_contact=np.zeros(count, dtype=bool),
        tau=zeros,
        tau_unsaturated=zeros,
        saturated=np.zeros(count, dtype=bool),
        control_period=period,
    )


def offline(robot: RobotModel, surface=None) -> Viewer:
    return Viewer(robot, surface, serve=False, verbose=False)


# -------------------------------------------------------------------- tests
@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_robot", "panda_robot"])
def test_the_new_scene_frames_the_robot(robot_fixture, request):
    robot = request.getfixturevalue(robot_fixture)
    with offline(robot) as viewer:
        target, eye = camera_of(decode_commands(viewer.meshcat.static_html()))
        np.testing.assert_allclose(viewer.camera_target, target, atol=ATOL)
        np.testing.assert_allclose(viewer.camera_position, eye, atol=ATOL)
    points = frame_points(robot, robot.neutral_configuration())
    assert_within_bounds(target, points)
    assert_in_view(points, target, eye)
    assert np.linalg.norm(eye - target) < MESHCAT_DEFAULT_DISTANCE


def test_the_recording_frames_the_start_of_the_run_the_path_and_the_surface(
    panda_robot, tmp_path: Path
):
    log = sweep_log(panda_robot)
    robot_at_start = frame_points(panda_robot, log.q[0])
    lowest = min(robot_at_start[:, 2].min(), log.position_desired[:, 2].min())
    table = Plane.table(float(lowest) - 0.3)  # 0.3 m under the robot and the path
    html = export_html(panda_robot, table, log, tmp_path / "run.html").read_text()
    target, eye = camera_of(decode_commands(html))
    center = 0.5 * (robot_at_start.min(axis=0) + robot_at_start.max(axis=0))
    table_point = center - table.signed_distance(center) * table.normal(center)
    scene = np.vstack([robot_at_start, log.position_desired, table_point])
    assert_within_bounds(target, scene)
    assert_in_view(scene, target, eye)
    assert np.linalg.norm(eye - target) < MESHCAT_DEFAULT_DISTANCE
    # The table pulls the view down: without it the target is higher.
    with offline(panda_robot) as viewer:
        viewer.display(log.q[0])
        viewer.show_path(log.position_desired)
        assert viewer.camera_target[2] > target[2] + 0.05


def test_a_distant_surface_does_not_zoom_the_camera_out(panda_robot):
    log = sweep_log(panda_robot)
    views = []
    for surface in (None, Plane.table(-50.0)):
        with offline(panda_robot, surface) as viewer:
            viewer.display(log.q[0])
            viewer.show_path(log.position_desired)
            views.append((viewer.camera_target, viewer.camera_position))
    np.testing.assert_allclose(views[0][0], views[1][0], atol=ATOL)
    np.testing.assert_allclose(views[0][1], views[1][1], atol=ATOL)


def test_the_first_live_tick_frames_the_start_configuration(panda_robot):
    log = sweep_log(panda_robot)
    with offline(panda_robot) as viewer:
        before = viewer.camera_target
        state = types.SimpleNamespace(time=0.0, q=log.q[0], position=log.position[0])
        output = types.SimpleNamespace(rotation=np.eye(3), in_contact=False)
        reference = types.SimpleNamespace(position=log.position_desired[0])
        viewer.on_tick(Tick(0, state, reference, output, np.zeros(3)))  # type: ignore[arg-type]
        target, eye = camera_of(decode_commands(viewer.meshcat.static_html()))
    assert np.linalg.norm(target - before) > 0.01
    points = frame_points(panda_robot, log.q[0])
    assert_within_bounds(target, points)
    assert_in_view(points, target, eye)


def test_the_live_server_gets_the_camera(panda_robot):
    table = Plane.table(0.0)
    with Viewer(panda_robot, table, verbose=False) as viewer:
        target, eye = camera_of(decode_commands(viewer.meshcat.static_html()))
        np.testing.assert_allclose(viewer.camera_target, target, atol=ATOL)
    assert_in_view(frame_points(panda_robot, panda_robot.neutral_configuration()), target, eye)


def test_look_at_overrides_the_framing_and_moves_user_drawings_with_the_robot(planar_robot):
    with offline(planar_robot) as viewer:
        viewer.look_at([0.5, 0.2, 0.1], [0.5, -1.0, 1.1])
        commands = decode_commands(viewer.meshcat.static_html())
        with pytest.raises(InvalidInput, match=r"^position"):
            viewer.look_at([0.5, 0.2, 0.1], [0.5, 0.2, 0.1])
        with pytest.raises(InvalidShape, match=r"^target"):
            viewer.look_at([0.5, 0.2], [0.5, -1.0, 1.1])
        np.testing.assert_allclose(viewer.camera_target, [0.5, 0.2, 0.1])
    target, eye = camera_of(commands)
    np.testing.assert_allclose(target, [0.5, 0.2, 0.1], atol=ATOL)
    np.testing.assert_allclose(eye, [0.5, -1.0, 1.1], atol=ATOL)
    # The robot's subtree is not moved on its own: objects drawn through
    # viewer.meshcat (the /meshcat node) keep their place relative to it.
    assert last_transform(commands, "/meshcat/hic") is None


def test_a_panda_recording_is_mostly_meshes(panda_robot, tmp_path: Path):
    """README note: an HTML recording of the Panda is ~15 MB, nearly all of it meshes."""
    period = 1.0 / 30.0
    log = sweep_log(panda_robot, count=141, period=period)  # 4.7 s, one frame per tick
    path = export_html(panda_robot, Plane.table(0.0), log, tmp_path / "panda.html", fps=30)
    html = path.read_text()
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]+)"\)', html)
    by_type: dict[str, int] = {}
    for blob in blobs:
        kind = umsgpack.unpackb(base64.b64decode(blob))["type"]
        by_type[kind] = by_type.get(kind, 0) + len(blob)
    total = path.stat().st_size
    print(
        f"Panda recording, 4.7 s at 30 fps: {total / 1e6:.1f} MB; "
        + ", ".join(f"{kind} {size / 1e6:.2f} MB" for kind, size in sorted(by_type.items()))
    )
    assert by_type["set_object"] > 0.85 * total  # the meshes
    assert by_type["set_animation"] < 0.05 * total  # the run itself
    assert total < 30e6
