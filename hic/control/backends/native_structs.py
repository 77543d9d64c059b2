"""The compiled step's ``hic._core`` parameter structs, filled by name from Python parameters.

Each concept's C++ struct (``cpp/contact.hpp`` ContactParams,
``cpp/surfaces.hpp`` Surface, ``cpp/laws.hpp`` LawParams,
``cpp/torque.hpp`` PostureParams, ``cpp/schedule.hpp`` ScheduleParams,
``cpp/surface_estimate.hpp`` EstimateParams) is declared once by a field list whose
names are the Python parameters' names, and is bound with ``FIELDS``, those
names in order. :func:`fill` copies them generically, so adding an option
to a concept touches its Python module and its C++ header and source, not
this file.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from hic.control.gain_schedule import GainSchedule
from hic.control.step import StepDescription
from hic.control.surface_estimate import (
    CURVATURE_INNOVATION_MAX,
    CURVATURE_REFERENCE_SPEED,
    SurfaceEstimateParams,
)
from hic.exceptions import HicError, InvalidParameter
from hic.model.estimated_surface import EstimatedSurface
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface
from hic.model.task_space import TaskAxes


class UnfilledNativeField(HicError, TypeError):
    """A field of a ``hic._core`` parameter struct that no Python parameter provides.

    Every field of the C++ struct must come from a same-named attribute of
    the Python parameters (:func:`fill`), so that an option added on one
    side only cannot silently stay at its C++ default.

    Attributes:
        struct: The ``hic._core`` struct's name.
        field: The field no source has.
        sources: The names of the sources' types.
    """

    def __init__(self, struct: str, field: str, sources: tuple[str, ...]) -> None:
        self.struct, self.field, self.sources = struct, field, sources
        super().__init__(
            f"hic._core.{struct}.{field} has no same-named parameter in "
            f"{', '.join(sources) or 'no source'}: add it to the Python parameters "
            "(or rename the C++ field to the Python name)"
        )


_MISSING = object()


def _first_value(name: str, sources: tuple[object, ...]) -> object:
    """The attribute (or key, of a mapping) ``name`` of the first source with it, else _MISSING."""
    for source in sources:
        if isinstance(source, Mapping):
            value = source.get(name, _MISSING)
        else:
            value = getattr(source, name, _MISSING)
        if value is not _MISSING:
            return value
    return _MISSING


def fill(native: Any, *sources: object, unused: Iterable[str] = ()) -> Any:
    """Set every field of a ``hic._core`` struct from the Python parameters, by name.

    Each name of ``type(native).FIELDS`` (the C++ field list, fields.hpp)
    takes the value of the same-named attribute (or key, for a mapping) of
    the first source that has it. A None-able Python ``x`` is the C++
    ``has_x`` and ``x``: ``has_x = x is not None`` and ``x`` is 0 when None.
    Array fields (numpy views) get the value in their leading entries.

    Args:
        native: A ``hic._core`` struct with ``FIELDS`` (ContactParams,
            Surface, LawParams, PostureParams).
        sources: Parameter objects or mappings, looked up in order.
        unused: Fields that keep their C++ default (a surface kind's
            fields that another kind uses).

    Returns:
        ``native``, filled.

    Raises:
        UnfilledNativeField: If a field is in no source.
    """
    fields = type(native).FIELDS
    skip = set(unused)
    for name in fields:
        if name in skip or (name.startswith("has_") and name[4:] in fields):
            continue  # a default kept, or derived with its value below
        value = _first_value(name, sources)
        if value is _MISSING:
            raise UnfilledNativeField(
                type(native).__name__, name, tuple(type(s).__name__ for s in sources)
            )
        if f"has_{name}" in fields:
            setattr(native, f"has_{name}", value is not None)
            value = 0 if value is None else value
        target = getattr(native, name)
        if isinstance(target, np.ndarray):
            values = np.asarray(value, dtype=float).ravel()
            target[: values.size] = values
        else:
            setattr(native, name, value)
    return native


# The C++ Surface is one struct for the three kinds (cpp/surfaces.hpp): for
# each kind, its constant, the fields it names differently (C++: Python) and
# the ones it does not use (their C++ default stays).
_SURFACE_KINDS: dict[type[Surface], tuple[str, dict[str, str], tuple[str, ...]]] = {
    Plane: ("SURFACE_PLANE", {"vector": "coefficients", "axis": "unit_normal"}, ("radius",)),
    Sphere: ("SURFACE_SPHERE", {"vector": "center"}, ("offset", "gradient_norm", "axis")),
    Cylinder: ("SURFACE_CYLINDER", {"vector": "point"}, ("offset", "gradient_norm")),
}


def native_surface(surface: Surface | None) -> Any:
    """The ``hic._core.Surface`` of a Plane, Sphere or Cylinder (no surface for None).

    The one description of a surface that the compiled step and the
    compiled plant (:mod:`hic.sim.compiled_rk4`) share (``cpp/surfaces.hpp``).
    """
    from hic import _core

    native = _core.Surface()
    entry = None if surface is None else _SURFACE_KINDS.get(type(surface))
    if entry is None:
        native.kind = _core.SURFACE_NONE
        return native
    kind, renamed, unused = entry
    values = {"kind": getattr(_core, kind)} | {c: getattr(surface, p) for c, p in renamed.items()}
    return fill(native, values, surface, unused=unused)


def native_params(description: StepDescription) -> Any:
    """The ``hic._core.Params`` of a description (every constant of the step).

    The concepts' own structs (contact, surface, law, posture, schedule,
    surface estimate) are filled by name from their Python parameters
    (:func:`fill`); the rest is the step's shape and gains. An
    :class:`~hic.model.estimated_surface.EstimatedSurface` is its prior
    plane in ``surface`` (which the step then does not read) and its
    estimator's constants in ``surface_estimate``.
    """
    from hic import _core

    d, robot = description, description.robot
    m, nv = d.task_dimension, robot.nv
    p = _core.Params()
    p.m, p.k, p.nv, p.nq, p.normal_row = m, d.force_dimension, nv, robot.nq, d.normal_row
    p.pose = robot.task_axes is TaskAxes.POSE
    p.rotating_frame_terms = d.rotating_frame_terms
    surface = d.surface.prior if isinstance(d.surface, EstimatedSurface) else d.surface
    p.surface = native_surface(surface)
    p.dob = d.law.kind == "dob"
    p.law = fill(_core.LawParams(), d.law)
    p.control_period = d.control_period
    p.max_task_inertia = robot.max_task_inertia
    p.alpha = d.alpha
    p.min_tangential_speed = d.min_tangential_speed
    p.contact = fill(_core.ContactParams(), d.contact, d.contact_timing)
    p.damping_free[:m] = d.damping_free
    p.damping_contact[:m] = d.damping_contact
    p.stiffness[:m] = d.stiffness
    p.effort_limit[:nv] = d.effort_limit
    p.has_posture = d.posture is not None
    if d.posture is not None:
        p.posture = fill(_core.PostureParams(), d.posture)
    p.normal_only_feedback = d.normal_only_feedback
    p.schedule = native_schedule(d.schedule)
    p.surface_estimate = native_surface_estimate(d.surface_estimate)
    return p


def native_schedule(schedule: GainSchedule | None) -> Any:
    """The ``hic._core.ScheduleParams`` of a gain schedule (disabled for None)."""
    from hic import _core

    native = _core.ScheduleParams()
    if schedule is None:
        native.enabled = False
        return native
    table = schedule.force_table
    values: dict[str, object] = {"enabled": True, "has_force_table": table is not None}
    if table is None:
        values |= {"table_size": 0, "log_inertia_start": 0.0, "log_inertia_step": 1.0}
        return fill(native, values, schedule, unused=("log_damping", "log_low", "log_high"))
    if table.size > _core.SCHEDULE_TABLE_MAX:
        raise InvalidParameter(
            "inertia_range",
            f"at most {_core.SCHEDULE_TABLE_MAX} table samples in the compiled step",
            str(table.size),
        )
    values["table_size"] = table.size
    return fill(native, values, schedule, table)


def native_surface_estimate(params: SurfaceEstimateParams | None) -> Any:
    """The ``hic._core.EstimateParams`` of the estimator's constants (disabled for None).

    With the module's constants of the curvature's update, so that C++
    repeats no number of :mod:`hic.control.surface_estimate`.
    """
    from hic import _core

    native = _core.EstimateParams()
    if params is None:
        native.enabled = False
        return native
    constants = {
        "enabled": True,
        "curvature_reference_speed": CURVATURE_REFERENCE_SPEED,
        "curvature_innovation_max": CURVATURE_INNOVATION_MAX,
    }
    return fill(native, constants, params)


__all__ = [
    "UnfilledNativeField",
    "fill",
    "native_params",
    "native_schedule",
    "native_surface",
    "native_surface_estimate",
]
