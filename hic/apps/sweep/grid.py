"""The grid of a sweep: one axis per swept parameter, cells their product.

An axis is written ``NAME=SPEC`` on the command line, with SPEC a list
``1e3,1e4,1e5``, or ``START:STOP:COUNT`` (linear, ends included), or
``START:STOP:COUNT:log`` (log-spaced). The same axes come from a TOML file::

    [grid]
    environment_stiffness = "1e3:1e6:4:log"
    alpha = [0.2, 0.6, 1.0]
    law = ["model_based", "dob"]
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hic.apps.sweep.parameters import get_parameter
from hic.exceptions import InvalidParameter, MissingDependency

Value = float | int | str
"""A parameter value of a cell."""

MAX_AXIS_COUNT = 100_000
"""Most values an axis may hold (a guard against a mistyped COUNT)."""


@dataclass(frozen=True)
class Axis:
    """One swept parameter and its values.

    Attributes:
        name: The parameter (:data:`hic.apps.sweep.parameters.PARAMETERS`).
        values: Its values, in order, each of the parameter's type.
        log: True if the values are log-spaced (figures use a log axis).
    """

    name: str
    values: tuple[Value, ...]
    log: bool = False

    def __post_init__(self) -> None:
        if not self.values:
            raise InvalidParameter(f"grid {self.name}", "at least one value", "none")
        if len(set(self.values)) != len(self.values):
            raise InvalidParameter(f"grid {self.name}", "distinct values", repr(self.values))


def _number(axis: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError as err:
        raise InvalidParameter(f"grid {axis}", "a number", repr(text)) from err
    if not math.isfinite(value):
        raise InvalidParameter(f"grid {axis}", "a finite number", repr(text))
    return value


def _range(axis: str, start: float, stop: float, count: float, log: bool) -> list[float]:
    if not float(count).is_integer() or not 1 <= count <= MAX_AXIS_COUNT:
        raise InvalidParameter(
            f"grid {axis}", f"a whole COUNT in [1, {MAX_AXIS_COUNT}]", repr(count)
        )
    if log and not (start > 0.0 and stop > 0.0):
        raise InvalidParameter(f"grid {axis}", "START, STOP > 0 for log spacing", f"{start}:{stop}")
    spaced = np.geomspace if log else np.linspace
    return [float(x) for x in spaced(start, stop, int(count))]


def parse_axis(text: str, base_kind: str = "paper") -> Axis:
    """An axis from ``NAME=SPEC`` (see the module docstring).

    Args:
        text: E.g. ``"alpha=0.2:1.0:5"``.
        base_kind: ``"paper"`` or ``"scenario"``: the parameter must apply to it.

    Raises:
        InvalidParameter: Naming the axis, on an unknown parameter or a bad SPEC.
    """
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not spec.strip():
        raise InvalidParameter("grid", "NAME=SPEC, e.g. alpha=0.2:1.0:5", repr(text))
    parameter = get_parameter(name, base_kind)
    spec = spec.strip()
    parts = spec.split(":")
    if parameter.kind != "str" and len(parts) in (3, 4):
        log = len(parts) == 4
        if log and parts[3].strip().lower() != "log":
            raise InvalidParameter(f"grid {name}", "START:STOP:COUNT[:log]", repr(spec))
        start, stop, count = (_number(name, part) for part in parts[:3])
        values: list[object] = list(_range(name, start, stop, count, log))
    else:
        values, log = [item.strip() for item in spec.split(",") if item.strip()], False
        if parameter.kind != "str":
            values = [_number(name, str(item)) for item in values]
    return Axis(name, tuple(parameter.convert(value) for value in values), log)


def axis_from_toml(name: str, value: object, base_kind: str = "paper") -> Axis:
    """An axis from a TOML value: a list, a SPEC string, or a table.

    The table form is ``{start = 1e3, stop = 1e6, count = 4, log = true}``.

    Raises:
        InvalidParameter: Naming the axis, on a bad value.
    """
    if isinstance(value, str):
        return parse_axis(f"{name}={value}", base_kind)
    parameter = get_parameter(name, base_kind)
    if isinstance(value, list):
        return Axis(name, tuple(parameter.convert(item) for item in value))
    if isinstance(value, Mapping) and {"start", "stop", "count"} <= set(value):
        log = bool(value.get("log", False))
        numbers = _range(name, float(value["start"]), float(value["stop"]), value["count"], log)
        return Axis(name, tuple(parameter.convert(x) for x in numbers), log)
    raise InvalidParameter(
        f"grid {name}", "a list, 'START:STOP:COUNT[:log]' or {start, stop, count, log}", repr(value)
    )


@dataclass(frozen=True)
class Grid:
    """The product of axes: the cells of a sweep.

    Attributes:
        axes: The axes, each a distinct parameter; the last varies fastest.
    """

    axes: tuple[Axis, ...]

    def __post_init__(self) -> None:
        names = [axis.name for axis in self.axes]
        if len(set(names)) != len(names):
            raise InvalidParameter("grid", "each parameter on one axis only", repr(names))

    @property
    def names(self) -> tuple[str, ...]:
        """The swept parameters, in order."""
        return tuple(axis.name for axis in self.axes)

    @property
    def size(self) -> int:
        """Number of cells."""
        return math.prod(len(axis.values) for axis in self.axes)

    def cells(self) -> Iterator[dict[str, Value]]:
        """The cells' parameter values, in order (lazily: a grid may be large)."""
        for values in itertools.product(*(axis.values for axis in self.axes)):
            yield dict(zip(self.names, values, strict=True))

    def axis(self, name: str) -> Axis:
        """The axis of parameter ``name``.

        Raises:
            InvalidParameter: If ``name`` is not swept (listing those that are).
        """
        for axis in self.axes:
            if axis.name == name:
                return axis
        raise InvalidParameter("axis", f"one of {list(self.names)}", repr(name))


def make_grid(axes: Sequence[str | Axis], base_kind: str = "paper") -> Grid:
    """A grid from axes, each an :class:`Axis` or a ``NAME=SPEC`` string."""
    return Grid(tuple(a if isinstance(a, Axis) else parse_axis(a, base_kind) for a in axes))


def load_grid_toml(path: str | Path, base_kind: str = "paper") -> Grid:
    """The ``[grid]`` table of a TOML file (see the module docstring).

    Raises:
        InvalidParameter: If the file has no ``[grid]`` table or a bad axis.
        OSError: If the file cannot be read.
    """
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        try:
            import tomli as tomllib
        except ImportError as err:
            raise MissingDependency("tomli", "sweep") from err
    with open(path, "rb") as stream:
        try:
            document = tomllib.load(stream)
        except tomllib.TOMLDecodeError as err:
            raise InvalidParameter("grid file", "valid TOML", f"{path}: {err}") from err
    table = document.get("grid")
    if not isinstance(table, dict) or not table:
        raise InvalidParameter("grid file", "a [grid] table of NAME = values", str(path))
    return Grid(tuple(axis_from_toml(name, value, base_kind) for name, value in table.items()))


def cell_key(values: Mapping[str, Value]) -> str:
    """A stable identifier of a cell's parameter values (resume and de-duplication)."""
    text = json.dumps({k: values[k] for k in sorted(values)}, sort_keys=True, default=repr)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


__all__ = [
    "MAX_AXIS_COUNT",
    "Axis",
    "Grid",
    "Value",
    "axis_from_toml",
    "cell_key",
    "load_grid_toml",
    "make_grid",
    "parse_axis",
]
