"""Tests of hic.control.gains: the target impedance of Eq. (10) and the observer of Eq. (19)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains, ObserverParams, force_damping_for_ratio
from hic.control.stability import effective_normal_inertia
from hic.exceptions import InvalidGains
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

GAIN_NAMES = ("damping_position", "damping_force", "stiffness")


def test_defaults_are_the_papers():
    gains = ImpedanceGains()
    assert gains.alpha == 0.8
    assert gains.damping_position == 40.0
    assert gains.damping_force == 100.0
    assert gains.stiffness == 400.0
    assert gains.contact_threshold == 0.0
    damping_position, damping_force, stiffness = gains.diagonals(3)
    np.testing.assert_array_equal(damping_position, [40.0, 40.0, 40.0])
    np.testing.assert_array_equal(damping_force, [100.0, 100.0, 100.0])
    np.testing.assert_array_equal(stiffness, [400.0, 400.0, 400.0])


def test_per_axis_gains_are_kept_in_order():
    gains = ImpedanceGains(stiffness=[100, 200, 300], damping_position=np.array([1.0, 2.0, 3.0]))
    assert gains.stiffness == (100.0, 200.0, 300.0)
    _, _, stiffness = gains.diagonals(3)
    np.testing.assert_array_equal(stiffness, [100.0, 200.0, 300.0])
    damping_position, damping_force, _ = gains.diagonals(3)
    np.testing.assert_array_equal(damping_position, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(damping_force, [100.0, 100.0, 100.0])


def test_scalar_gains_broadcast_to_any_dimension():
    for dimension in (2, 3, 6):
        for diagonal in ImpedanceGains().diagonals(dimension):
            assert diagonal.shape == (dimension,)


@pytest.mark.parametrize("alpha", [0.0, -0.5, float("nan"), float("inf")])
def test_bad_alpha_raises(alpha):
    with pytest.raises(InvalidGains, match=r"^alpha"):
        ImpedanceGains(alpha=alpha)


@pytest.mark.parametrize("name", GAIN_NAMES)
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), (1.0, 0.0, 1.0)])
def test_non_positive_or_non_finite_gain_raises(name, value):
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        ImpedanceGains(**{name: value})


@pytest.mark.parametrize("name", GAIN_NAMES)
def test_gain_of_wrong_shape_raises(name):
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        ImpedanceGains(**{name: [[1.0, 2.0], [3.0, 4.0]]})
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        ImpedanceGains(**{name: []})


@pytest.mark.parametrize("name", GAIN_NAMES)
def test_per_axis_gain_of_wrong_length_raises_for_the_task(name):
    gains = ImpedanceGains(**{name: (1.0, 2.0)})
    np.testing.assert_array_equal(gains.diagonals(2)[GAIN_NAMES.index(name)], [1.0, 2.0])
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        gains.diagonals(3)


@pytest.mark.parametrize("threshold", [-1.0, float("nan")])
def test_bad_contact_threshold_raises(threshold):
    with pytest.raises(InvalidGains, match=r"^contact_threshold"):
        ImpedanceGains(contact_threshold=threshold)


@pytest.mark.parametrize("alpha", [None, "fast"])
def test_non_numeric_alpha_raises_invalid_gains(alpha):
    with pytest.raises(InvalidGains, match=r"^alpha"):
        ImpedanceGains(alpha=alpha)  # type: ignore[arg-type]


def test_non_numeric_gain_raises_invalid_gains():
    with pytest.raises(InvalidGains, match=r"^stiffness"):
        ImpedanceGains(stiffness="stiff")  # type: ignore[arg-type]


def test_gains_are_frozen():
    gains = ImpedanceGains()
    with pytest.raises(dataclasses.FrozenInstanceError):
        gains.alpha = 0.5  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        gains.stiffness = 1.0  # type: ignore[misc]
    params = ObserverParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.cutoff_hz = 10.0  # type: ignore[misc]


def test_replace_revalidates():
    with pytest.raises(InvalidGains, match=r"^alpha"):
        dataclasses.replace(ImpedanceGains(), alpha=-1.0)
    assert dataclasses.replace(ImpedanceGains(), alpha=0.5).alpha == 0.5


def test_observer_defaults():
    params = ObserverParams()
    assert params.cutoff_hz == 60.0
    assert params.prewarp is True
    assert ObserverParams(cutoff_hz=30).cutoff_hz == 30.0


@pytest.mark.parametrize("cutoff", [0.0, -60.0, float("nan"), float("inf"), "fast"])
def test_observer_rejects_bad_cutoff(cutoff):
    with pytest.raises(InvalidGains, match=r"^cutoff_hz"):
        ObserverParams(cutoff_hz=cutoff)  # type: ignore[arg-type]


# ------------------------------------------------ B_fd for a contact damping ratio
def test_force_damping_for_ratio_tends_to_the_continuous_formula():
    # B_fd = 2 ζ √(α k_e W_nn) is the T → 0 limit of the discrete design.
    fast = 1e-6  # [s]
    assert force_damping_for_ratio(1.0, 0.8, 1e5, 1.0, control_period=fast) == pytest.approx(
        2.0 * np.sqrt(8e4), rel=0.02
    )
    assert force_damping_for_ratio(0.5, 2.0, 50.0, 4.0, control_period=fast) == pytest.approx(
        20.0, rel=0.02
    )
    # At the paper's 500 Hz the same ζ needs less damping (B_fd T / W_nn is not small).
    assert force_damping_for_ratio(1.0, 0.8, 1e5, 1.0) < 0.8 * 2.0 * np.sqrt(8e4)


@pytest.mark.parametrize(
    "name", ["damping_ratio", "alpha", "environment_stiffness", "normal_inertia"]
)
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), "one", True])
def test_force_damping_for_ratio_rejects_bad_arguments(name, value):
    arguments = {"damping_ratio": 1.0, "alpha": 0.8, "environment_stiffness": 1e5}
    arguments["normal_inertia"] = 2.0
    arguments[name] = value
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        force_damping_for_ratio(**arguments)


def test_inertia_along_is_the_quadratic_form_of_w(ur5_pose_robot):
    dynamics = ur5_pose_robot.compute_task_dynamics(
        np.array([0.3, -1.2, 1.4, -1.0, 0.8, 0.3]), np.zeros(6)
    )
    inertia = dynamics.inertia
    normal = np.array([0.0, 0.6, -0.8])
    # A (k,) direction uses the translational block of a pose task's 6×6 W.
    assert dynamics.inertia_along(normal) == pytest.approx(normal @ inertia[:3, :3] @ normal)
    full = np.concatenate([normal, np.zeros(3)])
    assert dynamics.inertia_along(full) == pytest.approx(normal @ inertia[:3, :3] @ normal)
    axis = np.eye(6)[4]
    assert dynamics.inertia_along(axis) == pytest.approx(inertia[4, 4])
    assert dynamics.inertia_along(normal) > 0.0


# Contact mode of Eq. (10): W δ̈ + B_fd δ̇ + α k_e δ = α λ_d, a step of λ_d from rest.
CONTACT_PLANE = Plane((5.0, 1.0, 0.0), -2.0)
CONTACT_POINT = np.array([0.38, 0.1])  # on the plane: 5 · 0.38 + 0.1 − 2 = 0
CONTACT_STIFFNESS = 1e5  # [N/m]
FORCE_START, FORCE_DESIRED = 5.0, 20.0  # [N]
FAST_PERIOD = 1.0 / 2000.0
"""[s] At the paper's 500 Hz, ω_n T = √(α k_e / W_nn) T ≈ 0.76 on the 2-link arm and the
sampled loop no longer behaves like the continuous Eq. (10) (ζ = 1 even bounces off)."""


def force_step(planar_robot, damping_ratio: float) -> np.ndarray:
    """λ(t) of the planar arm pressing on the paper's plane, λ_d stepping from 5 N to 20 N."""
    normal = CONTACT_PLANE.normal(np.zeros(3))[:2]
    start = CONTACT_POINT + FORCE_START / CONTACT_STIFFNESS * normal  # at rest, λ = 5 N
    q0 = solve_position_ik(planar_robot, start, [0.0, 1.5])
    normal_inertia = effective_normal_inertia(
        planar_robot.compute_task_dynamics(q0, np.zeros(2)).inertia, normal
    )
    damping = force_damping_for_ratio(
        damping_ratio, 0.8, CONTACT_STIFFNESS, normal_inertia, control_period=FAST_PERIOD
    )
    controller = HybridImpedanceController(
        planar_robot,
        CONTACT_PLANE,
        ImpedanceGains(alpha=0.8, damping_force=damping),
        control_period=FAST_PERIOD,
    )
    plant = Plant(
        planar_robot,
        SpringEnvironment(CONTACT_PLANE, CONTACT_STIFFNESS),
        q0,
        control_period=FAST_PERIOD,
        substeps=10,
    )
    trajectory = LineTrajectory(CONTACT_POINT, CONTACT_POINT, 1.0, force_normal=FORCE_DESIRED)
    log = simulate(controller, plant, trajectory, 0.1)
    assert log.in_contact.all()
    return log.force_normal


