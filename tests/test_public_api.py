"""The top-level package exports what it lists."""

import hic
import hic.exceptions


def test_every_exported_name_exists():
    missing = [name for name in hic.__all__ if not hasattr(hic, name)]
    assert missing == []


def test_every_error_derives_from_hic_error():
    errors = [getattr(hic, name) for name in hic.__all__ if name.endswith(("Error", "Found"))]
    errors += [
        hic.exceptions.InvalidInput,
        hic.exceptions.NonFiniteInput,
        hic.exceptions.InvalidGains,
        hic.exceptions.NotSetUp,
    ]
    assert all(issubclass(error, hic.HicError) for error in errors)
