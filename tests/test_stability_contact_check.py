"""hic.control.stability.contact_check: the gain and the Q cut-off the pre-contact check judges.

:func:`check_controller_contact` reads a controller, :func:`check_step_contact`
a step's description (what the controller itself now uses); both must judge
the B_fd of the normal row (not another axis of a per-axis gain) and the
DOB's own Q-filter cut-off (not the default 60 Hz).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import hic
from hic.apps.study import PAPER_SURFACE
from hic.control.laws import DisturbanceObserverLaw
from hic.control.stability import (
    ContactLoop,
    check_controller_contact,
    check_step_contact,
    stable_damping_interval,
)
from hic.control.stability.contact_check import stiffness_estimate
from hic.exceptions import InvalidGains, InvalidParameter

PAPER_INERTIA = 0.494
"""n̂ᵀ W n̂ of the paper's arm at first contact [kg] (tests/test_stability.py)."""
STIFFNESS = 1e5
"""The paper's wall [N/m]."""
PERIOD = 0.002
"""The paper's control period [s]."""
STABLE_B = 100.0
"""B_fd stable at the paper's point for both laws [N s/m]."""
UNSTABLE_B = 600.0
"""B_fd past the upper limit (460 N s/m) at the paper's point [N s/m]."""
LOW_CUTOFF_HZ = 30.0
"""A Q cut-off whose lower B_fd limit (7.9 N s/m) is below the 60 Hz one (14.1 N s/m)."""
BETWEEN_B = 10.0
"""B_fd stable with the DOB at LOW_CUTOFF_HZ and unstable at 60 Hz [N s/m]."""
TASK_DIMENSION = 6
"""A pose task: rows t̂1, t̂2, n̂, then three rotational ones."""
NORMAL_ROW = 2
"""The row of n̂ of a pose task (not the last row)."""


def _per_axis(normal: float, other: float) -> tuple[float, ...]:
    """A per-axis B_fd with ``normal`` on the normal row and ``other`` everywhere else."""
    damping = [other] * TASK_DIMENSION
    damping[NORMAL_ROW] = normal
    return tuple(damping)


def _controller(damping, law="model_based", cutoff_hz=60.0, stiffness=(STIFFNESS, STIFFNESS)):
    """What check_controller_contact reads of a controller, for a 6-D task."""
    return SimpleNamespace(
        law=SimpleNamespace(name=law, params=hic.ObserverParams(cutoff_hz=cutoff_hz)),
        gains=hic.ImpedanceGains(alpha=0.8, damping_force=damping),
        task_dimension=TASK_DIMENSION,
        normal_row=NORMAL_ROW,
        control_period=PERIOD,
        environment_stiffness=stiffness,
    )


def _description(damping, law="model_based", cutoff_hz=60.0):
    """What check_step_contact reads of a step's description, for a 6-D task."""
    prototype = SimpleNamespace(params=hic.ObserverParams(cutoff_hz=cutoff_hz))
    return SimpleNamespace(
        law=SimpleNamespace(kind=law, prototype=prototype),
        control_period=PERIOD,
        alpha=0.8,
        damping_contact=np.broadcast_to(np.asarray(damping, dtype=float), (TASK_DIMENSION,)),
        normal_row=NORMAL_ROW,
    )


def test_the_chosen_cutoff_separates_the_dob_verdicts():
    # The premise of the cut-off tests: BETWEEN_B is stable at 30 Hz, not at 60 Hz.
    def interval(cutoff):
        loop = ContactLoop(PERIOD, STIFFNESS, 0.8, 1.0, PAPER_INERTIA, "dob", q_cutoff_hz=cutoff)
        return stable_damping_interval(loop)

    assert interval(LOW_CUTOFF_HZ)[0] < BETWEEN_B < interval(60.0)[0]


@pytest.mark.parametrize("other", [STABLE_B, UNSTABLE_B])
def test_controller_check_judges_the_normal_row_of_a_per_axis_gain(other):
    stable = _controller(_per_axis(STABLE_B, other))
    assert check_controller_contact(stable, PAPER_INERTIA) is None
    unstable = _controller(_per_axis(UNSTABLE_B, STABLE_B))
    message = check_controller_contact(unstable, PAPER_INERTIA)
    assert message.startswith(f"damping_force = {UNSTABLE_B:.3g} N s/m")
    assert "is unstable" in message


