"""Tests of hic.control.stability: the sampled contact loop of Eq. (14) and Eqs. (15)-(19)."""

from __future__ import annotations

import importlib.util
import itertools
import math
import sys
import warnings
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hic
from hic.control.gains import force_damping_for_ratio
from hic.control.stability import (
    ContactLoop,
    closed_loop_matrix,
    contact_stability,
    describe_instability,
    design_force_damping,
    effective_normal_inertia,
    max_stable_stiffness,
    stability_map,
    stable_damping_interval,
)
from hic.exceptions import (
    ContactStabilityWarning,
    InvalidGains,
    InvalidParameter,
    InvalidShape,
    UnstableContact,
)

ROOT = Path(__file__).resolve().parents[1]
PAPER_INERTIA = 0.494
"""n̂ᵀ W n̂ of the paper's arm at first contact [kg] (test_paper_normal_inertia checks it);
its contact mode has 1/(n̂ᵀ W⁻¹ n̂) = 0.369 kg, tested on the arm at the end of this file."""
PAPER = ContactLoop(0.002, 1e5, 0.8, 100.0, PAPER_INERTIA)
"""The paper's point: T = 2 ms, k_e = 1e5 N/m, α = 0.8, B_fd = 100 N s/m, W_nn = n̂ᵀ W n̂."""
TRAJECTORY_RTOL = 1e-9
"""Matrix against the scalar recurrence, relative to the largest |δ|."""
LIMIT_RTOL = 1e-3
"""Discrete s = ln(z)/T against the continuous roots at T = 1 µs (the error is O(T))."""
RATIO_ATOL = 1e-6
"""Tolerance on an achieved damping ratio."""
STEADY_FORCE_ATOL = 0.5
"""Largest steady |λ − λ_d| of the closed-loop bounds [N]."""


