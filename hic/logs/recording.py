"""Recording a control loop: :class:`LogRecorder`, preallocated arrays.

The recorder writes each step into row i of two arrays allocated once, one
of float64 (each field a range of its columns, read back as views) and one
of bools (the three flags): at the run's length when it is known
(``capacity``, which :func:`hic.simulate` passes), otherwise at
:data:`INITIAL_CAPACITY` rows doubled whenever they fill (amortised O(1) per
step, at most twice the rows in memory). :meth:`LogRecorder.log` returns
views of the rows written, no copy; ``normal`` is a view of the rotation's
row. A step costs its numbers only: 219 bytes per row for the 2-link arm
and 475 for the Panda's pose task (m = 6, nq = 7); ``tracemalloc`` measures
209–219 and 471–474 bytes per tick over whole runs, against 1.6–2.1 kB when each
step was kept as Python objects.

For longer runs, ``every=N`` keeps one step in N, and ``stream_to=PATH``
keeps only :data:`hic.logs.stream.CHUNK_ROWS` rows in memory and writes the
rest to ``PATH`` (an ``.npz`` that :func:`hic.load_log` reads; see
:mod:`hic.logs.stream`).
"""

from __future__ import annotations

import os
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol, runtime_checkable

import numpy as np

from hic._validation import describe
from hic.control.output import ControlOutput
from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput, InvalidParameter
from hic.logs.files import header
from hic.logs.io import load_log
from hic.logs.log import SimulationLog, check_record_every
from hic.logs.stream import CHUNK_ROWS, ColumnFiles

INITIAL_CAPACITY = 1024
"""Rows allocated first when the run's length is not known; doubled when full."""

MAX_INITIAL_CAPACITY = 1 << 20
"""Most rows allocated at once (about 2000 s at 500 Hz, 0.25–0.5 GB); more by doubling.

A run longer than this (past the resource limits on purpose) does not
reserve its whole log before the first tick."""

_SCALARS = ("time", "force_normal", "force_desired", "force_normal_true")
_VECTORS = (
    "q",
    "v",
    "position",
    "position_desired",
    "error_world",
    "constraint_rotation",
    "force",
    "tau",
    "tau_unsaturated",
    "force_true",
)
_FLAGS = ("in_contact", "saturated", "force_held")
_TRUE = ("force_normal_true", "force_true")


@runtime_checkable
class RecordedController(Protocol):
    """What a :class:`LogRecorder` reads of the controller whose steps it records.

    :class:`hic.HybridImpedanceController` has these; the recorder needs
    nothing else of it (and so does not import it).
    """

    @property
    def translation_dimension(self) -> int:
        """k, the translational task coordinates (2 or 3)."""

    @property
    def normal_row(self) -> int:
        """Row of the constraint rotation R that is the surface normal."""

    @property
    def control_period(self) -> float:
        """Control sample period [s]."""


