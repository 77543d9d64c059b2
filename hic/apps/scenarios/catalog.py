"""The four scenarios of ``hic run``: the UR5 and the Panda on a plane, a sphere and a cylinder."""

from __future__ import annotations

import math

import numpy as np

from hic.apps.scenarios.scenario import PathFactory, Scenario
from hic.exceptions import InvalidInput, ScenarioNotFound
from hic.model.surfaces import Cylinder, Plane, Sphere
from hic.trajectory import CircleTrajectory, LineTrajectory, Trajectory

_UR5_GUESS = (0.0, -1.4, 1.6, -1.8, -1.57, 0.0)
_PANDA_READY = (0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398)


def _tilted_plane(point: tuple[float, float, float], tilt_deg: float) -> Plane:
    """A plane through ``point`` whose inward normal is −z tilted by ``tilt_deg`` about x."""
    tilt = math.radians(tilt_deg)
    normal = np.array([0.0, math.sin(tilt), -math.cos(tilt)])
    return Plane(normal, -float(normal @ np.asarray(point)))


def _line_on_plane(
    plane: Plane,
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    depth: float,
    duration: float,
    start_time: float,
    force_normal: float,
) -> PathFactory:
    """A line between two points projected onto the plane and pushed ``depth`` into it."""
    normal = plane.normal(np.zeros(3))

    def project(point: tuple[float, float, float]) -> np.ndarray:
        p = np.asarray(point, dtype=float)
        return p - plane.signed_distance(p) * normal + depth * normal

    def make(rotation: np.ndarray | None) -> Trajectory:
        return LineTrajectory(
            project(start),
            project(end),
            duration,
            start_time=start_time,
            force_normal=force_normal,
            rotation=rotation,
        )

    return make


_UR5_PLANE = _tilted_plane((0.45, 0.15, 0.25), 15.0)
_PANDA_PLANE = _tilted_plane((0.45, 0.0, 0.25), -15.0)
_PANDA_SPHERE = Sphere((0.45, 0.0, 0.20), 0.15)
_PANDA_CYLINDER = Cylinder((0.45, 0.0, 0.12), (1.0, 0.0, 0.0), 0.15)


def _sphere_circle(rotation: np.ndarray | None) -> Trajectory:
    return CircleTrajectory.on_sphere(
        _PANDA_SPHERE.center,
        _PANDA_SPHERE.radius,
        math.radians(40.0),
        4.0,
        depth=0.003,
        start_angle=math.pi,
        start_time=1.7,
        force_normal=20.0,
        rotation=rotation,
    )


CYLINDER_ARC_DURATION_S = 5.5
"""Travel time of the cylinder arc [s] (peak speed 52 mm/s).

Under friction the arm sticks at the start until the path has run
α μλ / K_d ahead (5 mm at μ = 0.5), then breaks away and catches up with
the path at a tangential acceleration of about B_pd Δv / W_tt, Δv being the
path's speed at breakaway. With M_d = W_c the normal row of Eq. (10)
carries W_nt ë_t, so λ moves by about −W_nt ë_t / α. Where this arc starts
the Panda's |W_nt| / W_tt is 0.8 (2.25 kg / 2.84 kg; 0.15–0.22 on the other
Panda scenarios), and the quintic start of a 3 s arc reaches 27 mm/s at
breakaway: λ rose by 0.6 N. Δv falls as 1/duration: 5.5 s brings it
under 0.4 N for μ ≤ 0.5 (docs/friction_notes.md)."""


def _cylinder_arc(rotation: np.ndarray | None) -> Trajectory:
    # An arc over the top of a cylinder lying along x, from 30° on one side of
    # the top to 30° on the other, in the y-z plane.
    return CircleTrajectory(
        _PANDA_CYLINDER.point,
        _PANDA_CYLINDER.axis,
        _PANDA_CYLINDER.radius - 0.003,
        CYLINDER_ARC_DURATION_S,
        reference_direction=(0.0, 0.0, 1.0),
        start_angle=math.radians(30.0),
        turns=-60.0 / 360.0,
        start_time=1.7,
        force_normal=20.0,
        rotation=rotation,
    )


SCENARIOS: dict[str, Scenario] = {
    scenario.name: scenario
    for scenario in (
        Scenario(
            name="ur5_tilted_plane",
            description="UR5, full pose (m = 6): a 20 cm line on a plane tilted 15°, 20 N",
            robot="ur5",
            task_axes="pose",
            surface=_UR5_PLANE,
            make_path=_line_on_plane(
                _UR5_PLANE, (0.40, 0.05, 0.25), (0.50, 0.25, 0.25), 0.003, 2.5, 1.7, 20.0
            ),
            q_guess=_UR5_GUESS,
            damping_position=(80.0, 80.0, 80.0, 0.5, 0.5, 0.5),
            stiffness=(1600.0, 1600.0, 1600.0, 5.0, 5.0, 5.0),
        ),
        Scenario(
            name="panda_tilted_plane",
            description="Panda, full pose (m = 6, 1 redundant joint): a 20 cm line on a "
            "plane tilted 15°, 20 N",
            robot="panda",
            task_axes="pose",
            surface=_PANDA_PLANE,
            make_path=_line_on_plane(
                _PANDA_PLANE, (0.40, -0.10, 0.25), (0.50, 0.10, 0.25), 0.003, 2.5, 1.7, 20.0
            ),
            q_guess=_PANDA_READY,
            damping_position=(80.0, 80.0, 80.0, 0.5, 0.5, 0.5),
            stiffness=(1600.0, 1600.0, 1600.0, 5.0, 5.0, 5.0),
        ),
        Scenario(
            name="panda_sphere_circle",
            description="Panda, position (m = 3, 4 redundant joints): a circle on a "
            "15 cm sphere at up to 0.3 m/s, 20 N",
            robot="panda",
            task_axes="xyz",
            surface=_PANDA_SPHERE,
            make_path=_sphere_circle,
            q_guess=_PANDA_READY,
            # W_nn falls from 2.4 to 1.2 kg along the circle: ζ = 1 is out of
            # reach at 500 Hz over that range (hic.control.stability), 0.8 is not.
            force_damping_ratio=0.8,
        ),
        Scenario(
            name="panda_cylinder_arc",
            description="Panda, position (m = 3): a 60° arc over a 15 cm cylinder lying "
            "along x, 20 N",
            robot="panda",
            task_axes="xyz",
            surface=_PANDA_CYLINDER,
            make_path=_cylinder_arc,
            q_guess=_PANDA_READY,
        ),
    )
}
"""The scenarios of ``hic run``, by name."""


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``.

    Raises:
        ScenarioNotFound: If there is none (the message lists the scenarios).
    """
    if not isinstance(name, str):
        raise InvalidInput("name", "a scenario name (str)", repr(name))
    if name not in SCENARIOS:
        raise ScenarioNotFound(name, sorted(SCENARIOS))
    return SCENARIOS[name]


__all__ = ["CYLINDER_ARC_DURATION_S", "SCENARIOS", "get_scenario"]
