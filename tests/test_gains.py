"""Tests of hic.gains: the target impedance of Eq. (10) and the observer of Eq. (19)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hic.exceptions import InvalidGains
from hic.gains import ImpedanceGains, ObserverParams

GAIN_NAMES = ("damping_position", "damping_force", "stiffness")


def test_defaults_are_the_papers():
    gains = ImpedanceGains()
    assert gains.alpha == 0.8
    assert gains.damping_position == 40.0
    assert gains.damping_force == 100.0
    assert gains.stiffness == 400.0
    assert gains.contact_threshold == 0.0
    damping_position, damping_force, stiffness = gains.diagonals(3)
    np.testing.assert_array_equal(damping_position, [40.0, 40.0, 40.0])
    np.testing.assert_array_equal(damping_force, [100.0, 100.0, 100.0])
    np.testing.assert_array_equal(stiffness, [400.0, 400.0, 400.0])


def test_per_axis_gains_are_kept_in_order():
    gains = ImpedanceGains(stiffness=[100, 200, 300], damping_position=np.array([1.0, 2.0, 3.0]))
    assert gains.stiffness == (100.0, 200.0, 300.0)
    _, _, stiffness = gains.diagonals(3)
    np.testing.assert_array_equal(stiffness, [100.0, 200.0, 300.0])
    damping_position, damping_force, _ = gains.diagonals(3)
    np.testing.assert_array_equal(damping_position, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(damping_force, [100.0, 100.0, 100.0])


def test_scalar_gains_broadcast_to_any_dimension():
    for dimension in (2, 3, 6):
        for diagonal in ImpedanceGains().diagonals(dimension):
            assert diagonal.shape == (dimension,)


@pytest.mark.parametrize("alpha", [0.0, -0.5, float("nan"), float("inf")])
def test_bad_alpha_raises(alpha):
    with pytest.raises(InvalidGains, match=r"^alpha"):
        ImpedanceGains(alpha=alpha)


@pytest.mark.parametrize("name", GAIN_NAMES)
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), (1.0, 0.0, 1.0)])
def test_non_positive_or_non_finite_gain_raises(name, value):
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        ImpedanceGains(**{name: value})


@pytest.mark.parametrize("name", GAIN_NAMES)
def test_gain_of_wrong_shape_raises(name):
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        ImpedanceGains(**{name: [[1.0, 2.0], [3.0, 4.0]]})
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        ImpedanceGains(**{name: []})


@pytest.mark.parametrize("name", GAIN_NAMES)
def test_per_axis_gain_of_wrong_length_raises_for_the_task(name):
    gains = ImpedanceGains(**{name: (1.0, 2.0)})
    np.testing.assert_array_equal(gains.diagonals(2)[GAIN_NAMES.index(name)], [1.0, 2.0])
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        gains.diagonals(3)


@pytest.mark.parametrize("threshold", [-1.0, float("nan")])
def test_bad_contact_threshold_raises(threshold):
    with pytest.raises(InvalidGains, match=r"^contact_threshold"):
        ImpedanceGains(contact_threshold=threshold)


@pytest.mark.parametrize("alpha", [None, "fast"])
def test_non_numeric_alpha_raises_invalid_gains(alpha):
    with pytest.raises(InvalidGains, match=r"^alpha"):
        ImpedanceGains(alpha=alpha)  # type: ignore[arg-type]


def test_non_numeric_gain_raises_invalid_gains():
    with pytest.raises(InvalidGains, match=r"^stiffness"):
        ImpedanceGains(stiffness="stiff")  # type: ignore[arg-type]


def test_gains_are_frozen():
    gains = ImpedanceGains()
    with pytest.raises(dataclasses.FrozenInstanceError):
        gains.alpha = 0.5  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        gains.stiffness = 1.0  # type: ignore[misc]
    params = ObserverParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.cutoff_hz = 10.0  # type: ignore[misc]


def test_replace_revalidates():
    with pytest.raises(InvalidGains, match=r"^alpha"):
        dataclasses.replace(ImpedanceGains(), alpha=-1.0)
    assert dataclasses.replace(ImpedanceGains(), alpha=0.5).alpha == 0.5


def test_observer_defaults():
    params = ObserverParams()
    assert params.cutoff_hz == 60.0
    assert params.prewarp is True
    assert ObserverParams(cutoff_hz=30).cutoff_hz == 30.0


@pytest.mark.parametrize("cutoff", [0.0, -60.0, float("nan"), float("inf"), "fast"])
def test_observer_rejects_bad_cutoff(cutoff):
    with pytest.raises(InvalidGains, match=r"^cutoff_hz"):
        ObserverParams(cutoff_hz=cutoff)  # type: ignore[arg-type]
