"""Tests of hic.apps.visualization: the MeshCat scene, its server, replay and HTML export.

The scene is checked through the commands MeshCat stores for a browser: the
static HTML embeds each one as base64 msgpack, and they are decoded here.
"""

from __future__ import annotations

import base64
import gc
import ipaddress
import math
import re
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np
import pytest

from hic.apps.visualization import Viewer, ViewerError, export_html, screenshot_html
from hic.exceptions import InvalidInput, InvalidParameter, InvalidShape, MissingDependency
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, ImplicitSurface, Plane, Sphere
from hic.sim.loop import SimulationLog, Tick

umsgpack = pytest.importorskip("umsgpack")
pytest.importorskip("meshcat")

ATOL = 1e-6
FLOAT32_ATOL = 1e-5
ROOT = "/meshcat/hic"
FORCE_SCALE = 0.005


# ------------------------------------------------------------------ helpers
def decode_commands(html: str) -> list[dict]:
    """The MeshCat commands embedded in a static HTML page, in order."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]+)"\)', html)
    return [umsgpack.unpackb(base64.b64decode(blob)) for blob in blobs]


def scene_of(viewer: Viewer) -> list[dict]:
    return decode_commands(viewer.meshcat.static_html())


def objects(commands: list[dict]) -> dict[str, dict]:
    """Path -> the object of its last set_object."""
    return {c["path"]: c["object"] for c in commands if c["type"] == "set_object"}


def transform(commands: list[dict], path: str) -> np.ndarray:
    matrices = [c["matrix"] for c in commands if c["type"] == "set_transform" and c["path"] == path]
    return np.array(matrices[-1], dtype=float).reshape(4, 4).T  # MeshCat sends column-major


def visible(commands: list[dict], path: str) -> bool:
    values = [
        c["value"]
        for c in commands
        if c["type"] == "set_property" and c["path"] == path and c["property"] == "visible"
    ]
    return bool(values[-1])


def geometry_of(obj: dict) -> dict:
    return obj["geometries"][0]


def float_array(packed: dict) -> np.ndarray:
    return np.frombuffer(packed["array"].data, dtype=np.float32)


def listening_addresses(pid: int) -> set[tuple[str, int]]:
    """(IP, port) of the TCP sockets process ``pid`` listens on."""
    try:
        import psutil
    except ImportError:
        return _listening_addresses_from_proc(pid)
    connections = psutil.Process(pid).net_connections(kind="inet")
    return {(c.laddr.ip, c.laddr.port) for c in connections if c.status == psutil.CONN_LISTEN}


def _listening_addresses_from_proc(pid: int) -> set[tuple[str, int]]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        target = str(fd.readlink()) if fd.is_symlink() else ""
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:  # 0A: LISTEN
                address, port = local.split(":")
                raw = bytes.fromhex(address)  # 32-bit words in host (little-endian) order
                ordered = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))
                found.add((str(ipaddress.ip_address(ordered)), int(port, 16)))
    return found


def process_gone(pid: int, timeout: float = 10.0) -> bool:
    """True once ``pid`` no longer runs (bounded polling; zombies count as gone)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        stat = Path(f"/proc/{pid}/stat")
        try:
            state = stat.read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state == "Z":
            return True
        time.sleep(0.05)
    return False


# ----------------------------------------------------------------- fixtures
@pytest.fixture
def offline(planar_robot: RobotModel, paper_plane: Plane) -> Viewer:
    with Viewer(planar_robot, paper_plane, serve=False) as viewer:
        yield viewer


# ------------------------------------------------------------ optional import
def test_importing_hic_does_not_import_meshcat_or_selenium() -> None:
    code = (
        "import sys, hic, hic.apps.visualization; "
        "assert 'meshcat' not in sys.modules, 'meshcat'; "
        "assert 'selenium' not in sys.modules, 'selenium'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_missing_meshcat_raises_missing_dependency(
    monkeypatch: pytest.MonkeyPatch, planar_robot: RobotModel, contact_log: SimulationLog, tmp_path
) -> None:
    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(MissingDependency, match="meshcat"):
        Viewer(planar_robot, serve=False)
    with pytest.raises(MissingDependency, match="meshcat"):
        export_html(planar_robot, None, contact_log, tmp_path / "run.html")


