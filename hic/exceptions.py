"""The exception hierarchy of hic.

Every error the library raises on purpose derives from :class:`HicError`, so
that ``except hic.HicError`` catches all of them and nothing else. Each
subclass is named after the condition, carries structured fields and builds
its own message, naming the argument and what was expected.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class HicError(Exception):
    """Root of every exception raised by hic."""


class InvalidInput(HicError, ValueError):
    """An argument has the wrong shape, type or value.

    Attributes:
        argument: Name of the offending argument.
        expected: What was expected, in words.
        got: What was received, in words.
    """

    def __init__(self, argument: str, expected: str, got: str) -> None:
        self.argument = argument
        self.expected = expected
        self.got = got
        super().__init__(f"{argument}: expected {expected}, got {got}")


class InvalidShape(InvalidInput):
    """An array argument does not have the expected shape."""


class NonFiniteInput(InvalidInput):
    """An array argument holds NaN or infinity."""

    def __init__(self, argument: str, indices: Sequence[int]) -> None:
        self.indices = tuple(int(i) for i in indices)
        super().__init__(argument, "finite values", f"NaN or Inf at indices {list(self.indices)}")


class InvalidParameter(InvalidInput):
    """A model, geometry, timing or environment parameter is out of range."""


class InvalidGains(InvalidParameter):
    """An impedance or observer gain (α, B_d, K_d, Q cut-off) is out of range."""


class FrameNotFound(HicError, KeyError):
    """A frame name is not in the robot model.

    Attributes:
        frame: The name that was asked for.
        available: The frame names the model has.
        argument: The argument that named it (``"end_effector_frame"``,
            ``"frame"``, ``"parent_frame"``, ``"replacing"``).
    """

    def __init__(
        self, frame: str, available: Sequence[str], argument: str = "end_effector_frame"
    ) -> None:
        self.frame = frame
        self.available = tuple(available)
        self.argument = argument
        super().__init__(frame)

    def __str__(self) -> str:
        return (
            f"{self.argument}: frame {self.frame!r} is not in the model; "
            f"available frames: {', '.join(self.available)}"
        )


class RobotNotFound(HicError, LookupError):
    """A robot name is neither shipped with hic nor in example-robot-data.

    Attributes:
        name: The name that was asked for.
        available: The robot names that can be loaded.
    """

    def __init__(self, name: str, available: Sequence[str]) -> None:
        self.name = name
        self.available = tuple(available)
        super().__init__(
            f"robot {name!r} is unknown; available robots: {', '.join(self.available)}"
        )


class ScenarioNotFound(HicError, LookupError):
    """A scenario name is not in :data:`hic.apps.scenarios.SCENARIOS`.

    Attributes:
        name: The name that was asked for.
        available: The scenario names that exist.
    """

    def __init__(self, name: str, available: Sequence[str]) -> None:
        self.name = name
        self.available = tuple(available)
        super().__init__(
            f"scenario {name!r} is unknown; available scenarios: {', '.join(self.available)}"
        )


class WorkspaceError(HicError, ValueError):
    """A task cannot be carried out by the robot; reported before a run starts.

    Raised when a path point is out of reach, needs a configuration outside
    the joint limits, or when the path does not meet the surface it is to
    press on.

    Attributes:
        what: The offending object (e.g. ``"path point at t = 2.1 s"``).
        reason: Why it cannot be done.
    """

    def __init__(self, what: str, reason: str) -> None:
        self.what = what
        self.reason = reason
        super().__init__(f"{what}: {reason}")


class RobotDescriptionError(HicError):
    """A URDF file is missing or cannot be parsed.

    Attributes:
        path: The file that failed.
        reason: Why it failed.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"URDF {path!r}: {reason}")


class DegenerateSurface(HicError, ValueError):
    """The surface gradient vanishes, so the normal of Eq. (2) is undefined.

    Attributes:
        point: The point where the gradient was evaluated, world frame [m].
        gradient_norm: The norm of the gradient there.
    """

    def __init__(self, point: Sequence[float], gradient_norm: float) -> None:
        self.point = tuple(float(p) for p in point)
        self.gradient_norm = float(gradient_norm)
        super().__init__(
            f"surface gradient is zero at point {list(self.point)} "
            f"(|grad phi| = {self.gradient_norm:.3g}): the normal of Eq. (2) is undefined"
        )


