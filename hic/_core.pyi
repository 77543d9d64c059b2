"""hic's compiled control step (Pinocchio and the step in C++) and plant."""

import enum
from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray

COMPILER: str = ...

NV_MAX: int = 32

SURFACE_NONE: int = 0

SURFACE_PLANE: int = 1

SURFACE_SPHERE: int = 2

SURFACE_CYLINDER: int = 3

BEHIND_SURFACE_FACTOR: float = 0.4

OFF_FACTOR: float = 0.2

class Status(enum.Enum):
    """What a compiled step returns (cpp/step_types.hpp)."""

    OK = 0

    BAD_INPUT = 1

    DEGENERATE = 2

    SINGULAR = 3

    BAD_DISTURBANCE = 4

    BAD_TORQUE = 5

    BAD_ROTATION = 6

    BAD_FORCE = 7

    BAD_SHAPE = 8

class Surface:
    """A closed-form surface (cpp/surfaces.hpp): plane, sphere, cylinder."""

    def __init__(self) -> None: ...
    @property
    def kind(self) -> int:
        """SURFACE_NONE, _PLANE, _SPHERE or _CYLINDER."""

    @kind.setter
    def kind(self, arg: int, /) -> None: ...
    @property
    def vector(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """Plane: a of φ = a·x + b; sphere: the centre; cylinder: a point."""

    @property
    def offset(self) -> float:
        """Plane: b."""

    @offset.setter
    def offset(self, arg: float, /) -> None: ...
    @property
    def gradient_norm(self) -> float:
        """Plane: ‖a‖ (Plane.gradient_norm)."""

    @gradient_norm.setter
    def gradient_norm(self, arg: float, /) -> None: ...
    @property
    def axis(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """Plane: a/‖a‖ (Plane.unit_normal); cylinder: the unit axis."""

    @property
    def radius(self) -> float:
        """Sphere and cylinder: the radius [m]."""

    @radius.setter
    def radius(self, arg: float, /) -> None: ...

    FIELDS: tuple = ...

class ContactParams:
    """hic.control.contact.ContactDetection and its DetectorTiming (cpp/contact.hpp)."""

    def __init__(self) -> None: ...
    @property
    def on_threshold(self) -> float:
        """Floor of the on-threshold [N]."""

    @on_threshold.setter
    def on_threshold(self, arg: float, /) -> None: ...
    @property
    def off_threshold(self) -> float:
        """Floor of the off-threshold [N]."""

    @off_threshold.setter
    def off_threshold(self, arg: float, /) -> None: ...
    @property
    def noise_factor(self) -> float:
        """The thresholds' multiple of the noise σ̂."""

    @noise_factor.setter
    def noise_factor(self, arg: float, /) -> None: ...
    @property
    def has_noise_std(self) -> bool:
        """A known noise_std (else estimated)."""

    @has_noise_std.setter
    def has_noise_std(self, arg: bool, /) -> None: ...
    @property
    def noise_std(self) -> float:
        """The known sensor noise σ [N], if has_noise_std."""

    @noise_std.setter
    def noise_std(self, arg: float, /) -> None: ...
    @property
    def dwell_ticks(self) -> int:
        """Ticks a new state must hold before S switches."""

    @dwell_ticks.setter
    def dwell_ticks(self, arg: int, /) -> None: ...
    @property
    def release_s(self) -> float:
        """λ below the off-threshold this long ends contact [s]."""

    @release_s.setter
    def release_s(self, arg: float, /) -> None: ...
    @property
    def control_period(self) -> float:
        """T [s], for the release in ticks."""

    @control_period.setter
    def control_period(self, arg: float, /) -> None: ...
    @property
    def smoothing(self) -> float:
        """The low-pass's gain per tick (1: no filter)."""

    @smoothing.setter
    def smoothing(self, arg: float, /) -> None: ...
    @property
    def has_distance_gate_m(self) -> bool:
        """A distance gate."""

    @has_distance_gate_m.setter
    def has_distance_gate_m(self, arg: bool, /) -> None: ...
    @property
    def distance_gate_m(self) -> float:
        """The gate [m], if has_distance_gate_m."""

    @distance_gate_m.setter
    def distance_gate_m(self, arg: float, /) -> None: ...
    @property
    def auto_tare(self) -> bool:
        """Estimate the bias farther than the gate."""

    @auto_tare.setter
    def auto_tare(self, arg: bool, /) -> None: ...
    @property
    def tare_max_samples(self) -> int:
        """Samples of the running mean's memory."""

    @tare_max_samples.setter
    def tare_max_samples(self, arg: int, /) -> None: ...
    @property
    def force_in_free_motion(self) -> bool:
        """Feed the force to the loop also while σ = 0."""

    @force_in_free_motion.setter
    def force_in_free_motion(self, arg: bool, /) -> None: ...

    FIELDS: tuple = ...

class LawParams:
    """hic.control.step.LawDescription's Q-filter (cpp/laws.hpp)."""

    def __init__(self) -> None: ...
    @property
    def q_numerator(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """(b0, b1, b2) of the Q-filter of Eq. (19) (DOB)."""

    @property
    def q_denominator(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """(1, a1, a2) of the same (DOB)."""

    @property
    def hold_at_switch(self) -> bool:
        """Hold Q f_dist on a tick where σ changes (DOB)."""

    @hold_at_switch.setter
    def hold_at_switch(self, arg: bool, /) -> None: ...

    FIELDS: tuple = ...

class PostureParams:
    """hic.control.posture.NullSpacePosture (cpp/torque.hpp)."""

    def __init__(self) -> None: ...
    @property
    def configuration(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """q_0 (nv used)."""

    @property
    def stiffness(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """K_q (nv used) [1/s²]."""

    @property
    def damping(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """D_q (nv used) [1/s]."""

    FIELDS: tuple = ("configuration", "stiffness", "damping")

class ScheduleParams:
    """hic.control.gain_schedule.GainSchedule (cpp/schedule.hpp)."""

    def __init__(self) -> None: ...
    @property
    def enabled(self) -> bool:
        """Schedule or check the gains every tick."""

    @enabled.setter
    def enabled(self, arg: bool, /) -> None: ...
    @property
    def scheduled(self) -> bool:
        """Damping from the schedule (else the fixed B_d, checked)."""

    @scheduled.setter
    def scheduled(self, arg: bool, /) -> None: ...
    @property
    def position_damping_ratio(self) -> float:
        """ζ_p of the scheduled motion rows."""

    @position_damping_ratio.setter
    def position_damping_ratio(self, arg: float, /) -> None: ...
    @property
    def has_force_table(self) -> bool:
        """A force-row table (k_e known)."""

    @has_force_table.setter
    def has_force_table(self, arg: bool, /) -> None: ...
    @property
    def table_size(self) -> int:
        """Samples of the table."""

    @table_size.setter
    def table_size(self, arg: int, /) -> None: ...
    @property
    def log_inertia_start(self) -> float:
        """Ln W_nn of the first sample."""

    @log_inertia_start.setter
    def log_inertia_start(self, arg: float, /) -> None: ...
    @property
    def log_inertia_step(self) -> float:
        """Spacing of the samples in ln W_nn."""

    @log_inertia_step.setter
    def log_inertia_step(self, arg: float, /) -> None: ...
    @property
    def log_damping(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """Ln of the designed B_fd."""

    @property
    def log_low(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """Ln of the stable interval's lower end."""

    @property
    def log_high(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """Ln of the stable interval's upper end."""

    FIELDS: tuple = ...

SCHEDULE_TABLE_MAX: int = 64

class EstimateParams:
    """hic.control.surface_estimate.SurfaceEstimateParams (cpp/surface_estimate.hpp)."""

    def __init__(self) -> None: ...
    @property
    def enabled(self) -> bool:
        """Estimate the surface (an EstimatedSurface)."""

    @enabled.setter
    def enabled(self, arg: bool, /) -> None: ...
    @property
    def prior_normal(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """The prior's unit normal n̂_0, world."""

    @property
    def prior_point(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """A point of the prior (the anchor's foot) [m]."""

    @property
    def has_anchor(self) -> bool:
        """The band widens with the tilt from prior_point."""

    @has_anchor.setter
    def has_anchor(self, arg: bool, /) -> None: ...
    @property
    def cos_tilt(self) -> float:
        """The cosine of θ, the tilt uncertainty."""

    @cos_tilt.setter
    def cos_tilt(self, arg: float, /) -> None: ...
    @property
    def tan_tilt(self) -> float:
        """The tangent of θ."""

    @tan_tilt.setter
    def tan_tilt(self, arg: float, /) -> None: ...
    @property
    def offset_uncertainty(self) -> float:
        """The band's offset d [m]."""

    @offset_uncertainty.setter
    def offset_uncertainty(self, arg: float, /) -> None: ...
    @property
    def forgetting(self) -> float:
        """The forgetting factor λ_f per tick."""

    @forgetting.setter
    def forgetting(self, arg: float, /) -> None: ...
    @property
    def alpha(self) -> float:
        """The tracker's normal gain."""

    @alpha.setter
    def alpha(self, arg: float, /) -> None: ...
    @property
    def beta(self) -> float:
        """The tracker's curvature gain."""

    @beta.setter
    def beta(self, arg: float, /) -> None: ...
    @property
    def burn_in(self) -> int:
        """Samples before κ adapts."""

    @burn_in.setter
    def burn_in(self, arg: int, /) -> None: ...
    @property
    def min_force(self) -> float:
        """The least force across the slip for a sample [N]."""

    @min_force.setter
    def min_force(self, arg: float, /) -> None: ...
    @property
    def max_friction(self) -> float:
        """μ_max: a larger force along the slip is no sample."""

    @max_friction.setter
    def max_friction(self, arg: float, /) -> None: ...
    @property
    def min_slip_speed(self) -> float:
        """The least |ẋ| and |ẋ_d| for a sample [m/s]."""

    @min_slip_speed.setter
    def min_slip_speed(self, arg: float, /) -> None: ...
    @property
    def max_step(self) -> float:
        """The largest turn of n̂ in one tick [rad]."""

    @max_step.setter
    def max_step(self, arg: float, /) -> None: ...
    @property
    def max_rate(self) -> float:
        """The largest |dn̂/dt| [rad/s]."""

    @max_rate.setter
    def max_rate(self, arg: float, /) -> None: ...
    @property
    def max_curvature(self) -> float:
        """The largest |κ| [1/m]."""

    @max_curvature.setter
    def max_curvature(self, arg: float, /) -> None: ...
    @property
    def control_period(self) -> float:
        """The control period T [s]."""

    @control_period.setter
    def control_period(self, arg: float, /) -> None: ...
    @property
    def curvature_reference_speed(self) -> float:
        """Below it κ's gain stops growing [m/s]."""

    @curvature_reference_speed.setter
    def curvature_reference_speed(self, arg: float, /) -> None: ...
    @property
    def curvature_innovation_max(self) -> float:
        """The largest |e| on which κ adapts [rad]."""

    @curvature_innovation_max.setter
    def curvature_innovation_max(self, arg: float, /) -> None: ...

    FIELDS: tuple = ...

class EstimateState:
    """hic.control.surface_estimate.SurfaceEstimate (cpp/surface_estimate.hpp)."""

    def __init__(self) -> None: ...
    @property
    def normal(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """n̂_e, unit, world (into the material)."""

    @property
    def point(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """p_e, a point of the estimated surface [m]."""

    @property
    def normal_rate(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """ω_e = dn̂_e/dt, world [1/s]."""

    @property
    def curvature(self) -> float:
        """The local sphere's curvature κ [1/m]."""

    @curvature.setter
    def curvature(self, arg: float, /) -> None: ...
    @property
    def measurements(self) -> int:
        """Force-and-slip samples used so far."""

    @measurements.setter
    def measurements(self, arg: int, /) -> None: ...
    @property
    def measured(self) -> bool:
        """This tick's sample was used."""

    @measured.setter
    def measured(self, arg: bool, /) -> None: ...

    FIELDS: tuple = ...

class Params:
    """Every constant of one compiled step (a StepDescription)."""

    def __init__(self) -> None: ...
    @property
    def m(self) -> int: ...
    @m.setter
    def m(self, arg: int, /) -> None: ...
    @property
    def k(self) -> int: ...
    @k.setter
    def k(self, arg: int, /) -> None: ...
    @property
    def nv(self) -> int: ...
    @nv.setter
    def nv(self, arg: int, /) -> None: ...
    @property
    def nq(self) -> int: ...
    @nq.setter
    def nq(self, arg: int, /) -> None: ...
    @property
    def normal_row(self) -> int: ...
    @normal_row.setter
    def normal_row(self, arg: int, /) -> None: ...
    @property
    def pose(self) -> bool: ...
    @pose.setter
    def pose(self, arg: bool, /) -> None: ...
    @property
    def rotating_frame_terms(self) -> bool: ...
    @rotating_frame_terms.setter
    def rotating_frame_terms(self, arg: bool, /) -> None: ...
    @property
    def surface(self) -> Surface: ...
    @surface.setter
    def surface(self, arg: Surface, /) -> None: ...
    @property
    def dob(self) -> bool: ...
    @dob.setter
    def dob(self, arg: bool, /) -> None: ...
    @property
    def law(self) -> LawParams: ...
    @law.setter
    def law(self, arg: LawParams, /) -> None: ...
    @property
    def has_posture(self) -> bool: ...
    @has_posture.setter
    def has_posture(self, arg: bool, /) -> None: ...
    @property
    def posture(self) -> PostureParams: ...
    @posture.setter
    def posture(self, arg: PostureParams, /) -> None: ...
    @property
    def max_task_inertia(self) -> float: ...
    @max_task_inertia.setter
    def max_task_inertia(self, arg: float, /) -> None: ...
    @property
    def alpha(self) -> float: ...
    @alpha.setter
    def alpha(self, arg: float, /) -> None: ...
    @property
    def min_tangential_speed(self) -> float: ...
    @min_tangential_speed.setter
    def min_tangential_speed(self, arg: float, /) -> None: ...
    @property
    def contact(self) -> ContactParams: ...
    @contact.setter
    def contact(self, arg: ContactParams, /) -> None: ...
    @property
    def control_period(self) -> float: ...
    @control_period.setter
    def control_period(self, arg: float, /) -> None: ...
    @property
    def normal_only_feedback(self) -> bool: ...
    @normal_only_feedback.setter
    def normal_only_feedback(self, arg: bool, /) -> None: ...
    @property
    def schedule(self) -> ScheduleParams: ...
    @schedule.setter
    def schedule(self, arg: ScheduleParams, /) -> None: ...
    @property
    def surface_estimate(self) -> EstimateParams: ...
    @surface_estimate.setter
    def surface_estimate(self, arg: EstimateParams, /) -> None: ...
    @property
    def damping_free(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """B_d out of contact (m used)."""

    @property
    def damping_contact(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """B_d in contact (m used)."""

    @property
    def stiffness(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """K_d (m used)."""

    @property
    def effort_limit(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """Actuator limits (nv used)."""

class DetectorState:
    """The contact detector's memory (cpp/contact.hpp)."""

    def __init__(self) -> None: ...
    @property
    def in_contact(self) -> bool:
        """σ at the last committed step."""

    @in_contact.setter
    def in_contact(self, arg: bool, /) -> None: ...
    @property
    def candidate_ticks(self) -> int:
        """Ticks the wanted state has differed from σ."""

    @candidate_ticks.setter
    def candidate_ticks(self, arg: int, /) -> None: ...
    @property
    def filtered(self) -> float:
        """The low-passed λ [N]."""

    @filtered.setter
    def filtered(self, arg: float, /) -> None: ...
    @property
    def bias(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """The running bias (k used) [N]."""

    @property
    def variance(self) -> float:
        """The running variance [N²]."""

    @variance.setter
    def variance(self, arg: float, /) -> None: ...
    @property
    def samples(self) -> int:
        """Samples behind the bias and variance."""

    @samples.setter
    def samples(self, arg: int, /) -> None: ...
    @property
    def tared(self) -> bool:
        """The bias fixed by a tare."""

    @tared.setter
    def tared(self, arg: bool, /) -> None: ...
    @property
    def fixed_bias(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """The tare's bias (k used) [N]."""

    FIELDS: tuple = ...

    def snapshot(self) -> bytes:
        """The state's bytes."""

    def restore(self, data: bytes) -> None:
        """Set the state from snapshot()'s bytes."""

    def __getstate__(self) -> bytes: ...
    def __setstate__(self, arg: bytes, /) -> None: ...

class State:
    """What a compiled step remembers between ticks."""

    def __init__(self) -> None: ...
    @property
    def has_tangent(self) -> bool: ...
    @has_tangent.setter
    def has_tangent(self, arg: bool, /) -> None: ...
    @property
    def detector(self) -> DetectorState: ...
    @detector.setter
    def detector(self, arg: DetectorState, /) -> None: ...
    @property
    def has_previous(self) -> bool: ...
    @has_previous.setter
    def has_previous(self, arg: bool, /) -> None: ...
    @property
    def has_applied(self) -> bool: ...
    @has_applied.setter
    def has_applied(self, arg: bool, /) -> None: ...
    @property
    def safe_mode(self) -> bool: ...
    @safe_mode.setter
    def safe_mode(self, arg: bool, /) -> None: ...
    @property
    def surface_estimate(self) -> EstimateState: ...
    @surface_estimate.setter
    def surface_estimate(self, arg: EstimateState, /) -> None: ...
    def reset(self) -> None:
        """Forget everything."""

    @property
    def tangent(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """The held tangent (k used)."""

    @property
    def previous_velocity(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """DOB: ẋ of the last step."""

    @property
    def applied(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """DOB: the task force applied last step [N]."""

    @property
    def estimate(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """DOB: Q f_dist [N] (m used)."""

    @property
    def z1(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """DOB: the Q-filter's state."""

    @property
    def z2(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """DOB: the Q-filter's state."""

    @property
    def force_last(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,))]:
        """The last force the step used (k) [N]."""

    def snapshot(self) -> bytes:
        """The state's bytes."""

    def restore(self, data: bytes) -> None:
        """Set the state from snapshot()'s bytes."""

    def __getstate__(self) -> bytes: ...
    def __setstate__(self, arg: bytes, /) -> None: ...

class Output:
    """The results of one compiled step, one buffer."""

    @property
    def buffer(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)]:
        """Every array result, row-major, at the offsets of `fields`."""

    @property
    def fields(self) -> dict:
        """name: (offset, shape) of each array in `buffer`."""

    @property
    def in_contact(self) -> bool: ...
    @property
    def saturated(self) -> bool: ...
    @property
    def contact_gated(self) -> bool: ...
    @property
    def first_contact(self) -> bool: ...
    @property
    def inertia_regularized(self) -> bool: ...
    @property
    def task_scale(self) -> float: ...
    @property
    def force_normal(self) -> float: ...
    @property
    def unstable_rows(self) -> int: ...

class Kernel:
    """The base of hic._core.Step: what a Shell runs."""

class Shell:
    """The compiled step's one-call fast path (cpp/step_shell.hpp) and its Python fallback."""

    def __init__(
        self,
        step: object,
        reference_type: object,
        output_type: object,
        constants: dict,
        force_hold: object,
        selection_free: object,
        selection_contact: object,
        buffer: object,
        force_last: object,
        fallback: object,
        max_force: float,
        ndarray_type: object,
        float64: object,
        probe: object,
        probe_address: int,
        saturation_possible: bool,
    ) -> None: ...
    def step(
        self, q: object | None, v: object | None, force: object | None, reference: object | None
    ) -> object:
        """One step: the output, or the fallback's (which raises the readable error)."""

    @property
    def fast(self) -> bool:
        """Whether numpy's array layout matched (else every call falls back)."""

def log3(
    rotation: Annotated[
        NDArray[numpy.float64], dict(shape=(3, 3), order="C", device="cpu", writable=False)
    ],
) -> tuple:
    """The step's log3 of a rotation (3x3, C order)."""

def is_rotation(
    matrix: Annotated[
        NDArray[numpy.float64], dict(shape=(3, 3), order="C", device="cpu", writable=False)
    ],
) -> bool:
    """The step's check of a reference rotation."""

class Step(Kernel):
    """One controller's compiled step: its model, params, state, output."""

    def __init__(
        self,
        params: Params,
        kinds: Sequence[str],
        parents: Sequence[int],
        axes: Sequence[float],
        placements: Sequence[float],
        masses: Sequence[float],
        levers: Sequence[float],
        rotational_inertias: Sequence[float],
        armature: Sequence[float],
        gravity: Sequence[float],
        frame_joint: int,
        frame_placement: Sequence[float],
    ) -> None: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def params(self) -> Params:
        """The step's constants (read them only)."""

    @property
    def state(self) -> State:
        """The step's live state."""

    @property
    def output(self) -> Output:
        """The last step's results (live)."""

    def call(
        self,
        q: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        v: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        force: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        position_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        velocity_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        acceleration_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        force_desired: float,
        rotation_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(3, 3), order="C", device="cpu", writable=False)
        ],
    ) -> tuple:
        """One step; checks the force and R_d itself."""

    def call_trusted(
        self,
        q: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        v: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        force: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        position_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        velocity_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        acceleration_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        force_desired: float,
        rotation_desired: Annotated[
            NDArray[numpy.float64], dict(shape=(3, 3), order="C", device="cpu", writable=False)
        ],
    ) -> tuple:
        """One step on a force and R_d the caller validated."""

    def reset(self) -> None:
        """Forget the state; the surface estimate (if any) starts again at the prior."""

    def terms(
        self,
        q: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        v: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
    ) -> tuple: ...

PLANT_STATUS_OK: int = 0

PLANT_STATUS_DEGENERATE: int = 1

class PlantRk4:
    """The plant's RK4 steps (aba, kinematics, spring contact) in C++ (cpp/plant.hpp)."""

    def __init__(
        self,
        kinds: Sequence[str],
        parents: Sequence[int],
        axes: Sequence[float],
        placements: Sequence[float],
        masses: Sequence[float],
        levers: Sequence[float],
        rotational_inertias: Sequence[float],
        armature: Sequence[float],
        gravity: Sequence[float],
        frame_joint: int,
        frame_placement: Sequence[float],
        surface: Surface,
        stiffness: float,
        friction: float,
        slope: float,
        damping: Sequence[float],
    ) -> None: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    def load(
        self,
        q: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        v: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
    ) -> int:
        """Set the state to (q, v) and evaluate the contact; a status."""

    def steps(
        self,
        tau: Annotated[
            NDArray[numpy.float64], dict(shape=(None,), order="C", device="cpu", writable=False)
        ],
        dt: float,
        steps: int,
    ) -> int:
        """`steps` RK4 steps of `dt` with `tau` held; a status."""

    @property
    def q(self) -> Annotated[NDArray[numpy.float64], dict(writable=False)]: ...
    @property
    def v(self) -> Annotated[NDArray[numpy.float64], dict(writable=False)]: ...
    @property
    def force_normal(self) -> float: ...
    @property
    def depth(self) -> float: ...
    @property
    def force(self) -> Annotated[NDArray[numpy.float64], dict(writable=False)]: ...
    @property
    def position(self) -> Annotated[NDArray[numpy.float64], dict(writable=False)]: ...
    @property
    def in_contact(self) -> bool: ...
    @property
    def jacobian(self) -> Annotated[NDArray[numpy.float64], dict(writable=False)]: ...
    @property
    def degenerate_position(self) -> Annotated[NDArray[numpy.float64], dict(writable=False)]: ...
