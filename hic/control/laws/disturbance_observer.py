"""The disturbance-observer (DOB) hybrid impedance law, Eqs. (15)-(19).

The observer estimates the lumped disturbance of Eqs. (16)-(17),

    f_dist = f_in − Ŵ r̈ − f^c = (W − Ŵ) r̈ + η,

from the applied input force f_in, the nominal inertia Ŵ, the measured
acceleration (a backward difference of the measured task velocity, the
"numerical derivative" of the paper) and the measured contact force, and
low-pass filters it with the Q-filter of Eq. (19). The input force is
``f_in = f_ref + Q f_dist`` with f_ref of Eq. (18), which closes the loop
of Eq. (15): ``f_ref = Ŵ r̈ + f^c + (I − Q) f_dist``.

The observer runs in the world frame Σ^0. Since Q = q(s) I, filtering in
Σ^0 equals filtering in Σ^c for a fixed frame, and it stays consistent when
the constraint frame rotates. Because it reshapes the world-frame dynamics
to ``Ŵ ẍ + f = f_in − (I − Q) f_dist``, the command acceleration r̈_c of
Σ^c corresponds to ``ẍ = Rᵀ (r̈_c − Ṙ ẋ)``: f_ref carries ``−Ŵ_c Ṙ ẋ``, the
kinematic counterpart of the model-based law's ``η_c = R η − W_c Ṙ ẋ``
(zero when R is constant, as in the paper).
"""

from __future__ import annotations

import numpy as np

from hic.control.gains import ObserverParams
from hic.control.laws.base import ControlLaw, LawInputs
from hic.control.qfilter import QFilter
from hic.exceptions import NonFiniteResult, NotSetUp


def compute_dob_reference_force(
    inertia_nominal_c: np.ndarray,
    selection_position: np.ndarray,
    acceleration_desired_c: np.ndarray,
    impedance_force_c: np.ndarray,
    force_c: np.ndarray,
) -> np.ndarray:
    """Reference force f_ref of Eq. (18), in Σ^c.

    ``f_ref = Ŵ_c S r̈_d + B_d (S ṙ_d − ṙ) + K_d S R (x_d − x) + α (S̃ f_d^c − f^c) + f^c``

    Args:
        inertia_nominal_c: Ŵ_c, shape (m, m) [kg].
        selection_position: Diagonal of S, shape (m,).
        acceleration_desired_c: r̈_d, shape (m,) [m/s²].
        impedance_force_c: The bracket of Eq. (12), shape (m,) [N].
        force_c: Measured contact force f^c, shape (m,) [N].

    Returns:
        f_ref, shape (m,) [N].
    """
    return (
        inertia_nominal_c @ (selection_position * acceleration_desired_c)
        + impedance_force_c
        + force_c
    )


def compute_disturbance(
    applied_force: np.ndarray,
    inertia_nominal: np.ndarray,
    acceleration: np.ndarray,
    force: np.ndarray,
) -> np.ndarray:
    """The disturbance of Eq. (16): ``f_in − Ŵ r̈ − f^c`` [N] (any one frame)."""
    return applied_force - inertia_nominal @ acceleration - force


class DisturbanceObserverLaw(ControlLaw):
    """Eqs. (15)-(19): f_ref of Eq. (18) plus the Q-filtered disturbance.

    Uses only the nominal inertia Ŵ of the controller's model, never η.
    A step is transactional: :meth:`compute_task_force` does not change the
    observer's state; :meth:`record_applied`, called by the controller once
    the torque is known to be valid, commits it.

    Args:
        params: Observer parameters (Q-filter cut-off, pre-warp).
    """

    name = "dob"

    def __init__(self, params: ObserverParams | None = None) -> None:
        self.params = params or ObserverParams()
        self._filter: QFilter | None = None
        self._period = 0.0
        self._previous_velocity: np.ndarray | None = None
        self._applied: np.ndarray | None = None
        self._estimate: np.ndarray | None = None
        self._pending: tuple[np.ndarray, np.ndarray | None, np.ndarray | None] | None = None
        self._in_contact = False  # σ at the last committed step
        self._pending_contact = False

    def setup(self, task_dimension: int, control_period: float) -> None:
        """Discretise Eq. (19) at the control rate (bilinear transform)."""
        self._filter = QFilter(
            self.params.cutoff_hz,
            control_period,
            task_dimension,
            prewarp=self.params.prewarp,
        )
        self._period = control_period
        self.reset()

    def reset(self) -> None:
        """Zero the filter state, the velocity history and the estimate."""
        if self._filter is not None:
            self._filter.reset()
            self._estimate = np.zeros(self._filter.dimension)
        self._previous_velocity = None
        self._applied = None
        self._pending = None
        self._in_contact = False
        self._pending_contact = False

    @property
    def qfilter(self) -> QFilter | None:
        """The discrete Q-filter, once :meth:`setup` has run."""
        return self._filter

    @property
    def disturbance_estimate(self) -> np.ndarray | None:
        """Q f_dist in Σ^0 [N] as used at the last committed step (a copy)."""
        return None if self._estimate is None else self._estimate.copy()

    def compute_task_force(self, inputs: LawInputs) -> np.ndarray:
        """Eq. (18) plus ``R Q f_dist``, with f_dist of Eq. (16), minus ``Ŵ_c Ṙ ẋ``.

        Raises:
            NotSetUp: If :meth:`setup` has not run.
            NonFiniteResult: If the disturbance overflowed.
        """
        if self._filter is None or self._estimate is None:
            raise NotSetUp("DisturbanceObserverLaw", "setup(task_dimension, control_period)")
        dynamics = inputs.dynamics
        velocity = dynamics.velocity
        disturbance = None
        estimate = self._estimate
        in_contact = bool(inputs.selection.force.any())
        switched = in_contact != self._in_contact
        self._pending_contact = in_contact
        if self.params.hold_at_switch and switched:
            pass  # σ changed: f_dist of this tick is the impact; Q f_dist is held
        elif self._previous_velocity is not None and self._applied is not None:
            # r̈ by a backward difference of the measured task velocity.
            acceleration = (velocity - self._previous_velocity) / self._period
            disturbance = compute_disturbance(
                self._applied, dynamics.inertia, acceleration, inputs.force_world
            )
            if not np.isfinite(disturbance).all():
                raise NonFiniteResult("the disturbance f_dist of Eq. (16)")
            estimate = self._filter.output(disturbance)
        self._pending = (velocity.copy(), disturbance, estimate)  # the caller may edit it
        rotation = inputs.rotation
        inertia_nominal_c = rotation @ dynamics.inertia @ rotation.T
        reference = compute_dob_reference_force(
            inertia_nominal_c,
            inputs.selection.position,
            inputs.acceleration_desired_c,
            inputs.impedance_force_c,
            inputs.force_c,
        )
        frame_rate_force = inertia_nominal_c @ inputs.frame_rate_velocity
        return reference - frame_rate_force + rotation @ estimate

    def record_applied(self, task_force_world: np.ndarray) -> None:
        """Commit the step: advance Q and store f_in for the next Eq. (16)."""
        if self._pending is None or self._filter is None:
            return
        velocity, disturbance, estimate = self._pending
        if disturbance is not None and estimate is not None:
            self._filter.advance(disturbance, estimate)
            self._estimate = estimate
        self._previous_velocity = velocity
        self._applied = task_force_world.copy()
        self._in_contact = self._pending_contact
        self._pending = None
