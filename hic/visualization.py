"""MeshCat viewer of hic runs: live in the browser, replayed, or exported to HTML.

The scene, under the MeshCat path ``/meshcat/hic``, shows the robot (its URDF
visuals, ``RobotModel.visual_model``; joints as spheres without one), the
contact surface (planes as a slab on the environment side φ > 0, spheres,
cylinders 1 m long or more, other surfaces as points sampled on φ = 0), the
desired path, the constraint frame Σ^c of Eq. (5) at the end effector (t̂1
red, t̂2 green, n̂ blue; for planar tasks t̂ red, world z green, n̂ blue), the
desired position as a dot and the measured contact force as an arrow
(``force_scale`` [m/N]), hidden out of contact. Positions are world-frame
[m]; the scene is shifted so that the workspace is at the origin, where the
camera looks.

MeshCat is imported only when a :class:`Viewer` is made (selenium only by
the screenshot helpers), so ``import hic.visualization`` works without them.

Live, during :func:`hic.simulate`; the browser is updated ``live_fps`` times
per simulated second (30 by default), which costs about 0.1 ms per drawn
node and frame::

    with Viewer(robot, surface) as viewer:        # prints viewer.url; open it
        viewer.show_path(points)                  # optional, shape (N, k) [m]
        log = hic.simulate(controller, plant, trajectory, 3.0, on_tick=viewer)
        viewer.record(log)                        # the open tab gets the animation,
        # or: viewer.replay(log, speed=0.5)       # drawn again at half speed

A page opened late receives the current scene. When the server stops (end of
the ``with`` block or of the program) an open tab keeps what it shows.

Self-contained HTML (MeshCat's JavaScript inlined, opens offline, the run as
an animation with play/pause and a time slider in the "Animations" panel);
no server, process or port is used::

    export_html(robot, surface, log, "run.html", fps=30)
    screenshot_html("run.html", "run.png", time_s=2.0)    # headless Chromium

For a command line: ``--meshcat`` makes a ``Viewer(robot, surface)`` before the
run and passes it as ``on_tick`` (then ``record`` and close it, or wait for
the user before closing); ``--html FILE`` calls ``export_html`` on the log.

Server: the live viewer runs MeshCat's ZMQ/web server in a subprocess whose
web server binds ``host`` only (127.0.0.1 by default; MeshCat's own server
binds every interface) and whose ZMQ socket binds 127.0.0.1; MeshCat picks
free ports from 7000 (web) and 6000 (ZMQ). Each request has a timeout, and
no call waits for a browser. The subprocess stops with :meth:`Viewer.close`,
the ``with`` block, garbage collection, interpreter exit, or when this
process dies (it watches its stdin).
"""

from __future__ import annotations

import math
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import types
import warnings
import weakref
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector, check_positive
from hic.exceptions import HicError, InvalidInput, InvalidShape, MissingDependency, ViewerError
from hic.robot import RobotModel
from hic.simulation import SimulationLog, Tick
from hic.surfaces import Cylinder, Plane, Sphere, Surface

CHROMIUM_FLAGS: tuple[str, ...] = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--no-first-run",
)
"""Flags of the headless Chromium of :func:`screenshot_html` (software WebGL)."""

_SURFACE_COLOR = 0x7A9CC6
_PATH_COLOR = 0xE69500
_AXIS_COLORS = (0xE03030, 0x30B030, 0x3050E0)  # t̂1 red, t̂2 green, n̂ blue
_FORCE_COLOR = 0xD02090
_Y = np.array([0.0, 1.0, 0.0])

# MeshCat's server, bound to the web host of argv[1]; ZMQ always on 127.0.0.1.
# MeshCat's own ``app.listen(port)`` binds every interface: the subclass adds
# ``address``. The server exits when its stdin closes (the parent ended).
_SERVER_CODE = """
import functools, os, sys, threading
from meshcat.servers.zmqserver import ZMQWebSocketBridge
web_host, url_host = sys.argv[1], sys.argv[2]
class Bridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        app.listen = functools.partial(app.listen, address=web_host)
        return app
def watch_parent():
    sys.stdin.buffer.read()
    os._exit(0)
threading.Thread(target=watch_parent, daemon=True).start()
bridge = Bridge(host="127.0.0.1")
print("zmq_url=" + bridge.zmq_url)
print("web_url=http://%s:%d/static/" % (url_host, bridge.fileserver_port))
try:
    bridge.run()
except KeyboardInterrupt:
    pass
"""


