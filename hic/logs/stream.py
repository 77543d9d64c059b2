"""Streaming a log to disk as the run goes, and reading a saved log memory-mapped.

A :class:`hic.LogRecorder` given ``stream_to=PATH`` (``hic.simulate(...,
log_to=PATH)``) keeps only one chunk of rows in memory
(:data:`CHUNK_ROWS`). Each full chunk is appended, column by column, to raw
files in a hidden directory next to ``PATH`` (``.NAME.parts-…``); closing
the recorder writes ``PATH`` as the same ``.npz`` that :func:`hic.save_log`
writes (the ``.npy`` entries of an uncompressed zip, no pickling, the
header of :mod:`hic.logs.files`), atomically, copying each column in 1 MiB
pieces, then removes the directory.

Why this layout: ``.npz`` is bit-exact and already what :func:`hic.load_log`
reads, with no dependency beyond NumPy; but a zip's entries are written one
after another, so the columns of a run cannot grow inside it side by side,
hence one raw file per column until the end (``.csv`` appended row by row
would also stream, at 2–3 times the size, with every float printed and parsed
again). :func:`hic.simulate` closes the recorder when the run raises, so a
failed run leaves a readable file of the ticks done; a process killed
outright leaves only the directory of raw columns.

Since ``np.savez`` stores its entries uncompressed, every array of such a file
is a contiguous run of bytes; :func:`read_npz_mapped` maps them
(``np.memmap``, read-only) instead of reading them, so a long log streamed
to disk comes back without loading it (``hic.load_log(path, mmap=True)``).
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import struct
import zipfile
from pathlib import Path
from typing import IO, Any

import numpy as np

from hic.exceptions import InvalidInput
from hic.logs.files import META_KEY, atomic_write

CHUNK_ROWS = 4096
"""Rows a streaming recorder holds in memory before writing them out."""

_COPY_BYTES = 1 << 20
_LOCAL_HEADER = struct.Struct("<4s22xHH")  # signature, ..., name length, extra length


class ColumnFiles:
    """Raw column files of a log being streamed, and their assembly into an ``.npz``.

    Args:
        target: The ``.npz`` file the log becomes.

    Raises:
        InvalidInput: ``stream_to``, if ``target`` is not a path ending in ``.npz``.
        OSError: If the directory of parts cannot be created.
    """

    def __init__(self, target: str | os.PathLike[str]) -> None:
        if not isinstance(target, (str, os.PathLike)):
            raise InvalidInput("stream_to", "a file path ending in .npz", repr(target))
        path = Path(target)
        if path.suffix.lower() != ".npz":
            raise InvalidInput("stream_to", "a file name ending in .npz", repr(str(target)))
        path.parent.mkdir(parents=True, exist_ok=True)
        self.target = path
        self.parts = path.with_name(f".{path.name}.parts-{os.getpid()}-{secrets.token_hex(4)}")
        self.parts.mkdir()
        self._files: dict[str, IO[bytes]] = {}
        self._tails: dict[str, tuple[tuple[int, ...], np.dtype]] = {}
        self.rows = 0

    def write(self, columns: dict[str, np.ndarray]) -> None:
        """Append the same number of rows to every column (the first call fixes the set)."""
        rows = {len(value) for value in columns.values()}
        if len(rows) != 1:
            raise ValueError(f"columns of different lengths: {sorted(rows)}")
        for name, value in columns.items():
            if name not in self._files:
                if self.rows:
                    raise ValueError(f"column {name!r} started after row 0")
                self._files[name] = (self.parts / f"{name}.bin").open("wb")
                self._tails[name] = (value.shape[1:], value.dtype)
            self._files[name].write(np.ascontiguousarray(value).tobytes())
        self.rows += rows.pop()

    def finish(self, meta: dict[str, Any], keep: tuple[str, ...]) -> Path:
        """Write the ``.npz`` of the columns in ``keep`` (atomically) and remove the parts.

        Args:
            meta: The :mod:`hic.logs.files` header, without its ``fields`` and ``ticks``.
            keep: The columns to write, in order.

        Returns:
            The file written.
        """
        for f in self._files.values():
            f.close()
        meta = {
            **meta,
            "ticks": self.rows,
            "fields": {
                name: {"shape": list(self._tails[name][0]), "dtype": self._tails[name][1].str}
                for name in keep
            },
        }

        def write(f: IO[Any]) -> None:
            with zipfile.ZipFile(f, "w", zipfile.ZIP_STORED, allowZip64=True) as archive:
                with archive.open(f"{META_KEY}.npy", "w", force_zip64=True) as entry:
                    np.lib.format.write_array(entry, np.array(json.dumps(meta)))
                for name in keep:
                    tail, dtype = self._tails[name]
                    header = {
                        "descr": np.lib.format.dtype_to_descr(dtype),
                        "fortran_order": False,
                        "shape": (self.rows, *tail),
                    }
                    with (
                        archive.open(f"{name}.npy", "w", force_zip64=True) as entry,
                        (self.parts / f"{name}.bin").open("rb") as part,
                    ):
                        np.lib.format.write_array_header_1_0(entry, header)
                        shutil.copyfileobj(part, entry, _COPY_BYTES)

        atomic_write(self.target, write, binary=True)
        self.discard()
        return self.target

    def discard(self) -> None:
        """Close and remove the column files (no log is written)."""
        for f in self._files.values():
            f.close()
        shutil.rmtree(self.parts, ignore_errors=True)


def read_npz_mapped(path: Path, names: list[str]) -> dict[str, np.ndarray]:
    """The arrays ``names`` of an uncompressed ``.npz``, memory-mapped read-only.

    Raises:
        ValueError: If an entry is compressed or not a plain ``.npy`` array.
        KeyError: If an entry is missing.
    """
    with zipfile.ZipFile(path) as archive:
        infos = {info.filename: info for info in archive.infolist()}
    arrays = {}
    with path.open("rb") as f:
        for name in names:
            info = infos[f"{name}.npy"]
            if info.compress_type != zipfile.ZIP_STORED:
                raise ValueError(f"{name} is compressed: it cannot be memory-mapped")
            f.seek(info.header_offset)
            signature, name_length, extra_length = _LOCAL_HEADER.unpack(f.read(_LOCAL_HEADER.size))
            if signature != b"PK\x03\x04":
                raise ValueError(f"{name}: no zip entry at its offset")
            f.seek(name_length + extra_length, os.SEEK_CUR)
            version = np.lib.format.read_magic(f)
            read_header = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, fortran_order, dtype = read_header(f)
            if fortran_order or dtype.hasobject:
                raise ValueError(f"{name} is not a C-ordered array of numbers")
            if int(np.prod(shape)) == 0:
                arrays[name] = np.zeros(shape, dtype=dtype)
            else:
                mapped = np.memmap(f, dtype=dtype, mode="r", offset=f.tell(), shape=shape)
                arrays[name] = np.asarray(mapped)  # a plain read-only view of the map
    return arrays


__all__ = ["CHUNK_ROWS", "ColumnFiles", "read_npz_mapped"]