def test_missing_selenium_raises_missing_dependency(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    page = tmp_path / "page.html"
    page.write_text("<html></html>")
    monkeypatch.setitem(sys.modules, "selenium", None)
    with pytest.raises(MissingDependency, match="selenium"):
        screenshot_html(page, tmp_path / "page.png")


# ------------------------------------------------------------------- server
def test_server_listens_on_loopback_only_and_close_stops_it(
    planar_robot: RobotModel, paper_plane: Plane
) -> None:
    viewer = Viewer(planar_robot, paper_plane, verbose=False)
    pid = viewer.server_pid
    assert pid is not None
    try:
        match = re.fullmatch(r"http://127\.0\.0\.1:(\d+)/static/", viewer.url or "")
        assert match, viewer.url
        addresses = listening_addresses(pid)
        assert ("127.0.0.1", int(match.group(1))) in addresses  # the web server
        assert len(addresses) == 2  # web and ZMQ
        assert {ip for ip, _ in addresses} == {"127.0.0.1"}
    finally:
        viewer.close()
    assert process_gone(pid)
    viewer.close()  # idempotent
    with pytest.raises(ViewerError, match="closed"):
        viewer.display(planar_robot.neutral_configuration())


def test_url_is_printed(capsys: pytest.CaptureFixture[str], planar_robot: RobotModel) -> None:
    with Viewer(planar_robot) as viewer:
        assert viewer.url is not None
        assert viewer.url in capsys.readouterr().out


def test_context_manager_stops_the_server(planar_robot: RobotModel) -> None:
    with Viewer(planar_robot, verbose=False) as viewer:
        pid = viewer.server_pid
        assert pid is not None and not process_gone(pid, timeout=0.0)
    assert process_gone(pid)


def test_garbage_collection_stops_the_server(planar_robot: RobotModel) -> None:
    viewer = Viewer(planar_robot, verbose=False)
    pid = viewer.server_pid
    assert pid is not None
    del viewer
    gc.collect()
    assert process_gone(pid)


def test_server_exits_when_its_parent_dies_without_cleanup() -> None:
    code = (
        "import os, hic\n"
        "from hic.apps.visualization import Viewer\n"
        "viewer = Viewer(hic.load_robot('planar_2link'), verbose=False)\n"
        "print(viewer.server_pid, flush=True)\n"
        "os._exit(0)  # no atexit, no finalizer\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert process_gone(int(done.stdout.split()[-1]))


def test_server_that_does_not_start_raises(
    monkeypatch: pytest.MonkeyPatch, planar_robot: RobotModel
) -> None:
    monkeypatch.setattr(
        "hic.apps.visualization._server._SERVER_CODE", "import sys; print('boom'); sys.exit(3)"
    )
    with pytest.raises(ViewerError, match=r"did not start.*boom"):
        Viewer(planar_robot, timeout=10.0)


def test_silent_server_times_out_instead_of_hanging(
    monkeypatch: pytest.MonkeyPatch, planar_robot: RobotModel
) -> None:
    code = "import time\nprint('zmq_url=tcp://127.0.0.1:9')\nprint('web_url=x')\ntime.sleep(60)"
    monkeypatch.setattr("hic.apps.visualization._server._SERVER_CODE", code)
    with pytest.raises(ViewerError, match="no reply"):
        Viewer(planar_robot, timeout=0.5)


# -------------------------------------------------------------------- scene
@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_pose_robot", "panda_robot"])
def test_scene_has_every_visual_of_the_robot(
    robot_fixture: str, request: pytest.FixtureRequest
) -> None:
    robot = request.getfixturevalue(robot_fixture)
    with Viewer(robot, serve=False) as viewer:
        scene = objects(scene_of(viewer))
    names = [geometry.name for geometry in robot.visual_model.geometryObjects]
    for name in names:
        assert f"{ROOT}/robot/visuals/{name}" in scene
    expected = "_meshfile_object" if robot_fixture != "planar_robot" else "Mesh"
    assert {scene[f"{ROOT}/robot/visuals/{name}"]["object"]["type"] for name in names} == {expected}


def test_planar_arm_primitives(offline: Viewer) -> None:
    scene = objects(scene_of(offline))
    types_ = {geometry_of(scene[f"{ROOT}/robot/visuals/{n}"])["type"] for n in ("link1_0", "ee_0")}
    assert types_ == {"CylinderGeometry", "SphereGeometry"}


def test_robot_placement_follows_pinocchio(planar_robot: RobotModel, offline: Viewer) -> None:
    q = np.array([0.3, 1.1])
    offline.display(q)
    commands = scene_of(offline)
    placement = planar_robot.frame_placement(q)
    np.testing.assert_allclose(
        transform(commands, f"{ROOT}/robot/end_effector")[:3, 3], placement.translation, atol=ATOL
    )


def test_robot_without_visuals_draws_its_joints(planar_robot: RobotModel) -> None:
    bare = RobotModel(planar_robot.model, "ee", "xy", name="bare")
    with pytest.warns(UserWarning, match="no visual model"):
        viewer = Viewer(bare, serve=False)
    scene = objects(scene_of(viewer))
    joints = [name for name in planar_robot.model.names[1:]]
    assert all(f"{ROOT}/robot/joints/{name}" in scene for name in joints)


def test_plane_is_a_slab_on_the_environment_side(offline: Viewer, paper_plane: Plane) -> None:
    commands = scene_of(offline)
    box = geometry_of(objects(commands)[f"{ROOT}/surface"])
    assert box["type"] == "BoxGeometry"
    width, height, depth = box["width"], box["height"], box["depth"]
    assert width > height > depth > 0.0 and width > 0.3  # a low wall for a planar task
    pose = transform(commands, f"{ROOT}/surface")
    # The box's z axis is the unit normal, its centre half its depth inside (φ > 0).
    np.testing.assert_allclose(pose[:3, 2], paper_plane.normal(np.zeros(3)), atol=ATOL)
    np.testing.assert_allclose(np.abs(pose[:3, 1]), [0.0, 0.0, 1.0], atol=ATOL)  # height along z
    np.testing.assert_allclose(paper_plane.signed_distance(pose[:3, 3]), depth / 2, atol=ATOL)
    np.testing.assert_allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=ATOL)


def test_sphere_and_cylinder_surfaces(panda_robot: RobotModel) -> None:
    sphere = Sphere((0.5, 0.0, 0.3), 0.15)
    with Viewer(panda_robot, sphere, serve=False) as viewer:
        commands = scene_of(viewer)
    assert geometry_of(objects(commands)[f"{ROOT}/surface"])["radius"] == pytest.approx(0.15)
    np.testing.assert_allclose(transform(commands, f"{ROOT}/surface")[:3, 3], sphere.center)

    cylinder = Cylinder((0.4, 0.0, 0.2), (0.0, 0.0, 2.0), 0.1)
    with Viewer(panda_robot, cylinder, serve=False) as viewer:
        commands = scene_of(viewer)
    geometry = geometry_of(objects(commands)[f"{ROOT}/surface"])
    assert geometry["type"] == "CylinderGeometry" and geometry["height"] >= 1.0
    assert geometry["radiusTop"] == pytest.approx(0.1)
    pose = transform(commands, f"{ROOT}/surface")
    np.testing.assert_allclose(pose[:3, 1], cylinder.axis, atol=ATOL)  # MeshCat's axis is y
    np.testing.assert_allclose(cylinder.phi(pose[:3, 3]), 0.1, atol=ATOL)  # on the axis


def test_implicit_surface_is_sampled_on_phi_zero(ur5_robot: RobotModel) -> None:
    surface = ImplicitSurface(lambda p: p[2] - 0.2 - 0.05 * np.sin(6.0 * p[0]))
    with Viewer(ur5_robot, surface, serve=False) as viewer:
        commands = scene_of(viewer)
    cloud = objects(commands)[f"{ROOT}/surface"]
    assert cloud["object"]["type"] == "Points"
    points = float_array(geometry_of(cloud)["data"]["attributes"]["position"]).reshape(-1, 3)
    assert len(points) > 100
    spacing = 0.2  # well above the grid step: the points lie close to φ = 0
    assert np.max(np.abs([surface.phi(p) for p in points.astype(float)])) < spacing


def test_implicit_surface_without_zero_is_skipped_with_a_warning(
    planar_robot: RobotModel,
) -> None:
    with pytest.warns(UserWarning, match="surface not drawn"):
        viewer = Viewer(planar_robot, ImplicitSurface(lambda p: 1.0), serve=False)
    assert f"{ROOT}/surface" not in objects(scene_of(viewer))


def test_path_line_and_planar_points_at_z_zero(offline: Viewer) -> None:
    offline.show_path([[0.38, -0.03], [0.37, 0.23]])
    line = objects(scene_of(offline))[f"{ROOT}/path"]
    assert line["object"]["type"] == "Line"
    points = float_array(geometry_of(line)["data"]["attributes"]["position"]).reshape(-1, 3)
    np.testing.assert_allclose(points, [[0.38, -0.03, 0.0], [0.37, 0.23, 0.0]], atol=FLOAT32_ATOL)


def test_constraint_frame_axes_follow_the_rows_of_r(offline: Viewer) -> None:
    tangent, normal = np.array([-0.19611614, 0.98058068]), np.array([0.98058068, 0.19611614])
    offline.display([0.3, 1.1], rotation=np.array([tangent, normal]))
    commands = scene_of(offline)
    assert visible(commands, f"{ROOT}/frame")
    expected = {"t1": [*tangent, 0.0], "t2": [0.0, 0.0, 1.0], "n": [*normal, 0.0]}
    for name, axis in expected.items():
        pose = transform(commands, f"{ROOT}/frame/{name}")
        np.testing.assert_allclose(pose[:3, 1], axis, atol=ATOL)  # the cylinder's y axis
        np.testing.assert_allclose(np.linalg.det(pose[:3, :3]), 1.0, atol=ATOL)


def test_force_arrow_length_direction_and_visibility(offline: Viewer) -> None:
    q = [0.3, 1.1]
    offline.display(q, force=[3.0, 4.0], in_contact=False)
    assert not visible(scene_of(offline), f"{ROOT}/force")
    offline.display(q, force=[0.0, 0.0], in_contact=True)
    assert not visible(scene_of(offline), f"{ROOT}/force")
    offline.display(q, force=[30.0, 40.0], in_contact=True)
    commands = scene_of(offline)
    assert visible(commands, f"{ROOT}/force")
    pose = transform(commands, f"{ROOT}/force")
    np.testing.assert_allclose(pose[:3, 1], [0.6, 0.8, 0.0], atol=ATOL)
    np.testing.assert_allclose(
        pose[:3, 3], transform(commands, f"{ROOT}/robot/end_effector")[:3, 3], atol=ATOL
    )
    shaft = transform(commands, f"{ROOT}/force/shaft")
    head = transform(commands, f"{ROOT}/force/head")
    head_height = geometry_of(objects(commands)[f"{ROOT}/force/head"])["height"] * head[1, 1]
    tip = head[1, 3] + head_height / 2
    np.testing.assert_allclose(tip, FORCE_SCALE * 50.0, atol=ATOL)
    np.testing.assert_allclose(shaft[1, 1] + head_height, tip, atol=ATOL)


def test_display_validates_its_inputs(offline: Viewer) -> None:
    with pytest.raises(InvalidShape, match="q"):
        offline.display([0.1, 0.2, 0.3])
    with pytest.raises(InvalidShape, match="force"):
        offline.display([0.1, 0.2], force=[1.0, 2.0, 3.0], in_contact=True)
    with pytest.raises(InvalidShape, match="rotation"):
        offline.display([0.1, 0.2], rotation=np.eye(3))
    with pytest.raises(InvalidShape, match="points"):
        offline.show_path([1.0, 2.0])


def test_constructor_validates_its_inputs(planar_robot: RobotModel) -> None:
    with pytest.raises(InvalidInput, match="robot"):
        Viewer("planar_2link", serve=False)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match="surface"):
        Viewer(planar_robot, "plane", serve=False)  # type: ignore[arg-type]
    with pytest.raises(InvalidParameter, match="force_scale"):
        Viewer(planar_robot, force_scale=-1.0, serve=False)