def _import_meshcat() -> types.ModuleType:
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry
    except ImportError as err:
        raise MissingDependency("meshcat", "viz") from err
    return meshcat


# ----------------------------------------------------------------- windows
class _OfflineWindow:
    """MeshCat's window protocol kept in this process: the scene tree, no server.

    Commands go through the server's own ``handle_zmq`` on a stand-in object,
    so :meth:`get_scene` returns exactly the HTML of MeshCat's ``static_html``.
    """

    web_url: str | None = None

    def __init__(self) -> None:
        import umsgpack
        from meshcat.servers.tree import SceneTree
        from meshcat.servers.zmqserver import ZMQWebSocketBridge

        self._pack = umsgpack.packb
        self._handle = ZMQWebSocketBridge.handle_zmq
        self._replies: list[bytes] = []
        self._closed = False
        self._bridge = types.SimpleNamespace(
            tree=SceneTree(),
            web_url="",
            zmq_socket=types.SimpleNamespace(send=self._replies.append),
            forward_to_websockets=lambda frames: None,
        )

    def send(self, command: Any) -> None:
        data = command.lower()
        self._call([data["type"].encode(), data["path"].encode(), self._pack(data)])

    def get_scene(self) -> str:
        return self._call([b"get_scene"]).decode("utf-8")

    def _call(self, frames: list[bytes]) -> bytes:
        if self._closed:
            raise ViewerError("the viewer is closed")
        self._handle(self._bridge, frames)
        return self._replies.pop()

    def close(self) -> None:
        self._closed = True


def _drain(stream: Any, tail: deque[str], lines: list[queue.Queue[str | None]]) -> None:
    """Read the server's output (stdout and stderr) until it exits; None marks the end."""
    for raw in iter(stream.readline, b""):
        line = raw.decode("utf-8", "replace").rstrip()
        tail.append(line)
        for receiver in lines[:]:
            receiver.put(line)
    for receiver in lines[:]:
        receiver.put(None)


def _stop_server(process: subprocess.Popen[bytes], socket: Any) -> None:
    """Close the ZMQ socket and end the server subprocess (idempotent)."""
    if socket is not None:
        socket.close(linger=0)
    if process.poll() is None:
        if process.stdin is not None:
            process.stdin.close()  # the server's watchdog exits on EOF
        for stop in (process.terminate, process.kill):
            try:
                process.wait(timeout=1.0)
                return
            except subprocess.TimeoutExpired:
                stop()
        process.wait(timeout=5.0)