class LogRecorder:
    """Builds a :class:`SimulationLog` from the steps of any control loop.

    :func:`simulate` uses it; in a hand-written loop (or on hardware) call
    :meth:`append` after each ``controller.compute`` and :meth:`log` at the
    end, then use the log with :func:`hic.compute_metrics`, the plots or
    :func:`hic.apps.visualization.export_html`. With ``stream_to``, use it as a
    context manager (or call :meth:`close`) so that the file is written
    even if the loop raises.

    Args:
        controller: The controller whose steps are recorded (for the normal
            row and the control period): a :class:`hic.HybridImpedanceController`,
            or any :class:`RecordedController`.
        every: Keep one step in ``every`` (steps 0, every, 2 every, …);
            the log's ``record_every``.
        capacity: Rows to allocate at once (the steps recorded, i.e. the
            loop's steps / ``every``, rounded up), at most
            :data:`MAX_INITIAL_CAPACITY`; when None, or when it is exceeded,
            the arrays grow by doubling.
        stream_to: Write the log to this ``.npz`` file as the loop goes,
            keeping :data:`~hic.logs.stream.CHUNK_ROWS` rows in memory;
            :meth:`log` then closes the file and returns its arrays
            memory-mapped.

    Raises:
        InvalidInput: ``controller``, ``every``, ``capacity`` or
            ``stream_to``, if one is not what is described above.
    """

    def __init__(
        self,
        controller: RecordedController,
        *,
        every: int = 1,
        capacity: int | None = None,
        stream_to: str | os.PathLike[str] | None = None,
    ) -> None:
        if not isinstance(controller, RecordedController):
            raise InvalidInput(
                "controller", "a hic.HybridImpedanceController", type(controller).__name__
            )
        self._every = check_record_every("every", every)
        if capacity is not None and (
            isinstance(capacity, bool) or not isinstance(capacity, (int, np.integer))
        ):
            raise InvalidInput("capacity", "an integer >= 1 (rows), or None", describe(capacity))
        if capacity is not None and capacity < 1:
            raise InvalidInput("capacity", "an integer >= 1 (rows), or None", describe(capacity))
        self._k = controller.translation_dimension
        self._normal_row = controller.normal_row
        self._period = controller.control_period
        # No finite effort limit (HybridImpedanceController.effort_limit): no saturation
        # was possible, and the log's `saturated` is None rather than a quiet False.
        limit = getattr(controller, "effort_limit", None)
        self._saturation_possible = limit is None or bool(np.isfinite(limit).any())
        self._stream = None if stream_to is None else ColumnFiles(stream_to)
        size = INITIAL_CAPACITY if capacity is None else min(int(capacity), MAX_INITIAL_CAPACITY)
        self._capacity = min(size, CHUNK_ROWS) if self._stream is not None else size
        # Allocated at the first recorded step (their layout needs its sizes).
        self._floats: np.ndarray | None = None
        self._flags: np.ndarray | None = None
        self._layout: dict[str, tuple[int, int, tuple[int, ...]]] = {}
        self._first_vector = 0
        self._no_force = np.zeros(0)
        self._rows = 0  # rows in the arrays
        self._ticks = 0  # steps given to append
        self._true = False  # the true force is recorded (given at the first step)
        self._true_complete = True
        self._closed: Path | None = None
        self._finished = False  # closed or discarded: no more steps

    def __len__(self) -> int:
        """Rows recorded (steps / ``every``, rounded up), those written to disk included."""
        return self._rows + (self._stream.rows if self._stream is not None else 0)

    @property
    def ticks(self) -> int:
        """Steps given to :meth:`append`, recorded or skipped."""
        return self._ticks

    @property
    def capacity(self) -> int:
        """Rows the arrays in memory hold now."""
        return self._capacity

    def append(
        self,
        time: float,
        reference: TaskReference,
        output: ControlOutput,
        force: np.ndarray,
        *,
        q: np.ndarray | None = None,
        v: np.ndarray | None = None,
        position: np.ndarray | None = None,
        force_true: np.ndarray | None = None,
        force_normal_true: float | None = None,
    ) -> None:
        """Record one control step (or skip it, between every Nth).

        Args:
            time: Time of the step [s].
            reference: The reference given to ``compute``.
            output: What ``compute`` returned.
            force: The measured force given to ``compute``, world, shape (k,) [N].
            q: Joint configuration to log; the measured one (``output.dynamics.q``)
                if None (a simulation passes the plant's true state).
            v: Joint velocity to log [rad/s]; the measured one if None.
            position: End-effector position to log, shape (3,) [m]; the
                controller's from the measured q if None.
            force_true: The true contact force, world, shape (k,) or (3,) [N],
                when it is known (a simulation); give it at every step or never.
            force_normal_true: The true λ [N], with ``force_true``.

        Raises:
            InvalidParameter: If the recorder was closed.
        """
        if self._finished:
            raise InvalidParameter(
                "LogRecorder", "an open recorder", "closed by log(), close() or discard()"
            )
        tick = self._ticks
        self._ticks = tick + 1
        if tick % self._every:
            return
        k = self._k
        if q is None or v is None or position is None:
            dynamics = output.dynamics
            q = dynamics.q if q is None else q
            v = dynamics.v if v is None else v
            position = dynamics.position if position is None else position
        vectors = [
            q,
            v,
            position,
            reference.position,
            output.error_world,
            output.rotation[:k, :k].ravel(),
            np.asarray(force, dtype=float)[:k],
            output.tau,
            output.tau_unsaturated,
        ]
        if self._floats is None:
            self._true = force_true is not None
            self._allocate(vectors, force_true)
        true_normal = 0.0
        if self._true:
            if force_true is None:
                self._true_complete = False
                vectors.append(self._no_force)
            else:
                vectors.append(np.asarray(force_true, dtype=float)[:k])
                true_normal = float(force_normal_true or 0.0)
        elif force_true is not None:
            self._true_complete = False
        if self._rows == self._capacity:
            self._make_room()
        i = self._rows
        floats = self._floats
        assert floats is not None
        row = floats[i]
        try:
            np.concatenate(vectors, out=row[self._first_vector :])
        except ValueError:
            self._blame_shape(vectors)
            raise
        row[0] = time
        row[1] = output.force_normal
        row[2] = reference.force_normal
        if self._true:
            row[3] = true_normal
        flags = self._flags
        assert flags is not None
        flags[i, 0] = output.in_contact  # one item at a time: twice as fast as a tuple
        flags[i, 1] = output.saturated
        flags[i, 2] = output.force_held
        self._rows = i + 1

    def _allocate(self, vectors: list[Any], force_true: np.ndarray | None) -> None:
        """One float64 array (a row per step) and one of flags, laid out after the first step.

        Each field is a range of columns of the float array: the scalars
        first, then the vectors flattened (R row by row).
        """
        k = self._k
        names = _SCALARS if force_true is not None else _SCALARS[:-1]
        layout: dict[str, tuple[int, int, tuple[int, ...]]] = {
            name: (j, j + 1, ()) for j, name in enumerate(names)
        }
        values = list(vectors)
        if force_true is not None:
            values.append(np.asarray(force_true, dtype=float)[:k])
        start = self._first_vector = len(names)
        for name, value in zip(_VECTORS, values, strict=False):
            tail = (k, k) if name == "constraint_rotation" else tuple(np.shape(value))
            width = int(np.prod(tail, dtype=int))
            layout[name] = (start, start + width, tail)
            start += width
        self._layout = layout
        self._no_force = np.zeros(k)
        self._floats = np.empty((self._capacity, start))
        self._flags = np.empty((self._capacity, len(_FLAGS)), dtype=bool)

    def _blame_shape(self, vectors: list[Any]) -> None:
        """Raise :class:`InvalidInput` naming the value whose size changed since the first step."""
        for name, value in zip(_VECTORS, vectors, strict=False):
            tail = self._layout[name][2]
            if name != "constraint_rotation" and np.shape(value) != tail:
                raise InvalidInput(
                    name, f"shape {tail}, as at the first step", f"shape {np.shape(value)}"
                )

    def _make_room(self) -> None:
        """Write the chunk out (streaming) or double the arrays."""
        if self._stream is not None:
            self._stream.write(self._chunk())
            self._rows = 0
            return
        self._capacity *= 2
        n = self._rows
        floats, flags = self._floats, self._flags
        assert floats is not None and flags is not None
        self._floats = np.empty((self._capacity, floats.shape[1]))
        self._floats[:n] = floats[:n]
        self._flags = np.empty((self._capacity, flags.shape[1]), dtype=bool)
        self._flags[:n] = flags[:n]

    def _chunk(self) -> dict[str, np.ndarray]:
        """The rows in memory, by field name: views (``normal`` is a view of R's row)."""
        n = self._rows
        floats, flags = self._floats, self._flags
        assert floats is not None and flags is not None
        arrays = {
            name: floats[:n, start] if not tail else floats[:n, start:stop].reshape(n, *tail)
            for name, (start, stop, tail) in self._layout.items()
        }
        arrays.update({name: flags[:n, j] for j, name in enumerate(_FLAGS)})
        arrays["normal"] = arrays["constraint_rotation"][:, self._normal_row, :]
        return arrays

    def log(self) -> SimulationLog:
        """The steps recorded so far, as arrays (one row per recorded step).

        In memory these are views of the recorder's arrays (later steps do
        not change them); with ``stream_to`` the recorder is closed first and
        the arrays are mapped from the file.

        Raises:
            InvalidParameter: If nothing was recorded.
        """
        if self._stream is not None:
            return load_log(self.close(), mmap=True)
        if not self._rows:
            raise InvalidParameter("LogRecorder", "at least one appended step", "none")
        arrays: dict[str, Any] = dict(self._chunk())
        if not self._true_complete:
            arrays.update(dict.fromkeys(_TRUE))
        if not self._saturation_possible:
            arrays["saturated"] = None
        return SimulationLog(control_period=self._period, record_every=self._every, **arrays)

    def close(self) -> Path:
        """Write the streamed log's file (once) and return its path.

        Raises:
            InvalidParameter: If the recorder does not stream (no
                ``stream_to``) or nothing was recorded (the parts are removed).
            OSError: If the file cannot be written.
        """
        if self._closed is not None:
            return self._closed
        stream = self._stream
        if self._finished:
            raise InvalidParameter("LogRecorder.close", "a recorder not discarded", "discarded")
        if stream is None:
            raise InvalidParameter("LogRecorder.close", "a recorder with stream_to", "none")
        self._finished = True
        if not len(self):
            stream.discard()
            raise InvalidParameter("LogRecorder", "at least one appended step", "none")
        if self._rows:
            stream.write(self._chunk())
        self._rows = 0
        self._floats = self._flags = None
        keep = ["normal", *_SCALARS, *_VECTORS, *_FLAGS]
        if not (self._true and self._true_complete):
            keep = [name for name in keep if name not in _TRUE]
        if not self._saturation_possible:
            keep.remove("saturated")
        self._closed = stream.finish(header(self._period, self._every), tuple(keep))
        return self._closed

    def discard(self) -> None:
        """Stop a streaming recorder without writing its file (removes its parts)."""
        if self._stream is not None and self._closed is None:
            self._finished = True
            self._stream.discard()

    def __enter__(self) -> LogRecorder:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._stream is None or self._finished:
            return
        if len(self):
            self.close()
        else:
            self.discard()


__all__ = ["INITIAL_CAPACITY", "MAX_INITIAL_CAPACITY", "LogRecorder", "RecordedController"]
