"""The plant's integrators: classical RK4 (the default) and semi-implicit Euler.

Both hold the torque τ over the control period (zero-order hold) and
integrate the true robot's forward dynamics

    q̈ = ABA(q, q̇, τ − Jᵀ f(q, q̇) − D q̇),

f the spring environment's contact force (λ n̂, and the regularised Coulomb
friction of :mod:`hic.sim.environment` when μ > 0, at the contact point's
velocity J q̇) and D the optional joint viscous friction.

* ``"rk4"``: the classical fourth-order Runge–Kutta method, ``substeps``
  steps per control period, each of four evaluations of the right-hand side
  (kinematics, contact force and friction, joint damping, ABA) at the stage
  states. On the configuration manifold the stage configurations are
  ``q_s = integrate(q, c_s dt k_v)`` and the step ends at
  ``integrate(q, dt/6 (k₁ + 2k₂ + 2k₃ + k₄))`` with the stage velocities
  k; for the vector-space joints of hic's robots (revolute and prismatic,
  nq = nv) this is ``q + c_s dt k_v`` (computed so), i.e. exact RK4.
* ``"euler"``: semi-implicit (symplectic) Euler,
  ``v₁ = v₀ + dt a(q₀, v₀)``, ``q₁ = integrate(q₀, dt v₁)``, hic's plant
  before RK4, kept bit for bit (:func:`euler_steps`).

Stability on the test equation ẏ = z y: RK4 is stable for z dt on the
imaginary axis up to 2√2 ≈ 2.83 (an undamped wall, z = iω,
ω = √(k_e / W_nn)) and on the negative real axis up to ≈ 2.785 (a viscous
decay, z = −c / W, c the friction slope or a joint damping); semi-implicit
Euler up to 2 on both (ω dt < 2 for the wall, c dt / W < 2 for the
explicit velocity update).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hic.exceptions import HicError, InvalidInput
from hic.sim.environment import SpringEnvironment, compute_friction_force

INTEGRATORS = ("rk4", "euler")
"""Names of the plant's integrators; the first is the default."""

DEFAULT_INTEGRATOR = "rk4"
"""The integrator a :class:`hic.Plant` uses unless told otherwise."""

DEFAULT_SUBSTEPS = {"rk4": 4, "euler": 100}
"""Steps per control period when none are given: RK4's fewest (more for a stiff
wall, friction or joint damping: :func:`automatic_substeps`), Euler's the paper's 100."""

STABLE_OMEGA_DT = {"rk4": 2.0 * math.sqrt(2.0), "euler": 2.0}
"""Largest ω dt on an undamped spring (the imaginary axis) each integrator is stable for."""

STABLE_DECAY_DT = {"rk4": 2.785, "euler": 2.0}
"""Largest c dt / m of a viscous decay (the negative real axis) each integrator is stable for."""

SUGGESTED_OMEGA_DT = {"rk4": 0.3, "euler": 0.5}
"""The ω dt the divergence message suggests: RK4's accuracy target (see
:data:`ACCURATE_OMEGA_DT`), Euler's 4× margin to its limit."""

SUGGESTED_DECAY_DT = {"rk4": 1.0, "euler": 0.5}
"""The c dt / m the divergence message suggests (RK4: :data:`ACCURATE_DECAY_DT`)."""

ACCURATE_OMEGA_DT = 0.3
"""ω dt that :func:`automatic_substeps` keeps RK4 below (the wall's oscillation).

The paper's wall (k_e = 1e5 N/m on W_nn ≥ 0.33 kg) has ω = 548 rad/s, so the
default 4 steps of 0.5 ms give ω dt = 0.27 and λ within 0.01 N of the
converged trace (``tests/test_plant_accuracy.py``); the RK4 error per step
grows as (ω dt)⁵, so this keeps a stiffer wall as accurate."""

ACCURATE_DECAY_DT = 1.0
"""c dt / W that :func:`automatic_substeps` keeps RK4 below (stick friction,
joint damping): well inside the stability limit 2.785, and the steady state of
a decay is exact at any step."""


