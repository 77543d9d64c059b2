"""Tests of :mod:`hic.control.watchdog`: synthetic signals, then the paper's arm in closed loop."""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from typing import NamedTuple

import numpy as np
import pytest

import hic
import hic.apps.study as study
from hic.control.watchdog import STALL_CHANNEL, Watchdog, WatchdogSettings
from hic.exceptions import (
    ContactStabilityWarning,
    HicError,
    InstabilityDetected,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
)
from hic.sim.loop import Tick

PERIOD = 1.0 / 500.0
"""Control period of the paper [s]."""

SETTINGS = WatchdogSettings()
FLOOR_V = SETTINGS.velocity_floor_rad_s
FLOOR_F = SETTINGS.force_floor_n
FORCE_DESIRED = 20.0
"""λ_d the synthetic force signals oscillate about [N]."""


def _feed(
    samples: np.ndarray,
    channel: str,
    settings: WatchdogSettings = SETTINGS,
    in_contact: np.ndarray | None = None,
    force_noise_std: float = 0.0,
) -> list[InstabilityDetected]:
    """The events of one watchdog fed ``samples`` as joint 1's velocity or as λ."""
    watchdog = Watchdog(settings, 1, PERIOD)
    contact = np.ones(len(samples), bool) if in_contact is None else in_contact
    zero = np.zeros(1)
    events = []
    for x, touching in zip(samples, contact, strict=True):
        if channel == "velocity":
            event = watchdog.observe(np.array([x]), 0.0, False, False, 1.0)
        else:
            event = watchdog.observe(zero, float(x), bool(touching), False, 1.0, force_noise_std)
        if event is not None:
            events.append(event)
    return events


def _signal(channel: str, oscillation: np.ndarray) -> tuple[np.ndarray, float]:
    """The oscillation as a velocity [rad/s] or as λ about λ_d [N], and that channel's floor."""
    if channel == "velocity":
        return oscillation * FLOOR_V, FLOOR_V
    return FORCE_DESIRED + oscillation * FLOOR_F, FLOOR_F


# --- growing oscillations ----------------------------------------------------------


@pytest.mark.parametrize("channel", ["velocity", "force"])
def test_period_two_growth_is_caught_within_five_ticks_of_the_floor(channel: str) -> None:
    k = np.arange(80)
    amplitude = 1e-3 * 1.3**k  # in floors
    samples, _ = _signal(channel, amplitude * (-1.0) ** k)
    crossing = int(np.argmax(amplitude > 1.0))
    events = _feed(samples, channel)
    assert len(events) == 1
    assert 0 <= events[0].tick - crossing <= 5
    assert events[0].channel == ("joint 1 velocity" if channel == "velocity" else "normal force")
    np.testing.assert_allclose(events[0].growth_per_tick, math.log(1.3), rtol=1e-9)


@pytest.mark.parametrize("phase", [0.0, 1.0, 2.5])
@pytest.mark.parametrize("growth_per_half_cycle", [1.08, 1.2, 1.5])
@pytest.mark.parametrize("channel", ["velocity", "force"])
def test_period_ten_growth_is_caught_within_two_periods(
    channel: str, growth_per_half_cycle: float, phase: float
) -> None:
    period = 10.0  # [ticks]
    rate = math.log(growth_per_half_cycle) / (period / 2.0)  # [1/tick]
    k = np.arange(1500.0)
    amplitude = 1e-3 * np.exp(rate * k)
    samples, _ = _signal(channel, amplitude * np.sin(2.0 * np.pi * k / period + phase))
    crossing = int(np.argmax(amplitude > 1.0))
    events = _feed(samples[: crossing + 60], channel)
    assert len(events) == 1
    assert 0 <= events[0].tick - crossing <= 2 * period
    np.testing.assert_allclose(events[0].growth_per_tick, rate, rtol=0.2)


# --- what must never fire -----------------------------------------------------------


@pytest.mark.parametrize("damping_ratio", [0.01, 0.05, 0.2])
@pytest.mark.parametrize("period", [2.6, 3.0, 4.0, 6.7, 10.0, 20.0])
@pytest.mark.parametrize("channel", ["velocity", "force"])
def test_decaying_ring_after_an_impact_never_fires(
    channel: str, period: float, damping_ratio: float
) -> None:
    omega = 2.0 * np.pi / period  # [rad/tick]
    t = np.arange(1200.0) - 100.0  # the impact at tick 100
    for phase in np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False):
        ring = np.exp(-damping_ratio * omega * t) * np.sin(
            omega * math.sqrt(1 - damping_ratio**2) * t + phase
        )
        ring = np.where(t >= 0.0, 20.0 * ring, 0.0)  # 20 floors at the impact
        before = np.where(t < 0.0, 10.0, 0.0)  # approaching at 10 floors, then stopped
        samples, _ = _signal(channel, before + ring)
        assert _feed(samples, channel) == [], f"phase {phase:.2f}"


