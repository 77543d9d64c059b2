"""The MeshCat viewer of hic runs: live, replayed, exported to HTML (see the package)."""

from __future__ import annotations

import math
import os
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector, check_positive
from hic.apps.visualization._camera import aim_camera, frame_view
from hic.apps.visualization._playback import build_animation, log_frame_indices, log_state
from hic.apps.visualization._scene import (
    _as_points,
    _embed,
    draw_surface,
)
from hic.apps.visualization._scene_objects import SceneObjects
from hic.apps.visualization._server import _import_meshcat, _OfflineWindow, _ServerWindow
from hic.exceptions import InvalidInput
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface
from hic.sim.loop import SimulationLog, Tick


class Viewer:
    """A MeshCat scene of a robot, its contact surface, Σ^c and the contact force.

    Args:
        robot: The robot; its ``visual_model`` is drawn (joints as spheres if None).
        surface: The contact surface, or None. Planes are drawn as a slab on the
            environment side (φ > 0), cylinders 1 m long or more, other
            surfaces as points sampled on φ = 0.
        serve: Start a MeshCat server for a browser (live view, :meth:`replay`);
            False keeps the scene in this process, for :meth:`save_html` only.
        host: Interface the web server binds [IP address]; ``"0.0.0.0"``
            serves every interface (the ZMQ command socket stays on 127.0.0.1).
        open_browser: Open :attr:`url` in the default browser (without waiting).
        force_scale: Arrow length per contact force [m/N].
        frame_length: Length of the constraint-frame axes [m].
        live_fps: Browser updates per simulated second in :meth:`on_tick` [Hz].
        realtime: Pace :meth:`on_tick` to wall-clock time (slows the run).
        timeout: Bound on the server's start and on each request [s].
        verbose: Print :attr:`url` when the server starts.

    Raises:
        MissingDependency: If meshcat is not installed.
        ViewerError: If the server does not start within ``timeout``.
        InvalidInput: On a wrong argument.
    """

    def __init__(
        self,
        robot: RobotModel,
        surface: Surface | None = None,
        *,
        serve: bool = True,
        host: str = "127.0.0.1",
        open_browser: bool = False,
        force_scale: float = 0.005,
        frame_length: float = 0.1,
        live_fps: float = 30.0,
        realtime: bool = False,
        timeout: float = 20.0,
        verbose: bool = True,
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        if surface is not None and not isinstance(surface, Surface):
            raise InvalidInput("surface", "a hic.Surface or None", type(surface).__name__)
        if not isinstance(host, str):
            raise InvalidInput("host", "an IP address or host name (str)", repr(host))
        self.robot, self.surface = robot, surface
        force_scale = check_positive("force_scale", force_scale)
        self.frame_length = check_positive("frame_length", frame_length)
        self.live_fps = check_positive("live_fps", live_fps)
        self.realtime = bool(realtime)
        self._k = robot.task_axes.translation_dimension
        self._shown: dict[str, bool] = {}
        self._center, self._radius = np.zeros(3), 0.5
        self._camera_target, self._camera_position = np.zeros(3), np.zeros(3)
        self._path: np.ndarray | None = None
        self._animated = False
        self._trail: list[np.ndarray] = []
        self._live_next = self._trail_next = self._live_start = self._wall_start = 0.0
        meshcat = _import_meshcat()
        self._mg = meshcat.geometry
        self._animation = meshcat.animation
        timeout = check_positive("timeout", timeout)
        self._window: _OfflineWindow | _ServerWindow = (
            _ServerWindow(host, timeout) if serve else _OfflineWindow()
        )
        try:
            self._vis = meshcat.Visualizer(window=self._window)
            self._root = self._vis["hic"]
            self._objects = SceneObjects(
                robot, self._vis, self._root, self._mg, force_scale, self.frame_length
            )
            self._objects.build()
            self.display(robot.neutral_configuration())
            self._layout()
        except BaseException:
            self._window.close()
            raise
        if serve and verbose:
            print(f"MeshCat viewer of {robot.name}: {self.url}")
        if serve and open_browser:
            import webbrowser

            threading.Thread(target=webbrowser.open, args=(self.url,), daemon=True).start()

    # --------------------------------------------------------------- properties
    @property
    def url(self) -> str | None:
        """Address of the viewer page, None without a server (``serve=False``)."""
        return self._window.web_url

    @property
    def server_pid(self) -> int | None:
        """Process id of the MeshCat server subprocess, None without a server."""
        return self._window.process.pid if isinstance(self._window, _ServerWindow) else None

    @property
    def force_scale(self) -> float:
        """Arrow length per contact force [m/N]; may be changed."""
        return self._objects.force_scale

    @force_scale.setter
    def force_scale(self, value: float) -> None:
        self._objects.force_scale = value

    @property
    def meshcat(self) -> Any:
        """The ``meshcat.Visualizer`` at the scene root, for custom drawing."""
        return self._vis

    # ---------------------------------------------------------------- lifecycle
    def close(self) -> None:
        """Stop the server subprocess (if any); idempotent."""
        self._window.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def camera_target(self) -> np.ndarray:
        """Point the camera looks at and orbits about, world frame, shape (3,) [m]."""
        return self._camera_target.copy()

    @property
    def camera_position(self) -> np.ndarray:
        """Position of the camera, world frame, shape (3,) [m]."""
        return self._camera_position.copy()

    # ------------------------------------------------------------------ drawing
    def look_at(self, target: npt.ArrayLike, position: npt.ArrayLike) -> None:
        """Place the camera at ``position``, looking at ``target``; the mouse orbits ``target``.

        The viewer frames the robot, the path and the surface itself (when
        made, on :meth:`show_path`, at the first tick of a live run, and in
        :meth:`record` and :meth:`replay`); this overrides it until the next
        of these. Sent live to an open page and kept in :meth:`save_html`.

        MeshCat's camera always faces the origin of its scene, so the drawn
        world is moved instead (``hic.apps.visualization._camera.aim_camera``):
        objects drawn through :attr:`meshcat` in world coordinates stay in
        place relative to the robot.

        Args:
            target: Point looked at, world frame, shape (3,) [m].
            position: Camera position, world frame, shape (3,) [m], not ``target``.

        Raises:
            InvalidShape: If an argument is not a 3-vector.
            NonFiniteInput: On NaN or Inf.
            InvalidInput: If ``position`` equals ``target``.
        """
        center = as_vector("target", target, 3)
        eye = as_vector("position", position, 3)
        offset = eye - center
        if float(np.linalg.norm(offset)) < 1e-9:
            raise InvalidInput("position", "a point other than target", str(eye.tolist()))
        aim_camera(self._vis, center, eye)
        self._camera_target, self._camera_position = center.copy(), eye.copy()

    def show_path(self, points: npt.ArrayLike) -> None:
        """Draw the desired path as a line and frame the camera around it and the robot.

        Args:
            points: Path points in the world frame, shape (N, 2) (planar, z = 0)
                or (N, 3) [m].
        """
        self._path = _as_points("points", points)
        self._objects.draw_path(self._path)
        self._layout()

    def display(
        self,
        q: npt.ArrayLike,
        *,
        rotation: npt.ArrayLike | None = None,
        force: npt.ArrayLike | None = None,
        in_contact: bool = False,
        desired: npt.ArrayLike | None = None,
    ) -> None:
        """Show one state.

        Args:
            q: Joint configuration, shape (nq,).
            rotation: R of Eq. (5), shape (k, k), rows t̂1, t̂2, n̂ (or t̂, n̂),
                or a pose task's (6, 6) ``ControlOutput.rotation``
                in the world frame; None hides the constraint frame.
            force: Measured contact force, world frame, shape (k,) [N]; drawn
                only when ``in_contact`` and non-zero.
            in_contact: σ(λ) of Eq. (11).
            desired: Desired position x_d, shape (k,) [m], drawn as a dot; None hides it.

        Raises:
            InvalidShape: On a wrong shape.
            NonFiniteInput: On NaN or Inf.
        """
        frame = self._objects.compute_frame(q, rotation, force, in_contact, desired)
        for path, matrix in frame.transforms.items():
            scale = frame.scales.get(path)
            self._root[path].set_transform(
                matrix if scale is None else matrix @ np.diag([*scale, 1])
            )
        for path, flag in frame.visible.items():
            if self._shown.get(path) is not flag:
                self._root[path].set_property("visible", flag)
                self._shown[path] = flag

    def on_tick(self, tick: Tick) -> None:
        """Live view: the ``on_tick`` callback of :func:`hic.simulate`.

        Draws at most ``live_fps`` states per simulated second (and waits for
        the wall clock if ``realtime``); until :meth:`show_path` is called the
        desired positions seen so far are drawn as the path.
        """
        now = float(tick.state.time)
        if tick.index == 0:
            self._live_next = self._trail_next = self._live_start = now
            self._wall_start = time.monotonic()
            self._trail = []
        if now < self._live_next - 1e-9:
            return
        self._live_next = now + 1.0 / self.live_fps
        if self.realtime:
            time.sleep(max(0.0, (now - self._live_start) - (time.monotonic() - self._wall_start)))
        k = self._k
        self.display(
            tick.state.q,
            rotation=tick.output.rotation[:k, :k],
            force=tick.force,
            in_contact=tick.output.in_contact,
            desired=tick.reference.position,
        )
        if tick.index == 0:  # frame the run's start, not the neutral configuration
            self._layout()
        if self._path is None:
            self._trail.append(_embed(np.asarray(tick.reference.position, dtype=float)))
            if now >= self._trail_next and len(self._trail) > 1:
                self._objects.draw_path(np.array(self._trail))
                self._trail_next = now + 0.5

    __call__ = on_tick

    def replay(self, log: SimulationLog, *, speed: float = 1.0, fps: float | None = None) -> int:
        """Play a recorded run in the browser; returns after ``duration / speed`` [s].

        Args:
            log: The run.
            speed: Playback speed, > 0; ``math.inf`` draws the frames without waiting.
            fps: Frames per simulated second [Hz]; ``live_fps`` if None.

        Returns:
            The number of frames drawn.

        Raises:
            InvalidInput: If ``speed`` is not > 0 or ``log`` is not a run of this robot.
            ViewerError: If the server stopped.
        """
        if isinstance(speed, bool) or not (isinstance(speed, (int, float)) and speed > 0.0):
            raise InvalidInput("speed", "a number > 0 (math.inf: no waiting)", repr(speed))
        indices = log_frame_indices(log, self.robot.nq, self.live_fps if fps is None else fps)
        if self._animated:  # a playing animation would override the frames drawn here
            self._vis.set_animation(self._animation.Animation(), play=False)
            self._animated = False
        self.display(**log_state(log, indices[0]))
        self.show_path(log.position_desired)  # framed at the first state
        wall_start, time_start = time.monotonic(), float(log.time[indices[0]])
        for index in indices:
            if math.isfinite(speed):
                late = (float(log.time[index]) - time_start) / speed
                time.sleep(max(0.0, late - (time.monotonic() - wall_start)))
            self.display(**log_state(log, index))
        return len(indices)

    def record(self, log: SimulationLog, *, fps: float = 30.0, play: bool = True) -> int:
        """Set a recorded run as the scene's MeshCat animation (time 0 = first tick).

        The desired path is drawn and the first state is shown; the browser
        and :meth:`save_html` get play/pause and a time slider.

        Args:
            log: The run.
            fps: Animation frames per simulated second [Hz].
            play: Start playing when the page opens.

        Returns:
            The number of animation frames.

        Raises:
            InvalidInput: If ``log`` is not a run of this robot or ``fps`` is not > 0.
        """
        indices = log_frame_indices(log, self.robot.nq, fps)
        self.display(**log_state(log, indices[0]))
        self.show_path(log.position_desired)  # framed at the first state
        animation = build_animation(self._animation, self._objects, log, indices, fps)
        # Three.js's boolean track on the arrow's group does not always apply
        # (Panda recordings kept it hidden through contact): in a recording the
        # arrow stays visible and collapses to a point out of contact instead.
        self._root["force"].set_property("visible", True)
        self._shown["force"] = True
        self._vis.set_animation(animation, play=play, repetitions=1)
        self._animated = True
        return len(indices)

    def save_html(
        self, path: str | os.PathLike[str], log: SimulationLog | None = None, *, fps: float = 30.0
    ) -> Path:
        """Write the scene as a self-contained HTML file (no network needed to open it).

        Args:
            path: Output file.
            log: A run to :meth:`record` first; None saves the scene as it is.
            fps: Animation frames per simulated second [Hz].

        Returns:
            The path written.

        Raises:
            InvalidInput: If ``path`` is not a path or ``log`` not a run of this robot.
            OSError: If the file cannot be written.
        """
        if not isinstance(path, (str, os.PathLike)):
            raise InvalidInput("path", "a file path (str or os.PathLike)", repr(path))
        if log is not None:
            self.record(log, fps=fps)
        target = Path(path)
        target.write_text(self._window.get_scene(), encoding="utf-8")
        return target

    # ---------------------------------------------------------------- internals
    def _layout(self) -> None:
        """Frame the camera on the robot (as last drawn), the path and the surface; draw it."""
        objects = self._objects
        self._center, self._radius, eye = frame_view(
            objects.model, objects.data, self._path, self.surface, self._k == 2
        )
        self.look_at(self._center, eye)
        if self.surface is not None:
            node, planar = self._root["surface"], self._k == 2
            draw_surface(node, self._mg, self.surface, self._center, self._radius, planar)


def export_html(
    robot: RobotModel,
    surface: Surface | None,
    log: SimulationLog,
    path: str | os.PathLike[str],
    *,
    fps: float = 30.0,
    force_scale: float = 0.005,
    frame_length: float = 0.1,
) -> Path:
    """Write a run as a self-contained HTML animation, without a server.

    Args:
        robot: The robot of the run.
        surface: Its contact surface, or None.
        log: The run.
        path: Output HTML file.
        fps: Animation frames per simulated second [Hz].
        force_scale: Arrow length per contact force [m/N].
        frame_length: Length of the constraint-frame axes [m].

    Returns:
        The path written.

    Raises:
        MissingDependency: If meshcat is not installed.
    """
    with Viewer(
        robot, surface, serve=False, force_scale=force_scale, frame_length=frame_length
    ) as viewer:
        return viewer.save_html(path, log, fps=fps)


# -------------------------------------------------------------- screenshots