# --------------------------------------------------- an independent recurrence
def _expm(matrix: np.ndarray) -> np.ndarray:
    """exp(M) by scaling and squaring a Taylor series (independent of hic's closed form)."""
    norm = np.abs(matrix).sum(axis=1).max()
    squarings = max(0, math.ceil(math.log2(norm)) + 1) if norm > 0 else 0
    scaled = matrix / 2.0**squarings
    result, term = np.eye(len(matrix)), np.eye(len(matrix))
    for i in range(1, 30):
        term = term @ scaled / i
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def _zoh(stiffness: float, inertia: float, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Φ, Γ of W δ̈ = u − k_e δ held over T, from exp([[A, B], [0, 0]] T)."""
    augmented = np.zeros((3, 3))
    augmented[0, 1] = 1.0
    augmented[1, 0] = -stiffness / inertia
    augmented[1, 2] = 1.0 / inertia
    exponential = _expm(augmented * period)
    return exponential[:2, :2], exponential[:2, 2]


def _tustin_q(cutoff_hz: float, period: float) -> tuple[np.ndarray, np.ndarray]:
    """a²/(s + a)², pre-warped, by s = K (1 − z⁻¹)/(1 + z⁻¹): numerator, denominator."""
    warped = 2.0 / period * math.tan(math.pi * cutoff_hz * period)
    pole = warped / math.sqrt(math.sqrt(2.0) - 1.0)
    gain = 2.0 / period
    c0, c1 = gain + pole, pole - gain
    return pole**2 / c0**2 * np.array([1.0, 2.0, 1.0]), np.array([1.0, 2 * c1 / c0, (c1 / c0) ** 2])


def run_recurrence(loop: ContactLoop, ticks: int, delta0: float) -> np.ndarray:
    """δ_k of the sampled loop written out tick by tick (direct-form-I Q-filter)."""
    phi, gamma = _zoh(loop.environment_stiffness, loop.normal_inertia, loop.control_period)
    numerator, denominator = _tustin_q(loop.q_cutoff_hz, loop.control_period)
    k, T = loop.environment_stiffness, loop.control_period
    nominal = loop.nominal_inertia_ratio * loop.normal_inertia
    state = np.array([delta0, 0.0])
    past = deque([delta0] * loop.delay_ticks)
    velocity_prev, applied_prev = 0.0, 0.0
    inputs, outputs = [0.0, 0.0], [0.0, 0.0]
    trace = []
    for _ in range(ticks):
        delta, velocity = state
        trace.append(delta)
        past.append(delta)
        force = k * past.popleft()  # λ_m,k = k_e δ_{k−d}
        command = -loop.damping_force * velocity + (1.0 - loop.alpha) * force
        if loop.law == "dob":
            disturbance = applied_prev - nominal * (velocity - velocity_prev) / T - force
            estimate = (
                numerator[0] * disturbance
                + numerator[1] * inputs[0]
                + numerator[2] * inputs[1]
                - denominator[1] * outputs[0]
                - denominator[2] * outputs[1]
            )
            inputs, outputs = [disturbance, inputs[0]], [estimate, outputs[0]]
            command += estimate
            velocity_prev, applied_prev = velocity, command
        state = phi @ state + gamma * command
    return np.array(trace)


def run_matrix(loop: ContactLoop, ticks: int, delta0: float) -> np.ndarray:
    matrix = closed_loop_matrix(loop)
    state = np.zeros(len(loop.state_names))
    state[0] = delta0
    for index, name in enumerate(loop.state_names):
        if name.startswith("delta_k-"):
            state[index] = delta0
    trace = []
    for _ in range(ticks):
        trace.append(state[0])
        state = matrix @ state
    return np.array(trace)


@pytest.mark.parametrize(
    "loop",
    [
        PAPER,
        PAPER.with_(damping_force=430.0),
        PAPER.with_(delay_ticks=2),
        PAPER.with_(law="dob"),
        PAPER.with_(law="dob", nominal_inertia_ratio=0.6, delay_ticks=1, damping_force=30.0),
        ContactLoop(1 / 250, 3e6, 1.3, 900.0, 4.0, law="dob", nominal_inertia_ratio=1.7),
        ContactLoop(1 / 2000, 1e3, 0.3, 3.0, 0.3, law="model_based", delay_ticks=3),
        ContactLoop(1 / 1000, 2e5, 0.8, 50.0, 0.5, law="dob", prewarp=True, q_cutoff_hz=200.0),
    ],
)
def test_matrix_reproduces_the_scalar_recurrence(loop):
    ticks = 120
    expected = run_recurrence(loop, ticks, 1e-4)
    actual = run_matrix(loop, ticks, 1e-4)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(actual, expected, atol=TRAJECTORY_RTOL * scale)


def test_matrix_spectrum_matches_the_recurrence_growth():
    """Far into the run, |δ| grows or decays as the spectral radius says."""
    for loop in (PAPER.with_(damping_force=470.0), PAPER.with_(law="dob", damping_force=12.0)):
        trace = np.abs(run_recurrence(loop, 3000, 1e-4))
        rate = (np.log(trace[-200:].max()) - np.log(trace[-1200:-1000].max())) / 1000
        assert rate == pytest.approx(math.log(contact_stability(loop).spectral_radius), abs=2e-4)


def test_state_names_and_matrix_size():
    assert PAPER.state_names == ("delta", "v")
    dob = PAPER.with_(law="dob", delay_ticks=2)
    assert dob.state_names == (
        "delta",
        "v",
        "v_prev",
        "f_in_prev",
        "z1",
        "z2",
        "delta_k-1",
        "delta_k-2",
    )
    assert closed_loop_matrix(dob).shape == (8, 8)


def test_zoh_is_the_exact_exponential():
    loop = ContactLoop(0.003, 7e5, 1.0, 1e-9, 0.7)  # α = 1, B → 0: A is Φ itself
    phi, _ = _zoh(7e5, 0.7, 0.003)
    np.testing.assert_allclose(closed_loop_matrix(loop), phi, atol=1e-9 * np.abs(phi).max())


# -------------------------------------------------------- limits and known cases
@pytest.mark.parametrize(
    ("stiffness", "alpha", "damping", "inertia"),
    [(1e5, 0.8, 100.0, 1.0), (1e4, 1.3, 5.0, 0.3), (1e6, 0.2, 2000.0, 10.0)],
)
def test_small_period_gives_the_continuous_mass_spring_damper(stiffness, alpha, damping, inertia):
    loop = ContactLoop(1e-6, stiffness, alpha, damping, inertia)
    s_discrete = np.sort_complex(np.log(contact_stability(loop).eigenvalues) / 1e-6)
    s_continuous = np.sort_complex(np.roots([inertia, damping, alpha * stiffness]).astype(complex))
    np.testing.assert_allclose(
        s_discrete, s_continuous, rtol=LIMIT_RTOL, atol=LIMIT_RTOL * np.abs(s_continuous).max()
    )


@pytest.mark.parametrize("alpha", [0.3, 0.8, 1.4])
@pytest.mark.parametrize("damping", [1.0, 100.0, 5000.0])
def test_plant_oscillating_at_nyquist_is_marginal_for_every_damping(alpha, damping):
    """ω T = π: Γ's velocity entry vanishes, z = −1 and z = 1 − 2α whatever B_fd."""
    inertia, period = 0.5, 0.002
    stiffness = inertia * (math.pi / period) ** 2
    eigenvalues = contact_stability(ContactLoop(period, stiffness, alpha, damping, inertia))
    np.testing.assert_allclose(
        np.sort(eigenvalues.eigenvalues.real), np.sort([-1.0, 1.0 - 2.0 * alpha]), atol=1e-9
    )


def test_free_mass_limit():
    """k_e → 0: z = 1 and z = 1 − B T / W, unstable past B T / W = 2."""
    loop = ContactLoop(0.002, 1e-9, 0.8, 300.0, 0.5)
    np.testing.assert_allclose(
        np.sort(contact_stability(loop).eigenvalues.real),
        [1.0 - 300.0 * 0.002 / 0.5, 1.0],
        atol=1e-6,
    )
    assert not contact_stability(loop.with_(damping_force=520.0)).stable


def test_paper_point():
    result = contact_stability(PAPER)
    assert result.stable
    assert result.margin == pytest.approx(0.2437, abs=1e-3)
    assert result.damping_ratio == pytest.approx(0.303, abs=1e-3)
    low, high = stable_damping_interval(PAPER)
    assert low == 0.0
    assert high == pytest.approx(460.2, rel=1e-3)
    assert max_stable_stiffness(PAPER) == pytest.approx(1.0104e6, rel=1e-3)
    dob = PAPER.with_(law="dob")
    assert contact_stability(dob).margin == pytest.approx(0.1331, abs=1e-3)
    low, high = stable_damping_interval(dob)
    assert (low, high) == pytest.approx((14.08, 460.2), rel=2e-3)


def test_known_unstable_cases():
    too_much_damping = PAPER.with_(damping_force=600.0)
    assert not contact_stability(too_much_damping).stable
    too_stiff = PAPER.with_(environment_stiffness=1.1e6)  # just past max_stable_stiffness
    assert not contact_stability(too_stiff).stable
    # α > 1 feeds the held force back negatively: it needs B_fd > about (α − 1) k_e T / 2.
    assert not contact_stability(PAPER.with_(alpha=1.5, damping_force=10.0)).stable
    assert contact_stability(PAPER.with_(alpha=1.5, damping_force=100.0)).stable
    # The DOB's backward difference needs some damping at the paper's point.
    assert not contact_stability(PAPER.with_(law="dob", damping_force=10.0)).stable


def test_interval_ends_are_the_boundary():
    for loop in (PAPER, PAPER.with_(law="dob"), PAPER.with_(alpha=1.4)):
        low, high = stable_damping_interval(loop)
        assert not contact_stability(loop.with_(damping_force=high * 1.001)).stable
        assert contact_stability(loop.with_(damping_force=high * 0.999)).stable
        if low > 0.0:
            assert not contact_stability(loop.with_(damping_force=low * 0.999)).stable
            assert contact_stability(loop.with_(damping_force=low * 1.001)).stable


def test_no_stable_damping():
    loop = PAPER.with_(environment_stiffness=1e8, alpha=1.5)
    assert stable_damping_interval(loop) is None
    text = describe_instability(contact_stability(loop))
    assert "no B_fd is stable at α = 1.5" in text
    assert "would be stable" in text


def test_max_stable_stiffness_is_the_boundary():
    limit = max_stable_stiffness(PAPER)
    assert contact_stability(PAPER.with_(environment_stiffness=limit * 0.999)).stable
    assert not contact_stability(PAPER.with_(environment_stiffness=limit * 1.001)).stable
    unstable = PAPER.with_(environment_stiffness=1.1e6)  # scanned downwards from here
    assert max_stable_stiffness(unstable) == pytest.approx(limit, rel=1e-6)
    # Past the first instability stable bands come back (aliasing); they are not counted.
    assert contact_stability(PAPER.with_(environment_stiffness=2e6)).stable
    assert max_stable_stiffness(PAPER.with_(damping_force=2000.0)) == 0.0  # B T / W > 2


@pytest.mark.parametrize(
    ("stiffness", "inertia", "alpha", "period"),
    [(1e5, PAPER_INERTIA, 0.8, 0.002), (1e5, PAPER_INERTIA, 1.2, 0.002), (3e5, 1.0, 0.5, 0.001)],
)
def test_delay_ticks_reduce_the_margin(stiffness, inertia, alpha, period):
    """At the critically damped design each tick of force delay costs margin."""
    design = design_force_damping(1.0, alpha, stiffness, inertia, period)
    loop = ContactLoop(period, stiffness, alpha, design.damping_force, inertia)
    margins = [contact_stability(loop.with_(delay_ticks=d)).margin for d in range(5)]
    assert all(a > b for a, b in itertools.pairwise(margins))
    dob = loop.with_(law="dob")
    margins = [contact_stability(dob.with_(delay_ticks=d)).margin for d in range(5)]
    assert all(a > b for a, b in itertools.pairwise(margins[1:]))
    assert margins[2] < margins[0]


def test_delay_is_irrelevant_without_force_feedback_and_can_help_an_underdamped_loop():
    # α = 1: Eq. (14) feeds back (1 − α) λ = 0, so the force delay does not matter.
    loop = PAPER.with_(alpha=1.0)
    margins = [contact_stability(loop.with_(delay_ticks=d)).margin for d in range(4)]
    np.testing.assert_allclose(margins, margins[0], atol=1e-12)
    # The held positive feedback (1 − α) λ of α < 1 damps more when late by one tick.
    assert contact_stability(PAPER.with_(delay_ticks=1)).margin > contact_stability(PAPER).margin


def test_describe_instability_names_the_limit():
    text = describe_instability(contact_stability(PAPER.with_(damping_force=600.0)))
    assert text.startswith("damping_force = 600 N s/m with k_e = 1e+05 N/m, α = 0.8")
    assert "is unstable (spectral radius 1.56, margin -0.559)" in text
    assert "stable B_fd: below 460 N s/m, e.g. 248" in text
    dob = describe_instability(contact_stability(PAPER.with_(law="dob", damping_force=10.0)))
    assert "(DOB, Ŵ/W = 1, Q 60 Hz) is unstable" in dob
    assert "stable B_fd: 14.1–460 N s/m" in dob
    assert "is stable" in describe_instability(contact_stability(PAPER))


def test_check_controller_contact():
    from types import SimpleNamespace

    from hic.control.stability import check_controller_contact

    def controller(damping, law="model_based", stiffness=(1e5, 1e5)):
        return SimpleNamespace(
            law=SimpleNamespace(name=law, params=hic.ObserverParams()),
            gains=hic.ImpedanceGains(alpha=0.8, damping_force=damping),
            task_dimension=2,
            normal_row=1,
            control_period=0.002,
            environment_stiffness=stiffness,
        )

    assert check_controller_contact(controller(100.0), PAPER_INERTIA) is None
    message = check_controller_contact(controller(600.0), PAPER_INERTIA)
    assert message.startswith("damping_force = 600 N s/m")
    assert "unstable" in message
    # A range is checked over its samples: 1.1e6 N/m is past the limit at B_fd = 100.
    assert check_controller_contact(controller(100.0, stiffness=(1e5, 1.1e6)), PAPER_INERTIA)
    assert check_controller_contact(controller(10.0, law="dob"), PAPER_INERTIA) is not None
    assert check_controller_contact(controller(100.0, law="custom"), PAPER_INERTIA) is None


def test_stability_map_matches_single_analyses():
    stiffness, damping = np.array([1e4, 1e5, 1e6]), np.array([10.0, 100.0, 1000.0])
    grid = stability_map(PAPER, "environment_stiffness", stiffness, "damping_force", damping)
    assert grid.spectral_radius.shape == (3, 3)
    for i, b in enumerate(damping):
        for j, k in enumerate(stiffness):
            expected = contact_stability(PAPER.with_(damping_force=b, environment_stiffness=k))
            assert grid.spectral_radius[i, j] == pytest.approx(expected.spectral_radius)
            assert grid.damping_ratio[i, j] == pytest.approx(expected.damping_ratio)
    with pytest.raises(InvalidParameter, match="y_name"):
        stability_map(PAPER, "alpha", [1.0], "alpha", [1.0])


# ----------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("name", "value", "error"),
    [
        ("control_period", 0.0, InvalidParameter),
        ("environment_stiffness", -1.0, InvalidParameter),
        ("alpha", float("nan"), InvalidGains),
        ("damping_force", 0.0, InvalidGains),
        ("normal_inertia", float("inf"), InvalidParameter),
        ("law", "pid", InvalidParameter),
        ("nominal_inertia_ratio", 0.0, InvalidParameter),
        ("q_cutoff_hz", -60.0, InvalidGains),
        ("prewarp", 1, InvalidParameter),
        ("delay_ticks", -1, InvalidParameter),
        ("delay_ticks", 1.5, InvalidParameter),
        ("delay_ticks", True, InvalidParameter),
    ],
)
def test_loop_validation_names_the_field(name, value, error):
    with pytest.raises(error, match=rf"^{name}"):
        PAPER.with_(**{name: value})


