"""The numbers of ``hic paper`` and ``hic run`` against the JSONs saved before the redesign.

``tests/data/golden/`` holds what ``hic paper --json`` and ``hic run
SCENARIO --json`` wrote on main 638c5ee, before hic was rebuilt in layers
(the compiled and the readable step agreed on them to 1e-8). Every figure of
merit must still be equal to 1e-8: a change of behaviour shows here. A change
that means to move these numbers regenerates the files, and says so.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from hic.apps.cli import main

GOLDEN = Path(__file__).parent / "data" / "golden"
RTOL = ATOL = 1e-8
SCENARIOS = ("ur5_tilted_plane", "panda_tilted_plane", "panda_sphere_circle", "panda_cylinder_arc")


def _differences(expected: object, actual: object, path: str = "") -> list[str]:
    """Where two JSON values differ by more than the tolerance (by key path)."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        if expected.keys() != actual.keys():
            return [f"{path}: keys {sorted(expected)} != {sorted(actual)}"]
        return [
            d for key in expected for d in _differences(expected[key], actual[key], f"{path}/{key}")
        ]
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [f"{path}: {len(expected)} items != {len(actual)}"]
        return [
            d
            for i, (e, a) in enumerate(zip(expected, actual, strict=True))
            for d in _differences(e, a, f"{path}[{i}]")
        ]
    if isinstance(expected, float) and isinstance(actual, (int, float)):
        if math.isclose(expected, actual, rel_tol=RTOL, abs_tol=ATOL):
            return []
        return [f"{path}: {expected!r} != {actual!r}"]
    return [] if expected == actual else [f"{path}: {expected!r} != {actual!r}"]


RUNS = [
    ("paper", ["paper"], "native"),
    (
        "paper",
        ["paper"],
        "python",
    ),  # the readable step's scenarios: tests/test_backends_lockstep.py
    *((name, ["run", name], "native") for name in SCENARIOS),
]


@pytest.mark.parametrize(("name", "argv", "backend"), RUNS, ids=[f"{r[0]}-{r[2]}" for r in RUNS])
def test_the_json_is_the_one_saved_before_the_redesign(name, argv, backend, tmp_path):
    out = tmp_path / "out.json"
    assert main([*argv, "--quiet", "--backend", backend, "--json", str(out)]) == 0
    expected = json.loads((GOLDEN / f"{name}.json").read_text())
    assert _differences(expected, json.loads(out.read_text())) == []


def test_the_comparison_can_fail():
    assert _differences({"a": [1.0, 2.0]}, {"a": [1.0, 2.0 + 1e-6]}) == ["/a[1]: 2.0 != 2.000001"]
    assert _differences({"a": 1}, {"b": 1}) != []
