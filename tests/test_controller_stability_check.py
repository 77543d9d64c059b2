"""The controller warns, at construction and at first contact, about gains that lose contact."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import hic
import hic.exceptions
from hic.apps.study import PAPER_SURFACE, StudyConfig
from hic.exceptions import ContactStabilityWarning, InvalidParameter

PAPER_INERTIA = 0.369  # W_nn of the paper's arm at first contact [kg]


def _controller(alpha=0.8, damping=100.0, **kwargs):
    return hic.HybridImpedanceController(
        hic.load_robot("planar_2link"),
        PAPER_SURFACE,
        hic.ImpedanceGains(alpha=alpha, damping_force=damping),
        **kwargs,
    )


def test_unstable_gains_warn_at_construction_naming_the_gain_and_a_stable_value():
    with pytest.warns(ContactStabilityWarning, match="at construction") as record:
        _controller(alpha=1.5, environment_stiffness=2e5, normal_inertia=PAPER_INERTIA)
    message = str(record[0].message)
    assert "damping_force = 100 N s/m" in message
    assert "margin" in message and "stable" in message
    assert record[0].filename == __file__  # points at the caller


def test_stable_gains_and_no_estimate_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactStabilityWarning)
        _controller(environment_stiffness=1e5, normal_inertia=PAPER_INERTIA)
        _controller()  # no k_e estimate: nothing to check
        _controller(alpha=1.5, normal_inertia=PAPER_INERTIA)


def test_a_range_of_walls_is_checked_over_the_whole_range():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactStabilityWarning)
        _controller(environment_stiffness=(1e4, 1e5), normal_inertia=PAPER_INERTIA)
    with pytest.warns(ContactStabilityWarning, match="unstable"):
        _controller(alpha=1.5, environment_stiffness=(1e4, 2e5), normal_inertia=PAPER_INERTIA)


@pytest.mark.parametrize("value", [0.0, -1e5, (1e5,), (2e5, 1e5), (1e5, float("inf")), "1e5"])
def test_bad_stiffness_estimates_are_refused(value):
    with pytest.raises(hic.exceptions.InvalidInput, match=r"^environment_stiffness"):
        _controller(environment_stiffness=value)


def test_bad_normal_inertia_is_refused():
    with pytest.raises(InvalidParameter, match=r"^normal_inertia"):
        _controller(environment_stiffness=1e5, normal_inertia=-1.0)


def test_first_contact_warns_once_with_the_inertia_met():
    config = StudyConfig(substeps=10, duration_s=1.8)
    robot = hic.load_robot("planar_2link")
    controller = _controller(alpha=1.5, environment_stiffness=2e5)  # no W_nn: no check yet
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    plant = hic.Plant(robot, hic.SpringEnvironment(PAPER_SURFACE, 1e5), q0, substeps=10)
    with pytest.warns(ContactStabilityWarning, match="at first contact") as record:
        hic.simulate(controller, plant, config.trajectory(), config.duration_s)
    first_contact = [r for r in record if "first contact" in str(r.message)]
    assert len(first_contact) == 1
    quoted = float(str(first_contact[0].message).split("W_nn = ")[1].split(" kg")[0])
    assert quoted == pytest.approx(PAPER_INERTIA, rel=0.05)
    controller.reset()  # a new run checks again
    assert not controller._stability_checked_at_contact
    assert np.isfinite(quoted)


def test_a_first_impact_too_short_for_the_loop_is_warned_for_any_gains():
    """π√(W_nn/k_e) under two periods: the arm rebounds before the loop acts, whatever B_fd."""
    import warnings

    import hic
    from hic.exceptions import ContactStabilityWarning

    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    for gains in (hic.ImpedanceGains(damping_force=50.0), hic.ScheduledGains(1e6)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            hic.HybridImpedanceController(
                robot, plane, gains, environment_stiffness=1e6, normal_inertia=0.37
            )
        rebounds = [w for w in caught if "rebounds before the loop can act" in str(w.message)]
        assert rebounds and issubclass(rebounds[0].category, ContactStabilityWarning), gains
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactStabilityWarning)
        hic.HybridImpedanceController(
            robot, plane, environment_stiffness=1e4, normal_inertia=0.37, stability_check=False
        )  # 12 ms at 1e4 N/m: no impact warning