def test_q_cutoff_must_be_below_nyquist_for_the_dob():
    PAPER.with_(q_cutoff_hz=300.0)  # unused by the model-based law
    with pytest.raises(InvalidGains, match=r"^q_cutoff_hz.*Nyquist"):
        PAPER.with_(law="dob", q_cutoff_hz=300.0)
    ContactLoop(1 / 250, 1e5, 0.8, 100.0, 1.0, law="dob", q_cutoff_hz=60.0)  # 125 Hz Nyquist


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("damping_ratio", 0.0),
        ("damping_ratio", 1.5),
        ("alpha", -0.8),
        ("environment_stiffness", (1e5, 1e4)),
        ("environment_stiffness", (1e4, 2e4, 3e4)),
        ("normal_inertia", "one"),
        ("normal_inertia", (0.0, 1.0)),
    ],
)
def test_design_validation_names_the_argument(name, value):
    arguments = {"damping_ratio": 1.0, "alpha": 0.8, "environment_stiffness": 1e5}
    arguments |= {"normal_inertia": 0.5, "control_period": 0.002, name: value}
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        design_force_damping(**arguments)


# --------------------------------------------------------------------- design
def test_design_reaches_the_ratio_with_the_smallest_damping():
    design = design_force_damping(1.0, 0.8, 1e5, PAPER_INERTIA, 0.002)
    assert design.achieved
    assert design.damping_force == pytest.approx(248.3, rel=1e-3)
    assert design.damping_ratio >= 1.0 - RATIO_ATOL
    assert contact_stability(PAPER.with_(damping_force=design.damping_force)).damping_ratio >= (
        1.0 - RATIO_ATOL
    )
    below = contact_stability(PAPER.with_(damping_force=design.damping_force * 0.99))
    assert below.damping_ratio < 1.0 - 1e-4
    light = design_force_damping(0.3, 0.8, 1e5, PAPER_INERTIA, 0.002)
    assert light.achieved
    assert light.damping_ratio == pytest.approx(0.3, abs=1e-6)