class _ServerWindow:
    """MeshCat's window protocol over ZMQ to a server subprocess, with timeouts."""

    def __init__(self, host: str, timeout: float) -> None:
        import zmq

        self._zmq = zmq
        env = dict(os.environ)
        meshcat_root = str(Path(sys.modules["meshcat"].__file__ or ".").parent.parent)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [meshcat_root, env.get("PYTHONPATH")]))
        url_host = "127.0.0.1" if host in ("", "0.0.0.0") else host
        url_host = f"[{url_host}]" if ":" in url_host else url_host
        self.process = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER_CODE, host, url_host],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,
        )
        self._finalizer = weakref.finalize(self, _stop_server, self.process, None)
        self._tail: deque[str] = deque(maxlen=30)
        lines: queue.Queue[str | None] = queue.Queue()
        self._lines: list[queue.Queue[str | None]] = [lines]  # emptied once started
        # The thread must not hold ``self``, or the finalizer could never run.
        reader = threading.Thread(
            target=_drain, args=(self.process.stdout, self._tail, self._lines), daemon=True
        )
        reader.start()
        urls: dict[str, str] = {}
        deadline = time.monotonic() + timeout
        while len(urls) < 2:
            try:
                line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                line = None
                self._tail.append(f"(no URL within {timeout:g} s)")
            if line is None:
                self._finalizer()
                raise ViewerError(f"the MeshCat server did not start: {' | '.join(self._tail)}")
            key, _, value = line.partition("=")
            if key in ("zmq_url", "web_url"):
                urls[key] = value
        self._lines.clear()  # the output is only kept in the tail from now on
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        self._socket: Any = zmq.Context.instance().socket(zmq.REQ)
        for option in (zmq.RCVTIMEO, zmq.SNDTIMEO):
            self._socket.setsockopt(option, int(timeout * 1000))
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.connect(self.zmq_url)
        self._finalizer.detach()
        self._finalizer = weakref.finalize(self, _stop_server, self.process, self._socket)
        self._timeout = timeout

    def _request(self, frames: list[bytes]) -> bytes:
        """Send one request and return the reply; stop the server on a timeout."""
        if not self._finalizer.alive:
            raise ViewerError("the viewer is closed")
        deadline = time.monotonic() + self._timeout
        try:
            self._socket.send_multipart(frames)
            while not self._socket.poll(100):  # [ms]; notice a dead server at once
                if self.process.poll() is not None or time.monotonic() > deadline:
                    raise self._zmq.Again()
            return bytes(self._socket.recv())
        except self._zmq.ZMQError as err:
            self._finalizer()
            exit_code = self.process.returncode
            raise ViewerError(
                f"no reply from the MeshCat server within {self._timeout:g} s "
                f"(exit code {exit_code}); it is stopped"
            ) from err

    def send(self, command: Any) -> None:
        import umsgpack

        data = command.lower()
        self._request([data["type"].encode(), data["path"].encode(), umsgpack.packb(data)])

    def get_scene(self) -> str:
        return self._request([b"get_scene"]).decode("utf-8")

    def close(self) -> None:
        self._finalizer()


# ---------------------------------------------------------------- geometry
def _transform(
    rotation: np.ndarray | None = None, translation: npt.ArrayLike = (0, 0, 0)
) -> np.ndarray:
    """Homogeneous transform, shape (4, 4), from a rotation (3, 3) and a translation [m]."""
    matrix = np.eye(4)
    if rotation is not None:
        matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def _rotation_y_to(direction: np.ndarray) -> np.ndarray:
    """The smallest rotation taking the y axis (MeshCat cylinders) to a unit ``direction``."""
    cosine = float(direction @ _Y)
    if cosine < -1.0 + 1e-9:
        return np.diag([1.0, -1.0, -1.0])
    x, y, z = np.cross(_Y, direction)
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + skew + skew @ skew / (1.0 + cosine)


def _embed(vector: np.ndarray) -> np.ndarray:
    """A planar (k = 2) or spatial vector as a 3-vector with z = 0 for planar ones."""
    return vector if vector.shape == (3,) else np.append(vector, 0.0)


