"""One clean switch at touchdown on hic's plant: a bouncing approach, and a lift-off after it.

The scene of docs/make_touchdown_figures.py (``bouncing_run``): the Panda
touches a table of k_e = 1e6 N/m with gains designed for a soft pad's
3e4 N/m, and bounces. Today's options switch S at every bounce (no dwell, 0.5 N and 2 N
thresholds); :meth:`hic.ContactDetection.touchdown` switches once, with an
impact peak within 1.2 times the best of today's options (no dwell,
thresholds, 10 ms dwell). Both step backends run the release alike, and a
path that lifts off the table still ends contact, after the release.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import hic
from hic.trajectory import SequenceTrajectory

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
import make_touchdown_figures as scenes

RELEASE = "touchdown() (50 ms release)"
MAX_SWITCHES = 3
"""The issue's bound on σ switches at touchdown."""
MAX_PEAK_RATIO = 1.2
"""The impact peak may exceed the best of today's options by 20 % at most."""


@pytest.fixture(scope="module")
def runs() -> dict[str, scenes.Touchdown]:
    return {name: scenes.bouncing_run(detection) for name, detection in scenes.OPTIONS.items()}


def test_todays_options_switch_at_every_bounce(runs):
    for name in ("no dwell", "0.5 N threshold", "2 N threshold"):
        assert runs[name].switches >= 2 * MAX_SWITCHES, name  # 13, 13 and 17 when written


def test_the_release_switches_once_through_the_bounces(runs):
    run = runs[RELEASE]
    assert run.switches <= MAX_SWITCHES
    assert run.metrics.contact_switches <= MAX_SWITCHES  # the whole run, not only touchdown
    assert run.metrics.contact_losses >= 1  # the arm did bounce off: σ held through it
    assert run.metrics.contact_switch_ticks[0] == run.first_tick  # on at the first touch


def test_the_release_does_not_raise_the_impact_peak(runs):
    best = min(runs[name].impact_peak_n for name in scenes.TODAY)
    assert runs[RELEASE].impact_peak_n <= MAX_PEAK_RATIO * best


def test_the_release_settles_on_the_desired_force(runs):
    log = runs[RELEASE].log
    last = log.time >= log.time[-1] - 0.2
    assert np.all(log.in_contact[last])
    assert abs(np.mean(log.force_normal_true[last]) - scenes.FORCE) < 1.0


class _Lockstep(hic.HybridImpedanceController):
    """The readable step drives the plant; the compiled one, fed the same inputs, must agree."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.pop("backend", None)
        super().__init__(*args, backend="python", **kwargs)
        self.twin = hic.HybridImpedanceController(*args, backend="native", **kwargs)
        self.ticks = 0

    def compute(self, q, v, force, reference):  # type: ignore[no-untyped-def]
        expected = super().compute(q, v, force, reference)
        actual = self.twin.compute(q, v, force, reference)
        assert actual.in_contact == expected.in_contact, self.ticks
        np.testing.assert_allclose(actual.tau, expected.tau, rtol=1e-12, atol=1e-12)
        self.ticks += 1
        return expected


def test_both_backends_run_the_release_tick_by_tick():
    run = scenes.bouncing_run(scenes.OPTIONS[RELEASE], controller_class=_Lockstep)
    assert run.metrics.contact_switches == 1 and run.metrics.contact_losses >= 1


def test_a_lift_off_ends_contact_after_the_release():
    robot, q0, _ = scenes.touchdown_setup(0.02, 0.6)
    table = hic.Plane.table(scenes.TABLE_HEIGHT)
    rotation = robot.frame_placement(q0).rotation
    above = robot.frame_placement(q0).translation
    start = above + (0.02 + scenes.DEPTH) * table.normal(above)  # DEPTH into the table
    # Press λ_d for 0.5 s after the approach, then lift 2 cm off the table with λ_d = 0.
    press = hic.LineTrajectory(
        start, start, 0.5, start_time=0.8, force_normal=scenes.FORCE, rotation=rotation
    )
    lift = hic.LineTrajectory(start, above, 0.3, start_time=1.3, rotation=rotation)
    path = hic.approach_then(SequenceTrajectory([press, lift]), above, 0.6, start_time=0.1)
    detection = scenes.OPTIONS[RELEASE]
    controller = scenes.touchdown_controller(robot, q0, "dob", 1.0e6, detection)
    plant = hic.Plant(
        robot, hic.SpringEnvironment(table, 1.0e6), q0, control_period=scenes.PERIOD, substeps=20
    )
    log = hic.simulate(controller, plant, path, 2.0)
    metrics = hic.compute_metrics(log)
    assert metrics.contact_switches == 2  # on at the touch, off after the lift
    off = metrics.contact_switch_ticks[1]
    touching = np.flatnonzero(log.force_normal_true[:off] > 0.0)
    held = (off - touching[-1] - 1) * scenes.PERIOD  # σ = 1 after the last touch
    assert held <= detection.release_s + 1.5 * scenes.PERIOD
    assert log.time[off] > 1.3  # the lift, not a bounce
    assert table.signed_distance(log.position[-1]) < -0.015  # and the arm went up
