"""The check a controller runs before contact: is its law stable on the estimated wall?

:func:`check_step_contact` reads a step's description
(:class:`~hic.control.step.StepDescription`); :func:`check_controller_contact`
reads the same quantities off a controller object, without importing the
controller (the controller builds on this module, not the reverse).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from hic._validation import check_positive
from hic.control.stability.loop import LAWS, ContactLoop, _spectrum, contact_stability
from hic.control.stability.report import describe_instability
from hic.control.stability.worst_case import _range_samples
from hic.exceptions import InvalidParameter


class DescribedStep(Protocol):
    """What :func:`check_step_contact` reads of a step's description.

    (:class:`~hic.control.step.StepDescription` has it; typed by its fields
    so that this module, below the step in the layers, does not import it.)
    """

    @property
    def law(self) -> Any:
        """The law (its ``kind`` and ``prototype``)."""

    @property
    def control_period(self) -> float:
        """T [s]."""

    @property
    def alpha(self) -> float:
        """α of Eq. (10)."""

    @property
    def damping_contact(self) -> np.ndarray:
        """B_d in contact, shape (m,) [N s/m]."""

    @property
    def normal_row(self) -> int:
        """The row of n̂ in Σ^c."""


def stiffness_estimate(
    value: float | tuple[float, float] | None,
) -> tuple[float, float] | None:
    """``environment_stiffness`` (a k_e [N/m], a range, or None) as a range (low, high), or None.

    Raises:
        InvalidParameter: If it is not a positive k_e or a finite range low <= high.
    """
    if value is None:
        return None
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise InvalidParameter(
                "environment_stiffness", "k_e [N/m] or a range (low, high)", repr(value)
            )
        low = check_positive("environment_stiffness", value[0])
        high = check_positive("environment_stiffness", value[1])
        if low > high or not math.isfinite(high):
            raise InvalidParameter(
                "environment_stiffness", "a finite range (low, high) with low <= high", repr(value)
            )
        return (low, high)
    stiffness = check_positive("environment_stiffness", value)
    return (stiffness, stiffness)


_DEFAULT_Q_CUTOFF_HZ = 60.0
"""Q-filter cut-off of the loop when the law carries no observer parameters [Hz]."""


def _check_contact(
    law: str,
    control_period: float,
    alpha: float,
    damping_force: float,
    environment_stiffness: npt.ArrayLike,
    normal_inertia: float,
    q_cutoff_hz: float,
    prewarp: bool,
) -> str | None:
    """:func:`describe_instability` of the least stable k_e sample, or None if all are stable."""
    values = np.ravel(np.asarray(environment_stiffness, dtype=float))
    stiffness = _range_samples(
        "environment_stiffness", (float(values.min()), float(values.max())), 12.0, 25
    )
    loop = ContactLoop(
        control_period,
        float(stiffness[0]),
        alpha,
        damping_force,
        check_positive("normal_inertia", normal_inertia),
        law=law,
        q_cutoff_hz=q_cutoff_hz,
        prewarp=prewarp,
    )
    radius, _ = _spectrum(loop, stiffness, loop.alpha, loop.damping_force, loop.normal_inertia)
    worst = int(np.argmax(radius))
    if radius[worst] < 1.0:
        return None
    return describe_instability(
        contact_stability(replace(loop, environment_stiffness=float(stiffness[worst])))
    )


def check_step_contact(
    description: DescribedStep,
    environment_stiffness: npt.ArrayLike | None,
    normal_inertia: float,
) -> str | None:
    """Why a step's contact would be unstable at W_nn = ``normal_inertia``, or None.

    Analyses the step's law (``description.law.kind``: ``"model_based"`` or
    ``"dob"``; a ``"custom"`` law is not checked), control period, α and the
    in-contact B_fd of its normal row over ``environment_stiffness`` (a range
    is sampled log-spaced, up to 25 points), with Ŵ/W = 1 (the step knows no
    other W) and no sensor delay.

    Args:
        description: The step's description.
        environment_stiffness: The estimate of k_e [N/m]: a value, a
            ``(low, high)`` range (any sequence: its smallest and largest
            values), or None (unknown: nothing is checked).
        normal_inertia: W_nn at the contact pose [kg], > 0
            (:func:`~hic.control.stability.effective_normal_inertia`).

    Returns:
        :func:`~hic.control.stability.describe_instability` of the least
        stable sample, or None if every sample is stable (or the law or k_e
        is unknown).

    Raises:
        InvalidGains: On a k_e that is not > 0.
        InvalidParameter: On a W_nn that is not > 0.
    """
    law = description.law
    if law.kind not in LAWS or environment_stiffness is None:
        return None
    params = getattr(law.prototype, "params", None) if law.kind == "dob" else None
    return _check_contact(
        law.kind,
        description.control_period,
        description.alpha,
        float(description.damping_contact[description.normal_row]),
        environment_stiffness,
        normal_inertia,
        params.cutoff_hz if params is not None else _DEFAULT_Q_CUTOFF_HZ,
        params.prewarp if params is not None else True,
    )


def check_controller_contact(controller: object, normal_inertia: float) -> str | None:
    """Why a controller's contact would be unstable at W_nn = ``normal_inertia``, or None.

    Analyses the controller's law (``"model_based"`` or ``"dob"``; other laws
    are not checked), control period, α and the B_fd of its normal row over
    its ``environment_stiffness`` estimate (a range is sampled log-spaced,
    up to 25 points), with Ŵ/W = 1 (the controller knows no other W) and
    no sensor delay. :func:`check_step_contact` is the same check on a step's
    description.

    Args:
        controller: The controller (a
            :class:`~hic.control.controller.HybridImpedanceController`: its
            ``law``, ``environment_stiffness``, ``gains``,
            ``task_dimension``, ``normal_row`` and ``control_period`` are
            read); its ``environment_stiffness`` must be set.
        normal_inertia: W_nn at the contact pose [kg].

    Returns:
        :func:`~hic.control.stability.describe_instability` of the least
        stable sample, or None if every sample is stable (or the law or k_e
        is unknown).
    """
    c: Any = controller
    law = getattr(c.law, "name", None)
    estimate = getattr(c, "environment_stiffness", None)
    if law not in LAWS or estimate is None:
        return None
    params = getattr(c.law, "params", None) if law == "dob" else None  # ObserverParams
    damping = c.gains.diagonals(c.task_dimension).damping_force
    return _check_contact(
        law,
        c.control_period,
        c.gains.alpha,
        float(damping[c.normal_row]),
        estimate,
        normal_inertia,
        params.cutoff_hz if params is not None else _DEFAULT_Q_CUTOFF_HZ,
        params.prewarp if params is not None else True,
    )


__all__ = ["check_controller_contact", "check_step_contact", "stiffness_estimate"]
