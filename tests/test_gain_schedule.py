"""Gains for the current W(q): the force row's table, the rows' intervals, the coupled limit."""

from __future__ import annotations

import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

import hic
from hic.control.gain_monitor import EXCURSION_END_TICKS, GainMonitor
from hic.control.gain_schedule import (
    GainSchedule,
    ScheduledRows,
    coupled_damping,
    inverse_inertia_c,
    motion_damping_interval,
    schedule_rows,
)
from hic.control.stability import ContactLoop, design_force_damping, stable_damping_interval
from hic.control.stability.schedule_table import force_row_table
from hic.exceptions import ContactStabilityWarning, InvalidGains

T = 0.002


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_table_interpolates_the_design_between_its_samples(law):
    table = force_row_table(
        law=law,
        control_period=T,
        alpha=0.8,
        environment_stiffness=(3e4, 3e5),
        inertia_range=(0.3, 30.0),
        damping_ratio=1.0,
    )
    assert table.size == 2 + 6 * 2
    unreached = set(table.unreached)
    checked = 0
    for i in range(table.size - 1):
        w0, w1 = (
            math.exp(table.log_inertia_start + j * table.log_inertia_step) for j in (i, i + 1)
        )
        w = math.sqrt(w0 * w1)
        interpolated = math.exp(0.5 * (table.log_damping[i] + table.log_damping[i + 1]))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactStabilityWarning)
            direct = design_force_damping(1.0, 0.8, (3e4, 3e5), w, T, law=law)
        if direct.achieved and not {w0, w1} & unreached:  # ζ reached: B_fd is smooth in W
            assert interpolated == pytest.approx(direct.damping_force, rel=0.03)
            checked += 1
        for k in (3e4, 1e5, 3e5):  # where ζ is not reached, still stable at every k_e
            loop = ContactLoop(T, k, 0.8, interpolated, w, law=law)
            assert hic.control.stability.contact_stability(loop).stable
    assert checked >= (4 if law == "model_based" else 0)  # the DOB reaches ζ = 1 nowhere here


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_table_intervals_are_the_stable_intervals(law):
    table = force_row_table(
        law=law,
        control_period=T,
        alpha=0.8,
        environment_stiffness=(1e5, 1e5),
        inertia_range=(0.1, 10.0),
        damping_ratio=None,
    )
    for i in range(0, table.size, 4):
        w = math.exp(table.log_inertia_start + i * table.log_inertia_step)
        low, high = stable_damping_interval(ContactLoop(T, 1e5, 0.8, 1.0, w, law=law))
        assert math.exp(table.log_high[i]) == pytest.approx(high, rel=1e-4)
        assert math.exp(table.log_low[i]) == pytest.approx(low, rel=1e-4, abs=1e-300)


def test_table_marks_where_no_damping_is_stable():
    """At the Nyquist wall k_e = W (π/T)² nothing is stable; the table says so."""
    wall = 1e5 * (T / math.pi) ** 2
    table = force_row_table(
        law="model_based",
        control_period=T,
        alpha=0.8,
        environment_stiffness=(1e5, 1e5),
        inertia_range=(wall, 10 * wall),
        damping_ratio=None,
    )
    assert table.infeasible and table.infeasible[0] == pytest.approx(wall)
    assert table.log_low[0] > table.log_high[0]


@pytest.mark.parametrize("seed", range(5))
def test_motion_interval_is_the_sampled_rows_stability(seed):
    rng = np.random.default_rng(seed)
    stiffness, inertia = rng.uniform(10.0, 5e4), rng.uniform(0.01, 5.0)
    low, high = motion_damping_interval(stiffness, inertia, T)

    def radius(damping: float) -> float:  # the exact ZOH of w ë = −B ė_k − K e_k
        a, b = stiffness * T**2 / inertia, damping * T / inertia
        matrix = np.array([[1 - a / 2, T * (1 - b / 2)], [-a / T, 1 - b]])
        return float(np.abs(np.linalg.eigvals(matrix)).max())

    if low < high:
        assert radius(math.sqrt(low * high)) < 1.0
        assert radius(high * 1.001) > 1.0
        assert radius(low * 0.999) > 1.0
    assert radius(high * 0.999) < 1.0 or low >= high * 0.999


