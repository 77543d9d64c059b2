"""hic: hybrid impedance control for free and contact motion, on Pinocchio.

The top level holds what a newcomer needs to load a robot, describe a
surface, build the controller, close the loop, log, plot and view::

    robot = hic.load_robot("planar_2link")
    controller = hic.HybridImpedanceController(robot, hic.Plane((5, 1, 0), -2.0))
    output = controller.compute(q, v, force, reference)   # output.tau [N m]

Everything else lives in its layer, each importing only the ones before it:
:mod:`hic.model` (robot, task space, surfaces, IK) -> :mod:`hic.control`
(the controller, its parts, the laws, the stability design, the step's two
backends) -> :mod:`hic.trajectory` -> :mod:`hic.logs` (logs, recording,
files, metrics) -> :mod:`hic.sim` (plants, sensors, the simulate loop) ->
:mod:`hic.apps` (the paper's study, scenarios, plots, sweeps, benchmarks,
the viewer and the command line). The errors are in :mod:`hic.exceptions`.
A name that used to be at the top level still works for one release, with a
``DeprecationWarning`` naming its new place.
"""

from hic import _moved
from hic._version import __version__
from hic.control.approach import GuardedApproach
from hic.control.contact import ContactDetection
from hic.control.controller import ControlOutput, HybridImpedanceController
from hic.control.gains import ImpedanceGains, ObserverParams, force_damping_for_ratio
from hic.control.posture import NullSpacePosture, PostureGains
from hic.control.reference import TaskReference
from hic.control.scheduled_gains import ScheduledGains
from hic.control.watchdog import WatchdogSettings
from hic.exceptions import HicError
from hic.logs.io import load_log, save_log
from hic.logs.log import SimulationLog
from hic.logs.metrics import compute_metrics
from hic.logs.recording import LogRecorder
from hic.logs.stiffness import estimate_contact_stiffness
from hic.model.estimated_surface import EstimatedSurface
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import available_robots, load_robot
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface
from hic.model.task_space import TaskAxes
from hic.model.wrist_sensor import WristSensor
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import simulate
from hic.sim.path_check import check_path
from hic.sim.plant import Plant
from hic.trajectory import (
    CircleTrajectory,
    LineTrajectory,
    SplineTrajectory,
    approach_from_current,
    approach_then,
)

_moved.install()

_OPTIONAL = {
    "MujocoPlant": "hic.sim.mujoco_plant",  # the mujoco extra
    "Viewer": "hic.apps.visualization",  # the viz extra
    "plot_log": "hic.apps.plotting",  # the plot extra (matplotlib, imported when called)
}
"""Top-level names imported on first use, so that ``import hic`` needs no optional extra."""

_MOVED_NAMES = {
    **dict.fromkeys(
        "Case CaseResult StudyConfig format_table paper_cases run_case single_case".split(),
        "hic.apps.study",
    ),
    **dict.fromkeys(
        "PreparedScenario Scenario get_scenario prepare_scenario run_scenario "
        "scenario_cases".split(),
        "hic.apps.scenarios",
    ),
    "figure_for_log": "hic.apps.plotting",
    "run_benchmark": "hic.apps.bench",
    **dict.fromkeys(
        "ConstraintFrame compute_constraint_rotation ContactDetector ControlLaw "
        "DisturbanceObserverLaw ModelBasedLaw QFilter compute_saturated_torque Selection "
        "compute_selection".split(),
        "hic.control",
    ),
    **dict.fromkeys(
        "ContactLoop ContactStability contact_stability design_force_damping "
        "effective_normal_inertia".split(),
        "hic.control.stability",
    ),
    **dict.fromkeys(
        "ContactStabilityWarning DegenerateSurface FrameNotFound InvalidGains InvalidInput "
        "InvalidParameter InvalidShape InverseKinematicsFailed MissingDependency "
        "MissingMeshWarning NonFiniteInput NonFiniteResult NotSetUp OutputPathError "
        "OutsideJointLimits PlantDiverged RedundancyWarning ResourceLimitExceeded "
        "RobotDescriptionError RobotNotFound ScenarioNotFound SensorFault SensorFaultWarning "
        "SingularConfiguration StartStateWarning UnstableContact ViewerError "
        "WorkspaceError".split(),
        "hic.exceptions",
    ),
    "RunMetrics": "hic.logs",
    **dict.fromkeys("JointState ImplicitSurface TaskDynamics".split(), "hic.model"),
    **dict.fromkeys(
        "Tick PlantState FaultySensor IdealSensor Measurement Sensor SensorFaults "
        "bias_along".split(),
        "hic.sim",
    ),
    **dict.fromkeys("Trajectory ForceProfile SequenceTrajectory".split(), "hic.trajectory"),
}
"""Names that left the top level in 0.2, and the module that has them now."""


def __getattr__(name: str) -> object:
    """The optional top-level names on first use; moved names with a ``DeprecationWarning``."""
    from importlib import import_module

    if name in _OPTIONAL:
        value = getattr(import_module(_OPTIONAL[name]), name)
        globals()[name] = value
        return value
    if name in _MOVED_NAMES or name == "benchmark":
        import warnings

        if name == "benchmark":  # the package hic.benchmark, now hic.apps.bench
            warnings.warn(
                "hic.benchmark moved to hic.apps.bench; the old name works until the next release",
                DeprecationWarning,
                stacklevel=2,
            )
            return import_module("hic.apps.bench")
        place = _MOVED_NAMES[name]
        warnings.warn(
            f"hic.{name} moved to {place}.{name}; the top-level name works until the next release",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(import_module(place), name)
    raise AttributeError(f"module 'hic' has no attribute {name!r}")


__all__ = [
    "CircleTrajectory",
    "ContactDetection",
    "ControlOutput",
    "Cylinder",
    "EstimatedSurface",
    "GuardedApproach",
    "HicError",
    "HybridImpedanceController",
    "ImpedanceGains",
    "LineTrajectory",
    "LogRecorder",
    "MujocoPlant",
    "NullSpacePosture",
    "ObserverParams",
    "Plane",
    "Plant",
    "PostureGains",
    "RobotModel",
    "ScheduledGains",
    "SimulationLog",
    "Sphere",
    "SplineTrajectory",
    "SpringEnvironment",
    "Surface",
    "TaskAxes",
    "TaskReference",
    "Viewer",
    "WatchdogSettings",
    "WristSensor",
    "__version__",
    "approach_from_current",
    "approach_then",
    "available_robots",
    "check_path",
    "compute_metrics",
    "estimate_contact_stiffness",
    "force_damping_for_ratio",
    "load_log",
    "load_robot",
    "plot_log",
    "save_log",
    "simulate",
    "solve_position_ik",
]
