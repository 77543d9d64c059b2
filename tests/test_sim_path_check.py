"""hic.check_path: the W_nn a path really meets, posture in the loop, and B_fd designed over it."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import hic
from hic.exceptions import ContactStabilityWarning, InvalidInput, WorkspaceError

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import scheduled_gains_case as case_module

SUBSTEPS = 10


def _controller(case, gains, **options):
    return hic.HybridImpedanceController(
        case.robot,
        case.surface,
        gains,
        environment_stiffness=1e5,
        **case.controller_options,
        **options,
    )


def test_check_path_designs_over_the_inertia_met_and_the_design_holds():
    case = case_module.build_case("model_based", substeps=SUBSTEPS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        check = hic.check_path(
            _controller(case, case.fixed_gains), case.plant, case.trajectory, 4.0
        )
    low, high = check.normal_inertia_range
    assert low < 0.6 < 1.4 < high  # the light link tilts: W_nn falls about 2.6x
    assert low < case.normal_inertia_start  # less than at the start pose the user designed at
    assert check.coupling_max > 2.0 and check.unstable_ticks > 0  # the fixed gains' fate
    assert check.design is not None and check.design.damping_force < case.fixed_gains.damping_force
    again = case_module.build_case("model_based", substeps=SUBSTEPS)
    gains = hic.ImpedanceGains(alpha=0.8, damping_force=check.design.damping_force)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactStabilityWarning)  # the check stays quiet
        log = hic.simulate(_controller(again, gains), again.plant, again.trajectory, 4.0)
    assert case_module.period_two_onset(log.time, log.v) is None
    end = log.time > 3.5
    np.testing.assert_allclose(log.force_normal[end], 15.0, atol=0.5)


def test_check_path_refuses_what_it_cannot_check():
    case = case_module.build_case("model_based", substeps=SUBSTEPS)
    unchecked = _controller(case, case.fixed_gains, stability_check=False)
    with pytest.raises(InvalidInput, match="stability_check"):
        hic.check_path(unchecked, case.plant, case.trajectory, 0.1)
    scheduled = _controller(case, hic.ScheduledGains(1e5))
    with pytest.raises(InvalidInput, match="ScheduledGains"):
        hic.check_path(scheduled, case.plant, case.trajectory, 0.1)
    unknown = hic.HybridImpedanceController(
        case.robot, case.surface, case.fixed_gains, **case.controller_options
    )
    with pytest.raises(InvalidInput, match="environment_stiffness"):
        hic.check_path(unknown, case.plant, case.trajectory, 0.1)
    with pytest.raises(WorkspaceError, match="no contact"):  # 0.5 s: still above the floor
        hic.check_path(_controller(case, case.fixed_gains), case.plant, case.trajectory, 0.5)
