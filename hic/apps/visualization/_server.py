"""The MeshCat server subprocess of a live viewer, and its in-process offline twin.

MeshCat's own server binds every interface; the launcher here binds the web
server to the requested host only (127.0.0.1 by default) and the ZMQ socket
to 127.0.0.1, stops when asked, at exit or when the parent dies, and gives
every request a timeout.
"""

from __future__ import annotations

import os
import queue
import subprocess
import sys
import threading
import time
import types
import weakref
from collections import deque
from pathlib import Path
from typing import Any

from hic.exceptions import MissingDependency, ViewerError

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