# ------------------------------------------------------------ live and replay
def test_on_tick_draws_at_most_live_fps_states_per_simulated_second(
    offline: Viewer, contact_log: SimulationLog, monkeypatch: pytest.MonkeyPatch
) -> None:
    drawn: list[float] = []
    display = offline.display
    monkeypatch.setattr(offline, "display", lambda q, **kw: (drawn.append(q), display(q, **kw)))
    period = contact_log.control_period
    for index, tick_time in enumerate(contact_log.time):
        offline.on_tick(fake_tick(contact_log, index, tick_time))
    times = [contact_log.time[np.flatnonzero((contact_log.q == q).all(axis=1))[0]] for q in drawn]
    gaps = np.diff(times)
    assert times[0] == contact_log.time[0]
    assert np.all(gaps >= 1.0 / offline.live_fps - ATOL)
    assert np.all(gaps < 1.0 / offline.live_fps + period + ATOL)
    assert visible(scene_of(offline), f"{ROOT}/force")  # the last tick is in contact
    assert f"{ROOT}/path" in objects(scene_of(offline))  # the trail of x_d


def fake_tick(log: SimulationLog, index: int, tick_time: float) -> Tick:
    """A Tick with the fields the viewer reads, from a log row."""
    state = types.SimpleNamespace(time=tick_time, q=log.q[index], position=log.position[index])
    output = types.SimpleNamespace(
        rotation=log.constraint_rotation[index], in_contact=bool(log.in_contact[index])
    )
    reference = types.SimpleNamespace(position=log.position_desired[index])
    return Tick(index, state, reference, output, log.force[index])  # type: ignore[arg-type]