def test_design_warns_and_returns_the_best_when_the_ratio_is_out_of_reach():
    with pytest.warns(ContactStabilityWarning, match="not reachable") as record:
        design = design_force_damping(1.0, 0.8, 1e5, PAPER_INERTIA, 0.002, law="dob")
    assert record[0].filename == __file__  # stacklevel points at the caller
    assert not design.achieved
    assert design.damping_ratio == pytest.approx(0.444, abs=1e-3)
    for factor in (0.97, 1.03):
        neighbour = PAPER.with_(law="dob", damping_force=design.damping_force * factor)
        assert contact_stability(neighbour).damping_ratio < design.damping_ratio + 1e-9


def test_design_raises_when_nothing_is_stable():
    with pytest.raises(UnstableContact, match=r"^damping_force.*would be stable"):
        design_force_damping(0.5, 1.5, 1e8, PAPER_INERTIA, 0.002)


def test_design_over_ranges_is_the_worst_case():
    stiffness, inertia = (3e4, 3e5), (0.3, 1.0)
    with pytest.warns(ContactStabilityWarning):
        design = design_force_damping(0.5, 0.8, stiffness, inertia, 0.002)
    ratios = []
    for k in np.geomspace(*stiffness, 15):
        for w in np.geomspace(*inertia, 7):
            result = contact_stability(ContactLoop(0.002, k, 0.8, design.damping_force, w))
            assert result.stable
            ratios.append(result.damping_ratio)
    assert min(ratios) == pytest.approx(design.damping_ratio, abs=0.02)
    single = design_force_damping(0.15, 0.8, 1e5, PAPER_INERTIA, 0.002)
    ranged = design_force_damping(0.15, 0.8, (5e4, 2e5), (0.4, 0.6), 0.002)
    assert single.achieved and ranged.achieved
    assert ranged.damping_force != single.damping_force


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    law=st.sampled_from(["model_based", "dob"]),
    period=st.sampled_from([1 / 250, 1 / 500, 1 / 1000, 1 / 2000]),
    log_stiffness=st.floats(3.0, 7.5),
    alpha=st.floats(0.1, 2.0),
    log_inertia=st.floats(-0.6, 1.0),
    ratio=st.floats(0.5, 2.0),
    zeta=st.floats(0.05, 1.0),
    spread=st.sampled_from([1.0, 3.0]),
)
def test_design_never_returns_an_unstable_gain(
    law, period, log_stiffness, alpha, log_inertia, ratio, zeta, spread
):
    stiffness = 10.0**log_stiffness
    k_range = stiffness if spread == 1.0 else (stiffness, stiffness * spread)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactStabilityWarning)
            design = design_force_damping(
                zeta,
                alpha,
                k_range,
                10.0**log_inertia,
                period,
                law=law,
                nominal_inertia_ratio=ratio,
            )
    except UnstableContact:
        probe = ContactLoop(period, stiffness, alpha, 1.0, 10.0**log_inertia, law, ratio)
        assert stable_damping_interval(probe) is None or spread > 1.0
        return
    assert design.margin > 0.0
    for k in np.atleast_1d(k_range):
        loop = ContactLoop(
            period, float(k), alpha, design.damping_force, 10.0**log_inertia, law, ratio
        )
        assert contact_stability(loop).stable
    if design.achieved:
        assert design.damping_ratio >= zeta - RATIO_ATOL


