"""The ``hic.apps.cli`` package: its re-exports, the old module name, a cheap parser."""

import subprocess
import sys

import hic.cli_stability

import hic
import hic.apps.cli
import hic.apps.cli.stability


def test_every_public_name_is_the_object_of_its_module():
    for name in hic.apps.cli.__all__:
        value = getattr(hic.apps.cli, name)
        module = sys.modules[getattr(value, "__module__", None) or "hic.apps.cli"]
        if callable(value) and module.__name__ != "hic.apps.cli":
            assert module.__name__.startswith("hic.apps.cli."), name
            assert getattr(module, name) is value, name


def test_the_old_stability_module_is_an_alias():
    for name in hic.cli_stability.__all__:
        assert getattr(hic.cli_stability, name) is getattr(hic.apps.cli.stability, name), name


def test_python_m_hic_cli_runs_the_command():
    out = subprocess.run(
        [sys.executable, "-m", "hic.apps.cli", "--version"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == f"hic {hic.__version__}"


def test_the_parser_imports_no_optional_extra():
    code = (
        "import sys; from hic.apps.cli import build_parser; build_parser(); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('matplotlib', 'meshcat', 'numba', 'dask', 'mujoco') "
        "or m.startswith(('hic.apps.sweep', 'hic.apps.bench'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
