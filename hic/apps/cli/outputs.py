"""The output files of the run commands: checked before the runs, written atomically.

:func:`check_outputs` refuses every bad ``--json``, ``--plot``, ``--html``
and ``--log`` path (and a missing extra) before the first simulation;
:func:`write_atomically` writes through a temporary file and
:func:`os.replace`, so a failed write leaves no half-written file and a
symlink is replaced, not followed; :func:`report_results` prints the metrics
table and writes ``--json`` and ``--plot``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from hic._validation import check_count
from hic.apps.cli.checks import _with_flag_prefix
from hic.apps.cli.host import check_host
from hic.apps.study import CaseResult, format_table
from hic.exceptions import HicError, InvalidInput, MissingDependency, OutputPathError
from hic.logs.io import SUFFIXES as LOG_SUFFIXES

OUTPUT_MIN_FREE_BYTES: Mapping[str, int] = {
    "--json": 1 << 20,
    "--plot": 4 << 20,
    "--html": 16 << 20,
}
"""Free space an output's filesystem must have before the runs start [bytes].

A floor, not a size: the metrics JSON is a few kB, a figure some 100 kB, a
recording about 1 MB for the 2-link arm and a few MB with meshes, plus
:data:`HTML_BYTES_PER_SECOND` per simulated second. A write that fails
anyway is reported naming the flag, and leaves no file.
"""

HTML_BYTES_PER_SECOND = 128 << 10
"""Extra free space asked for per simulated second of an ``--html`` recording [bytes]."""


def _html_path(html: Path, case_name: str, case_count: int) -> Path:
    """The ``--html`` file of one run: ``FILE`` for a single run, ``FILE-<case>.html`` else."""
    if case_count == 1:
        return html
    slug = case_name.replace("/", "-")
    return html.with_name(f"{html.stem}-{slug}{html.suffix or '.html'}")


def _kind_of(path: Path) -> str:
    """What a path that is not a regular file or symlink is, in words."""
    import stat

    mode = path.lstat().st_mode
    for test, name in (
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a named pipe"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def _check_output_path(flag: str, path: Path, free_bytes: int) -> None:
    """Refuse an output path that cannot be written atomically (see :func:`check_outputs`)."""
    expected = "a writable file path"
    if path.is_symlink():
        pass  # replaced by the write, never followed
    elif path.is_dir():
        raise OutputPathError(flag, "a file path, not a directory", f"{str(path)!r}, a directory")
    elif os.path.lexists(path) and not path.is_file():
        raise OutputPathError(
            flag,
            "a regular file or a new path (the output replaces it)",
            f"{str(path)!r}, {_kind_of(path)}",
        )
    # The nearest directory that exists: the missing ones are created at the write.
    ancestor = path.parent
    while not os.path.lexists(ancestor) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputPathError(
            flag,
            f"{expected} (its parent directories are created)",
            f"{str(path)!r}: {str(ancestor)!r} is a file, not a directory",
        )
    try:
        handle, probe = tempfile.mkstemp(dir=ancestor, prefix=".hic-probe-")
        os.close(handle)
        os.unlink(probe)
    except OSError as err:
        raise OutputPathError(
            flag,
            expected,
            f"{str(path)!r}: cannot create a file in {str(ancestor)!r} ({err.strerror or err})",
        ) from err
    free = shutil.disk_usage(ancestor).free
    if free < free_bytes:
        raise OutputPathError(
            flag,
            f"at least {free_bytes / 2**20:.3g} MiB free on the output's filesystem "
            "(hic.apps.cli.OUTPUT_MIN_FREE_BYTES)",
            f"{free / 2**20:.3g} MiB free in {str(ancestor)!r}",
        )


def _check_plot_format(path: Path) -> None:
    """``--plot``'s extension names a format matplotlib writes (matplotlib installed)."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError as err:
        from hic.exceptions import MissingDependency

        raise _with_flag_prefix(MissingDependency("matplotlib", "plot"), "--plot") from err
    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    extension = path.suffix.lstrip(".").lower()
    if extension not in formats:
        raise OutputPathError(
            "--plot",
            f"a file name whose extension is an image format: one of {', '.join(formats)}",
            repr(str(path)),
        )


def _check_meshcat(flag: str) -> None:
    from hic.apps.visualization._server import _import_meshcat

    try:
        _import_meshcat()
    except HicError as err:
        raise _with_flag_prefix(err, flag) from err


