"""Shared check of the log tests: two logs equal field by field, bit for bit."""

from __future__ import annotations

import numpy as np

from hic.logs.log import ARRAY_FIELDS, SimulationLog


def assert_logs_identical(actual: SimulationLog, expected: SimulationLog) -> None:
    """Same fields, shapes, dtypes and values, bit for bit."""
    assert actual.control_period == expected.control_period
    assert actual.record_every == expected.record_every
    for name in ARRAY_FIELDS:
        a, e = getattr(actual, name), getattr(expected, name)
        if e is None:
            assert a is None, name
            continue
        assert isinstance(a, np.ndarray), name
        assert (a.dtype, a.shape) == (e.dtype, e.shape), name
        np.testing.assert_array_equal(a, e, err_msg=name)
