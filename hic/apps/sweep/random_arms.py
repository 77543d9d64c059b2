"""Random 3-link planar arms for the schedule sweep (issue 20): a URDF from a seed.

:func:`random_arm` draws, with ``np.random.default_rng(seed)``, each link's
mass from U(:data:`MASS_RANGE`) [kg] and length from U(:data:`LENGTH_RANGE`)
[m]; the same seed always gives the same arm. The links are slender rods
like ``robots/planar_3link`` (centre of mass at mid-link, ``I = m L² / 12``
about the axes normal to the rod, 1e-6 kg m² about it), the joints turn
about z, the arm moves in the vertical x-y plane with gravity −y
(:data:`GRAVITY`: a URDF cannot state it; :func:`build_arm` sets it).

The effort limits are sized so that the arm holds itself and presses on a
floor: joint j gets :data:`EFFORT_FACTOR` times the torque it needs with
the arm stretched horizontally (the largest gravity torque) while the tip
pushes :data:`EFFORT_FORCE` [N] (twice the sweep's λ_d) at the full lever,

    τ_j = g Σ_{i ≥ j} m_i d_ij + F (Σ_{i ≥ j} l_i),

with d_ij the distance from joint j to the centre of mass of link i. For the
shipped arm (3 / 2 / 0.4 kg, 0.40 / 0.35 / 0.20 m) this gives 74 / 33 / 10 N m
against its 60 / 30 / 10.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hic.exceptions import InvalidParameter
from hic.model.robot import RobotModel

MASS_RANGE = (0.2, 5.0)
"""Range of each link's mass [kg]."""

LENGTH_RANGE = (0.1, 0.5)
"""Range of each link's length [m]."""

EFFORT_FACTOR = 1.5
"""Effort limit over the stretched-arm torque (see the module docstring) [1]."""

EFFORT_FORCE = 30.0
"""Tip force the effort limits allow for at the full lever [N]."""

GRAVITY = (0.0, -9.81, 0.0)
"""Gravity of the arms, world frame [m/s²]."""

LINKS = 3
"""Links (and revolute joints) of every arm."""

VELOCITY_LIMIT = 10.0
"""Joint velocity limit written in the URDF [rad/s]."""

ROD_AXIAL_INERTIA = 1e-6
"""Inertia of a rod about its own axis [kg m²]."""


@dataclass(frozen=True)
class ArmSpec:
    """One random planar arm.

    Attributes:
        seed: The seed it was drawn from, an int >= 0.
        masses: Link masses, shape (3,) [kg].
        lengths: Link lengths, shape (3,) [m].
        efforts: Joint effort limits, shape (3,) [N m].
    """

    seed: int
    masses: tuple[float, float, float]
    lengths: tuple[float, float, float]
    efforts: tuple[float, float, float]

    @property
    def reach(self) -> float:
        """Largest distance from the base to the tip, the sum of the lengths [m]."""
        return float(sum(self.lengths))

    @property
    def inner_reach(self) -> float:
        """Smallest distance from the base to the tip [m] (0 if the tip reaches the base)."""
        return max(0.0, 2.0 * max(self.lengths) - self.reach)

    def describe(self) -> str:
        """One line: masses, lengths and efforts."""
        masses = "/".join(f"{m:.2f}" for m in self.masses)
        lengths = "/".join(f"{length:.3f}" for length in self.lengths)
        efforts = "/".join(f"{e:.1f}" for e in self.efforts)
        return f"m {masses} kg, l {lengths} m, effort {efforts} N m"


def _check_seed(seed: object) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidParameter("arm_seed", "an integer >= 0", repr(seed))
    return int(seed)


def stretched_torques(
    masses: tuple[float, ...], lengths: tuple[float, ...], force: float = EFFORT_FORCE
) -> np.ndarray:
    """Torque each joint needs with the arm stretched horizontally and the tip pushing ``force``.

    Args:
        masses: Link masses [kg].
        lengths: Link lengths [m].
        force: Tip force, normal to the arm [N].

    Returns:
        Shape (links,) [N m] (see the module docstring).
    """
    g = abs(GRAVITY[1])
    joints = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])  # joint positions along the arm
    centres = joints + 0.5 * np.asarray(lengths)
    tip = float(np.sum(lengths))
    return np.array(
        [
            g * float(np.sum(np.asarray(masses[j:]) * (centres[j:] - joints[j])))
            + force * (tip - joints[j])
            for j in range(len(masses))
        ]
    )


