"""Which implementation integrates :class:`hic.Plant`: the compiled RK4 or the readable one.

``backend=`` takes the words and the default of the controller's
(:data:`hic.control.step.BACKENDS`):

* ``"auto"`` (the default): ``"native"`` wherever it supports the plant,
  ``"python"`` otherwise; :attr:`hic.Plant.backend_reason` says why;
* ``"native"``: the RK4 steps in C++ (``hic._core``,
  :mod:`hic.sim.compiled_rk4`); it needs the extension built, the RK4
  integrator, vector-space 1-dof joints (revolute or prismatic) and no
  surface or a plane, sphere or cylinder, and is refused otherwise;
* ``"python"``: the NumPy integrators of :mod:`hic.sim.integrators`, the
  reference the compiled steps are tested against (the same steps to
  round-off, ``tests/test_plant_kernel.py``).

``compiled=`` (True, False, None) is the old spelling, kept for one release
with a :class:`DeprecationWarning`: :func:`backend_from_compiled`.
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hic._validation import describe
from hic.control.step import BACKENDS
from hic.exceptions import InvalidInput
from hic.sim.compiled_rk4 import CompiledRk4
from hic.sim.compiled_rk4 import unsupported_reason as compiled_unsupported_reason
from hic.sim.environment import SpringEnvironment

NATIVE_NEEDS = (
    "hic._core built, the RK4 integrator, vector-space 1-dof joints (revolute or prismatic) "
    "and no surface or a plane, sphere or cylinder"
)
"""What the compiled RK4 needs, for the message that refuses ``backend="native"``."""


class BackendChoice(NamedTuple):
    """The backend a plant runs and why (:func:`choose_backend`)."""

    backend: str
    """``"native"`` or ``"python"``."""
    reason: str
    """Why, in words."""
    native: CompiledRk4 | None
    """The compiled RK4 steps for ``"native"``; None for ``"python"``."""


def check_backend(backend: object, argument: str = "backend") -> str:
    """``backend`` if it is one of :data:`~hic.control.step.BACKENDS`.

    Raises:
        InvalidInput: Naming ``argument`` and the choices otherwise.
    """
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise InvalidInput(argument, f"one of {list(BACKENDS)}", describe(backend))
    return backend


def backend_from_compiled(compiled: object, backend: str, integrator: str) -> str:
    """The ``backend=`` that the deprecated ``compiled=`` asks for, with its warning.

    ``compiled=True`` is ``"native"`` with RK4 (``"auto"``, i.e. the NumPy
    Euler, with Euler, as before), False ``"python"``, None ``"auto"``.

    Args:
        compiled: The deprecated argument: True, False or None.
        backend: The ``backend=`` given with it; must be the default ``"auto"``.
        integrator: The plant's integrator.

    Raises:
        InvalidInput: ``compiled`` not True, False or None, or given with a
            ``backend`` other than ``"auto"``.
    """
    if not isinstance(compiled, bool):
        raise InvalidInput("compiled", "True, False or None", describe(compiled))
    if backend != "auto":
        raise InvalidInput(
            "compiled", "None when backend= is given (compiled= is deprecated)", repr(compiled)
        )
    replacement = ("native" if integrator == "rk4" else "auto") if compiled else "python"
    warnings.warn(
        f"hic.Plant(compiled={compiled}) is deprecated and will be removed in the next release: "
        f"pass backend={replacement!r} (backend='native', 'python' or 'auto', the default)",
        DeprecationWarning,
        stacklevel=3,
    )
    return replacement


def unsupported_reason(
    model: pin.Model, environment: SpringEnvironment | None, integrator: str
) -> str | None:
    """Why the compiled RK4 cannot integrate this plant, or None if it can.

    Args:
        model: The true robot's model.
        environment: The spring environment, or None.
        integrator: ``"rk4"`` or ``"euler"``.
    """
    if integrator != "rk4":
        return f"integrator {integrator!r} (the compiled plant runs RK4 only)"
    return compiled_unsupported_reason(model, environment)


def choose_backend(
    backend: str,
    model: pin.Model,
    frame_id: int,
    environment: SpringEnvironment | None,
    integrator: str,
    damping: np.ndarray | None,
    *,
    argument: str = "backend",
) -> BackendChoice:
    """The backend ``backend`` asks for on this plant, built.

    Args:
        backend: ``"auto"``, ``"native"`` or ``"python"`` (checked).
        model: The true robot's model.
        frame_id: The end-effector frame.
        environment: The spring environment, or None.
        integrator: ``"rk4"`` or ``"euler"``.
        damping: Joint viscous friction D, shape (nv,) [N m s/rad], or None.
        argument: The argument to blame (``"compiled"`` for the old spelling).

    Raises:
        InvalidInput: ``argument``, for ``"native"`` on a plant it cannot
            run (the message says why).
    """
    if backend == "python":
        return BackendChoice("python", "backend='python' was asked for", None)
    reason = unsupported_reason(model, environment, integrator)
    if reason is not None:
        if backend == "native":
            raise InvalidInput(argument, NATIVE_NEEDS, f"a plant with {reason}")
        return BackendChoice("python", f"the compiled RK4 cannot run a plant with {reason}", None)

    native = CompiledRk4(model, frame_id, environment, damping)
    if backend == "native":
        return BackendChoice("native", "backend='native' was asked for", native)
    return BackendChoice("native", "the compiled RK4 (hic._core) runs this plant", native)


__all__ = [
    "BACKENDS",
    "NATIVE_NEEDS",
    "BackendChoice",
    "backend_from_compiled",
    "check_backend",
    "choose_backend",
    "unsupported_reason",
]