def _as_points(name: str, points: npt.ArrayLike) -> np.ndarray:
    """Points of shape (N, 2) or (N, 3) [m] as a finite float array (N, 3), N ≥ 2."""
    try:
        array = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidShape(name, "an array of shape (N, 2) or (N, 3) [m]", repr(points)) from err
    if array.ndim != 2 or array.shape[1] not in (2, 3) or array.shape[0] < 2:
        raise InvalidShape(name, "shape (N, 2) or (N, 3) with N >= 2", f"shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInput(name, "finite values", "NaN or Inf")
    if array.shape[1] == 2:
        array = np.column_stack([array, np.zeros(len(array))])
    return array


def _frame_indices(times: np.ndarray, fps: float) -> np.ndarray:
    """Indices of the ticks nearest to ``t0 + j / fps``, j = 0, 1, ..., ending on the last tick."""
    start, end = float(times[0]), float(times[-1])
    count = math.ceil((end - start) * fps - 1e-9) + 1
    targets = np.minimum(start + np.arange(count) / fps, end)
    after = np.searchsorted(times, targets).clip(0, len(times) - 1)
    before = (after - 1).clip(0)
    closer = np.abs(times[before] - targets) < np.abs(times[after] - targets)
    return np.where(closer, before, after)


def _sample_surface(
    surface: Surface, center: np.ndarray, half: float, count: int = 28
) -> np.ndarray:
    """Points where φ changes sign along the edges of a grid around ``center``, shape (N, 3)."""
    axis = np.linspace(-half, half, count)
    grid = center + np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1)
    values = np.array([surface.phi(point) for point in grid.reshape(-1, 3)]).reshape(grid.shape[:3])
    found = []
    for dim in range(3):
        low = [slice(None)] * 3
        high = [slice(None)] * 3
        low[dim], high[dim] = slice(None, -1), slice(1, None)
        a, b = values[tuple(low)], values[tuple(high)]
        crossing = np.isfinite(a) & np.isfinite(b) & ((a < 0.0) != (b < 0.0))
        weight = (a[crossing] / (a[crossing] - b[crossing]))[:, None]
        found.append(
            grid[tuple(low)][crossing] * (1.0 - weight) + grid[tuple(high)][crossing] * weight
        )
    return np.concatenate(found)


class _Frame:
    """One drawn state: node transforms (rigid), scales and visibility, paths under /hic."""

    def __init__(self) -> None:
        self.transforms: dict[str, np.ndarray] = {}
        self.scales: dict[str, list[float]] = {}
        self.visible: dict[str, bool] = {}