def random_arm(seed: int) -> ArmSpec:
    """The arm of ``seed`` (the same seed, the same arm).

    Raises:
        InvalidParameter: Naming ``arm_seed`` if ``seed`` is not an integer >= 0.
    """
    seed = _check_seed(seed)
    rng = np.random.default_rng(seed)
    masses = rng.uniform(*MASS_RANGE, size=LINKS)
    lengths = rng.uniform(*LENGTH_RANGE, size=LINKS)
    efforts = EFFORT_FACTOR * stretched_torques(tuple(masses), tuple(lengths))
    return ArmSpec(
        seed,
        (float(masses[0]), float(masses[1]), float(masses[2])),
        (float(lengths[0]), float(lengths[1]), float(lengths[2])),
        (float(efforts[0]), float(efforts[1]), float(efforts[2])),
    )


def _link(index: int, mass: float, length: float) -> str:
    inertia = mass * length**2 / 12.0
    return f"""  <link name="link{index}">
    <inertial>
      <origin xyz="{0.5 * length!r} 0 0" rpy="0 0 0"/>
      <mass value="{mass!r}"/>
      <inertia ixx="{ROD_AXIAL_INERTIA!r}" ixy="0" ixz="0" iyy="{inertia!r}" iyz="0"
               izz="{inertia!r}"/>
    </inertial>
  </link>
"""


def _joint(index: int, parent: str, offset: float, effort: float) -> str:
    return f"""  <joint name="joint{index}" type="revolute">
    <parent link="{parent}"/>
    <child link="link{index}"/>
    <origin xyz="{offset!r} 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="{effort!r}" velocity="{VELOCITY_LIMIT!r}"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
"""


def arm_urdf(spec: ArmSpec) -> str:
    """The URDF of ``spec``: base_link, link1-3 on joint1-3 (about z), frame "ee" at the tip.

    Values are written with ``repr``, so the model parsed from the text has
    exactly the spec's masses, lengths and efforts.
    """
    parts = [
        '<?xml version="1.0"?>\n',
        f"<!-- random planar 3-link arm, seed {spec.seed}: {spec.describe()}; gravity -y -->\n",
        f'<robot name="random_planar3_{spec.seed}">\n',
        '  <link name="base_link"/>\n',
    ]
    parent, offset = "base_link", 0.0
    for i, (mass, length, effort) in enumerate(
        zip(spec.masses, spec.lengths, spec.efforts, strict=True), start=1
    ):
        parts.append(_joint(i, parent, offset, effort))
        parts.append(_link(i, mass, length))
        parent, offset = f"link{i}", length
    parts.append(
        f"""  <joint name="ee_joint" type="fixed">
    <parent link="{parent}"/>
    <child link="ee"/>
    <origin xyz="{offset!r} 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
</robot>
"""
    )
    return "".join(parts)


def build_arm(spec: ArmSpec | int) -> RobotModel:
    """The :class:`~hic.model.robot.RobotModel` of ``spec`` (or of a seed): frame "ee", task "xy".

    Parsed from :func:`arm_urdf` by Pinocchio (no file), gravity :data:`GRAVITY`.

    Raises:
        InvalidParameter: Naming ``arm_seed`` on a bad seed.
    """
    if not isinstance(spec, ArmSpec):
        spec = random_arm(spec)
    model = pin.buildModelFromXML(arm_urdf(spec))
    return RobotModel(model, "ee", "xy", gravity=GRAVITY, name=f"random_planar3_{spec.seed}")


__all__ = [
    "EFFORT_FACTOR",
    "EFFORT_FORCE",
    "GRAVITY",
    "LENGTH_RANGE",
    "LINKS",
    "MASS_RANGE",
    "ArmSpec",
    "arm_urdf",
    "build_arm",
    "random_arm",
    "stretched_torques",
]
