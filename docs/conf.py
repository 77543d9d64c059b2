"""Sphinx configuration of hic's documentation site.

Build: ``sphinx-build -W --keep-going -b html docs docs/_build/html``.

The pages are Markdown (MyST), the API reference is generated from the
docstrings (autodoc with napoleon, Google style). ``hic._core`` and the
optional extras are mocked when they are not installed, so the site builds
from the ``docs`` extra alone; the compiled step is loaded lazily by hic, so
an installed ``hic._core`` is never imported either.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
from pathlib import Path

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

project = "hic"
author = "hic founders"
copyright = "hic founders, BSD-3-Clause"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "sweep_paper_dob", "sweep_panda_sphere", "**/.*"]

html_theme = "furo"
html_title = "hic"

myst_heading_anchors = 3
myst_enable_extensions = ["deflist"]

napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
python_use_unqualified_type_names = True
autodoc_type_aliases = {
    "npt.ArrayLike": "numpy.typing.ArrayLike",
    "ArrayLike": "numpy.typing.ArrayLike",
}
"""Keep ``numpy.typing.ArrayLike`` one word in signatures, not its expansion."""

OPTIONAL_IMPORTS = [
    "hic._core",
    "mujoco",
    "meshcat",
    "matplotlib",
    "selenium",
    "dask",
    "distributed",
    "pyarrow",
]
autodoc_mock_imports = [name for name in OPTIONAL_IMPORTS if importlib.util.find_spec(name) is None]

API_MODULES = [
    "hic",
    "hic.model",
    "hic.control",
    "hic.control.laws",
    "hic.control.stability",
    "hic.trajectory",
    "hic.logs",
    "hic.sim",
    "hic.sim.mujoco_plant",
    "hic.apps.study",
    "hic.apps.scenarios",
    "hic.apps.sweep",
    "hic.apps.bench",
    "hic.apps.plotting",
    "hic.apps.visualization",
    "hic.exceptions",
]
"""The modules of the API reference, in order.

A name is documented once, in the first that exports it.
"""


def _public_names(module_name: str) -> list[str]:
    """The names a module exports (its ``__all__``), without ``__version__``."""
    module = importlib.import_module(module_name)
    names = getattr(module, "__all__", None)
    if names is None:
        names = [name for name in vars(module) if not name.startswith("_")]
    return [name for name in names if not name.startswith("_")]


def _home_of_every_name() -> dict[int, str]:
    """For every exported class or function, the first of :data:`API_MODULES` exporting it."""
    home: dict[int, str] = {}
    for module_name in API_MODULES:
        module = importlib.import_module(module_name)
        for name in _public_names(module_name):
            value = getattr(module, name)
            if callable(value):
                home.setdefault(id(value), module_name)
    return home


class LayerDirective(SphinxDirective):
    """``.. hic-module:: NAME``: the module's docstring and the names it is the home of.

    A name exported by several layers (``hic.HybridImpedanceController`` is
    ``hic.control.HybridImpedanceController``) is documented once, where a
    reader of :data:`API_MODULES` meets it first; the other pages list it
    with a link there.
    """

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        module_name = self.arguments[0]
        module = importlib.import_module(module_name)
        home = _home_of_every_name()
        own, elsewhere = [], []
        for name in _public_names(module_name):
            value = getattr(module, name)
            if not callable(value) or home.get(id(value)) == module_name:
                own.append(name)
            else:
                elsewhere.append((name, home[id(value)]))
        lines = [f".. automodule:: {module_name}", f"   :members: {', '.join(own)}", ""]
        if elsewhere:
            links = ", ".join(f":py:obj:`~{place}.{name}`" for name, place in elsewhere)
            lines += [f"Also exported here, documented with their first layer: {links}.", ""]
        container = nodes.container()
        self.state.nested_parse(
            StringList(lines, source=module_name), self.content_offset, container
        )
        return container.children


_INLINE_LITERAL = re.compile(r"(``.+?``)")


def _escape_bars(line: str) -> str:
    """``|λ − λ_d|`` is an absolute value, not a substitution: escape ``|`` outside literals."""
    parts = _INLINE_LITERAL.split(line)
    return "".join(
        part if index % 2 else part.replace("|", "\\|") for index, part in enumerate(parts)
    )


def escape_absolute_values(app, what, name, obj, options, lines: list[str]) -> None:
    """Read ``|x|`` in docstrings as maths (hic writes absolute values and norms that way).

    Lines of a literal block (after ``::``) and of a table are left as they are.
    """
    literal_indent: int | None = None
    for index, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if not stripped or indent > literal_indent:
                continue
            literal_indent = None
        if stripped.startswith(("|", "+")):
            continue
        lines[index] = _escape_bars(line)
        if stripped.endswith("::"):
            literal_indent = indent


_FORWARD_REF = re.compile(r"TypeAliasForwardRef\('([^']+)'\)")


def tidy_signature(app, what, name, obj, options, signature, return_annotation):
    """Show an alias of ``autodoc_type_aliases`` by its name (Sphinx 9 shows its repr)."""
    tidy = [
        None if text is None else _FORWARD_REF.sub(r"\1", text)
        for text in (signature, return_annotation)
    ]
    return tidy[0], tidy[1]


def setup(app: object) -> None:
    """Register ``hic-module`` and the docstring hook."""
    app.add_directive("hic-module", LayerDirective)  # type: ignore[attr-defined]
    app.connect("autodoc-process-docstring", escape_absolute_values)  # type: ignore[attr-defined]
    app.connect("autodoc-process-signature", tidy_signature)  # type: ignore[attr-defined]