class SurfaceNotObservable(HicError, ValueError):
    """The data cannot tell where the surface is (no sliding contact with force).

    The normal is observable from force and motion only while the end
    effector slides under a contact force (:mod:`hic.control.surface_estimate`):
    at rest, static friction hides it in the force.

    Attributes:
        samples: How many samples were given.
        usable: How many of them slid under enough force (too few).
        reason: What was missing, in words.
    """

    def __init__(self, samples: int, usable: int, reason: str) -> None:
        self.samples, self.usable, self.reason = int(samples), int(usable), reason
        super().__init__(
            f"the surface is not observable: {usable} of {samples} samples slide under a "
            f"contact force ({reason})"
        )


class NotSetUp(HicError, RuntimeError):
    """An object was used before the call that configures it.

    Attributes:
        what: The object.
        call: The call that must come first.
    """

    def __init__(self, what: str, call: str) -> None:
        self.what = what
        self.call = call
        super().__init__(f"{what} is not set up: call {call} first")


class BackendStateUnavailable(HicError, AttributeError):
    """A part of the readable step was asked for while the compiled step runs.

    Attributes:
        part: The attribute asked for (``"detector"``, ``"frame"``).
        backend: The backend that runs the step.
    """

    def __init__(self, part: str, backend: str) -> None:
        self.part = part
        self.backend = backend
        super().__init__(
            f"controller.{part} exists only with backend='python' (this controller runs "
            f"backend={backend!r}): read controller.state, the same under either backend"
        )


class MissingDependency(HicError, ImportError):
    """An optional dependency is not installed.

    Attributes:
        package: The missing package.
        extra: The hic extra that installs it.
    """

    def __init__(self, package: str, extra: str) -> None:
        self.package = package
        self.extra = extra
        super().__init__(
            f"{package} is required for this; install it with: pip install 'hic[{extra}]'"
        )


class InverseKinematicsFailed(HicError):
    """No configuration reaches the target within tolerance.

    Attributes:
        target: The target position [m].
        residual: Remaining position error [m].
    """

    def __init__(self, target: Sequence[float], residual: float) -> None:
        self.target = np.asarray(target, dtype=float)
        self.residual = residual
        super().__init__(
            f"inverse kinematics: target {np.round(target, 4).tolist()} not reached "
            f"(residual {residual:.3g} m); it may be outside the workspace"
        )


class SingularConfiguration(HicError, ArithmeticError):
    """The task Jacobian is singular, so W = (J M⁻¹ Jᵀ)⁻¹ of Eq. (9) does not exist.

    Raised instead of returning a torque that is not finite.

    Attributes:
        q: The joint configuration.
        reason: What failed.
    """

    def __init__(self, q: Sequence[float], reason: str) -> None:
        self.q = tuple(float(x) for x in q)
        self.reason = reason
        super().__init__(f"singular configuration q = {[round(x, 6) for x in self.q]}: {reason}")


class NonFiniteResult(HicError, ArithmeticError):
    """A control step produced a non-finite value from finite inputs.

    Raised before any torque is returned and before any internal state is
    updated; huge inputs (an overflow) or a nearly singular W are the usual
    causes.

    Attributes:
        quantity: What was not finite.
    """

    def __init__(self, quantity: str) -> None:
        self.quantity = quantity
        super().__init__(
            f"{quantity} is not finite although every input was: an overflow from huge "
            "inputs or a nearly singular task inertia W"
        )