@pytest.mark.parametrize("other", [STABLE_B, UNSTABLE_B])
def test_step_check_judges_the_normal_row_of_a_per_axis_gain(other):
    assert (
        check_step_contact(_description(_per_axis(STABLE_B, other)), STIFFNESS, PAPER_INERTIA)
        is None
    )
    message = check_step_contact(
        _description(_per_axis(UNSTABLE_B, STABLE_B)), STIFFNESS, PAPER_INERTIA
    )
    assert message.startswith(f"damping_force = {UNSTABLE_B:.3g} N s/m")


def test_controller_check_uses_the_dob_cutoff():
    assert check_controller_contact(_controller(BETWEEN_B, "dob"), PAPER_INERTIA) is not None
    low = _controller(BETWEEN_B, "dob", cutoff_hz=LOW_CUTOFF_HZ)
    assert check_controller_contact(low, PAPER_INERTIA) is None
    message = check_controller_contact(
        _controller(0.5 * BETWEEN_B, "dob", cutoff_hz=LOW_CUTOFF_HZ), PAPER_INERTIA
    )
    assert f"Q {LOW_CUTOFF_HZ:.3g} Hz) is unstable" in message


def test_step_check_uses_the_dob_cutoff():
    assert check_step_contact(_description(BETWEEN_B, "dob"), STIFFNESS, PAPER_INERTIA) is not None
    low = _description(BETWEEN_B, "dob", cutoff_hz=LOW_CUTOFF_HZ)
    assert check_step_contact(low, STIFFNESS, PAPER_INERTIA) is None
    lower = _description(0.5 * BETWEEN_B, "dob", cutoff_hz=LOW_CUTOFF_HZ)
    assert f"Q {LOW_CUTOFF_HZ:.3g} Hz)" in check_step_contact(lower, STIFFNESS, PAPER_INERTIA)


def test_the_model_based_law_ignores_observer_parameters():
    # A model-based law with (irrelevant) ObserverParams: the 60 Hz of the DOB is not analysed.
    low_cutoff = _controller(BETWEEN_B, "model_based", cutoff_hz=LOW_CUTOFF_HZ)
    assert check_controller_contact(low_cutoff, PAPER_INERTIA) is None
    assert "DOB" not in check_controller_contact(_controller(UNSTABLE_B), PAPER_INERTIA)


def test_unknown_law_or_stiffness_is_not_checked():
    assert check_controller_contact(_controller(UNSTABLE_B, "custom"), PAPER_INERTIA) is None
    assert check_controller_contact(_controller(UNSTABLE_B, stiffness=None), PAPER_INERTIA) is None
    assert check_step_contact(_description(UNSTABLE_B, "custom"), STIFFNESS, PAPER_INERTIA) is None
    assert check_step_contact(_description(UNSTABLE_B), None, PAPER_INERTIA) is None


def test_a_range_is_judged_at_its_worst_sample():
    # 1.1e6 N/m is past the limit at B_fd = 100; its low end is stable.
    assert check_step_contact(_description(STABLE_B), (STIFFNESS, 1.1e6), PAPER_INERTIA)
    assert check_step_contact(_description(STABLE_B), (1.1e6, STIFFNESS), PAPER_INERTIA)
    assert check_step_contact(_description(STABLE_B), [STIFFNESS, 2e5, 1.1e6], PAPER_INERTIA)
    message = check_step_contact(_description(STABLE_B), (STIFFNESS, 1.1e6), PAPER_INERTIA)
    assert "k_e = 1.1e+06 N/m" in message  # the worst sample is the one described


def test_a_bad_normal_inertia_is_refused():
    with pytest.raises(InvalidParameter, match=r"^normal_inertia"):
        check_step_contact(_description(STABLE_B), STIFFNESS, 0.0)


@pytest.mark.parametrize(
    ("value", "expected"),
    [(None, None), (2e5, (2e5, 2e5)), ((1e4, 1e5), (1e4, 1e5)), ([3.0, 3.0], (3.0, 3.0))],
)
def test_stiffness_estimate_is_a_range(value, expected):
    assert stiffness_estimate(value) == expected


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ((1e5,), "k_e \\[N/m\\] or a range"),
        ((1e5, 1e4), "low <= high"),
        ((1e4, float("inf")), "environment_stiffness"),
        (0.0, "environment_stiffness"),
        ((-1.0, 1e4), "environment_stiffness"),
    ],
)
def test_bad_stiffness_estimates_are_refused(value, match):
    with pytest.raises((InvalidParameter, InvalidGains), match=match):
        stiffness_estimate(value)


