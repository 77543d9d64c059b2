"""The ``--meshcat`` live view, the ``--html`` and ``--log`` files and the progress bar of a run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hic.apps.cli.outputs import _html_path, write_atomically
from hic.apps.study import CaseResult
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface
from hic.sim.loop import SimulationLog, Tick, TickCallback
from hic.trajectory import Trajectory

if TYPE_CHECKING:
    from tqdm import tqdm

    from hic.apps.visualization import Viewer


PROGRESS_EVERY = 25
"""The progress bar is updated every this many control ticks."""


class RunViews:
    """The ``--meshcat`` live view and the ``--html`` recordings of a command's runs.

    A context manager: MeshCat is imported only when one of the two flags is
    given, and the live server is closed when the block ends, even on an
    error. For each run, pass ``start(...)`` as ``on_tick`` and hand the
    result to ``finish(...)``. At the end of a live view the last run is
    left in the browser as an animation and, on an interactive terminal,
    the server stays up until Enter is pressed (never on a pipe or in CI).

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        robot: The robot shown.
        surface: The contact surface shown.
        case_count: Number of runs (several runs write ``FILE-<case>.html``).
    """

    def __init__(
        self, args: argparse.Namespace, robot: RobotModel, surface: Surface, case_count: int
    ) -> None:
        self.robot = robot
        self.surface = surface
        self.live = bool(args.meshcat)
        self.html: Path | None = args.html
        self.host: str = args.host
        self.case_count = case_count
        self.viewer: Viewer | None = None
        self.last_log: SimulationLog | None = None
        self.log: Path | None = getattr(args, "log", None)
        self.log_every: int = getattr(args, "log_every", 1)
        self.progress = not getattr(args, "quiet", False) and sys.stderr.isatty()
        self._bar: tqdm | None = None

    def __enter__(self) -> RunViews:
        if self.html is not None and not self.live:
            # Fail before the first run, not after it, when MeshCat is missing.
            from hic.apps.visualization._server import _import_meshcat

            _import_meshcat()
        if self.live:
            from hic.apps.visualization import Viewer

            self.viewer = Viewer(self.robot, self.surface, host=self.host, verbose=False)
            print(f"MeshCat live view: open {self.viewer.url}")
        return self

    def __exit__(self, exc_type: object, *exc_info: object) -> None:
        if self.viewer is None:
            return
        try:
            if exc_type is None and self.last_log is not None:
                # The open tab gets the last run as an animation (play, pause, slider).
                self.viewer.record(self.last_log)
                if sys.stdin.isatty():
                    try:
                        input(f"viewer at {self.viewer.url}; press Enter to stop it ")
                    except (EOFError, KeyboardInterrupt):
                        print()
        finally:
            self.viewer.close()
            self.viewer = None

    def start(self, name: str, trajectory: Trajectory, duration: float) -> TickCallback | None:
        """The ``on_tick`` callback for a run: the live view and the progress bar, or None."""
        callbacks: list[TickCallback] = []
        if self.viewer is not None:
            times = np.linspace(0.0, duration, 200)
            self.viewer.show_path(np.array([trajectory.sample(float(t)).position for t in times]))
            print(f"live: {name}")
            callbacks.append(self.viewer.on_tick)
        if self.progress:
            callbacks.append(self._progress_bar(name, duration))
        if not callbacks:
            return None
        if len(callbacks) == 1:
            return callbacks[0]

        def both(tick: Tick) -> None:
            for callback in callbacks:
                callback(tick)

        return both

    def _progress_bar(self, name: str, duration: float) -> TickCallback:
        """A tqdm bar over simulated time, updated every :data:`PROGRESS_EVERY` ticks."""
        from tqdm import tqdm

        self._bar = tqdm(
            total=round(duration, 6),
            desc=name,
            unit="s",
            file=sys.stderr,
            leave=False,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} s "
            "[{elapsed}<{remaining}]",
        )
        bar = self._bar

        def update(tick: Tick) -> None:
            if tick.index % PROGRESS_EVERY == 0:
                bar.update(tick.state.time - bar.n)

        return update

    def finish(self, result: CaseResult) -> CaseResult:
        """Close the progress bar; write the run's ``--log`` and ``--html`` (atomically)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self.last_log = result.log
        if self.log is not None:
            from hic.logs.io import save_log

            target = _html_path(self.log, result.case.name, self.case_count)
            log = result.log.every(self.log_every)
            write_atomically("--log", target, lambda path: save_log(log, path))
            print(f"wrote {target}")
        if self.html is not None:
            from hic.apps.visualization import export_html

            path = _html_path(self.html, result.case.name, self.case_count)
            log = result.log
            write_atomically(
                "--html", path, lambda target: export_html(self.robot, self.surface, log, target)
            )
            print(f"wrote {path}")
        return result