# ------------------------------------------------------------------ viewer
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
        self.force_scale = check_positive("force_scale", force_scale)
        self.frame_length = check_positive("frame_length", frame_length)
        self.live_fps = check_positive("live_fps", live_fps)
        self.realtime = bool(realtime)
        self._k = robot.task_axes.translation_dimension
        self._model = robot.model
        self._data = self._model.createData()
        self._visual = robot.visual_model
        self._visual_data: Any = None if self._visual is None else self._visual.createData()
        self._shown: dict[str, bool] = {}
        self._center, self._radius = np.zeros(3), 0.5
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
            self._build()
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

    # ------------------------------------------------------------------ drawing
    def show_path(self, points: npt.ArrayLike) -> None:
        """Draw the desired path as a line and frame the camera around it and the robot.

        Args:
            points: Path points in the world frame, shape (N, 2) (planar, z = 0)
                or (N, 3) [m].
        """
        self._path = _as_points("points", points)
        self._draw_path(self._path)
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
            rotation: R of Eq. (5), shape (k, k), rows t̂1, t̂2, n̂ (or t̂, n̂)
                in the world frame; None hides the constraint frame.
            force: Measured contact force, world frame, shape (k,) [N]; drawn
                only when ``in_contact`` and non-zero.
            in_contact: σ(λ) of Eq. (11).
            desired: Desired position x_d, shape (k,) [m], drawn as a dot; None hides it.

        Raises:
            InvalidShape: On a wrong shape.
            NonFiniteInput: On NaN or Inf.
        """
        frame = self._compute_frame(q, rotation, force, in_contact, desired)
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
        if self._path is None:
            self._trail.append(_embed(np.asarray(tick.reference.position, dtype=float)))
            if now >= self._trail_next and len(self._trail) > 1:
                self._draw_path(np.array(self._trail))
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
        indices = self._indices(log, self.live_fps if fps is None else fps)
        if self._animated:  # a playing animation would override the frames drawn here
            self._vis.set_animation(self._animation.Animation(), play=False)
            self._animated = False
        self.show_path(log.position_desired)
        wall_start, time_start = time.monotonic(), float(log.time[indices[0]])
        for index in indices:
            if math.isfinite(speed):
                late = (float(log.time[index]) - time_start) / speed
                time.sleep(max(0.0, late - (time.monotonic() - wall_start)))
            self.display(**self._row(log, index))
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
        indices = self._indices(log, fps)
        self.show_path(log.position_desired)
        self.display(**self._row(log, indices[0]))
        animation = self._animation.Animation(default_framerate=fps)
        for number, index in enumerate(indices):
            state = self._compute_frame(**self._row(log, index))
            with animation.at_frame(self._root, number) as target:
                for path, matrix in state.transforms.items():
                    target[path].set_transform(matrix)
                for path, scale in state.scales.items():
                    target[path].set_property("scale", "vector3", scale)
                for path, flag in state.visible.items():
                    target[path].set_property("visible", "boolean", flag)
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
    def _indices(self, log: SimulationLog, fps: float) -> np.ndarray:
        if not isinstance(log, SimulationLog):
            raise InvalidInput("log", "a hic.SimulationLog", type(log).__name__)
        if log.q.ndim != 2 or log.q.shape[1] != self.robot.nq or len(log.time) == 0:
            raise InvalidShape("log.q", f"shape (N, {self.robot.nq}), N >= 1", f"{log.q.shape}")
        return _frame_indices(np.asarray(log.time, dtype=float), check_positive("fps", fps))

    @staticmethod
    def _row(log: SimulationLog, index: int) -> dict[str, Any]:
        return {
            "q": log.q[index],
            "rotation": log.constraint_rotation[index],
            "force": log.force[index],
            "in_contact": bool(log.in_contact[index]),
            "desired": log.position_desired[index],
        }

    def _material(self, color: int, opacity: float = 1.0) -> Any:
        return self._mg.MeshPhongMaterial(color=color, opacity=opacity)

    def _build(self) -> None:
        """Create the robot and the marker objects (once)."""
        mg, root, length = self._mg, self._root, self.frame_length
        if self._visual is not None:
            from pinocchio.visualize import MeshcatVisualizer

            loader = MeshcatVisualizer(self._model, None, self._visual)
            loader.initViewer(viewer=self._vis)
            loader.loadViewerModel(rootNodeName="hic/robot")
            self._geometry_paths = [
                (index, f"robot/visuals/{geometry.name}", np.asarray(geometry.meshScale, float))
                for index, geometry in enumerate(self._visual.geometryObjects)
            ]
        else:
            warnings.warn(
                f"robot {self.robot.name!r} has no visual model: its joints are drawn as spheres",
                stacklevel=3,
            )
            self._geometry_paths = []
            for joint in range(1, self._model.njoints):
                path = f"robot/joints/{self._model.names[joint]}"
                root[path].set_object(mg.Sphere(length / 5), self._material(0x999999))
        root["robot/end_effector"].set_object(mg.Sphere(length / 20), self._material(0x333333))
        for name, color in zip(("t1", "t2", "n"), _AXIS_COLORS, strict=True):
            shaft = root[f"frame/{name}/shaft"]
            shaft.set_object(mg.Cylinder(length, length / 30), self._material(color))
            shaft.set_transform(_transform(None, (0.0, length / 2, 0.0)))
        self._head_length = 0.3 * length
        root["force/shaft"].set_object(mg.Cylinder(1.0, length / 25), self._material(_FORCE_COLOR))
        head = mg.Cylinder(self._head_length, radiusTop=0.0, radiusBottom=length / 10)
        root["force/head"].set_object(head, self._material(_FORCE_COLOR))
        root["desired"].set_object(mg.Sphere(length / 12), self._material(_PATH_COLOR, 0.8))
        # MeshCat's world axes would read as a second constraint frame: hidden.
        self._vis["/Axes"].set_property("visible", False)

    def _compute_frame(
        self,
        q: npt.ArrayLike,
        rotation: npt.ArrayLike | None,
        force: npt.ArrayLike | None,
        in_contact: bool,
        desired: npt.ArrayLike | None,
    ) -> _Frame:
        k, model, data = self._k, self._model, self._data
        frame = _Frame()
        pin.forwardKinematics(model, data, as_vector("q", q, self.robot.nq))
        pin.updateFramePlacement(model, data, self.robot.frame_id)
        end_effector = data.oMf[self.robot.frame_id].translation.copy()
        if self._visual is not None:
            pin.updateGeometryPlacements(model, data, self._visual, self._visual_data)
            for index, path, scale in self._geometry_paths:
                frame.transforms[path] = self._visual_data.oMg[index].homogeneous
                if not np.allclose(scale, 1.0):
                    frame.scales[path] = scale.tolist()
        else:
            for joint in range(1, model.njoints):
                frame.transforms[f"robot/joints/{model.names[joint]}"] = data.oMi[joint].homogeneous
        frame.transforms["robot/end_effector"] = _transform(None, end_effector)
        frame.visible["frame"] = rotation is not None
        if rotation is not None:
            matrix = np.asarray(rotation, dtype=float)
            if matrix.shape != (k, k) or not np.all(np.isfinite(matrix)):
                raise InvalidShape("rotation", f"a finite ({k}, {k}) matrix", f"{matrix.shape}")
            rows = [_embed(row) for row in matrix]
            axes = rows if k == 3 else [rows[0], np.array([0.0, 0.0, 1.0]), rows[1]]
            for name, axis in zip(("t1", "t2", "n"), axes, strict=True):
                unit = axis / max(float(np.linalg.norm(axis)), 1e-12)
                frame.transforms[f"frame/{name}"] = _transform(_rotation_y_to(unit), end_effector)
        vector = None if force is None else _embed(as_vector("force", force, k))
        norm = 0.0 if vector is None else float(np.linalg.norm(vector))
        frame.visible["force"] = shown = bool(in_contact) and norm > 1e-9
        if shown and vector is not None:
            length = self.force_scale * norm
            head = min(self._head_length, length)
            shaft = max(length - head, 1e-6)
            frame.transforms["force"] = _transform(_rotation_y_to(vector / norm), end_effector)
            frame.transforms["force/shaft"] = _transform(None, (0.0, shaft / 2, 0.0))
            frame.scales["force/shaft"] = [1.0, shaft, 1.0]
            frame.transforms["force/head"] = _transform(None, (0.0, shaft + head / 2, 0.0))
            frame.scales["force/head"] = [head / self._head_length] * 3
        frame.visible["desired"] = desired is not None
        if desired is not None:
            frame.transforms["desired"] = _transform(None, _embed(as_vector("desired", desired, k)))
        return frame

    def _draw_path(self, points: np.ndarray) -> None:
        mg = self._mg
        geometry = mg.PointsGeometry(points.T.astype(np.float32))
        self._root["path"].set_object(mg.Line(geometry, mg.LineBasicMaterial(color=_PATH_COLOR)))

    def _layout(self) -> None:
        """Centre the scene on the robot and the path; place the camera and the surface."""
        data = self._data  # at the configuration last drawn
        points = [np.asarray(placement.translation) for placement in data.oMi]
        points.append(np.asarray(data.oMf[self.robot.frame_id].translation))
        if self._path is not None:
            points.extend(self._path)
        cloud = np.array(points)
        low, high = cloud.min(axis=0), cloud.max(axis=0)
        self._center = (low + high) / 2.0
        self._radius = max(0.5 * float(np.linalg.norm(high - low)), 0.2)
        shift = _transform(None, -self._center)
        for node in (self._root, self._vis["/Grid"], self._vis["/Axes"]):
            node.set_transform(shift)
        view = np.array([0.0, -0.35, 1.0]) if self._k == 2 else np.array([1.0, -1.3, 0.8])
        eye = 2.0 * self._radius * view / np.linalg.norm(view)
        # The camera lives in MeshCat's y-up frame: world (x, y, z) is (x, z, -y) there.
        camera = self._vis["/Cameras/default/rotated/<object>"]
        camera.set_property("position", [float(eye[0]), float(eye[2]), float(-eye[1])])
        self._draw_surface()

    def _draw_surface(self) -> None:
        surface, mg, node = self.surface, self._mg, self._root["surface"]
        if surface is None:
            return
        center, size = self._center, 3.0 * self._radius
        material = self._material(_SURFACE_COLOR, 0.55)
        if isinstance(surface, Plane):
            normal = surface.normal(center)
            foot = center - surface.signed_distance(center) * normal
            helper = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) < 0.9 else np.array([1.0, 0, 0])
            first = np.cross(helper, normal)
            first /= np.linalg.norm(first)
            depth = 0.1 * size  # a slab on the environment side, φ > 0
            # For planar tasks the plane is a wall across the x-y plane: keep it low.
            height = 0.25 * size if self._k == 2 else size
            node.set_object(mg.Box([size, height, depth]), material)
            basis = np.column_stack([first, np.cross(normal, first), normal])
            node.set_transform(_transform(basis, foot + normal * depth / 2))
        elif isinstance(surface, Sphere):
            node.set_object(mg.Sphere(surface.radius), material)
            node.set_transform(_transform(None, surface.center))
        elif isinstance(surface, Cylinder):
            length = max(1.0, 2.0 * self._radius)
            along = float((center - surface.point) @ surface.axis)
            node.set_object(mg.Cylinder(length, surface.radius), material)
            middle = surface.point + along * surface.axis
            node.set_transform(_transform(_rotation_y_to(surface.axis), middle))
        else:
            try:
                points = _sample_surface(surface, center, 0.6 * size)
            except (HicError, ArithmeticError, TypeError, ValueError) as err:
                warnings.warn(f"surface not drawn: φ failed ({err})", stacklevel=4)
                return
            if len(points) == 0:
                warnings.warn("surface not drawn: φ = 0 not found near the robot", stacklevel=4)
                return
            colors = np.tile(np.array([[0.48], [0.61], [0.78]], np.float32), len(points))
            cloud = mg.PointsGeometry(points.T.astype(np.float32), color=colors)
            node.set_object(mg.Points(cloud, mg.PointsMaterial(size=size / 150)))
            node.set_transform(np.eye(4))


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
_COUNT_OBJECTS_JS = """
if (typeof viewer === 'undefined' || !viewer.scene) { return -1; }
let count = 0;
viewer.scene.traverse(o => { if (o.isMesh || o.isLine || o.isPoints) { count += 1; } });
return count;
"""
_SEEK_JS = """
const animator = viewer.animator, seconds = arguments[0];
if (animator.actions.length > 0) {
    animator.pause();
    animator.seek(seconds === null ? animator.duration : seconds);
}
if (arguments[1]) { document.querySelectorAll('.dg.main').forEach(g => g.style.display = 'none'); }
viewer.scene_tree.find(['Grid']).set_property('visible', arguments[2]);
viewer.set_dirty();
"""
_NEXT_FRAMES_JS = """
const done = arguments[arguments.length - 1];
requestAnimationFrame(() => requestAnimationFrame(() => done(true)));
"""


def wait_for_scene(driver: Any, timeout: float = 20.0, *, settle: int = 3) -> int:
    """Wait until a MeshCat page has drawn its objects (count stable ``settle`` polls).

    Args:
        driver: A selenium WebDriver showing a MeshCat page.
        timeout: Bound on the wait [s].
        settle: Consecutive polls, 0.2 s apart, with the same object count.

    Returns:
        The number of meshes, lines and point clouds in the scene.

    Raises:
        ViewerError: If the scene does not settle within ``timeout``.
    """
    deadline = time.monotonic() + timeout
    counts: list[int] = []
    while time.monotonic() < deadline:
        counts.append(int(driver.execute_script(_COUNT_OBJECTS_JS)))
        if len(counts) >= settle and counts[-1] > 0 and len(set(counts[-settle:])) == 1:
            driver.execute_async_script(_NEXT_FRAMES_JS)
            return counts[-1]
        time.sleep(0.2)
    raise ViewerError(
        f"the MeshCat page did not finish drawing within {timeout:g} s ({counts[-3:]})"
    )


def start_chromium(
    width: int = 1280,
    height: int = 800,
    *,
    browser: str | None = None,
    driver: str | None = None,
    profile: str | os.PathLike[str] | None = None,
) -> Any:
    """Start headless Chromium through selenium, with software WebGL and no network use.

    The driver is given by path, so Selenium Manager never downloads anything.

    Args:
        width: Page width [pixels].
        height: Page height [pixels].
        browser: Chromium binary; found on ``PATH`` if None.
        driver: chromedriver binary; found on ``PATH`` if None.
        profile: Fresh user-data directory, kept; if None a temporary one,
            removed when the driver object is garbage-collected.

    Returns:
        A ``selenium.webdriver.Chrome``; call ``quit()`` when done.

    Raises:
        MissingDependency: If selenium is not installed.
        ViewerError: If Chromium or chromedriver is missing or does not start.
    """
    try:
        from selenium import webdriver
        from selenium.common.exceptions import WebDriverException
        from selenium.webdriver.chrome.service import Service
    except ImportError as err:
        raise MissingDependency("selenium", "dev") from err
    names = ("chromium", "chromium-browser", "google-chrome", "chrome")
    browser = browser or next(filter(None, map(shutil.which, names)), None)
    driver = driver or shutil.which("chromedriver")
    if browser is None or driver is None:
        raise ViewerError(
            "Chromium and chromedriver are needed (apt install chromium chromium-driver)"
        )
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    temporary = profile is None
    if profile is None:
        profile = tempfile.mkdtemp(prefix="hic-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    options.add_argument(f"--window-size={int(width)},{int(height)}")
    try:
        chromium = webdriver.Chrome(options=options, service=Service(driver))
    except WebDriverException as err:
        if temporary:
            shutil.rmtree(profile, ignore_errors=True)
        raise ViewerError(f"Chromium did not start: {err.msg}") from err
    # The window includes the browser's frame: make the page itself width × height.
    viewport = {"width": int(width), "height": int(height), "deviceScaleFactor": 1, "mobile": False}
    try:
        chromium.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", viewport)
    except WebDriverException as err:
        chromium.quit()
        raise ViewerError(f"Chromium cannot set the page size: {err.msg}") from err
    if temporary:  # removed with the driver object
        weakref.finalize(chromium, shutil.rmtree, profile, ignore_errors=True)
    return chromium


def screenshot_html(
    html_path: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    *,
    time_s: float | None = None,
    width: int = 1280,
    height: int = 800,
    timeout: float = 20.0,
    hide_controls: bool = True,
    show_grid: bool = False,
) -> Path:
    """Render an HTML file of :func:`export_html` to a PNG with headless Chromium.

    Args:
        html_path: The HTML file.
        png_path: Output PNG file.
        time_s: Animation time to show [s] from the first tick; None: the end.
        width: Image width [pixels].
        height: Image height [pixels].
        timeout: Bound on loading and drawing [s].
        hide_controls: Hide MeshCat's control panel.
        show_grid: Show MeshCat's ground grid (software WebGL drops the grid
            lines that pass behind the camera, so it is off by default).

    Returns:
        The PNG path written.

    Raises:
        MissingDependency: If selenium is not installed.
        ViewerError: If Chromium is missing or the page does not draw in time.
    """
    html = Path(html_path).resolve()
    if not html.is_file():
        raise InvalidInput("html_path", "an existing HTML file", str(html_path))
    with tempfile.TemporaryDirectory(prefix="hic-chromium-") as profile:
        browser = start_chromium(width, height, profile=profile)
        try:
            browser.set_page_load_timeout(timeout)
            browser.set_script_timeout(timeout)
            browser.get(html.as_uri())
            wait_for_scene(browser, timeout)
            browser.execute_script(_SEEK_JS, time_s, hide_controls, show_grid)
            browser.execute_async_script(_NEXT_FRAMES_JS)
            png = browser.get_screenshot_as_png()
        finally:
            browser.quit()
    target = Path(png_path)
    target.write_bytes(png)
    return target


__all__ = [
    "CHROMIUM_FLAGS",
    "Viewer",
    "ViewerError",
    "export_html",
    "screenshot_html",
    "start_chromium",
    "wait_for_scene",
]