@pytest.mark.parametrize("noise_over_floor", [0.25, 1.0 / 3.0, 0.5, 0.7])
@pytest.mark.parametrize("channel", ["velocity", "force"])
def test_white_noise_around_the_floor_never_fires(channel: str, noise_over_floor: float) -> None:
    rng = np.random.default_rng(11)
    samples, _ = _signal(channel, noise_over_floor * rng.standard_normal(10_000))
    assert _feed(samples, channel) == []


@pytest.mark.parametrize("seed", range(4))
def test_noise_above_the_floor_fires_only_while_the_median_climbs(seed: int) -> None:
    # σ = 2 floors: the floor follows the median swing, after which noise is quiet.
    rng = np.random.default_rng(seed)
    samples, _ = _signal("force", 2.0 * rng.standard_normal(10_000))
    assert all(event.tick < 200 for event in _feed(samples, "force"))


def test_force_noise_hint_raises_the_force_floor() -> None:
    k = np.arange(120)
    amplitude = 1e-3 * 1.3**k  # [N]
    samples = FORCE_DESIRED + amplitude * (-1.0) ** k
    plain = _feed(samples, "force")
    hinted = _feed(samples, "force", force_noise_std=1.0)  # floor 5 σ̂ = 5 N
    assert amplitude[plain[0].tick] < 5.0 <= amplitude[hinted[0].tick]


def test_an_impact_after_growing_wiggles_does_not_fire() -> None:
    # Free-motion wiggles far below the floor that happen to grow, then the step of an
    # impact: every swing is larger than the one before, but the chain is not an
    # oscillation (its first swings are below half the floor).
    wiggles = 1e-4 * 2.0 ** np.arange(8) * (-1.0) ** np.arange(8)
    samples = FLOOR_V * np.concatenate([np.zeros(5), wiggles, np.full(200, 6.0)])
    assert _feed(samples, "velocity") == []


def test_ramps_and_a_minimum_jerk_approach_never_fire() -> None:
    s = np.linspace(0.0, 1.0, 500)
    speed = 30.0 * s**2 * (1.0 - s) ** 2  # minimum-jerk velocity of a unit move in 500 ticks
    approach = np.concatenate([np.zeros(100), 0.7 * speed / speed.max(), np.zeros(400)])
    ramp = 0.002 * np.arange(2000.0)  # 1 rad/s^2
    assert _feed(approach, "velocity") == []
    assert _feed(ramp, "velocity") == []
    force_ramp = np.minimum(np.arange(1000.0) / 250.0, 1.0) * FORCE_DESIRED  # λ_d ramped in
    assert _feed(force_ramp, "force") == []


def test_contact_changes_drop_the_force_history() -> None:
    k = np.arange(80)
    samples = FORCE_DESIRED + 1e-3 * 1.3**k * (-1.0) ** k
    assert len(_feed(samples, "force")) == 1
    bouncing = k % 4 != 3  # contact lost every fourth tick: no chain of four half-cycles
    assert _feed(samples, "force", in_contact=bouncing) == []


# --- one excursion, one event; reset; stall ----------------------------------------


def _excursion(ticks_quiet: int) -> np.ndarray:
    """Growth at 1.3/tick to 10 floors, 300 ticks steady, decay, then ``ticks_quiet`` at rest."""
    grow = 1e-3 * 1.3 ** np.arange(36)
    hold = np.full(300, grow[-1])
    decay = grow[-1] * 0.8 ** np.arange(60)
    amplitude = np.concatenate([grow, hold, decay, np.zeros(ticks_quiet)])
    return FLOOR_V * amplitude * (-1.0) ** np.arange(len(amplitude))


def test_one_excursion_gives_one_event_and_a_later_one_another() -> None:
    first = _excursion(150)
    events = _feed(np.concatenate([first, first]), "velocity")
    assert len(events) == 2
    assert events[1].tick > len(first)
    assert len(_feed(_excursion(0), "velocity")) == 1


