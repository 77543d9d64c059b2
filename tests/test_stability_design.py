"""hic.control.stability.design and hic.control.gains.force_damping_for_ratio: the B_fd design.

The design over ranges samples k_e and W_nn, designs on coarse samples and
verifies on denser ones (12 per decade of k_e, up to 25; 8 per decade of
W_nn, up to 9; ends included): the ζ and margin it reports must hold there,
and nearly so on a finer grid still.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from hic.control.gains import force_damping_for_ratio
from hic.control.stability import ContactLoop, contact_stability, design_force_damping
from hic.control.stability.loop import _spectrum
from hic.exceptions import ContactStabilityWarning, UnstableContact

PERIOD = 0.002
"""The paper's control period [s]."""
ALPHA = 0.8
PAPER_INERTIA = 0.494
"""n̂ᵀ W n̂ of the paper's arm at first contact [kg]."""
CUTOFF_HZ = 30.0
"""A DOB Q cut-off other than the default 60 Hz."""
EXACT_ATOL = 1e-9
"""ζ and margin at the design's own verification samples (it reports their minimum)."""
FINE_ATOL = 3e-3
"""ζ and margin on a grid four times finer than the design's verification samples."""
RANGES = [
    # (law, k_e range [N/m], W_nn range [kg], requested ζ): all below the Nyquist wall
    # W_nn (π/T)², where no B_fd is stable.
    ("dob", (1e4, 1e5), (0.3, 1.0), 0.7),
    ("dob", (3e4, 3e5), (0.2, 2.0), 0.3),
    ("dob", (2e3, 2e5), (0.2, 2.0), 0.3),
    ("model_based", (3e4, 3e5), (0.3, 1.0), 0.5),
    ("model_based", (1e4, 1e5), (0.3, 1.0), 0.3),
]