def test_force_damping_for_ratio_is_the_discrete_design():
    value = force_damping_for_ratio(1.0, 0.8, 1e5, PAPER_INERTIA)
    assert isinstance(value, float)
    assert value == design_force_damping(1.0, 0.8, 1e5, PAPER_INERTIA, 0.002).damping_force
    ranged = force_damping_for_ratio(0.2, 0.8, (5e4, 2e5), (0.4, 0.6), control_period=0.001)
    assert ranged == design_force_damping(0.2, 0.8, (5e4, 2e5), (0.4, 0.6), 0.001).damping_force
    with pytest.warns(ContactStabilityWarning) as record:
        force_damping_for_ratio(1.0, 0.8, 1e5, PAPER_INERTIA, law="dob")
    assert record[0].filename == __file__


@pytest.mark.parametrize("zeta", [0.2, 0.7])
def test_force_damping_for_ratio_tends_to_the_continuous_formula(zeta):
    value = force_damping_for_ratio(zeta, 0.8, 1e5, 1.0, control_period=1e-5)
    assert value == pytest.approx(2.0 * zeta * math.sqrt(0.8 * 1e5 * 1.0), rel=5e-3)


def test_effective_normal_inertia():
    w = np.array([[2.0, 0.5], [0.5, 1.0]])
    normal = np.array([0.0, 1.0])
    assert effective_normal_inertia(w, normal) == pytest.approx(1.0 / np.linalg.inv(w)[1, 1])
    assert effective_normal_inertia(w, normal) < normal @ w @ normal
    assert effective_normal_inertia(np.diag([3.0, 2.0]), normal) == pytest.approx(2.0)
    with pytest.raises(InvalidShape, match=r"^normal"):
        effective_normal_inertia(w, np.ones(3))


