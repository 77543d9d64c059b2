"""Old module paths of hic, kept importable for one release with a ``DeprecationWarning``.

hic 0.2 grouped its 44 flat modules into layers (:mod:`hic.model`,
:mod:`hic.control`, :mod:`hic.trajectory`, :mod:`hic.logs`, :mod:`hic.sim`,
:mod:`hic.apps`). ``import hic.controller`` still works: the finder below
imports the module from its new place, registers it under the old name too
and warns once, naming the new place.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

MOVED_MODULES: dict[str, str] = {
    "hic._linalg": "hic.model._linalg",
    "hic.robot": "hic.model.robot",
    "hic.task_space": "hic.model.task_space",
    "hic.robots": "hic.model.loading",
    "hic._erd": "hic.model.meshless_loading",
    "hic.urdf": "hic.model.description_checks",
    "hic.kinematics": "hic.model.inverse_kinematics",
    "hic.surfaces": "hic.model.surfaces",
    "hic.controller": "hic.control.controller",
    "hic.constraint_frame": "hic.control.constraint_frame",
    "hic.contact": "hic.control.contact",
    "hic.selection": "hic.control.selection",
    "hic.impedance": "hic.control.impedance",
    "hic.gains": "hic.control.gains",
    "hic.qfilter": "hic.control.qfilter",
    "hic.posture": "hic.control.posture",
    "hic.saturation": "hic.control.saturation",
    "hic.reference": "hic.control.reference",
    "hic.laws": "hic.control.laws",
    "hic.stability": "hic.control.stability",
    "hic.log": "hic.logs.log",
    "hic.recording": "hic.logs.recording",
    "hic.log_io": "hic.logs.io",
    "hic.log_stream": "hic.logs.stream",
    "hic.metrics": "hic.logs.metrics",
    "hic.plant": "hic.sim.plant",
    "hic.plants": "hic.sim.factory",
    "hic.mujoco_plant": "hic.sim.mujoco_plant",
    "hic.environment": "hic.sim.environment",
    "hic.sensing": "hic.sim.sensing",
    "hic.simulation": "hic.sim.loop",
    "hic.study": "hic.apps.study",
    "hic.scenarios": "hic.apps.scenarios",
    "hic.plotting": "hic.apps.plotting",
    "hic.sweep": "hic.apps.sweep",
    "hic.benchmark": "hic.apps.bench",
    "hic.visualization": "hic.apps.visualization",
    "hic.cli": "hic.apps.cli",
    "hic.cli_stability": "hic.apps.cli.stability",
}
"""Old module path -> new module path (a package's submodules move with it)."""


def new_location(old: str) -> str | None:
    """Where the old module path ``old`` lives now, or None if it did not move."""
    for prefix in sorted(MOVED_MODULES, key=len, reverse=True):
        if old == prefix or old.startswith(prefix + "."):
            return MOVED_MODULES[prefix] + old[len(prefix) :]
    return None


class _AliasLoader(importlib.abc.Loader):
    """Loads an old path as the module at its new one (the same object)."""

    def __init__(self, new: str) -> None:
        self.new = new

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        warnings.warn(
            f"{spec.name} moved to {self.new}; the old path works until the next release",
            DeprecationWarning,
            stacklevel=2,
        )
        module = importlib.import_module(self.new)
        self._spec = module.__spec__  # the import system sets the alias's; restored below
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        """Nothing to run (the module ran at its new place): give it back its own spec."""
        module.__spec__ = self._spec


class MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds hic's old module paths (:data:`MOVED_MODULES`) and aliases them."""

    def find_spec(
        self,
        fullname: str,
        path: object = None,
        target: types.ModuleType | None = None,
    ) -> importlib.machinery.ModuleSpec | None:
        """The spec of an alias for a moved module, None for anything else."""
        new = new_location(fullname) if fullname.startswith("hic.") else None
        if new is None:
            return None
        module = sys.modules.get(new)
        is_package = hasattr(module, "__path__") if module is not None else None
        return importlib.machinery.ModuleSpec(fullname, _AliasLoader(new), is_package=is_package)


def install() -> None:
    """Put the finder on ``sys.meta_path`` once."""
    if not any(isinstance(finder, MovedModuleFinder) for finder in sys.meta_path):
        sys.meta_path.insert(0, MovedModuleFinder())