AUTOMATIC_SUBSTEPS_MAX = 100
"""Most RK4 steps per control period :func:`automatic_substeps` picks (400 ABA calls).

Enough for ω dt ≤ 0.3 up to ω = 15 000 rad/s at 500 Hz (k_e ≈ 7.5e7 N/m on the
paper's 0.33 kg), and stable to ω dt < 2.83 far beyond; a wall stiffer than
that is more likely a typo than a model, and diverges with a message naming
the substeps it would need (pass ``substeps`` to go there on purpose)."""


class NonFiniteStage(HicError):
    """A stage state left the finite numbers and the surface could not be evaluated there.

    Raised from the surface's error (its ``__cause__``); the plant reports
    :class:`~hic.exceptions.PlantDiverged`.
    """


class Contact(NamedTuple):
    """The contact at one state, as the plant's integrators use it."""

    force_normal: float
    """λ = k_e δ [N]."""
    force: np.ndarray
    """Force on the environment, world, shape (3,) [N]."""
    penetration: float
    """δ [m]."""
    position: np.ndarray
    """End-effector position, world, shape (3,) [m]."""
    jacobian: np.ndarray | None
    """Frame Jacobian (LOCAL_WORLD_ALIGNED), shape (6, nv), in contact; else None."""


def check_integrator(integrator: object) -> str:
    """``integrator`` if it names one of :data:`INTEGRATORS`.

    Raises:
        InvalidInput: Naming the choices otherwise.
    """
    if not isinstance(integrator, str) or integrator not in INTEGRATORS:
        raise InvalidInput("integrator", f"one of {list(INTEGRATORS)}", repr(integrator))
    return integrator


def is_vector_space(model: pin.Model) -> bool:
    """True if every joint's configuration space is a vector space (so integrate is q + v)."""
    if model.nq != model.nv:
        return False
    for joint in list(model.joints)[1:]:
        name = joint.shortname()
        revolute = name.startswith("JointModelR") and not name.startswith("JointModelRUB")
        prismatic = name.startswith("JointModelP") and not name.startswith("JointModelPlanar")
        if not (revolute or prismatic or name == "JointModelTranslation"):
            return False
    return True


def make_contact_function(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    environment: SpringEnvironment | None,
) -> Callable[[np.ndarray, np.ndarray], Contact]:
    """``contact(q, v)``: kinematics and contact force of the environment at (q, v).

    Leaves ``data`` with the placements at q (and the joint Jacobians in
    contact). The force is :meth:`SpringEnvironment.contact_force`'s, with
    the friction at the contact point's velocity J[:3] v.
    """
    forward_kinematics = pin.forwardKinematics
    frame_placement = pin.updateFramePlacement
    joint_jacobians = pin.computeJointJacobians
    frame_jacobian = pin.getFrameJacobian
    aligned = pin.LOCAL_WORLD_ALIGNED
    zero = np.zeros(3)
    if environment is None:

        def free(q: np.ndarray, v: np.ndarray) -> Contact:
            forward_kinematics(model, data, q)
            return Contact(0.0, zero, 0.0, frame_placement(model, data, frame_id).translation, None)

        return free
    surface = environment.surface
    signed_distance, normal_at = surface.signed_distance, surface.normal
    stiffness = environment.stiffness
    friction, slope = environment.friction, environment.friction_slope

    def contact(q: np.ndarray, v: np.ndarray) -> Contact:
        forward_kinematics(model, data, q)
        position = frame_placement(model, data, frame_id).translation
        try:
            depth = signed_distance(position)
            if not depth > 0.0:
                if depth != depth:  # NaN: the plant reports the divergence
                    return Contact(math.nan, zero, math.nan, position, None)
                return Contact(0.0, zero, 0.0, position, None)
            normal = normal_at(position)
        except HicError as err:  # e.g. no normal at a non-finite point
            if math.isfinite(float(position.sum())) and math.isfinite(float(v.sum())):
                raise
            raise NonFiniteStage("the state is no longer finite") from err
        force_normal = stiffness * depth
        joint_jacobians(model, data)
        jacobian = frame_jacobian(model, data, frame_id, aligned)
        force = force_normal * normal
        if friction > 0.0:
            force = force - compute_friction_force(
                force_normal, normal, jacobian[:3] @ v, friction, slope
            )
        return Contact(force_normal, force, depth, position, jacobian)

    return contact