def _quiet_design(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        return design_force_damping(*args, **kwargs)


def _samples(low: float, high: float, per_decade: float, most: int) -> np.ndarray:
    """Log-spaced samples of [low, high], ends included, as the design documents them."""
    return np.geomspace(low, high, min(2 + int(per_decade * math.log10(high / low)), most))


def _worst(law, stiffness, inertia, damping):
    """Least ζ and least margin 1 − ρ over the product of the samples."""
    k, w = (a.ravel() for a in np.meshgrid(stiffness, inertia, indexing="ij"))
    loop = ContactLoop(PERIOD, float(k[0]), ALPHA, damping, float(w[0]), law)
    radius, ratio = _spectrum(loop, k, ALPHA, damping, w)
    return float(ratio.min()), float(1.0 - radius.max())


# ------------------------------------------------ force_damping_for_ratio and the DOB
@pytest.mark.parametrize("zeta", [0.3, 1.0])
def test_force_damping_for_ratio_passes_the_q_cutoff_to_the_design(zeta):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        value = force_damping_for_ratio(
            zeta, ALPHA, 1e5, PAPER_INERTIA, law="dob", q_cutoff_hz=CUTOFF_HZ
        )
        default = force_damping_for_ratio(zeta, ALPHA, 1e5, PAPER_INERTIA, law="dob")
    design = _quiet_design(
        zeta, ALPHA, 1e5, PAPER_INERTIA, PERIOD, law="dob", q_cutoff_hz=CUTOFF_HZ
    )
    assert value == design.damping_force
    assert value != default  # the cut-off matters here
    assert (
        default == _quiet_design(zeta, ALPHA, 1e5, PAPER_INERTIA, PERIOD, law="dob").damping_force
    )


def test_force_damping_for_ratio_passes_the_period_ratio_and_delay():
    arguments = {"law": "dob", "nominal_inertia_ratio": 0.7, "q_cutoff_hz": 45.0, "delay_ticks": 1}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        value = force_damping_for_ratio(
            0.3, ALPHA, (5e4, 2e5), (0.4, 0.6), control_period=0.001, **arguments
        )
    design = _quiet_design(0.3, ALPHA, (5e4, 2e5), (0.4, 0.6), 0.001, **arguments)
    assert value == design.damping_force


def test_the_q_cutoff_changes_the_designed_loop():
    design = _quiet_design(0.3, ALPHA, 1e5, PAPER_INERTIA, PERIOD, law="dob", q_cutoff_hz=CUTOFF_HZ)
    loop = ContactLoop(
        PERIOD, 1e5, ALPHA, design.damping_force, PAPER_INERTIA, "dob", q_cutoff_hz=CUTOFF_HZ
    )
    result = contact_stability(loop)
    assert result.damping_ratio == pytest.approx(design.damping_ratio, abs=EXACT_ATOL)
    assert result.margin == pytest.approx(design.margin, abs=EXACT_ATOL)


# ------------------------------------------------ the design over ranges
@pytest.mark.parametrize(("law", "stiffness", "inertia", "zeta"), RANGES)
def test_reported_ratio_and_margin_hold_at_the_verification_samples(law, stiffness, inertia, zeta):
    design = _quiet_design(zeta, ALPHA, stiffness, inertia, PERIOD, law=law)
    ratio, margin = _worst(
        law, _samples(*stiffness, 12.0, 25), _samples(*inertia, 8.0, 9), design.damping_force
    )
    assert ratio >= design.damping_ratio - EXACT_ATOL
    assert margin >= design.margin - EXACT_ATOL
    assert design.margin > 0.0
    if design.achieved:
        assert design.damping_ratio >= zeta - EXACT_ATOL


@pytest.mark.parametrize(("law", "stiffness", "inertia", "zeta"), RANGES)
def test_reported_ratio_and_margin_hold_on_a_finer_grid(law, stiffness, inertia, zeta):
    design = _quiet_design(zeta, ALPHA, stiffness, inertia, PERIOD, law=law)
    ratio, margin = _worst(
        law, np.geomspace(*stiffness, 81), np.geomspace(*inertia, 41), design.damping_force
    )
    assert ratio >= design.damping_ratio - FINE_ATOL
    assert margin >= design.margin - FINE_ATOL
    assert margin > 0.0  # stable everywhere on the range, not only at the samples


def test_a_design_is_reported_at_its_worst_sample_not_its_best():
    # The reported ζ is attained (to the tolerance) at one of the verification samples.
    law, stiffness, inertia, zeta = RANGES[0]
    design = _quiet_design(zeta, ALPHA, stiffness, inertia, PERIOD, law=law)
    ratio, margin = _worst(
        law, _samples(*stiffness, 12.0, 25), _samples(*inertia, 8.0, 9), design.damping_force
    )
    assert ratio == pytest.approx(design.damping_ratio, abs=FINE_ATOL)
    assert margin == pytest.approx(design.margin, abs=FINE_ATOL)


def test_the_reported_margin_is_the_verification_samples_worst_too():
    # Here the least damped sample is not the least stable one (DOB, a late force, T = 4 ms):
    # the margin reported must be the worst over the verification samples as well.
    period, alpha, stiffness, inertia = 0.004, 1.05, (6.6e4, 1.2e5), (0.44, 2.93)
    design = _quiet_design(0.2, alpha, stiffness, inertia, period, law="dob", delay_ticks=1)
    k, w = (
        a.ravel()
        for a in np.meshgrid(
            _samples(*stiffness, 12.0, 25), _samples(*inertia, 8.0, 9), indexing="ij"
        )
    )
    loop = ContactLoop(period, float(k[0]), alpha, 1.0, float(w[0]), "dob", delay_ticks=1)
    radius, ratio = _spectrum(loop, k, alpha, design.damping_force, w)
    assert float(1.0 - radius.max()) >= design.margin - EXACT_ATOL
    assert float(ratio.min()) >= design.damping_ratio - EXACT_ATOL


def test_a_range_across_the_nyquist_wall_has_no_stable_design():
    # It was a bug (issue 19): the design's log-spaced samples stepped over the
    # wall and reported a margin the range does not have.
    # k_e = 0.3 (π / 2 ms)² = 7.4e5 N/m is inside the range: the loop there is at best
    # marginal for every B_fd (tests/test_stability.py), so no design holds on the range.
    stiffness, inertia = (1e5, 2e6), (0.3, 0.6)
    try:
        design = _quiet_design(0.2, ALPHA, stiffness, inertia, PERIOD)
    except UnstableContact:
        return
    _, margin = _worst(
        "model_based", np.geomspace(*stiffness, 2001), np.array(inertia), design.damping_force
    )
    assert margin >= design.margin - FINE_ATOL