def test_live_viewer_as_the_on_tick_of_simulate(
    planar_robot: RobotModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    from hic.apps.study import PAPER_SURFACE, StudyConfig
    from hic.control.controller import HybridImpedanceController
    from hic.model.inverse_kinematics import solve_position_ik
    from hic.sim.environment import SpringEnvironment
    from hic.sim.loop import simulate
    from hic.sim.plant import Plant
    from hic.trajectory import LineTrajectory

    config = StudyConfig()
    q0 = solve_position_ik(planar_robot, config.start, config.elbow_guess)
    controller = HybridImpedanceController(
        planar_robot, PAPER_SURFACE, config.gains(), control_period=0.002
    )
    environment = SpringEnvironment(PAPER_SURFACE, config.environment_stiffness)
    plant = Plant(planar_robot, environment, q0, control_period=0.002, substeps=10)
    trajectory = LineTrajectory(config.start, config.end, 0.5, force_normal=20.0)
    with Viewer(planar_robot, PAPER_SURFACE, verbose=False) as viewer:
        drawn: list[np.ndarray] = []
        display = viewer.display
        monkeypatch.setattr(viewer, "display", lambda q, **kw: (drawn.append(q), display(q, **kw)))
        log = simulate(controller, plant, trajectory, 0.1, on_tick=viewer)
        commands = scene_of(viewer)
    # 50 ticks of 2 ms at 30 frames per simulated second: t = 0, 34 and 68 ms.
    np.testing.assert_array_equal(np.array(drawn), log.q[[0, 17, 34]])
    np.testing.assert_allclose(
        transform(commands, f"{ROOT}/robot/end_effector")[:3, 3], log.position[34], atol=1e-9
    )


def test_replay_terminates_and_draws_the_last_state(
    planar_robot: RobotModel, paper_plane: Plane, contact_log: SimulationLog
) -> None:
    with Viewer(planar_robot, paper_plane, verbose=False) as viewer:
        frames = viewer.replay(contact_log, speed=math.inf)
        assert frames == 1 + math.ceil(contact_log.time[-1] * 30)
        assert viewer.replay(contact_log, speed=100.0, fps=10.0) == 6 + 1
        commands = scene_of(viewer)
    np.testing.assert_allclose(
        transform(commands, f"{ROOT}/robot/end_effector")[:3, 3],
        contact_log.position[-1],
        atol=1e-9,
    )
    assert visible(commands, f"{ROOT}/force")
    with pytest.raises(InvalidInput, match="speed"):
        viewer.replay(contact_log, speed=0.0)


# --------------------------------------------------------------------- html
def arrow_shown(clips: dict) -> list[bool]:
    """Per animation frame: is the force arrow drawn? (Out of contact its shaft collapses.)"""
    (scale,) = [t for t in clips[f"{ROOT}/force/shaft"]["tracks"] if t["name"] == ".scale"]
    return [key["value"][1] > 1e-5 for key in scale["keys"]]


def test_export_html_is_self_contained_with_the_animation(
    planar_robot: RobotModel, paper_plane: Plane, contact_log: SimulationLog, tmp_path: Path
) -> None:
    path = export_html(planar_robot, paper_plane, contact_log, tmp_path / "run.html", fps=30)
    html = path.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in html and len(html) < 5_000_000
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.IGNORECASE)
    assert not re.search(r"<link\b", html, re.IGNORECASE)
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html, re.IGNORECASE)
    assert not re.search(r"""(import\s*\(|importScripts\s*\(|url\()\s*["']?https?:""", html)
    commands = decode_commands(html)
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {entry["path"]: entry["clip"] for entry in animation["animations"]}
    frames = 1 + math.ceil(contact_log.time[-1] * 30)
    link = clips[f"{ROOT}/robot/visuals/link2_0"]
    assert link["fps"] == 30
    (position,) = [t for t in link["tracks"] if t["name"] == ".position"]
    assert [key["time"] for key in position["keys"]] == list(range(frames))
    flags = arrow_shown(clips)
    assert not flags[0] and flags[-1]  # the arrow appears with contact
    assert not any(t["name"] == ".visible" for t in clips[f"{ROOT}/force"]["tracks"])


