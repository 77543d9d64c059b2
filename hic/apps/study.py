"""The paper's Section 4 study: the 2-link arm pressing on φ = 5x + y − 2.

Three cases (the paper's two, plus the one it calls unacceptable):

1. ``ideal-model-based``: perfect model, the model-based law Eq. (14);
2. ``dob-model-error``: nominal masses scaled by ``mass_scale``, the DOB law
   Eqs. (15)-(19);
3. ``model-based-model-error``: the same model error with Eq. (14).

The study's parts: :mod:`hic.apps.study_config` (:class:`StudyConfig`),
:mod:`hic.apps.study_cases` (:class:`Case`, :class:`CaseResult`),
:mod:`hic.apps.study_contact` (W_nn at first contact, the designed B_fd,
the stability check) and :mod:`hic.apps.study_table`; this module builds a
case's controller and runs it.
"""

from __future__ import annotations

from hic.apps.study_cases import Case, CaseResult, paper_cases, single_case
from hic.apps.study_config import ELBOW_GUESSES, PAPER_SURFACE, StudyConfig
from hic.apps.study_contact import case_gains, check_case_contact, first_contact_inertia
from hic.apps.study_table import format_table
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ObserverParams
from hic.control.laws import make_law
from hic.logs.metrics import compute_metrics
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.sim.factory import make_plant
from hic.sim.loop import TickCallback, simulate
from hic.sim.sensing import FaultySensor


def case_controller(
    config: StudyConfig, case: Case, nominal: RobotModel | None = None, *, backend: str = "auto"
) -> HybridImpedanceController:
    """The controller :func:`run_case` runs for ``case``: nominal model, gains and law.

    Args:
        config: The study's parameters.
        case: Law and nominal mass scale.
        nominal: The controller's model; the paper's arm with the case's
            mass scale if None.
        backend: As in :func:`run_case`.
    """
    if nominal is None:
        robot = load_robot("planar_2link")
        nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    return HybridImpedanceController(
        nominal,
        config.controller_surface(),
        case_gains(config, case),
        make_law(case.law, ObserverParams(cutoff_hz=config.q_cutoff_hz)),
        control_period=config.control_period,
        contact_detection=config.controller_detection(),
        tangential_force_feedback=config.tangential_force_feedback,
        backend=backend,
    )


def run_case(
    config: StudyConfig,
    case: Case,
    *,
    on_tick: TickCallback | None = None,
    backend: str = "auto",
) -> CaseResult:
    """Simulate one case of the study.

    Args:
        config: The study's parameters.
        case: Law and nominal mass scale.
        on_tick: Per-tick callback of :func:`hic.sim.loop.simulate` (e.g.
            a live viewer).
        backend: The controller's step: ``"auto"`` (the compiled one where
            it runs, the default), ``"native"`` or ``"python"`` (the readable
            reference; the same torques to 1e-12), as
            :class:`~hic.control.controller.HybridImpedanceController`.

    Raises:
        InverseKinematicsFailed: If the path's start or end is out of reach.
    """
    true_robot = load_robot("planar_2link")
    nominal = true_robot if case.mass_scale == 1.0 else true_robot.with_mass_scale(case.mass_scale)
    q0 = solve_position_ik(true_robot, config.start, config.elbow_guess)
    solve_position_ik(true_robot, config.end, q0)  # the end must be reachable too
    controller = case_controller(config, case, nominal, backend=backend)
    plant = make_plant(
        config.plant,
        true_robot,
        config.environment(),
        q0,
        control_period=config.control_period,
        substeps=config.substeps,
        integrator=config.integrator,
    )
    sensor = FaultySensor(config.sensor_faults, 2, config.control_period)
    log = simulate(
        controller, plant, config.trajectory(), config.duration_s, sensor, on_tick=on_tick
    )
    return CaseResult(case=case, metrics=compute_metrics(log), log=log)


def run_study(
    config: StudyConfig, cases: list[Case] | None = None, *, backend: str = "auto"
) -> list[CaseResult]:
    """Run the given cases (the paper's three by default); ``backend`` as in :func:`run_case`."""
    cases = cases or paper_cases(config.mass_scale)
    return [run_case(config, case, backend=backend) for case in cases]


__all__ = [
    "ELBOW_GUESSES",
    "PAPER_SURFACE",
    "Case",
    "CaseResult",
    "StudyConfig",
    "case_controller",
    "case_gains",
    "check_case_contact",
    "first_contact_inertia",
    "format_table",
    "paper_cases",
    "run_case",
    "run_study",
    "single_case",
]
