"""The import contract of hic's layers, read from the source (an AST walk).

hic's layers import downwards only, in this order:

    hic.exceptions, hic._validation (the root)
      -> hic.model -> hic.control -> hic.trajectory -> hic.logs -> hic.sim -> hic.apps

and the package ``hic`` itself (the front door) sits on top. Every import
counts: at module level, inside a function and under ``TYPE_CHECKING``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "hic"

LAYERS = ("root", "model", "control", "trajectory", "logs", "sim", "apps", "top")
"""From the bottom up; a module may import its own layer and the ones below it."""

ROOT_MODULES = {"hic.exceptions", "hic._validation", "hic._version", "hic._core", "hic._moved"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(path): path for path in PACKAGE.rglob("*.py")}
KNOWN = {*MODULES, "hic._core"}  # and the compiled extension


def layer_of(module: str) -> str:
    """The layer a module of hic belongs to."""
    if module in ROOT_MODULES:
        return "root"
    if module in ("hic", "hic.__main__"):
        return "top"
    return module.split(".")[1]


class Import:
    """One import of a hic module by another: where, and whether it is local."""

    def __init__(self, target: str, line: int, local: bool) -> None:
        self.target, self.line, self.local = target, line, local


def _resolve(name: str) -> str | None:
    """The hic module that ``name`` (a module, or a name in a module) refers to."""
    while name:
        if name in KNOWN:
            return name
        name = name.rpartition(".")[0]
    return None


def imports_of(module: str) -> list[Import]:
    """Every import of a hic module that ``module`` makes."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: list[Import] = []

    def visit(node: ast.AST, local: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = local or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            names: list[str] = []
            if isinstance(child, ast.Import):
                names = [alias.name for alias in child.names]
            elif isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    parts = package.split(".")[: len(package.split(".")) - child.level + 1]
                    base = ".".join([*parts, base] if base else parts)
                # ``from a.b import c``: c may itself be a module.
                names = [
                    f"{base}.{alias.name}" if f"{base}.{alias.name}" in KNOWN else base
                    for alias in child.names
                ]
            for name in names:
                target = _resolve(name) if name.startswith("hic") else None
                if target is not None and target != module:
                    found.append(Import(target, child.lineno, local))
            visit(child, inner)

    visit(tree, False)
    return found


GRAPH = {module: imports_of(module) for module in MODULES}
GRAPH["hic._core"] = []  # the compiled extension imports nothing of hic


def test_the_layers_are_the_packages():
    layers = {layer_of(module) for module in MODULES}
    assert layers <= set(LAYERS), layers - set(LAYERS)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_import_from_a_higher_layer(module):
    rank = LAYERS.index(layer_of(module))
    upward = [
        f"{module}:{found.line} imports {found.target} ({layer_of(found.target)})"
        for found in GRAPH[module]
        if LAYERS.index(layer_of(found.target)) > rank
    ]
    assert upward == []


def test_no_import_circle():
    assert find_circles() == []


def find_circles() -> list[list[str]]:
    """Every import circle found by a depth-first walk of the graph."""
    circles: list[list[str]] = []
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def walk(module: str, path: list[str]) -> None:
        state[module] = 1
        for found in GRAPH[module]:
            target = found.target
            if target not in GRAPH:
                continue
            if state.get(target) == 1:
                circles.append([*path[path.index(target) :], target])
            elif target not in state:
                walk(target, [*path, target])
        state[module] = 2

    for module in sorted(GRAPH):
        if module not in state:
            walk(module, [module])
    return circles


def test_no_backend_imports_the_controller():
    backends = [module for module in MODULES if module.startswith("hic.control.backends.")]
    assert backends, "the backends package moved"
    offenders = [
        f"{module} imports {found.target}"
        for module in backends
        for found in GRAPH[module]
        if found.target in ("hic.control.controller", "hic.control")
    ]
    assert offenders == []


LOCAL_IMPORTS_ALLOWED = {
    # The compiled step needs hic._core, the C++ extension: without it (a
    # source tree that was not built) hic still imports, and backend="auto"
    # falls back to the readable step.
    ("hic.control.backends.choice", "hic.control.backends.native"),
}
"""Function-local imports of hic modules that stay, and why (all else is a top-level import)."""


def test_function_local_imports_only_where_they_keep_something_optional():
    local = sorted(
        {
            (module, found.target)
            for module, found_imports in GRAPH.items()
            for found in found_imports
            if found.local
        }
        - LOCAL_IMPORTS_ALLOWED
    )
    # Each entry left must import an optional dependency, or something that
    # does (matplotlib, meshcat, mujoco, dask, pyarrow, yourdfpy), on use;
    # or be the command line's, which imports a command's modules when that
    # command runs so that `hic --help` starts fast (tests/test_cli_package.py).
    unexplained = [
        (module, target)
        for module, target in local
        if not (_imports_optional(target) or module.startswith(COMMAND_LINE))
    ]
    assert unexplained == []


COMMAND_LINE = "hic.apps.cli"


OPTIONAL_PACKAGES = (
    "matplotlib",
    "meshcat",
    "mujoco",
    "dask",
    "distributed",
    "pyarrow",
    "yourdfpy",
)


def _imports_optional(module: str) -> bool:
    """Whether importing ``module`` imports an optional dependency (directly or through hic)."""
    return module in _OPTIONAL_CLOSURE


def _optional_closure() -> set[str]:
    """The hic modules that import an optional dependency at module level, or such a module."""
    direct = set()
    for module, path in MODULES.items():
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            if any(name.split(".")[0] in OPTIONAL_PACKAGES for name in names):
                direct.add(module)
    closure = direct | {"hic._core"}
    changed = True
    while changed:  # a module importing (at top level) one of the closure joins it
        changed = False
        for module, found_imports in GRAPH.items():
            if module not in closure and any(
                not found.local and found.target in closure for found in found_imports
            ):
                closure.add(module)
                changed = True
    return closure


_OPTIONAL_CLOSURE = _optional_closure()
