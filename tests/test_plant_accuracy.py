"""The default plant (RK4, 4 steps per 2 ms tick) against a converged reference.

The paper's three cases (hic.apps.study) in closed loop, compared on the contact
force λ at every control tick (the max abs difference over the run, in N).
The reference is RK4 at 32 steps per tick; halving its step to 16 moves λ by
less than 0.002 N, and its error is at most that (RK4's error falls at least
threefold per halving here, the contact's onset being only continuous), so
``|λ_default − λ_32| + |λ_32 − λ_16|`` bounds the default's distance to the
converged trace. Measured over the full 3 s (``hic paper``): 0.0042,
0.0063 and 0.0036 N for the three cases, against 0.058, 0.068 and 0.049 N
for the paper's 100 Euler substeps.

To keep the test short the runs stop at 1.8 s: the approach, the first
contact (about 1.3 s) and 0.5 s of sliding, where the full runs have their
largest differences.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.apps.study import StudyConfig, paper_cases, run_case

TOLERANCE_N = 0.01
"""The default plant's distance to the converged λ trace, max over the ticks [N]."""

WINDOW_S = 1.8
"""Simulated time of each run [s]: through first contact into sliding."""


def _force_trace(case, **plant) -> np.ndarray:
    return run_case(StudyConfig(duration_s=WINDOW_S, **plant), case).log.force_normal


@pytest.mark.parametrize("case", paper_cases(), ids=lambda case: case.name)
def test_the_default_plant_is_within_a_hundredth_of_a_newton_of_converged(case):
    default = _force_trace(case)
    reference = _force_trace(case, integrator="rk4", substeps=32)
    coarser = _force_trace(case, integrator="rk4", substeps=16)
    assert reference.max() > 15.0  # the run did reach the wall and press
    reference_error = float(np.abs(reference - coarser).max())
    assert reference_error < 0.002
    assert float(np.abs(default - reference).max()) + reference_error < TOLERANCE_N
