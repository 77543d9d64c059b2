"""hic's spring k_e on MuJoCo's soft contact, and MuJoCo's contact force read back.

Contact: direct ``solref = (−S, 0)`` and a constant impedance d
(``solimp = (d, d, …)``). A MuJoCo contact then obeys
``(1 − d) Â f = S δ + d δ̈`` with Â its approximate inverse inertia
(``efc_diagA``: the tool body's ``body_invweight0``, computed once at the
reference pose and independent of the configuration). ``S = k_e (1 − d) Â``
makes the static force exactly ``k_e δ`` everywhere; what remains is the
virtual normal mass ``d / ((1 − d) Â)``, 0.37 g on the planar arm at the
default ``d = 1e-4``. No damping, as hic's spring. Both references are
direct (negative), so they do not depend on MuJoCo's timestep: a step of
another length (a jittered control period) keeps the same contact law.

Friction μ = 0: frictionless, ``condim 1``. μ > 0: ``condim 3``, elliptic
cone, stiff friction rows (:data:`FRICTION_REGULARIZATION`); a pyramidal
cone breaks the k_e mapping (docs/friction_notes.md).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from hic.exceptions import InvalidParameter
from hic.sim.environment import SpringEnvironment

DEFAULT_CONTACT_IMPEDANCE = 1.0e-4
"""Constant impedance d of the contact: MuJoCo's smallest (mjMINIMP)."""

FRICTION_REGULARIZATION = 1.0e-2
"""μ > 0: regularisation of the friction rows as a fraction of Â (stiff friction)."""

FRICTION_TIME_CONSTANT_S = 0.01
"""μ > 0: time constant with which a sticking contact nulls its slip velocity [s]."""


class ContactModel(NamedTuple):
    """How k_e maps onto MuJoCo's contact parameters (see the module docstring).

    Attributes:
        stiffness: k_e [N/m].
        impedance: d, the constant solimp impedance.
        inverse_weight: Â, MuJoCo's approximate inverse inertia of the contact [1/kg].
        solref: ``(−S, 0)``, ``S = k_e (1 − d) Â`` [1/s²].
        virtual_mass: ``d / ((1 − d) Â)``, the mass the soft contact adds along n̂ [kg].
        impratio: MuJoCo's ``impratio``: 1, or for μ > 0 such that the friction
            rows' regularisation is :data:`FRICTION_REGULARIZATION` Â.
    """

    stiffness: float
    impedance: float
    inverse_weight: float
    solref: tuple[float, float]
    virtual_mass: float
    impratio: float


class ContactReading(NamedTuple):
    """The contact MuJoCo computed at a state (:func:`read_contact`)."""

    force_normal: float
    """λ, the normal force [N]."""
    force: np.ndarray
    """Force on the environment, world, shape (3,) [N]."""
    penetration: float
    """δ = −(MuJoCo's contact distance) [m], ≥ 0."""
    position: np.ndarray
    """The tool's centre, the end-effector frame origin, world, shape (3,) [m]."""


def check_friction(friction: float) -> float:
    """μ as a float ≥ 0.

    Raises:
        InvalidParameter: Naming ``friction`` otherwise.
    """
    try:
        value = float(friction)
    except (TypeError, ValueError) as err:
        raise InvalidParameter("friction", "a finite number >= 0", repr(friction)) from err
    if isinstance(friction, bool) or not np.isfinite(value) or value < 0.0:
        raise InvalidParameter("friction", "a finite number >= 0", repr(friction))
    return value


def check_contact_impedance(impedance: float) -> float:
    """The contact impedance d, checked to be in [1e-4, 0.9999].

    Raises:
        InvalidParameter: Naming ``contact_impedance`` otherwise.
    """
    if not 1e-4 <= impedance <= 0.9999:
        raise InvalidParameter("contact_impedance", "a number in [1e-4, 0.9999]", repr(impedance))
    return impedance


def set_contact_parameters(
    model: Any,
    tool_geom: int,
    environment: SpringEnvironment | None,
    friction: float,
    impedance: float,
) -> ContactModel | None:
    """Map k_e onto the pair's solref and solimp, S = k_e (1 − d) Â (writes ``model``).

    Args:
        model: The ``mujoco.MjModel`` with the one contact pair (tool, surface).
        tool_geom: Id of the tool geom.
        environment: The spring environment, or None (nothing to set).
        friction: μ ≥ 0 of the pair.
        impedance: d.

    Returns:
        The mapping, or None in free space.
    """
    if environment is None:
        return None
    inverse_weight = float(model.body_invweight0[model.geom_bodyid[tool_geom], 0])
    stiffness = environment.stiffness
    solref = (-stiffness * (1.0 - impedance) * inverse_weight, 0.0)
    model.pair_solref[0] = solref
    model.pair_solimp[0] = [impedance, impedance, 0.001, 0.5, 2.0]
    impratio = 1.0
    if friction > 0.0:
        # Friction rows: R_t = R / impratio with R = (1 − d) Â / d, and a
        # reference acceleration −v_t / FRICTION_TIME_CONSTANT_S.
        impratio = (1.0 - impedance) / (impedance * FRICTION_REGULARIZATION)
        model.opt.impratio = impratio
        model.pair_solreffriction[0] = (0.0, -impedance / FRICTION_TIME_CONSTANT_S)
    return ContactModel(
        stiffness=stiffness,
        impedance=impedance,
        inverse_weight=inverse_weight,
        solref=solref,
        virtual_mass=impedance / ((1.0 - impedance) * inverse_weight),
        impratio=impratio,
    )


def read_contact(
    mj: Any, model: Any, data: Any, tool: int, surface: int, buffer: np.ndarray
) -> ContactReading:
    """λ, the force on the environment (world), δ and the tool position, from MuJoCo.

    Args:
        mj: The ``mujoco`` module.
        model: The ``mujoco.MjModel``.
        data: Its ``mujoco.MjData``, after ``mj_forward``.
        tool: Id of the tool geom.
        surface: Id of the surface geom.
        buffer: Workspace of shape (6,) (overwritten).
    """
    position = np.array(data.geom_xpos[tool])
    force = np.zeros(3)
    force_normal = penetration = 0.0
    for index in range(data.ncon):
        contact = data.contact[index]
        if surface not in contact.geom or tool not in contact.geom:
            continue
        mj.mj_contactForce(model, data, index, buffer)
        # Rows of the contact frame are its axes, the normal first, from
        # geom1 to geom2; the force is the one geom1 exerts on geom2.
        on_geom2 = contact.frame.reshape(3, 3).T @ buffer[:3]
        force += on_geom2 if contact.geom[1] == surface else -on_geom2
        force_normal += float(buffer[0])
        penetration = max(penetration, -float(contact.dist))
    return ContactReading(force_normal, force, penetration, position)


__all__ = [
    "DEFAULT_CONTACT_IMPEDANCE",
    "FRICTION_REGULARIZATION",
    "FRICTION_TIME_CONSTANT_S",
    "ContactModel",
    "ContactReading",
    "check_contact_impedance",
    "check_friction",
    "read_contact",
    "set_contact_parameters",
]
