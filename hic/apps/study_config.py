"""The parameters of the paper's Section 4 study: the arm, the plane, the path and the gains."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hic._validation import as_vector, check_count, check_positive
from hic.apps.surface_error import SURFACE_MODES, RoughSurface, SurfaceError
from hic.control.contact import ContactDetection
from hic.control.gains import ImpedanceGains
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.surfaces import Plane, Surface
from hic.sim.environment import DEFAULT_FRICTION_SLOPE, SpringEnvironment
from hic.sim.factory import PLANTS
from hic.sim.integrators import check_integrator
from hic.sim.sensing import SensorFaults
from hic.trajectory import LineTrajectory

ELBOW_GUESSES = {"down": (0.0, 1.5), "up": (0.5, -1.7)}
"""IK guesses [rad] of the two branches of the 2-link arm at the path's start:
elbow below the shoulder (the default, q = (−0.63, 1.69) rad) or above it
(q = (0.47, −1.69) rad)."""

PAPER_SURFACE = Plane(normal=(5.0, 1.0, 0.0), offset=-2.0)
"""The environment of the paper's Fig. 4, φ(x) = 5x + y − 2 (x, y in m)."""


@dataclass(frozen=True)
class StudyConfig:
    """Parameters of the paper's study; the defaults are the paper's.

    Attributes:
        alpha: α of Eq. (10).
        damping_position: B_pd [N s/m].
        damping_force: B_fd [N s/m].
        impedance_stiffness: K_d [N/m].
        environment_stiffness: k_e [N/m] (100 N/mm = 1e5 N/m).
        force_desired: λ_d [N].
        control_rate_hz: Control rate [Hz].
        substeps: Plant integration steps per control period; None
            (default) for the integrator's (:class:`hic.Plant`: RK4 4, more
            for a stiff wall or friction; Euler the paper's 100).
        integrator: The plant's integrator, ``"rk4"`` (default) or
            ``"euler"`` (the paper's semi-implicit Euler; :class:`hic.Plant`).
        q_cutoff_hz: −3 dB frequency of the Q-filter, Eq. (19) [Hz].
        mass_scale: Nominal-model masses and inertias as a multiple of the
            true ones, for the model-error cases.
        start: Start of the straight-line path, shape (2,) [m] (free space).
        end: End of the path, shape (2,) [m] (past the surface).
        move_start_s: Time the motion starts [s].
        move_duration_s: Travel time along the line [s].
        duration_s: Simulated time [s].
        elbow_guess: Initial guess for the inverse kinematics of ``start``
            [rad], which selects the elbow branch: the default (0, 1.5) gives
            the paper's figure, the elbow below the shoulder ("down"; see
            :data:`ELBOW_GUESSES`).
        sensor_faults: Faults of the simulated sensors (none by default:
            the paper's ideal sensor).
        contact_detection: The controller's contact detection; None uses
            hic's robust default (:class:`~hic.control.contact.ContactDetection`).
        damping_ratio: If given, B_fd is designed per case in discrete time
            for this damping ratio ζ of the contact mode
            (:func:`hic.control.gains.force_damping_for_ratio`, with the case's law
            and model error and W_nn at the first contact point) instead of
            ``damping_force``.
        plant: The simulated plant, ``"hic"`` or ``"mujoco"``
            (:func:`hic.sim.factory.make_plant`).
        friction: Coulomb coefficient μ of the surface (0: frictionless, the
            paper); both plants apply it (:class:`~hic.sim.environment.SpringEnvironment`).
        friction_slope: Slope c of hic's regularised Coulomb law [N s/m].
        tangential_force_feedback: What the controller's tangential rows feed
            back: ``"measured"`` (the paper) or ``"normal_only"``
            (:class:`~hic.control.controller.HybridImpedanceController`).
        surface_tilt_deg: The tilt of the controller's prior of the plane
            [deg] (:class:`~hic.apps.surface_error.SurfaceError`).
        surface_offset_mm: How far into the material the prior lies [mm].
        surface_mode: What the controller is told of the plane: ``"true"``
            (default: the paper's plane, whatever the error), ``"prior"``
            (the prior as exact) or ``"estimate"`` (an EstimatedSurface on
            the prior; :mod:`hic.apps.surface_error`). Not ``"true"`` and
            with sensor noise, the controller is told the noise
            (:meth:`controller_detection`).
    """

    alpha: float = 0.8
    damping_position: float = 40.0
    damping_force: float = 100.0
    impedance_stiffness: float = 400.0
    environment_stiffness: float = 1.0e5
    force_desired: float = 20.0
    control_rate_hz: float = 500.0
    substeps: int | None = None
    integrator: str = "rk4"
    q_cutoff_hz: float = 60.0
    mass_scale: float = 0.5
    start: tuple[float, float] = (0.38, -0.03)
    end: tuple[float, float] = (0.37, 0.23)
    move_start_s: float = 0.2
    move_duration_s: float = 2.0
    duration_s: float = 3.0
    elbow_guess: tuple[float, float] = field(default=(0.0, 1.5))
    sensor_faults: SensorFaults = field(default_factory=SensorFaults)
    contact_detection: ContactDetection | None = None
    damping_ratio: float | None = None
    plant: str = "hic"
    friction: float = 0.0
    friction_slope: float = DEFAULT_FRICTION_SLOPE
    tangential_force_feedback: str = "measured"
    surface_tilt_deg: float = 0.0
    surface_offset_mm: float = 0.0
    surface_mode: str = "true"

    def __post_init__(self) -> None:
        for name in ("control_rate_hz", "q_cutoff_hz", "mass_scale", "move_duration_s"):
            check_positive(name, getattr(self, name))
        check_positive("duration_s", self.duration_s)
        if self.substeps is not None:
            object.__setattr__(self, "substeps", check_count("substeps", self.substeps))
        check_integrator(self.integrator)
        if self.move_start_s < 0.0 or not np.isfinite(self.move_start_s):
            raise InvalidInput("move_start_s", "a finite time >= 0 [s]", repr(self.move_start_s))
        object.__setattr__(self, "start", tuple(as_vector("start", self.start, 2).tolist()))
        object.__setattr__(self, "end", tuple(as_vector("end", self.end, 2).tolist()))
        if not isinstance(self.sensor_faults, SensorFaults):
            raise InvalidInput(
                "sensor_faults", "a hic.sim.SensorFaults", type(self.sensor_faults).__name__
            )
        if self.contact_detection is not None and not isinstance(
            self.contact_detection, ContactDetection
        ):
            raise InvalidInput(
                "contact_detection",
                "a hic.ContactDetection or None",
                type(self.contact_detection).__name__,
            )
        if self.damping_ratio is not None:
            check_positive("damping_ratio", self.damping_ratio)
        if self.plant not in PLANTS:
            raise InvalidInput("plant", f"one of {list(PLANTS)}", repr(self.plant))
        try:
            self.surface_error  # noqa: B018 (validates the tilt and the offset)
        except InvalidInput as err:
            name = {"tilt_deg": "surface_tilt_deg", "offset_m": "surface_offset_mm"}[err.argument]
            raise InvalidParameter(name, err.expected, err.got) from err
        if self.surface_mode not in SURFACE_MODES:
            raise InvalidInput(
                "surface_mode", f"one of {list(SURFACE_MODES)}", repr(self.surface_mode)
            )
        # Gains and friction are validated by the objects they build.
        self.gains()
        self.environment()

    @property
    def control_period(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate_hz

    def trajectory(self) -> LineTrajectory:
        """The straight path from ``start`` to ``end`` with λ_d, minimum-jerk timing."""
        return LineTrajectory(
            self.start,
            self.end,
            self.move_duration_s,
            start_time=self.move_start_s,
            force_normal=self.force_desired,
        )

    @property
    def surface_error(self) -> SurfaceError:
        """The prior's error (:class:`~hic.apps.surface_error.SurfaceError`)."""
        return SurfaceError(self.surface_tilt_deg, self.surface_offset_mm * 1e-3)

    def controller_surface(self) -> Surface:
        """The controller's surface: the paper's plane, or what ``surface_mode`` makes of it."""
        if self.surface_mode == "true":
            return PAPER_SURFACE
        rough = RoughSurface.of(PAPER_SURFACE, self.trajectory(), self.surface_error, 2)
        return rough.controller_surface(self.surface_mode)

    def controller_detection(self) -> ContactDetection | None:
        """The controller's contact detection: ``contact_detection``, or told the noise.

        A controller that does not know the plane (``surface_mode`` not
        ``"true"``) is told the sensor's noise σ when there is some: the
        band of plausible planes may cover where the tare would run.
        """
        if self.contact_detection is not None or self.surface_mode == "true":
            return self.contact_detection
        noise = self.sensor_faults.force_noise
        return ContactDetection(noise_std=noise) if noise > 0.0 else None

    def environment(self) -> SpringEnvironment:
        """The spring environment behind the paper's plane, with the friction."""
        return SpringEnvironment(
            PAPER_SURFACE,
            self.environment_stiffness,
            friction=self.friction,
            friction_slope=self.friction_slope,
        )

    def gains(self) -> ImpedanceGains:
        """The target impedance of Eq. (10)."""
        return ImpedanceGains(
            alpha=self.alpha,
            damping_position=self.damping_position,
            damping_force=self.damping_force,
            stiffness=self.impedance_stiffness,
        )


__all__ = ["ELBOW_GUESSES", "PAPER_SURFACE", "StudyConfig"]