@pytest.mark.parametrize("seed", range(5))
def test_coupled_damping_is_the_sampled_damping_loop(seed):
    """v_{k+1} = (I − T W_c⁻¹ B) v_k: unstable exactly when T λ_max(W_c⁻¹ B) > 2."""
    rng = np.random.default_rng(seed)
    m = int(rng.integers(2, 7))
    a = rng.normal(size=(m, m))
    inverse = np.linalg.inv(a @ a.T + 0.1 * np.eye(m))
    damping = rng.uniform(1.0, 100.0, m)
    coupling = coupled_damping(inverse, damping, T)
    step = np.eye(m) - T * inverse @ np.diag(damping)
    eigenvalues = np.linalg.eigvals(step)
    assert np.real(eigenvalues).min() == pytest.approx(1.0 - coupling, rel=1e-9, abs=1e-9)
    assert (np.abs(eigenvalues).max() > 1.0) == (coupling > 2.0)
    # a row's own limit 2 w_i / T bounds the coupled one: λ_max ≥ B_i (W_c⁻¹)_ii
    assert coupling >= T * float(np.max(damping * np.diag(inverse))) - 1e-12


def _rows(
    scheduled: bool, in_contact: bool, damping=(40.0, 400.0), inertia=((0.9, 0.3), (0.3, 0.5))
) -> ScheduledRows:
    table = force_row_table(
        law="model_based",
        control_period=T,
        alpha=0.8,
        environment_stiffness=(1e5, 1e5),
        inertia_range=(0.05, 20.0),
        damping_ratio=1.0,
    )
    inertia = np.array(inertia)
    return schedule_rows(
        GainSchedule(scheduled, 0.7, table),
        scheduled,
        inertia,
        np.eye(2),
        np.array(damping),
        np.array([400.0, 400.0]),
        T,
        1,
        in_contact,
    )


def test_scheduled_motion_rows_are_critically_damped_and_capped():
    rows = _rows(True, False)
    w = rows.row_inertia
    np.testing.assert_allclose(w, 1.0 / np.diag(np.linalg.inv([[0.9, 0.3], [0.3, 0.5]])))
    expected = np.minimum(2 * 0.7 * np.sqrt(400.0 * w), w / T)
    inverse_c = inverse_inertia_c(np.array([[0.9, 0.3], [0.3, 0.5]]), np.eye(2))
    if coupled_damping(inverse_c, expected, T) <= 1.0:
        np.testing.assert_allclose(rows.damping, expected)
    else:  # the rows together at half their limit
        np.testing.assert_allclose(rows.damping, expected / coupled_damping(inverse_c, expected, T))
    assert rows.unstable_rows == 0
    assert rows.coupling <= 1.0


def test_scheduled_force_row_follows_the_table():
    rows = _rows(True, True, inertia=((0.9, 0.1), (0.1, 2.0)))
    assert rows.coupling < 1.0  # not scaled down with the other rows
    w_nn = rows.row_inertia[1]
    direct = design_force_damping(1.0, 0.8, 1e5, float(w_nn), T).damping_force
    assert rows.damping[1] == pytest.approx(direct, rel=0.03)
    assert rows.damping_low[1] < rows.damping[1] < rows.damping_high[1]