def test_offline_html_matches_the_server_static_html(
    planar_robot: RobotModel, paper_plane: Plane, contact_log: SimulationLog, tmp_path: Path
) -> None:
    uuid = re.compile(r"[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}")

    def comparable(value: object) -> object:
        if isinstance(value, dict):
            return {key: comparable(item) for key, item in value.items()}
        if isinstance(value, list):
            return [comparable(item) for item in value]
        if isinstance(value, umsgpack.Ext):
            return (value.type, value.data)
        return uuid.sub("<uuid>", value) if isinstance(value, str) else value

    with Viewer(planar_robot, paper_plane, verbose=False) as viewer:
        served = viewer.save_html(tmp_path / "served.html", contact_log)
    offline = export_html(planar_robot, paper_plane, contact_log, tmp_path / "offline.html")
    assert comparable(decode_commands(served.read_text())) == comparable(
        decode_commands(offline.read_text())
    )


def synthetic_log(robot: RobotModel, count: int = 12, period: float = 0.05) -> SimulationLog:
    """A hand-made spatial log: the joints sweep, contact (force -z) in the second half."""
    rng = np.random.default_rng(3)
    q0 = robot.neutral_configuration() + 0.3 * rng.standard_normal(robot.nq)
    q = q0 + np.linspace(0.0, 0.4, count)[:, None]
    position = np.array([robot.frame_position(row) for row in q])
    in_contact = np.arange(count) >= count // 2
    force = np.where(in_contact[:, None], [0.0, 0.0, -15.0], 0.0)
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
        force=force,
        force_normal=15.0 * in_contact,
        force_desired=np.full(count, 15.0),
        in_contact=in_contact,
        tau=zeros,
        tau_unsaturated=zeros,
        saturated=np.zeros(count, dtype=bool),
        control_period=period,
    )