def overshoot(force: np.ndarray) -> float:
    return (force.max() - FORCE_DESIRED) / (FORCE_DESIRED - FORCE_START)


def damping_ratio_from_decay(force: np.ndarray) -> float:
    """ζ from the logarithmic decrement of the first two peaks of λ − λ_d."""
    error = force - FORCE_DESIRED
    peaks = [
        i
        for i in range(1, len(error) - 1)
        if error[i] > 0.01 and error[i - 1] < error[i] >= error[i + 1]
    ]
    assert len(peaks) >= 2
    decrement = np.log(error[peaks[0]] / error[peaks[1]])
    return float(decrement / np.sqrt(4.0 * np.pi**2 + decrement**2))


def test_critical_contact_damping_does_not_overshoot(planar_robot):
    force = force_step(planar_robot, 1.0)
    assert overshoot(force) < 0.05
    np.testing.assert_allclose(force[-1], FORCE_DESIRED, atol=0.05)


def test_light_contact_damping_rings_at_the_requested_ratio(planar_robot):
    """ζ = 0.2 asked: a 53 % overshoot in theory; W_nn ignores the coupling to the soft
    tangential axis, so the apparent inertia along n̂ is lower and the realised ζ a bit higher."""
    force = force_step(planar_robot, 0.2)
    assert overshoot(force) > 0.3
    assert 0.2 <= damping_ratio_from_decay(force) < 0.2 * 1.5
    np.testing.assert_allclose(force[-1], FORCE_DESIRED, atol=1.0)
