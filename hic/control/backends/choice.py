"""Which backend runs a controller's step: ``backend="auto"``, ``"native"`` or ``"python"``.

``"auto"`` (the default) takes the compiled step wherever
:func:`hic.control.backends.native.unsupported_reason` accepts the step's
description, and the readable one otherwise; the reason is kept for
``controller.backend_reason``.
"""

from __future__ import annotations

import warnings

from hic.control.backends.python import PythonStep
from hic.control.step import BACKENDS, StepBackend, StepDescription
from hic.exceptions import InvalidInput


def backend_argument(backend: object, fast: object) -> str:
    """``backend`` checked, with the deprecated ``fast`` mapped onto it."""
    if fast is not None:
        if not isinstance(fast, bool):
            raise InvalidInput("fast", "True or False (deprecated: use backend=)", repr(fast))
        warnings.warn(
            "HybridImpedanceController(fast=...) is deprecated: use backend='native' (fast=True) "
            "or backend='python' (fast=False); the default backend='auto' runs the compiled step "
            "wherever it can",
            DeprecationWarning,
            stacklevel=4,
        )
        if backend != "auto":
            raise InvalidInput("fast", "no fast= together with backend=", f"backend={backend!r}")
        return "native" if fast else "python"
    if backend not in BACKENDS:
        raise InvalidInput("backend", f"one of {list(BACKENDS)}", repr(backend))
    return str(backend)


def choose_backend(backend: str, description: StepDescription) -> tuple[str, str]:
    """The backend that runs the step and why."""
    if backend == "python":
        return "python", "backend='python' asked for the readable step"
    from hic.control.backends.native import unsupported_reason

    reason = unsupported_reason(description)
    if reason is None:
        why = "asked for" if backend == "native" else "the compiled step supports this controller"
        return "native", f"backend={backend!r}: {why}"
    if backend == "native":
        raise InvalidInput("backend", "a controller the compiled step supports", reason)
    return "python", f"the compiled step cannot run it: {reason}"


def _native_step(description: StepDescription) -> StepBackend:
    """The compiled step (imported here: ``hic._core`` loads on first use)."""
    from hic.control.backends.native import NativeStep

    return NativeStep(description)


def make_backend(backend: str, description: StepDescription) -> StepBackend:
    """The backend named ``backend`` (``"native"`` or ``"python"``) on ``description``."""
    return _native_step(description) if backend == "native" else PythonStep(description)


__all__ = ["backend_argument", "choose_backend", "make_backend"]