@pytest.mark.parametrize("robot_fixture", ["ur5_pose_robot", "panda_robot"])
def test_spatial_run_exports_an_animation_of_every_link(
    robot_fixture: str, request: pytest.FixtureRequest, tmp_path: Path
) -> None:
    robot = request.getfixturevalue(robot_fixture)
    log = synthetic_log(robot)
    table = Plane((0.0, 0.0, -1.0), 0.0)  # the environment is below z = 0
    html = export_html(robot, table, log, tmp_path / "run.html", fps=20).read_text()
    (animation,) = [c for c in decode_commands(html) if c["type"] == "set_animation"]
    clips = {entry["path"]: entry["clip"] for entry in animation["animations"]}
    for geometry in robot.visual_model.geometryObjects:
        clip = clips[f"{ROOT}/robot/visuals/{geometry.name}"]
        assert {track["name"] for track in clip["tracks"]} == {".position", ".quaternion"}
    assert arrow_shown(clips) == log.in_contact.tolist()  # 20 fps = 1/tick
    (normal_axis,) = [t for t in clips[f"{ROOT}/frame/n"]["tracks"] if t["name"] == ".position"]
    np.testing.assert_allclose(normal_axis["keys"][-1]["value"], log.position[-1], atol=ATOL)


def test_replay_after_record_stops_the_animation(
    offline: Viewer, contact_log: SimulationLog
) -> None:
    offline.record(contact_log)
    offline.replay(contact_log, speed=math.inf)
    (animation,) = [c for c in scene_of(offline) if c["type"] == "set_animation"]
    assert animation["animations"] == [] and animation["options"]["play"] is False


def test_display_takes_a_pose_tasks_rotation_as_the_controller_gives_it(ur5_pose_robot):
    viewer = Viewer(ur5_pose_robot, serve=False, verbose=False)
    block = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    viewer.display(np.zeros(6), rotation=block)
    expected = transform(scene_of(viewer), f"{ROOT}/frame/n")
    full = np.zeros((6, 6))
    full[:3, :3] = full[3:, 3:] = block
    viewer.display(np.zeros(6), rotation=np.eye(3))
    viewer.display(np.zeros(6), rotation=full)
    np.testing.assert_allclose(transform(scene_of(viewer), f"{ROOT}/frame/n"), expected)
    with pytest.raises(InvalidShape, match="rotation"):
        viewer.display(np.zeros(6), rotation=np.eye(4))
    viewer.close()
