"""hic: hybrid impedance control for free and contact motion, on Pinocchio.

The public API re-exported here covers one control step and the plant to
close the loop around it::

    robot = hic.load_robot("planar_2link")
    controller = hic.HybridImpedanceController(robot, hic.Plane((5, 1, 0), -2.0))
    output = controller.compute(q, v, force, reference)   # output.tau [N m]
"""

from importlib.metadata import PackageNotFoundError, version

from hic.constraint_frame import ConstraintFrame, compute_constraint_rotation
from hic.contact import ContactDetection, ContactDetector
from hic.controller import ControlOutput, HybridImpedanceController
from hic.environment import SpringEnvironment
from hic.exceptions import (
    ContactStabilityWarning,
    DegenerateSurface,
    FrameNotFound,
    HicError,
    InvalidGains,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    InverseKinematicsFailed,
    MissingDependency,
    MissingMeshWarning,
    NonFiniteInput,
    NonFiniteResult,
    NotSetUp,
    OutputPathError,
    OutsideJointLimits,
    PlantDiverged,
    RedundancyWarning,
    ResourceLimitExceeded,
    RobotDescriptionError,
    RobotNotFound,
    ScenarioNotFound,
    SensorFault,
    SensorFaultWarning,
    SingularConfiguration,
    StartStateWarning,
    UnstableContact,
    ViewerError,
    WorkspaceError,
)
from hic.gains import ImpedanceGains, ObserverParams, force_damping_for_ratio
from hic.kinematics import solve_position_ik
from hic.laws import ControlLaw, DisturbanceObserverLaw, ModelBasedLaw
from hic.log_io import load_log, save_log
from hic.metrics import RunMetrics, compute_metrics
from hic.plant import Plant, PlantState
from hic.plotting import figure_for_log, plot_log
from hic.posture import NullSpacePosture, PostureGains
from hic.qfilter import QFilter
from hic.reference import TaskReference
from hic.robot import JointState, RobotModel
from hic.robots import available_robots, load_robot
from hic.saturation import compute_saturated_torque
from hic.scenarios import (
    PreparedScenario,
    Scenario,
    get_scenario,
    prepare_scenario,
    run_scenario,
    scenario_cases,
)
from hic.selection import Selection, compute_selection
from hic.sensing import FaultySensor, IdealSensor, Measurement, Sensor, SensorFaults, bias_along
from hic.simulation import LogRecorder, SimulationLog, Tick, simulate
from hic.stability import (
    ContactLoop,
    ContactStability,
    contact_stability,
    design_force_damping,
    effective_normal_inertia,
)
from hic.study import (
    Case,
    CaseResult,
    StudyConfig,
    format_table,
    paper_cases,
    run_case,
    single_case,
)
from hic.surfaces import Cylinder, ImplicitSurface, Plane, Sphere, Surface
from hic.task_space import TaskAxes, TaskDynamics
from hic.trajectory import (
    CircleTrajectory,
    ForceProfile,
    LineTrajectory,
    SequenceTrajectory,
    Trajectory,
    approach_then,
)

try:
    __version__ = version("hic")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"


def __getattr__(name: str) -> object:
    """``hic.benchmark`` and ``hic.run_benchmark``, imported on first use, not by ``import hic``."""
    if name in ("benchmark", "run_benchmark"):
        from importlib import import_module

        module = import_module("hic.benchmark")
        return module if name == "benchmark" else module.run_benchmark
    raise AttributeError(f"module 'hic' has no attribute {name!r}")


__all__ = [
    "Case",
    "CaseResult",
    "CircleTrajectory",
    "ConstraintFrame",
    "ContactDetection",
    "ContactDetector",
    "ContactLoop",
    "ContactStability",
    "ContactStabilityWarning",
    "ControlLaw",
    "ControlOutput",
    "Cylinder",
    "DegenerateSurface",
    "DisturbanceObserverLaw",
    "FaultySensor",
    "ForceProfile",
    "FrameNotFound",
    "HicError",
    "HybridImpedanceController",
    "IdealSensor",
    "ImpedanceGains",
    "ImplicitSurface",
    "InvalidGains",
    "InvalidInput",
    "InvalidParameter",
    "InvalidShape",
    "InverseKinematicsFailed",
    "JointState",
    "LineTrajectory",
    "LogRecorder",
    "Measurement",
    "MissingDependency",
    "MissingMeshWarning",
    "ModelBasedLaw",
    "NonFiniteInput",
    "NonFiniteResult",
    "NotSetUp",
    "NullSpacePosture",
    "ObserverParams",
    "OutputPathError",
    "OutsideJointLimits",
    "Plane",
    "Plant",
    "PlantDiverged",
    "PlantState",
    "PostureGains",
    "PreparedScenario",
    "QFilter",
    "RedundancyWarning",
    "ResourceLimitExceeded",
    "RobotDescriptionError",
    "RobotModel",
    "RobotNotFound",
    "RunMetrics",
    "Scenario",
    "ScenarioNotFound",
    "Selection",
    "Sensor",
    "SensorFault",
    "SensorFaultWarning",
    "SensorFaults",
    "SequenceTrajectory",
    "SimulationLog",
    "SingularConfiguration",
    "Sphere",
    "SpringEnvironment",
    "StartStateWarning",
    "StudyConfig",
    "Surface",
    "TaskAxes",
    "TaskDynamics",
    "TaskReference",
    "Tick",
    "Trajectory",
    "UnstableContact",
    "ViewerError",
    "WorkspaceError",
    "__version__",
    "approach_then",
    "available_robots",
    "bias_along",
    "compute_constraint_rotation",
    "compute_metrics",
    "compute_saturated_torque",
    "compute_selection",
    "contact_stability",
    "design_force_damping",
    "effective_normal_inertia",
    "figure_for_log",
    "force_damping_for_ratio",
    "format_table",
    "get_scenario",
    "load_log",
    "load_robot",
    "paper_cases",
    "plot_log",
    "prepare_scenario",
    "run_benchmark",
    "run_case",
    "run_scenario",
    "save_log",
    "scenario_cases",
    "simulate",
    "single_case",
    "solve_position_ik",
]