def test_paper_normal_inertia():
    from hic.apps.cli.stability import PAPER_NORMAL_INERTIA

    along, effective = _validation_module().paper_normal_inertia()
    assert along == pytest.approx(PAPER_INERTIA, abs=5e-4)  # n̂ᵀ W n̂
    assert effective == pytest.approx(PAPER_NORMAL_INERTIA, abs=5e-4)  # 1/(n̂ᵀ W⁻¹ n̂)


# ------------------------------------------------- against the real closed loop
def _validation_module():
    """docs/make_stability_figures.py, which holds the simulation of one cell."""
    if "make_stability_figures" not in sys.modules:
        path = ROOT / "docs" / "make_stability_figures.py"
        spec = importlib.util.spec_from_file_location("make_stability_figures", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules["make_stability_figures"] = module
        spec.loader.exec_module(module)
    return sys.modules["make_stability_figures"]


CELL_BASES = [
    # law, T, k_e, α, W_nn, Ŵ/W, delay, [(edge, factor on that edge of the stable B_fd)]
    (
        "model_based",
        1 / 500,
        1e5,
        0.8,
        0.5,
        1.0,
        0,
        [("high", 0.85), ("high", 1.15), ("high", 0.4)],
    ),
    (
        "model_based",
        1 / 1000,
        3e5,
        1.3,
        1.0,
        1.0,
        0,
        [("low", 0.85), ("low", 1.15), ("high", 0.85), ("high", 1.15)],
    ),
    ("model_based", 1 / 500, 1e5, 0.8, 0.5, 1.0, 1, [("high", 0.85), ("high", 1.15)]),
    (
        "dob",
        1 / 500,
        1e5,
        0.8,
        0.5,
        1.0,
        0,
        [("low", 0.8), ("low", 1.25), ("high", 0.85), ("high", 1.15)],
    ),
    ("dob", 1 / 1000, 1e6, 0.6, 2.0, 0.7, 0, [("high", 0.85), ("high", 1.15), ("high", 0.3)]),
]


def _cells():
    validation = _validation_module()
    for law, period, stiffness, alpha, inertia, ratio, delay, picks in CELL_BASES:
        probe = ContactLoop(period, stiffness, alpha, 1.0, inertia, law, ratio, delay_ticks=delay)
        low, high = stable_damping_interval(probe)
        for edge, factor in picks:
            damping = (low if edge == "low" else high) * factor
            yield validation.Cell(law, period, stiffness, alpha, damping, inertia, ratio, delay)


@pytest.mark.parametrize("cell", list(_cells()), ids=lambda c: f"{c.law}-{c.damping_force:.4g}")
def test_prediction_matches_the_closed_loop_simulation(cell):
    validation = _validation_module()
    predicted = contact_stability(cell.loop())
    outcome = validation.simulate_cell(cell, validation.run_ticks(predicted.spectral_radius))
    assert outcome["stable"] == predicted.stable, outcome


# ---------------------------------------------------- closed-loop bounds: arms
FORCE_DESIRED = 20.0
ALPHA = 0.8
STIFFNESS = 1e5
PERIOD = 1 / 500


def press(robot, surface, q_start, start, end, damping, law, posture):
    """Approach along n̂ and press λ_d; returns λ at the ticks and the first-contact tick."""
    controller = hic.HybridImpedanceController(
        robot,
        surface,
        hic.ImpedanceGains(alpha=ALPHA, damping_force=damping),
        law,
        control_period=PERIOD,
        effort_limit=np.inf,
        posture=posture,
    )
    plant = hic.Plant(
        robot,
        hic.SpringEnvironment(surface, STIFFNESS),
        q_start,
        control_period=PERIOD,
        substeps=40,
        effort_limit=np.inf,
    )
    path = hic.LineTrajectory(start, end, 0.3, force_normal=FORCE_DESIRED)
    force = hic.simulate(controller, plant, path, 0.8).force_normal
    first = int(np.argmax(force > 0.0))
    assert force[first] > 0.0
    return force, first


@pytest.fixture(scope="module")
def kinova():
    """The Kinova Gen2 (j2s6s200) of example-robot-data pressing on a table, n̂ = −z."""
    robot = hic.load_robot("kinova", "xyz", end_effector_frame="j2s6s200_end_effector")
    import example_robot_data

    q_ready = np.array(example_robot_data.load("kinova").q0)
    contact = np.array([0.64, 0.0, 0.34])
    surface = hic.Plane((0.0, 0.0, -1.0), contact[2])  # the table top z = 0.34 m
    start = contact + np.array([0.0, 0.0, 0.01])
    q_start = hic.solve_position_ik(robot, start, q_ready)
    q_contact = hic.solve_position_ik(robot, contact, q_start)
    return robot, surface, q_start, start, contact, q_contact


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_kinova_designed_damping_holds_contact_and_the_continuous_one_does_not(kinova, law):
    robot, surface, q_start, start, contact, q_contact = kinova
    normal = np.array([0.0, 0.0, -1.0])
    inertia = robot.compute_task_dynamics(q_contact, np.zeros(robot.nv)).inertia
    along = normal @ inertia @ normal  # n̂ᵀ W n̂, TaskDynamics.inertia_along
    effective = effective_normal_inertia(inertia, normal)
    assert along == pytest.approx(0.53, abs=0.01)
    assert effective == pytest.approx(0.38, abs=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        designed = force_damping_for_ratio(1.0, ALPHA, STIFFNESS, effective, law=law)
    continuous = 2.0 * math.sqrt(ALPHA * STIFFNESS * along)  # the old formula at ζ = 1
    predicted = ContactLoop(PERIOD, STIFFNESS, ALPHA, continuous, effective, law=law)
    assert not contact_stability(predicted).stable
    # With n̂ᵀ W n̂ instead of the effective inertia the analysis would call it stable.
    assert contact_stability(predicted.with_(normal_inertia=along)).stable
    posture = hic.NullSpacePosture(robot, q_start)
    end = contact + 0.002 * normal  # 2 mm into the table
    force, first = press(robot, surface, q_start, start, end, designed, law, posture)
    assert (force[first:] > 0.0).all()  # no contact loss after the first contact
    assert abs(force[-100:].mean() - FORCE_DESIRED) < STEADY_FORCE_ATOL
    assert np.abs(force[-100:] - FORCE_DESIRED).max() < STEADY_FORCE_ATOL
    force, first = press(robot, surface, q_start, start, end, continuous, law, posture)
    assert (force[first:] <= 0.0).sum() > 50  # bounces off the table


def test_planar_3link_designed_damping_holds_contact():
    robot = hic.RobotModel.from_urdf(
        ROOT / "tests" / "data" / "planar_3link.urdf", "ee", "xy", gravity=(0.0, -9.81, 0.0)
    )
    surface = hic.Plane((1.0, 0.0, 0.0), -0.45)  # the wall x = 0.45 m, n̂ = +x
    normal = np.array([1.0, 0.0])
    contact = np.array([0.45, 0.15])
    start = contact - 0.01 * normal
    q_start = hic.solve_position_ik(robot, start, [0.3, 1.0, 0.8])
    q_contact = hic.solve_position_ik(robot, contact, q_start)
    inertia = robot.compute_task_dynamics(q_contact, np.zeros(3)).inertia
    effective = effective_normal_inertia(inertia, normal)
    assert effective == pytest.approx(0.198, abs=0.005)
    for law in ("model_based", "dob"):
        with pytest.warns(ContactStabilityWarning, match="not reachable"):  # ω_n T ≈ 1.3
            designed = force_damping_for_ratio(1.0, ALPHA, STIFFNESS, effective, law=law)
        assert contact_stability(
            ContactLoop(PERIOD, STIFFNESS, ALPHA, designed, effective, law)
        ).stable
        posture = hic.NullSpacePosture(robot, q_start)
        end = contact + 0.002 * normal
        force, first = press(robot, surface, q_start, start, end, designed, law, posture)
        assert (force[first:] > 0.0).all()
        assert np.abs(force[-100:] - FORCE_DESIRED).max() < STEADY_FORCE_ATOL


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_paper_arm_loses_contact_where_the_effective_inertia_says(law):
    """The paper's 2-link arm: stable B_fd < 335 N s/m with 1/(n̂ᵀW⁻¹n̂), < 460 with n̂ᵀWn̂."""
    validation = _validation_module()
    along, effective = validation.paper_normal_inertia()
    high = stable_damping_interval(ContactLoop(PERIOD, STIFFNESS, ALPHA, 1.0, effective, law))[1]
    assert high == pytest.approx(334.8, rel=1e-3)
    assert stable_damping_interval(ContactLoop(PERIOD, STIFFNESS, ALPHA, 1.0, along, law))[1] > 450
    held, lost = validation.paper_arm_scan(law, (0.95 * high, 1.07 * high))
    assert held["contact_lost_ticks"] == 0 and held["last_100_ticks_max_error_n"] < 0.01
    assert lost["contact_lost_ticks"] > 50