class ViewerError(HicError, RuntimeError):
    """The MeshCat server or the headless browser failed, or the viewer is closed.

    Attributes:
        reason: What failed.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f"viewer: {reason}")


class RedundancyWarning(UserWarning):
    """The task has fewer coordinates than the robot has joints (m < nv)."""


class UnstableContact(InvalidGains):
    """Gains that cannot hold a stable contact at the control period.

    Raised by the discrete-time design helpers of :mod:`hic.control.stability` when
    no gain in the searched range is stable, and by the command line when a
    user's fixed gains are predicted unstable before a run.

    Attributes:
        argument: The gain (or parameter) that breaks the limit.
        expected: The limit it breaks, in words (with a stable value).
        got: The value given and the predicted margin.
    """


class SensorFault(HicError, RuntimeError):
    """A sensor gave no usable sample for longer than the controller may bridge.

    Attributes:
        sensor: Which measurement failed (``"force"``).
        duration_s: How long it has been invalid [s].
        limit_s: The longest outage the controller bridges [s].
    """

    def __init__(self, sensor: str, duration_s: float, limit_s: float) -> None:
        self.sensor = sensor
        self.duration_s = float(duration_s)
        self.limit_s = float(limit_s)
        super().__init__(
            f"{sensor}: no valid sample for {self.duration_s * 1e3:.1f} ms, longer than the "
            f"{self.limit_s * 1e3:.1f} ms the controller holds the last valid value "
            "(ContactDetection.max_force_hold_s)"
        )


class PlantDiverged(HicError, ArithmeticError):
    """The simulated plant left every physical bound (energy, penetration, finiteness).

    Attributes:
        time_s: Simulated time when it was detected [s].
        reason: What went out of bounds and the likely cause.
    """

    def __init__(self, time_s: float, reason: str) -> None:
        self.time_s = float(time_s)
        self.reason = reason
        super().__init__(f"plant diverged at t = {self.time_s:.4f} s: {reason}")


class ContactStabilityWarning(UserWarning):
    """Contact gains predicted unstable (or poorly damped) at the control period."""


class InstabilityDetected(ContactStabilityWarning, HicError):
    """A growing oscillation or a stall at the torque limits, seen by the watchdog.

    :class:`~hic.control.watchdog.Watchdog` issues it as a warning by default
    and raises it with ``reaction="raise"`` (it is a :class:`HicError` too).

    Attributes:
        tick: The control tick at which it was detected (0: the first compute).
        channel: What grew, e.g. ``"joint 3 velocity"`` or ``"normal force"``.
        growth_per_tick: Amplitude growth rate [1/tick] (0 for a stall).
        reason: The evidence, in words.
    """

    def __init__(self, tick: int, channel: str, growth_per_tick: float, reason: str) -> None:
        self.tick = int(tick)
        self.channel = channel
        self.growth_per_tick = float(growth_per_tick)
        self.reason = reason
        super().__init__(f"instability at tick {self.tick} on the {channel}: {reason}")


class SensorFaultWarning(UserWarning):
    """A sensor sample was invalid and the controller bridged it (held the last value)."""


class OutsideJointLimits(InverseKinematicsFailed, WorkspaceError):
    """The IK reached its target only by leaving the joint limits.

    Raised by :mod:`hic.model.inverse_kinematics` when no attempt within the limits
    converges but the unconstrained iteration from the same start does: the
    target is out of reach within the limits, or (when the message says
    "another branch") reachable within them only on another branch than the
    start's. Both an :class:`InverseKinematicsFailed` (what the IK callers
    catch) and a :class:`WorkspaceError` (a task the robot cannot carry out).

    Attributes:
        target: The target position [m].
        residual: Smallest error reached within the limits [m, rad].
        joints: Names of the joints that the unconstrained solution takes
            outside their limits.
        what: ``"inverse kinematics: target [...]"`` (as a :class:`WorkspaceError`).
        reason: Why it cannot be done.
    """

    def __init__(
        self, target: Sequence[float], residual: float, joints: Sequence[str], details: str
    ) -> None:
        self.target = np.asarray(target, dtype=float)
        self.residual = residual
        self.joints = tuple(joints)
        self.what = f"inverse kinematics: target {np.round(target, 4).tolist()}"
        self.reason = (
            f"not reached within the joint limits (residual {residual:.3g} m); the "
            f"unconstrained iteration reaches it with {details}"
        )
        Exception.__init__(self, f"{self.what} {self.reason}")


class MissingMeshWarning(UserWarning):
    """A mesh file of a URDF's visual geometry was not found; the robot is shown without it."""


class ResourceLimitExceeded(InvalidParameter):
    """A run would take more time or memory than hic's resource limits allow.

    Raised before any work: by :class:`hic.Plant` (substeps per control
    period above :data:`hic.sim.plant.MAX_SUBSTEPS_PER_PERIOD`), by
    :func:`hic.simulate` (plant substeps in total above
    :data:`hic.sim.loop.MAX_PLANT_SUBSTEPS`, or a log larger than
    :data:`hic.sim.loop.MAX_LOG_BYTES`) and by the command line, which
    names the flag. Pass ``resource_limits=False`` (``--no-resource-limits``
    on the command line, or ``with hic.sim.loop.resource_limits(False):``)
    to go past a limit on purpose.

    Attributes:
        argument: The argument (or flag) that makes the run too large.
        expected: The limit, in words, with the constant that sets it.
        got: The estimated size of the run.
    """


class OutputPathError(InvalidInput):
    """An output file (``--json``, ``--plot``, ``--html``) cannot be written.

    The command line checks every output path before the first simulation
    and reports a write that still fails (a full disk) with the same class;
    either way nothing is left half-written.

    Attributes:
        argument: The flag.
        expected: What a usable output path is.
        got: The path and why it is not usable.
    """


class NoContactWarning(UserWarning):
    """The reference has been inside the surface for a while and no contact was made."""


class UnlimitedEffortWarning(UserWarning):
    """The robot has no finite effort limit: the controller can saturate no torque."""


class SurfaceBandWarning(UserWarning):
    """An estimated surface's band covers where the arm starts: the force tare cannot run there."""


class StartStateWarning(UserWarning):
    """A controller's first step sees a configuration outside the model's joint limits."""