# ---------------------------------------------- the two checks on a real controller
@pytest.mark.parametrize(
    ("damping", "law", "stiffness"),
    [
        ((40.0, STABLE_B), "model_based", STIFFNESS),
        ((STABLE_B, UNSTABLE_B), "model_based", STIFFNESS),
        ((UNSTABLE_B, STABLE_B), "model_based", STIFFNESS),
        (STABLE_B, "model_based", (STIFFNESS, 1.1e6)),
        (BETWEEN_B, "dob", STIFFNESS),
        (0.5 * BETWEEN_B, "dob", STIFFNESS),
    ],
)
@pytest.mark.parametrize("cutoff_hz", [60.0, LOW_CUTOFF_HZ])
def test_step_check_agrees_with_controller_check(damping, law, stiffness, cutoff_hz):
    controller = hic.HybridImpedanceController(
        hic.load_robot("planar_2link"),
        PAPER_SURFACE,
        hic.ImpedanceGains(alpha=0.8, damping_force=damping),
        law=DisturbanceObserverLaw(hic.ObserverParams(cutoff_hz=cutoff_hz))
        if law == "dob"
        else law,
        environment_stiffness=stiffness,
    )
    by_step = check_step_contact(
        controller.description, controller.environment_stiffness, PAPER_INERTIA
    )
    assert by_step == check_controller_contact(controller, PAPER_INERTIA)
    normal = damping if np.ndim(damping) == 0 else damping[controller.normal_row]
    if by_step is not None:
        assert by_step.startswith(f"damping_force = {normal:.3g} N s/m")


# ---------------------------------------------- the DOB's pre-warp and laws without parameters
PREWARP_B = 14.4
"""B_fd stable with the pre-warped 60 Hz Q-filter (from 14.08) and not without (from 14.77)."""


def test_both_checks_use_the_dob_prewarp_setting():
    def controller(prewarp):
        c = _controller(PREWARP_B, "dob")
        c.law.params = hic.ObserverParams(prewarp=prewarp)
        return c

    def description(prewarp):
        d = _description(PREWARP_B, "dob")
        d.law.prototype.params = hic.ObserverParams(prewarp=prewarp)
        return d

    assert check_controller_contact(controller(True), PAPER_INERTIA) is None
    assert check_controller_contact(controller(False), PAPER_INERTIA) is not None
    assert check_step_contact(description(True), STIFFNESS, PAPER_INERTIA) is None
    assert check_step_contact(description(False), STIFFNESS, PAPER_INERTIA) is not None


def test_a_dob_without_observer_parameters_is_checked_at_the_pre_warped_60_hz():
    controller = _controller(PREWARP_B, "dob")
    controller.law = SimpleNamespace(name="dob")  # no params
    assert check_controller_contact(controller, PAPER_INERTIA) is None
    controller.gains = hic.ImpedanceGains(alpha=0.8, damping_force=BETWEEN_B)
    assert "Q 60 Hz" in check_controller_contact(controller, PAPER_INERTIA)
    description = _description(PREWARP_B, "dob")
    description.law.prototype = SimpleNamespace()  # no params
    assert check_step_contact(description, STIFFNESS, PAPER_INERTIA) is None
    description = _description(BETWEEN_B, "dob")
    description.law.prototype = SimpleNamespace()
    assert "Q 60 Hz" in check_step_contact(description, STIFFNESS, PAPER_INERTIA)


def test_a_law_without_a_name_or_a_controller_without_an_estimate_is_not_checked():
    nameless = _controller(UNSTABLE_B)
    nameless.law = SimpleNamespace()  # a user's law: no name
    assert check_controller_contact(nameless, PAPER_INERTIA) is None
    no_estimate = _controller(UNSTABLE_B)
    del no_estimate.environment_stiffness
    assert check_controller_contact(no_estimate, PAPER_INERTIA) is None


@pytest.mark.parametrize("stiffness", [0.0, -1e5, (0.0, 1e5)])
def test_step_check_refuses_a_bad_stiffness_naming_it(stiffness):
    with pytest.raises(InvalidGains, match=r"^environment_stiffness"):
        check_step_contact(_description(STABLE_B), stiffness, PAPER_INERTIA)


def test_stiffness_estimate_errors_show_the_value():
    with pytest.raises(
        InvalidParameter, match=r"^environment_stiffness: .*got \(100000\.0, 10000\.0\)"
    ):
        stiffness_estimate((1e5, 1e4))
    with pytest.raises(
        InvalidParameter, match=r"^environment_stiffness: .*got \(1\.0, 2\.0, 3\.0\)"
    ):
        stiffness_estimate((1.0, 2.0, 3.0))
