"""What every log file of hic shares: its header and its atomic write.

A log file (:func:`hic.save_log`'s ``.npz`` or ``.csv``, or the ``.npz`` a
streaming :class:`hic.LogRecorder` assembles, :mod:`hic.logs.stream`)
starts with the same JSON header (:func:`header`: format, layout version,
control period, decimation), stored in an ``.npz`` as the entry
:data:`META_KEY`. Files are written atomically (:func:`atomic_write`): next
to their target, then renamed over it, so a reader never sees half a log
and a failed write leaves any previous file intact.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

FORMAT = "hic.SimulationLog"
"""Name recorded in every file written by :func:`hic.save_log`."""
VERSION = 1
"""Version of the file layout."""
META_KEY = "__hic_log__"
"""Name of the header's entry in an ``.npz`` log."""


def header(control_period: float, record_every: int) -> dict[str, Any]:
    """The start of a file's header: format, version, control period, decimation."""
    meta: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "control_period": float(control_period),
    }
    if record_every != 1:  # absent in the logs of every tick, as before it existed
        meta["record_every"] = int(record_every)
    return meta


def atomic_write(target: Path, write: Callable[[IO[Any]], None], binary: bool) -> None:
    """Write through ``write`` to a temporary file next to ``target``, then rename it.

    The temporary file is created with mode 0o666 minus the umask, as
    ``open`` would, so the log gets the permissions of any new file.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    temporary = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        f: IO[Any]
        if binary:
            f = os.fdopen(handle, "wb")
        else:
            f = os.fdopen(handle, "w", newline="", encoding="utf-8")
        with f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


__all__ = ["FORMAT", "META_KEY", "VERSION", "atomic_write", "header"]