def rk4_steps(
    model: pin.Model,
    data: pin.Data,
    contact: Callable[[np.ndarray, np.ndarray], Contact],
    q: np.ndarray,
    v: np.ndarray,
    start: Contact,
    tau: np.ndarray,
    damping: np.ndarray | None,
    dt: float,
    steps: int,
    vector_space: bool,
) -> tuple[np.ndarray, np.ndarray, Contact]:
    """``steps`` classical RK4 steps of ``dt`` with τ held; returns (q, v, contact at the end).

    Args:
        model: The true robot's model.
        data: Its workspace (overwritten).
        contact: From :func:`make_contact_function` on the same model and data.
        q: Start configuration, shape (nq,); not written.
        v: Start velocity, shape (nv,) [rad/s]; not written.
        start: ``contact(q, v)`` (the plant keeps it from the previous step).
        tau: Held joint torque, shape (nv,) [N m].
        damping: Joint viscous friction D, shape (nv,) [N m s/rad], or None.
        dt: Step [s].
        steps: Number of steps.
        vector_space: True if integrate(q, w) is q + w (:func:`is_vector_space`).
    """
    aba = pin.aba
    integrate = pin.integrate
    half, sixth, third = 0.5 * dt, dt / 6.0, dt / 3.0
    here = start
    for _ in range(steps):
        # Stage 1 at (q, v); its contact is the previous step's end.
        total = tau if here.jacobian is None else tau - here.force @ here.jacobian[:3]
        if damping is not None:
            total = total - damping * v
        a1 = aba(model, data, q, v, total)
        # Stage 2 at (q + dt/2 v, v + dt/2 a1).
        q2 = q + half * v if vector_space else integrate(model, q, half * v)
        v2 = v + half * a1
        c2 = contact(q2, v2)
        total = tau if c2.jacobian is None else tau - c2.force @ c2.jacobian[:3]
        if damping is not None:
            total = total - damping * v2
        a2 = aba(model, data, q2, v2, total)
        # Stage 3 at (q + dt/2 v2, v + dt/2 a2).
        q3 = q + half * v2 if vector_space else integrate(model, q, half * v2)
        v3 = v + half * a2
        c3 = contact(q3, v3)
        total = tau if c3.jacobian is None else tau - c3.force @ c3.jacobian[:3]
        if damping is not None:
            total = total - damping * v3
        a3 = aba(model, data, q3, v3, total)
        # Stage 4 at (q + dt v3, v + dt a3).
        q4 = q + dt * v3 if vector_space else integrate(model, q, dt * v3)
        v4 = v + dt * a3
        c4 = contact(q4, v4)
        total = tau if c4.jacobian is None else tau - c4.force @ c4.jacobian[:3]
        if damping is not None:
            total = total - damping * v4
        a4 = aba(model, data, q4, v4, total)
        # The weighted means of the stage slopes.
        step_q = sixth * (v + v4) + third * (v2 + v3)
        q = q + step_q if vector_space else integrate(model, q, step_q)
        v = v + sixth * (a1 + a4) + third * (a2 + a3)
        here = contact(q, v)
    return q, v, here


def euler_contact(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    environment: SpringEnvironment | None,
    q: np.ndarray,
    v: np.ndarray,
) -> Contact:
    """Kinematics, contact force and (in contact) joint Jacobians at (q, v), as Euler uses them.

    Leaves ``data`` with the placements at q and, in contact, the joint
    Jacobians, which :func:`euler_steps` reads; the returned contact has no
    ``jacobian``. The friction is evaluated at the contact point's velocity
    J[:3] v.
    """
    pin.forwardKinematics(model, data, q)
    position = pin.updateFramePlacement(model, data, frame_id).translation.copy()
    if environment is None:
        return Contact(0.0, np.zeros(3), 0.0, position, None)
    force_normal, force = environment.contact_force(position)
    penetration = force_normal / environment.stiffness
    if force_normal > 0.0:
        pin.computeJointJacobians(model, data)  # placements from the pass above
        if environment.friction > 0.0:
            # Coulomb friction at the contact point's velocity J q̇.
            jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
            force_normal, force = environment.contact_force(position, jacobian[:3] @ v)
    return Contact(force_normal, force, penetration, position, None)


