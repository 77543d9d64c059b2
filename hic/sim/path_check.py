"""The inertia a path really meets, with the posture in the loop, and B_fd designed over it.

W_nn at the IK poses of a path is not what the arm meets: a redundant arm
drifts in its null space under the posture and the contact (the xArm7's
wrist: 2.4 kg at the IK poses, 0.84 kg along the run). :func:`check_path`
runs the closed loop once on a plant (the controller's own model, or the
real robot's), records at every tick in contact the inertia of each row of
Σ^c that the step computes (``ControlOutput.gains``,
:mod:`hic.control.gain_schedule`) and the rows' coupled damping, and designs
B_fd over the W_nn range met (:func:`~hic.control.stability.design_force_damping`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hic.control.controller import HybridImpedanceController
from hic.control.scheduled_gains import ScheduledGains
from hic.control.stability import ForceDampingDesign, design_force_damping
from hic.control.stability.contact_check import stiffness_estimate
from hic.exceptions import InvalidInput, WorkspaceError
from hic.logs.log import SimulationLog
from hic.sim.base import SimulatedPlant
from hic.sim.loop import Tick, simulate
from hic.trajectory.base import Trajectory


@dataclass(frozen=True)
class PathCheck:
    """What :func:`check_path` found along a run.

    Attributes:
        normal_inertia_range: ``(low, high)`` of W_nn = 1 / (n̂ᵀ W⁻¹ n̂)
            over the ticks in contact [kg].
        row_inertia_min: The smallest inertia of each row of Σ^c in contact,
            shape (m,) [kg, kg m²].
        coupling_max: The largest ``T λ_max(W_c⁻¹ B)`` of the controller's
            gains in contact (stable below 2, :func:`~hic.control.gain_schedule.coupled_damping`).
        unstable_ticks: Ticks at which the controller's gains were outside
            a stable interval (``ControlOutput.unstable_rows``).
        contact_ticks: Ticks in contact.
        design: B_fd designed over ``normal_inertia_range`` (for the
            controller's law, α and period), or None when no ``damping_ratio``
            was asked for.
        log: The run's log.
    """

    normal_inertia_range: tuple[float, float]
    row_inertia_min: np.ndarray
    coupling_max: float
    unstable_ticks: int
    contact_ticks: int
    design: ForceDampingDesign | None
    log: SimulationLog


def check_path(
    controller: HybridImpedanceController,
    plant: SimulatedPlant,
    trajectory: Trajectory,
    duration: float,
    *,
    damping_ratio: float | None = 1.0,
    environment_stiffness: float | tuple[float, float] | None = None,
    delay_ticks: int = 0,
) -> PathCheck:
    """Run the path once and design B_fd over the W_nn it really meets.

    Args:
        controller: A controller with fixed gains and ``stability_check``
            on (its default); a first guess of B_fd is enough, the run only
            has to make contact. It runs (and its state changes).
        plant: The plant to run it on (e.g. ``hic.Plant`` of the controller's
            model with a :class:`~hic.sim.environment.SpringEnvironment`).
        trajectory: The path, approach included.
        duration: Simulated time [s].
        damping_ratio: ζ of the design (None: no design, the ranges only).
        environment_stiffness: k_e [N/m] or a range for the design; None
            uses the controller's ``environment_stiffness``.
        delay_ticks: The force sensor's delay for the design [ticks].

    Returns:
        The ranges met and the design.

    Raises:
        InvalidInput: If the controller does not check its gains, has
            scheduled gains, or no k_e is known for the design.
        WorkspaceError: If the run never made contact.
    """
    if not isinstance(controller, HybridImpedanceController):
        raise InvalidInput(
            "controller", "a hic.HybridImpedanceController", type(controller).__name__
        )
    if controller.description.schedule is None:
        raise InvalidInput(
            "controller", "a controller with stability_check=True", "stability_check=False"
        )
    if isinstance(controller.gains, ScheduledGains):
        raise InvalidInput("controller", "a controller with fixed ImpedanceGains", "ScheduledGains")
    stiffness = stiffness_estimate(
        environment_stiffness
        if environment_stiffness is not None
        else controller.environment_stiffness
    )
    if damping_ratio is not None and stiffness is None:
        raise InvalidInput(
            "environment_stiffness",
            "k_e [N/m] (here or the controller's) for the design",
            "None",
        )
    row = controller.normal_row
    inertias: list[np.ndarray] = []
    couplings: list[float] = []
    unstable = [0]

    def record(tick: Tick) -> None:
        gains = tick.output.gains
        if tick.output.in_contact and gains is not None:
            inertias.append(np.array(gains.row_inertia))
            couplings.append(gains.coupling)
            unstable[0] += tick.output.unstable_rows != 0

    log = simulate(controller, plant, trajectory, duration, on_tick=record)
    if not inertias:
        raise WorkspaceError(
            "check_path", f"the run made no contact in {duration:g} s: nothing to design for"
        )
    met = np.array(inertias)
    span = (float(met[:, row].min()), float(met[:, row].max()))
    design = None
    if damping_ratio is not None:
        assert stiffness is not None
        law = controller.description.law
        params = getattr(law.prototype, "params", None) if law.kind == "dob" else None
        design = design_force_damping(
            damping_ratio,
            controller.description.alpha,
            stiffness,
            span,
            controller.control_period,
            law=law.kind,
            q_cutoff_hz=params.cutoff_hz if params is not None else 60.0,
            prewarp=params.prewarp if params is not None else True,
            delay_ticks=delay_ticks,
        )
    return PathCheck(
        normal_inertia_range=span,
        row_inertia_min=met.min(axis=0),
        coupling_max=float(np.max(couplings)),
        unstable_ticks=unstable[0],
        contact_ticks=len(inertias),
        design=design,
        log=log,
    )


__all__ = ["PathCheck", "check_path"]
