"""The sensor models: each fault of FaultySensor, seeded and deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from hic.exceptions import InvalidInput, InvalidParameter
from hic.sim.base import PlantState
from hic.sim.sensing import FaultySensor, IdealSensor, SensorFaults, bias_along

PERIOD = 0.002
ATOL = 1e-12


def _state(time: float, force=(0.0, 0.0, 0.0), q=(0.1, 0.2), v=(0.3, -0.4)) -> PlantState:
    force = np.asarray(force, dtype=float)
    return PlantState(
        time=time,
        q=np.asarray(q, dtype=float),
        v=np.asarray(v, dtype=float),
        position=np.zeros(3),
        contact_force=force,
        force_normal=float(np.linalg.norm(force)),
        penetration=0.0,
        saturated=False,
    )


def _forces(sensor, forces, k=2):
    return np.array(
        [sensor.measure(_state(i * PERIOD, force)).force for i, force in enumerate(forces)]
    )


def test_no_faults_is_ideal():
    sensor = FaultySensor(SensorFaults(), 2, PERIOD)
    state = _state(0.0, (1.0, 2.0, 3.0))
    ideal = IdealSensor(2).measure(state)
    measured = sensor.measure(state)
    np.testing.assert_allclose(measured.force, ideal.force, atol=ATOL)
    np.testing.assert_allclose(measured.q, ideal.q, atol=ATOL)
    np.testing.assert_allclose(measured.v, ideal.v, atol=ATOL)


def test_noise_has_the_requested_spread_and_is_seeded():
    faults = SensorFaults(force_noise=0.5, seed=7)
    samples = _forces(FaultySensor(faults, 3, PERIOD), [(0.0, 0.0, 0.0)] * 4000)
    assert samples.std(axis=0) == pytest.approx([0.5] * 3, rel=0.05)
    assert np.abs(samples.mean(axis=0)).max() < 0.03
    again = _forces(FaultySensor(faults, 3, PERIOD), [(0.0, 0.0, 0.0)] * 10)
    np.testing.assert_array_equal(samples[:10], again)
    other = _forces(
        FaultySensor(SensorFaults(force_noise=0.5, seed=8), 3, PERIOD), [(0, 0, 0)] * 10
    )
    assert not np.allclose(other, again)


def test_reset_replays_the_same_samples():
    sensor = FaultySensor(SensorFaults(force_noise=1.0, velocity_noise=0.1, seed=3), 2, PERIOD)
    first = _forces(sensor, [(0.0, 0.0, 0.0)] * 5)
    sensor.reset()
    np.testing.assert_array_equal(_forces(sensor, [(0.0, 0.0, 0.0)] * 5), first)


def test_bias_is_added_per_axis_and_along_a_normal():
    sensor = FaultySensor(SensorFaults(force_bias=(1.0, -2.0)), 2, PERIOD)
    np.testing.assert_allclose(sensor.measure(_state(0.0, (3.0, 4.0, 0.0))).force, [4.0, 2.0])
    scalar = FaultySensor(SensorFaults(force_bias=0.5), 3, PERIOD)
    np.testing.assert_allclose(scalar.measure(_state(0.0)).force, [0.5, 0.5, 0.5])
    along = bias_along((5.0, 1.0, 0.0), 3.0, 2)
    np.testing.assert_allclose(np.linalg.norm(along), 3.0)
    np.testing.assert_allclose(5.0 * along[1] - 1.0 * along[0], 0.0, atol=1e-12)  # parallel


def test_delay_returns_the_force_of_earlier_ticks():
    sensor = FaultySensor(SensorFaults(force_delay_ticks=2), 2, PERIOD)
    forces = [(float(i), 0.0, 0.0) for i in range(6)]
    measured = _forces(sensor, forces)[:, 0]
    np.testing.assert_allclose(measured, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0])


def test_quantisation_rounds_to_the_resolution():
    sensor = FaultySensor(SensorFaults(force_quantum=0.25, position_quantum=0.01), 2, PERIOD)
    measured = sensor.measure(_state(0.0, (0.3, -0.13, 0.0), q=(0.123, -0.456)))
    np.testing.assert_allclose(measured.force, [0.25, -0.25])
    np.testing.assert_allclose(measured.q, [0.12, -0.46])


def test_dropout_windows_hold_or_give_nan():
    windows = ((0.004, 0.004),)  # ticks 2 and 3
    forces = [(float(i), 0.0, 0.0) for i in range(6)]
    held = _forces(FaultySensor(SensorFaults(dropout_windows_s=windows), 2, PERIOD), forces)
    np.testing.assert_allclose(held[:, 0], [0.0, 1.0, 1.0, 1.0, 4.0, 5.0])
    nan = _forces(
        FaultySensor(SensorFaults(dropout_windows_s=windows, dropout_nan=True), 2, PERIOD), forces
    )
    assert np.isnan(nan[2:4]).all() and np.isfinite(nan[[0, 1, 4, 5]]).all()


def test_random_dropouts_have_the_requested_rate_and_length():
    faults = SensorFaults(dropout_rate_hz=5.0, dropout_duration_s=0.01, dropout_nan=True, seed=2)
    samples = _forces(FaultySensor(faults, 2, PERIOD), [(1.0, 0.0, 0.0)] * 50_000)  # 100 s
    bad = np.isnan(samples[:, 0])
    starts = int(np.sum(np.diff(bad.astype(int)) == 1))
    assert 400 < starts < 600  # 5 Hz over 100 s
    assert bad.mean() == pytest.approx(500 * 5 / 50_000, rel=0.3)  # 5 ticks each


def test_encoder_and_velocity_noise():
    faults = SensorFaults(position_noise=1e-3, velocity_noise=0.05, seed=1)
    sensor = FaultySensor(faults, 2, PERIOD)
    qs, vs = [], []
    for i in range(3000):
        measurement = sensor.measure(_state(i * PERIOD))
        qs.append(measurement.q)
        vs.append(measurement.v)
    assert np.std(qs, axis=0) == pytest.approx([1e-3] * 2, rel=0.1)
    assert np.std(vs, axis=0) == pytest.approx([0.05] * 2, rel=0.1)
    np.testing.assert_allclose(np.mean(qs, axis=0), [0.1, 0.2], atol=1e-4)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"force_noise": -1.0}, "force_noise"),
        ({"force_noise": float("nan")}, "force_noise"),
        ({"force_noise": True}, "force_noise"),
        ({"force_noise": "0.5"}, "force_noise"),
        ({"force_bias": (1.0, 2.0, 3.0, 4.0)}, "force_bias"),
        ({"force_bias": "3"}, "force_bias"),
        ({"force_bias": (np.inf, 0.0)}, "force_bias"),
        ({"force_delay_ticks": -1}, "force_delay_ticks"),
        ({"force_delay_ticks": 1.5}, "force_delay_ticks"),
        ({"dropout_windows_s": ((0.0,),)}, "dropout_windows_s"),
        ({"dropout_windows_s": ((0.0, -1.0),)}, "dropout_windows_s"),
        ({"dropout_nan": 1}, "dropout_nan"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.0}, "seed"),
    ],
)
def test_bad_faults_name_the_field(kwargs, name):
    with pytest.raises(InvalidInput, match=f"^{name}"):
        SensorFaults(**kwargs)


def test_bias_of_the_wrong_dimension_and_bad_faults_type():
    with pytest.raises(InvalidParameter, match=r"^force_bias"):
        FaultySensor(SensorFaults(force_bias=(1.0, 2.0, 3.0)), 2, PERIOD)
    with pytest.raises(InvalidInput, match=r"^faults"):
        FaultySensor({"force_noise": 1.0}, 2, PERIOD)  # type: ignore[arg-type]
