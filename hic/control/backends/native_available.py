"""Whether the compiled extension ``hic._core`` is built, known without importing it."""

from __future__ import annotations

import importlib.util

AVAILABLE = importlib.util.find_spec("hic._core") is not None
"""Whether the compiled extension was built into this install."""

__all__ = ["AVAILABLE"]
