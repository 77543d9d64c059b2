"""Saving and loading a :class:`~hic.logs.log.SimulationLog`: ``.npz`` and ``.csv``.

Both formats keep every field, the optional ones (``force_normal_true``,
``force_true``, ``force_held``) when they are not None, the control period,
the decimation of a log of every Nth tick (``record_every``, in the header
only when it is not 1), and each array's shape and dtype, so that
:func:`load_log` returns arrays equal to the saved ones:

- ``.npz`` (NumPy's zip of ``.npy`` arrays, uncompressed, no pickling): the
  arrays as they are, bit for bit. The compact choice for tools; a
  :class:`hic.LogRecorder` streams a long run into the same file
  (:mod:`hic.logs.stream`), and ``load_log(path, mmap=True)`` maps its arrays
  instead of reading them.
- ``.csv``: one row per control tick, one column per scalar, named after the
  field with its index and unit, e.g. ``time [s]``, ``q_0 [rad]``,
  ``force_1 [N]``, ``constraint_rotation_0_1 [1]`` (row 0, column 1 of R).
  Floats are written with Python's ``repr``, the shortest text that reads back
  as the same double, so the round trip is exact (within 1e-15 relative, in
  fact bit for bit); booleans are 0/1. The first line, starting with
  ``#``, holds the control period and the shapes and dtypes as JSON; pandas
  reads the table with ``pandas.read_csv(path, comment="#")``.

The units in the column names are nominal: ``q`` and ``v`` are in rad and
rad/s for revolute joints (m and m/s for prismatic ones); ``error_world``
is [m] for its first k (translational) columns and [rad] for a pose task's
last three.

Writes are atomic (:func:`hic.logs.files.atomic_write`): the file is
written next to its target and then renamed over it, so a reader never sees
half a log and a failed write leaves any previous file intact.
"""

from __future__ import annotations

import csv
import json
import os
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

from hic.exceptions import InvalidInput
from hic.logs.files import FORMAT, META_KEY, VERSION, atomic_write, header
from hic.logs.log import ARRAY_FIELDS, OPTIONAL_FIELDS, SimulationLog, check_record_every
from hic.logs.stream import read_npz_mapped

SUFFIXES = (".npz", ".csv")
"""The file types of :func:`save_log` and :func:`load_log`."""

_OPTIONAL = OPTIONAL_FIELDS
_ARRAY_FIELDS = ARRAY_FIELDS
_UNITS = {
    "time": "s",
    "q": "rad",
    "v": "rad/s",
    "position": "m",
    "position_desired": "m",
    "normal": "1",
    "constraint_rotation": "1",
    "force": "N",
    "force_normal": "N",
    "force_desired": "N",
    "in_contact": "1",
    "tau": "N m",
    "tau_unsaturated": "N m",
    "saturated": "1",
    "force_normal_true": "N",
    "force_true": "N",
    "force_held": "1",
}
_CSV_PREFIX = "# hic-log "


