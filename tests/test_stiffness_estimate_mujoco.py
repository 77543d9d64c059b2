"""The contact stiffness measured from a touch on MuJoCo, soft and stiff (hic.logs.stiffness).

hic maps k_e onto MuJoCo's solref so that the static force is k_e δ
(hic.sim.mujoco_contact); the first test checks that independently of hic's
surface, from MuJoCo's own penetration (−contact.dist) and contact force.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.apps.study_config import PAPER_SURFACE
from hic.logs.stiffness import estimate_contact_stiffness

pytest.importorskip("mujoco")

from test_stiffness_estimate import REALISTIC, TOLERANCE, touch


def test_mujocos_effective_stiffness_is_k_e_from_its_own_penetration():
    """Static load against MuJoCo's contact.dist: Δλ / Δδ at rest under 10 and 30 N, 1e4 N/m."""
    from hic.apps.study import StudyConfig, run_case, single_case

    points = []
    for force in (10.0, 30.0):
        rest = []

        def on_tick(tick, rest=rest):
            if tick.state.time >= 2.4:  # the path ends at 2.2 s
                rest.append((tick.state.penetration, tick.state.force_normal))

        config = StudyConfig(
            environment_stiffness=1e4,
            damping_ratio=1.0,
            force_desired=force,
            duration_s=2.6,
            plant="mujoco",
        )
        run_case(config, single_case("model_based"), on_tick=on_tick)
        points.append(np.mean(rest, axis=0))
    (depth_low, force_low), (depth_high, force_high) = points
    np.testing.assert_allclose(force_low, 10.0, rtol=1e-3)
    np.testing.assert_allclose(force_high, 30.0, rtol=1e-3)
    np.testing.assert_allclose((force_high - force_low) / (depth_high - depth_low), 1e4, rtol=1e-3)


@pytest.mark.parametrize(("stiffness", "law"), [(1e3, "model_based"), (1e6, "dob")])
def test_offline_and_online_estimates_are_within_20_percent_on_mujoco(stiffness, law):
    log, online, _ = touch(stiffness, law, sensor=REALISTIC, plant="mujoco")
    estimate = estimate_contact_stiffness(log, PAPER_SURFACE)
    assert abs(estimate.stiffness / stiffness - 1.0) < TOLERANCE
    assert estimate.low < estimate.stiffness < estimate.high
    assert estimate.relative_uncertainty < 0.1
    assert online.stiffness is not None
    assert abs(online.stiffness / stiffness - 1.0) < TOLERANCE