def euler_steps(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    environment: SpringEnvironment | None,
    q: np.ndarray,
    v: np.ndarray,
    start: Contact,
    tau: np.ndarray,
    damping: np.ndarray | None,
    dt: float,
    steps: int,
) -> tuple[np.ndarray, np.ndarray, Contact]:
    """``steps`` semi-implicit Euler substeps of ``dt`` with τ held; returns (q, v, contact).

    ``v₁ = v₀ + dt a(q₀, v₀)``, ``q₁ = integrate(q₀, dt v₁)``: hic's plant
    before RK4, bit for bit.

    Args:
        model: The true robot's model.
        data: Its workspace, as :func:`euler_contact` left it at (q, v).
        frame_id: The end-effector frame.
        environment: The spring environment, or None.
        q: Start configuration, shape (nq,); not written.
        v: Start velocity, shape (nv,) [rad/s]; not written.
        start: ``euler_contact(..., q, v)``.
        tau: Held joint torque, shape (nv,) [N m].
        damping: Joint viscous friction D, shape (nv,) [N m s/rad], or None.
        dt: Substep [s].
        steps: Number of substeps.

    Raises:
        NonFiniteStage: If the state left the finite numbers and the surface
            raised there (its error is the ``__cause__``).
    """
    here = start
    for _ in range(steps):
        force = here.force
        if here.force_normal > 0.0:
            jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
            total = tau - jacobian[:3].T @ force
        else:
            total = tau
        if damping is not None:
            total = total - damping * v
        acceleration = pin.aba(model, data, q, v, total)
        v = v + dt * acceleration
        q = pin.integrate(model, q, dt * v)
        try:
            here = euler_contact(model, data, frame_id, environment, q, v)
        except HicError as err:  # e.g. a surface normal at a non-finite point
            if np.isfinite(q).all() and np.isfinite(v).all():
                raise
            raise NonFiniteStage("the state is no longer finite") from err
    return q, v, here


def automatic_substeps(
    model: pin.Model,
    frame_id: int,
    environment: SpringEnvironment | None,
    q: np.ndarray,
    damping: np.ndarray | None,
    control_period: float,
) -> int:
    """RK4 steps per control period for accuracy: ω dt, c dt / W and D dt / M kept small.

    At least :data:`DEFAULT_SUBSTEPS` ``["rk4"]``, at most
    :data:`AUTOMATIC_SUBSTEPS_MAX`; more than the default when the wall's
    ω = √(k_e / W) exceeds :data:`ACCURATE_OMEGA_DT` / dt, when friction's
    slope c makes c dt / W exceed :data:`ACCURATE_DECAY_DT`, or a joint
    damping makes dt λ_max(M⁻¹ D) exceed it. W is the lightest end-effector
    inertia at ``q``, 1 / λ_max(J M⁻¹ Jᵀ) over the translations (a lower
    bound on W_nn in any direction there), M the joint-space inertia at q.
    """
    substeps = DEFAULT_SUBSTEPS["rk4"]
    if environment is None and damping is None:
        return substeps
    data = model.createData()
    mass = np.array(pin.crba(model, data, q))
    mass = np.triu(mass) + np.triu(mass, 1).T
    if damping is not None and np.any(damping > 0.0):
        rates = np.linalg.eigvals(np.linalg.solve(mass, np.diag(damping)))
        fastest = float(np.max(np.abs(rates)))
        if math.isfinite(fastest):
            substeps = max(substeps, math.ceil(fastest * control_period / ACCURATE_DECAY_DT))
    if environment is None:
        return min(substeps, AUTOMATIC_SUBSTEPS_MAX)
    jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    mobility = jacobian @ np.linalg.solve(mass, jacobian.T)
    largest = float(np.linalg.eigvalsh(0.5 * (mobility + mobility.T)).max())
    if not (math.isfinite(largest) and largest > 0.0):
        return min(substeps, AUTOMATIC_SUBSTEPS_MAX)
    lightest = 1.0 / largest
    omega = math.sqrt(environment.stiffness / lightest)
    substeps = max(substeps, math.ceil(omega * control_period / ACCURATE_OMEGA_DT))
    if environment.friction > 0.0:
        decay = environment.friction_slope / lightest
        substeps = max(substeps, math.ceil(decay * control_period / ACCURATE_DECAY_DT))
    return min(substeps, AUTOMATIC_SUBSTEPS_MAX)