def _suffix(path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path, checked to end in one of :data:`SUFFIXES`."""
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidInput("path", "a file path (str or os.PathLike)", repr(path))
    target = Path(path)
    if target.suffix.lower() not in SUFFIXES:
        raise InvalidInput(
            "path", f"a file name ending in {' or '.join(SUFFIXES)}", repr(str(path))
        )
    return target


def _not_a_log(path: Path, reason: str) -> InvalidInput:
    return InvalidInput("path", "a log written by hic.save_log", f"{str(path)!r}: {reason}")


def _arrays(log: SimulationLog) -> dict[str, np.ndarray]:
    """The log's array fields that are not None, validated to share the tick count."""
    if not isinstance(log, SimulationLog):
        raise InvalidInput("log", "a hic.SimulationLog", type(log).__name__)
    arrays = {}
    for name in _ARRAY_FIELDS:
        value = getattr(log, name)
        if value is None and name in _OPTIONAL:
            continue
        array = np.asarray(value)
        if array.ndim == 0 or array.shape[0] != len(log.time):
            raise InvalidInput(
                f"log.{name}", f"one row per tick ({len(log.time)})", f"shape {array.shape}"
            )
        if array.dtype.kind not in "fbiu":
            raise InvalidInput(f"log.{name}", "real or boolean values", f"dtype {array.dtype}")
        arrays[name] = array
    return arrays


def _column_names(name: str, tail: tuple[int, ...], k: int) -> list[str]:
    """CSV column names of a field whose rows have shape ``tail``: name, index, unit."""
    if not tail:
        return [f"{name} [{_UNITS[name]}]"]
    names = []
    for index in np.ndindex(*tail):
        unit = _UNITS.get(name) or ("m" if index[0] < k else "rad")  # error_world
        names.append(f"{name}_{'_'.join(map(str, index))} [{unit}]")
    return names


def save_log(log: SimulationLog, path: str | os.PathLike[str]) -> Path:
    """Write ``log`` to ``path``, a ``.npz`` or ``.csv`` file (atomically).

    Args:
        log: The log (of :func:`hic.simulate` or a :class:`hic.LogRecorder`).
        path: Output file; its suffix chooses the format. Missing parent
            directories are created.

    Returns:
        The path written.

    Raises:
        InvalidInput: If ``path`` does not end in ``.npz`` or ``.csv``, or
            ``log`` is not a SimulationLog with one row per tick in every field.
        OSError: If the file cannot be written.
    """
    target = _suffix(path)
    arrays = _arrays(log)
    check_record_every("log.record_every", log.record_every)
    meta = {
        **header(log.control_period, log.record_every),
        "ticks": len(log.time),
        "fields": {
            name: {"shape": list(array.shape[1:]), "dtype": array.dtype.str}
            for name, array in arrays.items()
        },
    }
    if target.suffix.lower() == ".npz":
        entries: dict[str, Any] = {META_KEY: np.array(json.dumps(meta)), **arrays}

        def write(f: IO[Any]) -> None:
            np.savez(f, **entries)

        atomic_write(target, write, binary=True)
    else:
        atomic_write(target, lambda f: _write_csv(f, meta, arrays, log), binary=False)
    return target


def _write_csv(
    f: IO[Any], meta: dict[str, object], arrays: dict[str, np.ndarray], log: SimulationLog
) -> None:
    k = np.asarray(log.normal).shape[1]
    f.write(_CSV_PREFIX + json.dumps(meta, separators=(",", ":")) + "\n")
    header, columns = [], []
    for name, array in arrays.items():
        header += _column_names(name, array.shape[1:], k)
        flat = array.reshape(len(array), int(np.prod(array.shape[1:], dtype=int)))
        if flat.dtype.kind == "f":
            columns.append([[repr(float(x)) for x in row] for row in flat])
        else:  # bool, int: exact as integers
            columns.append([[str(int(x)) for x in row] for row in flat])
    writer = csv.writer(f, lineterminator="\n")
    writer.writerow(header)
    for tick in range(len(log.time)):
        writer.writerow([value for column in columns for value in column[tick]])


def load_log(path: str | os.PathLike[str], *, mmap: bool = False) -> SimulationLog:
    """Read a log written by :func:`save_log` (or streamed by a :class:`hic.LogRecorder`).

    Args:
        path: A ``.npz`` or ``.csv`` file of :func:`save_log`.
        mmap: Map the arrays of a ``.npz`` read-only from the file
            (``np.memmap``) instead of reading them into memory: for a long
            run streamed to disk (:mod:`hic.logs.stream`).

    Returns:
        The log, with the arrays (shapes, dtypes, values) that were saved.

    Raises:
        InvalidInput: If ``path`` does not end in ``.npz`` or ``.csv``, the
            file is not a log of :func:`save_log` (another file, or
            damaged), or ``mmap`` is not a bool or is True for a ``.csv``.
        OSError: If the file cannot be read (e.g. it does not exist).
    """
    target = _suffix(path)
    if not isinstance(mmap, bool):
        raise InvalidInput("mmap", "True or False", repr(mmap))
    npz = target.suffix.lower() == ".npz"
    if mmap and not npz:
        raise InvalidInput("mmap", "False for a .csv file (only a .npz can be mapped)", "True")
    try:
        meta, arrays = _read_npz(target, mmap) if npz else _read_csv(target)
        fields: dict[str, np.ndarray | None] = dict.fromkeys(_OPTIONAL)  # None: not in the file
        fields.update(arrays)
        return SimulationLog(
            control_period=float(meta["control_period"]),
            record_every=int(meta.get("record_every", 1)),
            **fields,  # type: ignore[arg-type]
        )
    except InvalidInput:
        raise
    except (KeyError, TypeError, ValueError, IndexError, EOFError, zipfile.BadZipFile) as err:
        # Malformed header entries, a damaged archive, text that is not UTF-8.
        detail = str(err) if len(str(err)) <= 120 else f"{str(err)[:117]}..."
        raise _not_a_log(target, f"damaged or not a log ({type(err).__name__}: {detail})") from err


def _check_meta(path: Path, text: str) -> dict:
    try:
        meta = json.loads(text)
    except ValueError as err:
        raise _not_a_log(path, "its header is not JSON") from err
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise _not_a_log(path, f"no {FORMAT} header")
    if meta.get("version") != VERSION:
        raise _not_a_log(path, f"layout version {meta.get('version')!r}, expected {VERSION}")
    every = meta.get("record_every", 1)
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise _not_a_log(path, f"record_every {every!r} is not an integer >= 1")
    fields = meta.get("fields")
    required = set(_ARRAY_FIELDS) - set(_OPTIONAL)
    if not isinstance(fields, dict) or not required <= set(fields) <= set(_ARRAY_FIELDS):
        raise _not_a_log(path, "its header does not list the fields of a SimulationLog")
    return meta


def _read_npz(path: Path, mmap: bool = False) -> tuple[dict, dict[str, np.ndarray]]:
    with np.load(path, allow_pickle=False) as archive:
        if META_KEY not in archive.files:
            raise _not_a_log(path, f"no {META_KEY} entry")
        meta = _check_meta(path, str(archive[META_KEY]))
        if not mmap:
            arrays = {name: archive[name] for name in meta["fields"]}
    if mmap:
        arrays = read_npz_mapped(path, list(meta["fields"]))
    for name, spec in meta["fields"].items():
        if arrays[name].shape[1:] != tuple(spec["shape"]) or len(arrays[name]) != meta["ticks"]:
            raise _not_a_log(path, f"{name} has shape {arrays[name].shape}")
    return meta, arrays


def _read_csv(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    with path.open(encoding="utf-8", newline="") as f:
        first = f.readline()
        if not first.startswith(_CSV_PREFIX):
            raise _not_a_log(path, f"the first line does not start with {_CSV_PREFIX.strip()!r}")
        meta = _check_meta(path, first[len(_CSV_PREFIX) :])
        reader = csv.reader(f)
        header = next(reader, None)
        rows = list(reader)
    k = meta["fields"]["normal"]["shape"][0] if meta["fields"]["normal"]["shape"] else 0
    expected = []
    for name, spec in meta["fields"].items():
        expected += _column_names(name, tuple(spec["shape"]), k)
    if header != expected:
        raise _not_a_log(path, "its column names do not match its header")
    if len(rows) != meta["ticks"] or any(len(row) != len(expected) for row in rows):
        raise _not_a_log(path, f"expected {meta['ticks']} rows of {len(expected)} values")
    arrays, start = {}, 0
    for name, spec in meta["fields"].items():
        shape = tuple(spec["shape"])
        width = int(np.prod(shape, dtype=int))
        dtype = np.dtype(spec["dtype"])
        if dtype.kind not in "fbiu":
            raise _not_a_log(path, f"{name} has dtype {spec['dtype']!r}")
        parse: Callable[[str], float | int] = float if dtype.kind == "f" else int
        try:
            values = [[parse(x) for x in row[start : start + width]] for row in rows]
        except ValueError as err:
            raise _not_a_log(path, f"column {name}: {err}") from err
        array = np.array(values, dtype=dtype).reshape(len(rows), *shape)
        arrays[name] = array
        start += width
    return meta, arrays


__all__ = ["SUFFIXES", "load_log", "save_log"]
