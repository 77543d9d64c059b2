"""The contact of a study case: W_nn at first contact, the designed B_fd and its stability."""

from __future__ import annotations

import dataclasses

import numpy as np

from hic.apps.study_cases import Case
from hic.apps.study_config import PAPER_SURFACE, StudyConfig
from hic.control.gains import ImpedanceGains, force_damping_for_ratio
from hic.control.stability import (
    ContactLoop,
    contact_stability,
    describe_impact_limit,
    describe_instability,
    effective_normal_inertia,
)
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot


def first_contact_inertia(config: StudyConfig) -> float:
    """W_nn of the contact mode where the path first meets the surface [kg].

    The effective inertia ``1 / (n̂ᵀ W⁻¹ n̂)`` of the true arm
    (:func:`hic.control.stability.effective_normal_inertia`) at the point where the
    straight path crosses φ = 0 (the path's end if it does not).
    """
    robot = load_robot("planar_2link")
    start, end = np.array([*config.start, 0.0]), np.array([*config.end, 0.0])
    phi_start, phi_end = PAPER_SURFACE.phi(start), PAPER_SURFACE.phi(end)
    fraction = phi_start / (phi_start - phi_end) if phi_start < 0.0 < phi_end else 1.0
    point = start + fraction * (end - start)
    q0 = solve_position_ik(robot, config.start, config.elbow_guess)
    q = solve_position_ik(robot, point[:2], q0)
    dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
    return effective_normal_inertia(dynamics.inertia, PAPER_SURFACE.normal(point)[:2])


def case_gains(
    config: StudyConfig, case: Case, normal_inertia: float | None = None
) -> ImpedanceGains:
    """The gains of one case: ``config.gains()``, or B_fd designed for ``damping_ratio``.

    Args:
        config: The study's parameters.
        case: Law and nominal mass scale (the design depends on both).
        normal_inertia: W_nn at first contact [kg]; computed if None.

    Raises:
        UnstableContact: If no B_fd is stable for the case (``damping_ratio`` set).
    """
    gains = config.gains()
    if config.damping_ratio is None:
        return gains
    inertia = first_contact_inertia(config) if normal_inertia is None else normal_inertia
    damping = force_damping_for_ratio(
        config.damping_ratio,
        config.alpha,
        config.environment_stiffness,
        inertia,
        control_period=config.control_period,
        law=case.law,
        nominal_inertia_ratio=case.mass_scale,
        q_cutoff_hz=config.q_cutoff_hz,
        delay_ticks=config.sensor_faults.force_delay_ticks,
    )
    return dataclasses.replace(gains, damping_force=damping)


def check_case_contact(
    config: StudyConfig, case: Case, normal_inertia: float | None = None
) -> str | None:
    """Why the case's contact would be unstable at the control period, or None.

    The discrete-time analysis of :mod:`hic.control.stability` with the case's law,
    gains, model error, sensor delay and W_nn at first contact, and the
    impact limit (:func:`hic.control.stability.describe_impact_limit`).
    """
    inertia = first_contact_inertia(config) if normal_inertia is None else normal_inertia
    impact = describe_impact_limit(config.environment_stiffness, inertia, config.control_period)
    if impact is not None:
        return impact
    gains = case_gains(config, case, inertia)
    stability = contact_stability(
        ContactLoop(
            config.control_period,
            config.environment_stiffness,
            gains.alpha,
            float(np.max(gains.damping_force)),
            inertia,
            law=case.law,
            nominal_inertia_ratio=case.mass_scale,
            q_cutoff_hz=config.q_cutoff_hz,
            delay_ticks=config.sensor_faults.force_delay_ticks,
        )
    )
    return None if stability.stable else describe_instability(stability)


__all__ = ["case_gains", "check_case_contact", "first_contact_inertia"]
