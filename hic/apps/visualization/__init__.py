"""MeshCat viewer of hic runs: live in the browser, replayed, or exported to HTML.

The scene, under the MeshCat path ``/meshcat/hic``, shows the robot (its URDF
visuals, ``RobotModel.visual_model``; joints as spheres without one), the
contact surface (planes as a slab on the environment side φ > 0, spheres,
cylinders 1 m long or more, other surfaces as points sampled on φ = 0), the
desired path, the constraint frame Σ^c of Eq. (5) at the end effector (t̂1
red, t̂2 green, n̂ blue; for planar tasks t̂ red, world z green, n̂ blue), the
desired position as a dot and the measured contact force as an arrow
(``force_scale`` [m/N]), hidden out of contact. Positions are world-frame
[m].

The camera frames the scene at the start, instead of MeshCat's default view
from about 3 m off the world origin: it looks at the centre of the bounding
box of the robot (the origins of all its frames, at the first state of a
run), the desired path and the point of the surface nearest to them, from
where that box fits MeshCat's 75° field of view, and the mouse orbits about
that centre. This happens live (when the viewer is made, on ``show_path``
and at the first tick) and in the recordings; ``Viewer.look_at`` overrides
it. As MeshCat's camera always faces the origin of its scene, the
``/meshcat`` tree, grid and axes are translated by −target (what you draw
through ``Viewer.meshcat`` in world coordinates moves with the robot).

MeshCat is imported only when a :class:`Viewer` is made (selenium only by
the screenshot helpers), so ``import hic.apps.visualization`` works without them.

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

from hic.apps.visualization.browser import (
    CHROMIUM_FLAGS,
    screenshot_html,
    start_chromium,
    wait_for_scene,
)
from hic.apps.visualization.viewer import Viewer, export_html
from hic.exceptions import ViewerError

__all__ = [
    "CHROMIUM_FLAGS",
    "Viewer",
    "ViewerError",
    "export_html",
    "screenshot_html",
    "start_chromium",
    "wait_for_scene",
]