def test_fixed_gains_out_of_their_interval_set_the_row_bit():
    high = _rows(False, True).damping_high[1]
    rows = _rows(False, True, damping=(40.0, 1.2 * high))
    assert rows.unstable_rows & 0b10
    assert not _rows(False, True, damping=(40.0, 0.5 * high)).unstable_rows & 0b10
    rows = _rows(False, False, damping=(2.5 * 0.9 / T, 40.0))
    assert rows.unstable_rows & 0b01  # above 2 w / T on the tangent
    assert rows.unstable_rows & 0b100  # and the rows together


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("environment_stiffness", -1.0),
        ("stiffness", 0.0),
        ("position_damping_ratio", 0.0),
        ("force_damping_ratio", 1.5),
        ("alpha", -0.1),
        ("contact_threshold", -1.0),
        ("inertia_range", (1.0, 0.5)),
        ("inertia_range", (1e-6, 1e6)),
        ("delay_ticks", -1),
    ],
)
def test_scheduled_gains_name_a_bad_field(field, value):
    arguments = {"environment_stiffness": 1e5, field: value}
    with pytest.raises((InvalidGains, hic.exceptions.InvalidParameter), match=field):
        hic.ScheduledGains(**arguments)


def test_scheduled_gains_refuse_a_custom_law():
    robot = hic.load_robot("planar_2link")

    class Custom(hic.control.ModelBasedLaw):
        pass

    with pytest.raises(hic.exceptions.InvalidInput, match="gains"):
        hic.HybridImpedanceController(
            robot, hic.Plane((5.0, 1.0, 0.0), -2.0), hic.ScheduledGains(1e5), law=Custom()
        )


def _output(unstable: int) -> SimpleNamespace:
    gains = ScheduledRows(
        np.array([40.0, 500.0]),
        np.array([0.2, 0.5]),
        np.array([0.4, 0.0]),
        np.array([200.0, 400.0]),
        unstable,
        0.9,
    )
    return SimpleNamespace(unstable_rows=unstable, gains=gains, in_contact=True)


def test_monitor_warns_once_per_excursion():
    monitor = GainMonitor(2, 2, 1, "model_based", (1e5, 1e5))
    q = np.zeros(2)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for tick in range(30):  # out, briefly in, out again: one excursion
            monitor.observe(_output(0b10 if tick % 5 else 0), q, tick, stacklevel=1)
        assert len(caught) == 1
        message = str(caught[0].message)
        assert "tick 1" in message and "W_nn = 0.5 kg" in message and "(0, 400)" in message
        for tick in range(30, 30 + EXCURSION_END_TICKS):
            monitor.observe(_output(0), q, tick, stacklevel=1)
        monitor.observe(_output(0b10), q, 200, stacklevel=1)  # a new excursion
        assert len(caught) == 2
        monitor.observe(_output(0b100), q, 201, stacklevel=1)  # the rows together
        assert len(caught) == 3 and "λ_max" in str(caught[2].message)
    assert monitor.warnings == 3


def test_stability_check_off_gives_no_schedule():
    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    checked = hic.HybridImpedanceController(robot, plane)
    unchecked = hic.HybridImpedanceController(robot, plane, stability_check=False)
    assert checked.description.schedule is not None
    assert checked.description.schedule.force_table is None  # k_e unknown: motion rows only
    assert unchecked.description.schedule is None
    with pytest.raises(hic.exceptions.InvalidInput, match="stability_check"):
        hic.HybridImpedanceController(robot, plane, stability_check="yes")


def test_a_lighter_model_is_analysed_at_the_true_inertia():
    """nominal_inertia_ratio = Ŵ/W: the model's W_nn sample w is the true w / ratio."""
    table = force_row_table(
        law="model_based",
        control_period=T,
        alpha=0.8,
        environment_stiffness=(1e5, 1e5),
        inertia_range=(0.2, 2.0),
        damping_ratio=None,
        nominal_inertia_ratio=0.5,
    )
    for i in (0, 3, table.size - 1):
        model = math.exp(table.log_inertia_start + i * table.log_inertia_step)
        _, high = stable_damping_interval(ContactLoop(T, 1e5, 0.8, 1.0, model / 0.5))
        assert math.exp(table.log_high[i]) == pytest.approx(high, rel=1e-4)
    with pytest.raises(InvalidGains, match="nominal_inertia_ratio"):
        hic.ScheduledGains(1e5, nominal_inertia_ratio=0.0)
