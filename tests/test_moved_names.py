"""Names and module paths that moved in the 0.2 redesign keep working for one release, warning."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
import warnings

import pytest

import hic
from hic._moved import MOVED_MODULES, new_location

_CHECK_OLD_PATHS = """
import importlib, json, sys, warnings
from hic._moved import MOVED_MODULES
results = {}
for old, new in MOVED_MODULES.items():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        module = importlib.import_module(new)  # the new path warns about nothing
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        alias = importlib.import_module(old)
    messages = [str(w.message) for w in caught if w.category is DeprecationWarning]
    results[old] = [alias is module, module.__name__, module.__spec__.name, messages]
print(json.dumps(results))
"""


def test_an_old_module_path_imports_the_new_module_with_a_warning():
    out = subprocess.run(
        [sys.executable, "-c", _CHECK_OLD_PATHS], capture_output=True, text=True, check=True
    )
    results = json.loads(out.stdout)
    assert sorted(results) == sorted(MOVED_MODULES)
    for old, (same, name, spec, messages) in results.items():
        new = MOVED_MODULES[old]
        assert same and name == new and spec == new, old  # one module, its own name and spec
        assert any(f"{old} moved to {new}" in message for message in messages), old


def test_a_submodule_of_a_moved_package_moves_with_it():
    assert new_location("hic.laws.base") == "hic.control.laws.base"
    assert new_location("hic.sweep.grid") == "hic.apps.sweep.grid"
    assert new_location("hic.lawsuit") is None  # a prefix only at a dot
    assert new_location("hic.control.controller") is None


@pytest.mark.parametrize("name", sorted(hic._MOVED_NAMES))
def test_a_name_that_left_the_top_level_still_works_with_a_warning(name):
    place = hic._MOVED_NAMES[name]
    with pytest.warns(DeprecationWarning, match=rf"hic\.{name} moved to {place}\.{name}"):
        value = getattr(hic, name)
    assert value is getattr(importlib.import_module(place), name)


def test_the_front_door_is_small_and_warns_about_nothing():
    assert 25 <= len(hic.__all__) <= 45
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in hic.__all__:
            getattr(hic, name)
    assert not set(hic.__all__) & set(hic._MOVED_NAMES)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        hic.nonsense  # noqa: B018