def check_outputs(args: argparse.Namespace, case_names: Sequence[str], duration: float) -> None:
    """Check every output of :func:`add_output_arguments`'s flags before the first run.

    Each output path (``--json``, ``--plot``, each ``--html`` file) must not
    be a directory or another output's path; an existing file must be a
    regular file (or a symlink, which the write replaces, never follows);
    its nearest existing ancestor must be a directory where a file can be
    created (missing parents are created at the write) with
    :data:`OUTPUT_MIN_FREE_BYTES` free. ``--plot`` needs matplotlib and an
    image extension, ``--html`` and ``--meshcat`` need meshcat, and
    ``--host`` must be an address of this machine (:func:`check_host`).
    Nothing is created.

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        case_names: Names of the runs (several runs write ``FILE-<case>.html``).
        duration: Simulated time of each run [s] (sizes the recordings).

    Raises:
        OutputPathError: Naming the flag, for a path.
        InvalidInput: ``--log-every``, if not an integer >= 1 or given without ``--log``.
        InvalidParameter: ``--host``.
        MissingDependency: Prefixed with the flag, for a missing extra.
    """
    outputs: list[tuple[str, Path, int]] = []
    if args.json is not None:
        outputs.append(("--json", args.json, OUTPUT_MIN_FREE_BYTES["--json"]))
    if args.plot is not None:
        outputs.append(("--plot", args.plot, OUTPUT_MIN_FREE_BYTES["--plot"]))
    log = getattr(args, "log", None)
    log_every = check_count("--log-every", getattr(args, "log_every", 1))
    if log_every > 1 and log is None:
        raise InvalidInput("--log-every", "--log FILE with it (it thins the saved log)", "no --log")
    if log is not None:
        if log.suffix.lower() not in LOG_SUFFIXES:
            raise OutputPathError(
                "--log", f"a file ending in {' or '.join(LOG_SUFFIXES)}", repr(str(log))
            )
        outputs += [
            ("--log", _html_path(log, name, len(case_names)), OUTPUT_MIN_FREE_BYTES["--json"])
            for name in case_names
        ]
    if args.html is not None:
        size = OUTPUT_MIN_FREE_BYTES["--html"] + int(HTML_BYTES_PER_SECOND * max(duration, 0.0))
        outputs += [
            ("--html", _html_path(args.html, name, len(case_names)), size) for name in case_names
        ]
    seen: dict[str, str] = {}
    for flag, path, free_bytes in outputs:
        key = os.path.normcase(os.path.abspath(path))
        if key in seen:
            raise OutputPathError(
                flag, "a file no other output writes", f"{str(path)!r}, also {seen[key]}'s"
            )
        seen[key] = flag
        _check_output_path(flag, path, free_bytes)
    if args.plot is not None:
        _check_plot_format(args.plot)
    if args.html is not None:
        _check_meshcat("--html")
    if args.meshcat:
        _check_meshcat("--meshcat")
    if getattr(args, "plant", "hic") == "mujoco":
        try:
            import mujoco  # noqa: F401
        except ImportError as err:
            raise _with_flag_prefix(MissingDependency("mujoco", "mujoco"), "--plant") from err
    check_host(args.host)


def _file_mode() -> int:
    """Permissions of a new file under the current umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def write_atomically(flag: str, target: Path, write: Callable[[Path], object]) -> Path:
    """Write ``target`` through a temporary file in its directory, then rename it.

    ``write(temporary)`` writes the content; the temporary file keeps the
    target's extension (matplotlib chooses the format by it). Missing parent
    directories are created. :func:`os.replace` then puts the file in place
    in one step: a symlink at ``target`` is replaced, not followed, and a
    write that fails (a full disk) leaves no file behind.

    Raises:
        OutputPathError: Naming ``flag``, if the file cannot be written.
    """
    temporary: Path | None = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(
            dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}"
        )
        os.close(handle)
        temporary = Path(name)
        write(temporary)
        os.chmod(temporary, _file_mode())
        os.replace(temporary, target)
        temporary = None
    except OSError as err:
        raise OutputPathError(
            flag,
            "a file that can be written",
            f"{str(target)!r}: {err.strerror or err} (nothing was written)",
        ) from err
    finally:
        if temporary is not None:
            temporary.unlink(missing_ok=True)
    return target


def report_results(
    args: argparse.Namespace,
    results: list[CaseResult],
    limits: list[float],
    settings: dict[str, object] | None = None,
) -> None:
    """Print the metrics table; write ``--json`` and ``--plot`` if asked for.

    Each file is written atomically (:func:`write_atomically`); check the
    paths before the runs with :func:`check_outputs`.

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        results: The runs.
        limits: Actuator limits to draw on the torque panels [N m].
        settings: How the runs were made (scenario, substeps, ...), written
            to the JSON as ``"settings"``.
    """
    print(format_table(results))
    if args.json is not None:
        payload: dict[str, object] = {"cases": [result.to_dict() for result in results]}
        if settings:
            payload["settings"] = settings
        text = json.dumps(payload, indent=2) + "\n"
        write_atomically("--json", args.json, lambda path: path.write_text(text))
        print(f"wrote {args.json}")
    if args.plot is not None:
        from hic.apps.plotting import plot_study

        write_atomically(
            "--plot", args.plot, lambda path: plot_study(results, path, effort_limit=limits)
        )
        print(f"wrote {args.plot}")