def test_channels_oscillating_together_give_one_event_naming_both() -> None:
    oscillation = _excursion(100)
    watchdog = Watchdog(SETTINGS, 2, PERIOD)
    events = [
        event
        for x in oscillation
        if (event := watchdog.observe(np.array([x, 0.9 * x]), 0.0, False, False, 1.0))
    ]
    assert len(events) == 1
    assert events[0].channel == "joint 1 velocity"
    assert "also seen on the joint 2 velocity" in events[0].reason


def test_reset_clears_the_latch_and_the_tick() -> None:
    samples = _excursion(0)
    watchdog = Watchdog(SETTINGS, 1, PERIOD)
    first = [e for x in samples if (e := watchdog.observe(np.array([x]), 0.0, False, False, 1.0))]
    assert watchdog.tick == len(samples)
    watchdog.reset()
    assert watchdog.tick == 0
    again = [e for x in samples if (e := watchdog.observe(np.array([x]), 0.0, False, False, 1.0))]
    assert [(e.tick, e.channel) for e in again] == [(e.tick, e.channel) for e in first]
    assert len(first) == 1


def test_stall_fires_after_exactly_stall_ticks_once_per_episode() -> None:
    settings = WatchdogSettings(stall_ticks=50)
    watchdog = Watchdog(settings, 2, PERIOD)
    v = np.zeros(2)

    def stalled_ticks(count: int, speed: float = 0.001, saturated: bool = True) -> list[int]:
        return [
            watchdog.tick - 1
            for _ in range(count)
            if watchdog.observe(v, 0.0, False, saturated, speed) is not None
        ]

    assert stalled_ticks(49) == []
    event_ticks = stalled_ticks(1)
    assert event_ticks == [49]
    assert stalled_ticks(200) == []  # the same episode
    assert stalled_ticks(1, speed=0.1) == []  # the end effector moves: the episode ends
    assert stalled_ticks(50) == [300]
    assert stalled_ticks(100, speed=0.1) == []  # saturated but moving
    assert stalled_ticks(100, saturated=False) == []  # still but not saturated
    watchdog.reset()
    event = None
    for _ in range(50):
        event = watchdog.observe(v, 0.0, True, True, 0.0) or event
    assert event is not None and event.channel == STALL_CHANNEL and event.growth_per_tick == 0.0
    assert isinstance(event, HicError) and isinstance(event, ContactStabilityWarning)


# --- validation ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("reaction", "stop"),
        ("reaction", None),
        ("half_cycles", 1),
        ("half_cycles", 2.5),
        ("half_cycles", True),
        ("min_growth", 1.0),
        ("min_growth", math.nan),
        ("min_growth", math.inf),
        ("min_growth", "1.1"),
        ("velocity_floor_rad_s", 0.0),
        ("velocity_floor_rad_s", -0.05),
        ("force_floor_n", math.inf),
        ("force_floor_n", math.nan),
        ("stall_ticks", 0),
        ("stall_ticks", 10.0),
        ("stall_speed_m_s", -0.001),
        ("max_period_s", 0.0),
    ],
)
def test_bad_settings_name_the_field(field: str, value: object) -> None:
    with pytest.raises(InvalidParameter, match=field):
        WatchdogSettings(**{field: value})


def test_bad_watchdog_arguments_are_refused() -> None:
    with pytest.raises(InvalidParameter, match="joint_count"):
        Watchdog(SETTINGS, 0, PERIOD)
    with pytest.raises(InvalidParameter, match="control_period"):
        Watchdog(SETTINGS, 2, 0.0)
    with pytest.raises(InvalidParameter, match="max_period_s"):
        Watchdog(WatchdogSettings(max_period_s=0.003), 2, PERIOD)
    with pytest.raises(InvalidInput, match="settings"):
        Watchdog({"reaction": "warn"}, 2, PERIOD)  # type: ignore[arg-type]
    with pytest.raises(InvalidShape, match="v"):
        Watchdog(SETTINGS, 2, PERIOD).observe(np.zeros(3), 0.0, False, False, 0.0)


# --- closed loop: the paper's arm ------------------------------------------------------


class Run(NamedTuple):
    """Per-tick signals of a closed-loop run and its watchdog's events."""

    force_normal: np.ndarray
    v: np.ndarray
    events: list[InstabilityDetected]


INJECTION_TICK = 900
"""Where an injection starts: 1.8 s, the arm sliding on the plane since tick 665."""

