"""Mutation testing of hic's modules outside the lockstep, with mutmut; not a CI job (too slow).

Each module of ``benchmarks/mutation/modules.toml`` is mutated on its own,
tested by its own test files only, in a scratch copy of the repository
(``git archive HEAD``, or the working tree with ``--worktree``), so that
nothing in the checkout is touched and the runs stay short. The score is
killed / (mutants − the equivalent ones listed in
``benchmarks/mutation/equivalent.txt``); see docs/testing.md.

Run it before a release (about 5 min on 2 cores)::

    pip install -e '.[mutation]'      # or: pip install 'mutmut>=3.2'
    python benchmarks/run_mutation.py                         # every module
    python benchmarks/run_mutation.py hic/sim/divergence.py   # one module
    python benchmarks/run_mutation.py --show-survivors        # diffs of the survivors

The extension ``hic._core`` is not copied: the scratch copy runs the
readable backend, which is what these modules' tests exercise.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
HERE = ROOT / "benchmarks" / "mutation"
MODULES = HERE / "modules.toml"
EQUIVALENT = HERE / "equivalent.txt"
ENTRY = HERE / "mutmut_entry.py"


def load_modules() -> tuple[dict[str, list[str]], dict[str, list[str]], dict[str, object]]:
    """``{module path: its test files}`` of the scored set and of the extra modules, and
    the shared mutmut settings."""
    document = tomllib.loads(MODULES.read_text())
    modules = {entry["path"]: list(entry["tests"]) for entry in document["module"]}
    extra = {entry["path"]: list(entry["tests"]) for entry in document.get("extra", [])}
    return modules, extra, dict(document.get("mutmut", {}))


def equivalent_mutants() -> set[str]:
    """Names of the mutants judged equivalent (one per line, ``#`` comments)."""
    names = set()
    for line in EQUIVALENT.read_text().splitlines():
        name = line.split("#", 1)[0].strip()
        if name:
            names.add(name)
    return names


def export_tree(destination: Path, worktree: bool) -> None:
    """The repository's files into ``destination``: HEAD, or the tracked working-tree files."""
    destination.mkdir(parents=True)
    if worktree:
        files = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, check=True, capture_output=True
        ).stdout.split(b"\0")
        for name in filter(None, files):
            source = ROOT / os.fsdecode(name)
            if source.is_file():
                target = destination / os.fsdecode(name)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, target)
    else:
        archive = subprocess.run(
            ["git", "archive", "--format=tar", "HEAD"], cwd=ROOT, check=True, capture_output=True
        ).stdout
        with tempfile.TemporaryFile() as stream:
            stream.write(archive)
            stream.seek(0)
            with tarfile.open(fileobj=stream) as tar:
                tar.extractall(destination, filter="data")
    # The wheel installs robots/ as the package hic.robot_files.
    shutil.copytree(destination / "robots", destination / "hic" / "robot_files")


def mutmut_section(module: str, tests: list[str], settings: dict[str, object]) -> str:
    """The ``[tool.mutmut]`` table of one module's run."""
    table = {
        "source_paths": ["hic/"],
        "only_mutate": [module],
        "pytest_add_cli_args_test_selection": tests,
        "pytest_add_cli_args": ["-p", "no:cacheprovider", "-q"],
        **settings,
    }
    lines = ["", "[tool.mutmut]"]
    lines += [f"{key} = {json.dumps(value)}" for key, value in table.items()]
    return "\n".join(lines) + "\n"


def mutmut(directory: Path, *arguments: str, quiet: bool = False) -> str:
    result = subprocess.run(
        [sys.executable, str(ENTRY), *arguments],
        cwd=directory,
        capture_output=True,
        text=True,
        check=False,
    )
    if result.returncode != 0 and not quiet:
        sys.stderr.write(result.stdout[-4000:] + result.stderr[-4000:])
        raise SystemExit(f"mutmut {' '.join(arguments)} failed in {directory}")
    return result.stdout


def run_module(
    module: str, tests: list[str], settings: dict[str, object], workdir: Path, args
) -> dict[str, object]:
    """Mutate one module in its own scratch copy; its counts and survivors."""
    directory = workdir / module.replace("/", "_").removesuffix(".py")
    if directory.exists():
        shutil.rmtree(directory)
    export_tree(directory, args.worktree)
    with open(directory / "pyproject.toml", "a") as stream:
        stream.write(mutmut_section(module, tests, settings))
    run = ["run"] + ([f"--max-children={args.max_children}"] if args.max_children else [])
    mutmut(directory, *run)
    mutmut(directory, "export-cicd-stats")
    stats = json.loads((directory / "mutants" / "mutmut-cicd-stats.json").read_text())
    survivors = [
        line.split(":")[0].strip()
        for line in mutmut(directory, "results").splitlines()
        if line.strip().endswith(("survived", "no tests", "timeout", "suspicious"))
    ]
    if args.show_survivors:
        for name in survivors:
            print(mutmut(directory, "show", name, quiet=True))
    return {"module": module, "directory": str(directory), "survivors": survivors, **stats}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("modules", nargs="*", help="module paths (default: modules.toml's)")
    parser.add_argument(
        "--workdir", type=Path, default=Path(tempfile.gettempdir()) / "hic-mutation"
    )
    parser.add_argument("--worktree", action="store_true", help="copy the working tree, not HEAD")
    parser.add_argument("--max-children", type=int, default=0, help="mutmut's parallel tests")
    parser.add_argument("--show-survivors", action="store_true", help="print their diffs")
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--extra", action="store_true", help="allow the [[extra]] modules")
    args = parser.parse_args()
    modules, extra, settings = load_modules()
    chosen = args.modules or list(modules)
    if args.extra:
        modules = {**modules, **extra}
    unknown = [m for m in chosen if m not in modules]
    if unknown:
        parser.error(f"not in {MODULES.relative_to(ROOT)}: {unknown}")
    equivalent = equivalent_mutants()
    results = []
    print(f"{'module':42s} {'mutants':>7s} {'killed':>6s} {'equiv.':>6s} {'score':>7s}")
    killed_all = scored_all = 0
    for module in chosen:
        result = run_module(module, modules[module], settings, args.workdir, args)
        survivors = result["survivors"]
        same = [name for name in survivors if name in equivalent]
        result["equivalent"] = same
        result["alive"] = [name for name in survivors if name not in equivalent]
        scored = int(result["total"]) - len(same) - int(result.get("skipped", 0))
        score = int(result["killed"]) / scored if scored else 1.0
        killed_all += int(result["killed"])
        scored_all += scored
        results.append(result)
        print(
            f"{module:42s} {result['total']:7d} {result['killed']:6d} {len(same):6d} {score:7.1%}"
        )
        for name in result["alive"]:
            print(f"    alive: {name}")
    total = killed_all / scored_all if scored_all else 1.0
    print(
        f"{'all':42s} {'':7s} {killed_all:6d} {'':6s} {total:7.1%} of {scored_all} non-equivalent"
    )
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
