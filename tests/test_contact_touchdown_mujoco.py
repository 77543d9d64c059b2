"""One clean switch at touchdown in MuJoCo: a soft pad of many contact points (issue 22, item 2).

The scene of docs/make_touchdown_figures.py (``soft_pad_run``), driven by
MuJoCo's own loop: the Panda's tool is an 8 × 8 grid of spheres with a soft
``solref = (0.2, 1)`` on a table, the force the sum of the pad's contact
forces. Each switch to the force row's damping brakes the arm and zeroes the
contact force read back, so today's options chatter (no dwell, 0.5 N and
2 N thresholds), a 10 ms dwell gets 3 switches, and the release of
:meth:`hic.ContactDetection.touchdown` one, with an impact peak within 1.2
times the best of today's, for both laws. The compiled step runs the
release as the readable one does, tick by tick.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import hic

pytest.importorskip("mujoco")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
import make_touchdown_figures as scenes

RELEASE = "touchdown() (50 ms release)"
MAX_SWITCHES = 3
"""The issue's bound on σ switches at touchdown."""
MAX_PEAK_RATIO = 1.2
"""The impact peak may exceed the best of today's options by 20 % at most."""
LAWS = ("dob", "model_based")


@pytest.fixture(scope="module")
def runs() -> dict[str, dict[str, scenes.Touchdown]]:
    options = scenes.OPTIONS.items()
    return {law: {name: scenes.soft_pad_run(det, law) for name, det in options} for law in LAWS}


def test_the_pad_touches_at_many_points(runs):
    assert runs["dob"]["no dwell"].contact_points >= 15
    assert runs["model_based"]["no dwell"].contact_points >= 30


@pytest.mark.parametrize("law", LAWS)
def test_todays_options_chatter_on_the_soft_pad(runs, law):
    assert runs[law]["no dwell"].switches >= 10
    assert runs[law]["0.5 N threshold"].switches >= 10
    assert runs[law]["2 N threshold"].switches >= 5
    assert 1 <= runs[law]["10 ms dwell"].switches <= 3  # the issue: 3


@pytest.mark.parametrize("law", LAWS)
def test_the_release_switches_once(runs, law):
    run = runs[law][RELEASE]
    assert run.switches <= MAX_SWITCHES
    assert run.metrics.contact_switches == 1
    assert run.metrics.contact_switch_ticks == [run.first_tick]  # on at the first touch


@pytest.mark.parametrize("law", LAWS)
def test_the_release_does_not_raise_the_impact_peak(runs, law):
    best = min(runs[law][name].impact_peak_n for name in scenes.TODAY)
    assert runs[law][RELEASE].impact_peak_n <= MAX_PEAK_RATIO * best
    # The dwell pushes on for 10 ms after the touch: a higher peak than the release's.
    assert runs[law]["10 ms dwell"].impact_peak_n > runs[law][RELEASE].impact_peak_n


class _Lockstep(hic.HybridImpedanceController):
    """The readable step drives MuJoCo; the compiled one, fed the same inputs, must agree."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.pop("backend", None)
        super().__init__(*args, backend="python", **kwargs)
        self.twin = hic.HybridImpedanceController(*args, backend="native", **kwargs)
        self.ticks = 0

    def compute(self, q, v, force, reference):  # type: ignore[no-untyped-def]
        expected = super().compute(q, v, force, reference)
        actual = self.twin.compute(q, v, force, reference)
        assert actual.in_contact == expected.in_contact, self.ticks
        np.testing.assert_allclose(actual.tau, expected.tau, rtol=0, atol=1e-12)
        self.ticks += 1
        return expected


def test_both_backends_run_the_release_tick_by_tick():
    run = scenes.soft_pad_run(scenes.OPTIONS[RELEASE], "dob", controller_class=_Lockstep)
    assert run.metrics.contact_switches == 1
