"""The compiled step's parameter structs are filled by name from the Python parameters.

Every field of ``hic._core.ContactParams``, ``Surface``, ``LawParams`` and
``PostureParams`` (their C++ field lists, ``cpp/fields.hpp``) must hold the
value of the same-named Python parameter; a field no parameter provides is
an error at construction, not a silent zero.
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

import hic
from hic import _core
from hic.control.backends.native import UnfilledNativeField, fill, native_params, native_surface
from hic.control.contact import ContactDetection
from hic.control.posture import NullSpacePosture, PostureGains
from hic.model.surfaces import Cylinder, Plane, Sphere

CONTACTS = {
    "default": ContactDetection(),
    "paper": ContactDetection.paper(0.5),
    "known noise, filtered, dwell": ContactDetection(
        on_threshold=2.0,
        off_threshold=1.0,
        noise_std=0.3,
        dwell_s=0.004,
        filter_cutoff_hz=20.0,
        distance_gate_m=0.01,
        tare_time_constant_s=0.5,
    ),
}


def _first(name: str, sources: tuple[object, ...]) -> object:
    for source in sources:
        if hasattr(source, name):
            return getattr(source, name)
    raise AssertionError(f"no Python parameter named {name}")


def _assert_filled(native: object, *sources: object) -> None:
    """Each field of ``native`` equals the same-named attribute of the first source with it."""
    fields = type(native).FIELDS
    assert fields, type(native).__name__
    for name in fields:
        if name.startswith("has_") and name[4:] in fields:
            assert getattr(native, name) == (_first(name[4:], sources) is not None), name
            continue
        expected = _first(name, sources)
        if f"has_{name}" in fields and expected is None:
            expected = 0.0
        actual = getattr(native, name)
        if isinstance(actual, np.ndarray):
            expected = np.asarray(expected, dtype=float).ravel()
            np.testing.assert_array_equal(actual[: expected.size], expected, err_msg=name)
        else:
            assert actual == expected, name


def _description(
    contact: ContactDetection | None = None, robot: str = "planar_2link", **options: object
):
    surface = Plane((0.0, 0.0, 1.0), -0.3)
    controller = hic.HybridImpedanceController(
        hic.load_robot(robot), surface, contact_detection=contact, backend="python", **options
    )
    return controller.description


@pytest.mark.parametrize("name", sorted(CONTACTS))
def test_every_contact_field_is_its_python_parameter(name):
    description = _description(CONTACTS[name])
    native = native_params(description).contact
    _assert_filled(native, description.contact, description.contact_timing)


CONTACT_IN_OTHER_FORM = {
    "dwell_s": "dwell_ticks",  # DetectorTiming, in control ticks
    "filter_cutoff_hz": "smoothing",
    "tare_time_constant_s": "tare_max_samples",
    "max_force_hold_s": "ForceHold of the native step (Python)",
}
"""The ContactDetection fields the compiled detector takes in another form."""


def test_every_contact_parameter_reaches_the_compiled_detector():
    """The reverse direction: a new ContactDetection field must be in ContactParams too."""
    names = {field.name for field in dataclasses.fields(ContactDetection)}
    assert names - set(CONTACT_IN_OTHER_FORM) <= set(_core.ContactParams.FIELDS)
    timing = set(ContactDetection().timing(1e-3)._fields)
    assert timing <= set(_core.ContactParams.FIELDS)


def test_a_none_parameter_clears_its_has_flag():
    params = ContactDetection(noise_std=None, distance_gate_m=None, auto_tare=False)
    native = fill(_core.ContactParams(), params, params.timing(1e-3))
    assert not native.has_noise_std and native.noise_std == 0.0
    assert not native.has_distance_gate_m and native.distance_gate_m == 0.0
    known = ContactDetection(noise_std=0.25, distance_gate_m=0.02)
    native = fill(_core.ContactParams(), known, known.timing(1e-3))
    assert (native.has_noise_std, native.noise_std) == (True, 0.25)
    assert (native.has_distance_gate_m, native.distance_gate_m) == (True, 0.02)


def test_a_field_without_a_python_parameter_is_refused():
    params = ContactDetection()
    with pytest.raises(UnfilledNativeField, match=r"ContactParams\.dwell_ticks"):
        fill(_core.ContactParams(), params)  # the timing is missing
    timing = params.timing(1e-3)._asdict()
    del timing["tare_max_samples"]
    with pytest.raises(UnfilledNativeField, match="tare_max_samples") as raised:
        fill(_core.ContactParams(), params, SimpleNamespace(**timing))
    assert raised.value.field == "tare_max_samples"


def test_the_law_and_posture_fields_are_their_python_parameters():
    robot = hic.load_robot("panda")
    posture = NullSpacePosture(robot, np.linspace(-0.5, 0.5, robot.nq), PostureGains(50.0, 10.0))
    description = _description(robot="panda", law="dob", posture=posture)
    params = native_params(description)
    _assert_filled(params.law, description.law)
    assert params.has_posture
    _assert_filled(params.posture, description.posture)
    assert not native_params(_description()).has_posture


@pytest.mark.parametrize(
    "surface",
    [
        Plane((0.3, -0.2, 1.0), -0.25),
        Sphere((0.5, 0.1, 0.0), 0.28),
        Cylinder((0.4, 0.0, 0.1), (0.2, 0.3, 1.0), 0.15),
    ],
    ids=type,
)
def test_every_surface_field_is_its_python_parameter(surface):
    unused = {"offset": 0.0, "gradient_norm": 1.0, "axis": np.zeros(3), "radius": 0.0}
    if isinstance(surface, Plane):
        kind, vector = _core.SURFACE_PLANE, surface.coefficients
        used = {"offset", "gradient_norm", "axis"}
        named = {"axis": surface.unit_normal}
    elif isinstance(surface, Sphere):
        kind, vector, used, named = _core.SURFACE_SPHERE, surface.center, {"radius"}, {}
    else:
        kind, vector, used, named = _core.SURFACE_CYLINDER, surface.point, {"axis", "radius"}, {}
    expected = {"kind": kind, "vector": vector} | {
        name: (named[name] if name in named else getattr(surface, name))
        if name in used
        else default
        for name, default in unused.items()
    }
    native = native_surface(surface)
    assert set(type(native).FIELDS) == set(expected)
    _assert_filled(native, SimpleNamespace(**expected))