INJECTIONS = {  # the injection and the gains (α, B_fd) under which it destabilises
    "gains": (0.8, 100.0),  # B_fd 100 -> 400 N s/m, above the stable limit of 335
    "wall": (1.2, 150.0),  # k_e 1e5 -> 1e6 N/m: stable at 1e5, unstable at 1e6
    "delay": (0.5, 60.0),  # λ three ticks late: B_fd must then exceed 89 (MB) / 110 (DOB)
}


@functools.cache
def _closed_loop(law: str, alpha: float, damping_force: float, injection: str | None) -> Run:
    """The paper's path and plane, 3 s, with ``injection`` from :data:`INJECTION_TICK`."""
    robot = hic.load_robot("planar_2link")
    config = study.StudyConfig(alpha=alpha, damping_force=damping_force)
    case = study.single_case(law, 0.5 if law == "dob" else 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)  # B_fd = 400 is predicted
        controller = study.case_controller(config, case)
        if injection == "gains":
            stiff = study.case_controller(dataclasses.replace(config, damping_force=400.0), case)
        q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
        environment = config.environment()
        substeps = hic.Plant(robot, dataclasses.replace(environment, stiffness=1e6), q0).substeps
        plant = hic.Plant(robot, environment, q0, substeps=substeps)
        trajectory = config.trajectory()
        watchdog = Watchdog(SETTINGS, robot.nv, config.control_period)
        forces, lam, velocities, events = [], [], [], []
        for tick in range(round(config.duration_s / config.control_period)):
            injected = injection is not None and tick >= INJECTION_TICK
            if injected and injection == "wall" and tick == INJECTION_TICK:
                # The wall stiffens tenfold; moved so that λ is continuous: δ -> δ/10.
                plane = study.PAPER_SURFACE
                shift = 0.9 * plant.state.penetration * plane.gradient_norm
                moved = hic.Plane(plane.coefficients, plane.offset - shift)
                plant.environment = hic.SpringEnvironment(moved, 1e6)
            state = plant.state
            forces.append(state.contact_force[:2])
            force = forces[-4] if injected and injection == "delay" else forces[-1]
            reference = trajectory.sample(state.time)
            output = controller.compute(state.q, state.v, force, reference)
            if injection == "gains":  # the other controller runs all along, to be warm
                alternative = stiff.compute(state.q, state.v, force, reference)
                output = alternative if injected else output
            event = watchdog.observe(
                state.v,
                output.force_normal,
                output.in_contact,
                output.saturated,
                float(np.linalg.norm(output.dynamics.velocity)),
                controller.state.noise_std,
            )
            lam.append(output.force_normal)
            velocities.append(state.v)
            if event is not None:
                events.append(event)
            plant.step(output.tau)
    return Run(np.array(lam), np.array(velocities), events)


@pytest.mark.parametrize("case", study.paper_cases(), ids=lambda case: case.name)
def test_the_paper_runs_give_no_event_impact_included(case: study.Case) -> None:
    config = study.StudyConfig()
    watchdog = Watchdog(SETTINGS, 2, config.control_period)
    events, contact = [], []

    def on_tick(tick: Tick) -> None:
        output = tick.output
        speed = float(np.linalg.norm(output.dynamics.velocity))
        event = watchdog.observe(
            tick.state.v, output.force_normal, output.in_contact, output.saturated, speed
        )
        contact.append(output.in_contact)
        if event is not None:
            events.append(event)

    study.run_case(config, case, on_tick=on_tick)
    assert any(contact) and not contact[0]  # the impact at first contact is in the run
    assert events == []


@pytest.mark.parametrize("injection", list(INJECTIONS))
@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_an_injected_instability_is_caught_within_ten_ticks(law: str, injection: str) -> None:
    alpha, damping_force = INJECTIONS[injection]
    nominal = _closed_loop(law, alpha, damping_force, None)
    injected = _closed_loop(law, alpha, damping_force, injection)
    assert nominal.events == []  # the same run without the injection never fires
    # Visible: the first tick the run leaves its nominal twin by more than a floor.
    deviation_f = np.abs(injected.force_normal - nominal.force_normal) / FLOOR_F
    deviation_v = np.abs(injected.v - nominal.v).max(axis=1) / FLOOR_V
    deviation = np.maximum(deviation_f, deviation_v)
    assert np.all(deviation[:INJECTION_TICK] == 0.0)
    visible = int(np.argmax(deviation > 1.0))
    assert visible >= INJECTION_TICK
    assert deviation[visible:].max() > 5.0  # it keeps growing: a real instability
    assert len(injected.events) == 1
    assert 0 <= injected.events[0].tick - visible <= 10
