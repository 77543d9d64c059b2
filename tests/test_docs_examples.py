"""Every ```python block of the documentation runs; every figure names the command that makes it.

The pages are ``docs/*.md`` and ``README.md``. The blocks of one page run in
order in one fresh interpreter (a later block may use an earlier block's
names), headless, in a temporary directory. A block preceded by the line
``<!-- skip: REASON -->`` is not run: a fragment of a user's own loop, a
server, a long benchmark. The site itself is built by ``.ci/run``
(``sphinx-build -W``).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = [*sorted(DOCS.glob("*.md")), ROOT / "README.md"]
SKIP = re.compile(r"^\s*<!-- skip: (?P<reason>.+?) -->\s*$")
FENCE = re.compile(r"^(?P<indent>\s*)```(?P<language>\S*)\s*$")
MAX_SKIPPED_FRACTION = 1 / 3
README_MAX_LINES = 300


class Block:
    """One fenced code block of a page."""

    def __init__(self, page: Path, line: int, language: str, code: str, skip: str | None):
        self.page, self.line, self.language, self.code, self.skip = page, line, language, code, skip


def extract_blocks(page: Path) -> list[Block]:
    """The fenced blocks of a Markdown page, with the skip reason on the line before each."""
    lines = page.read_text(encoding="utf-8").splitlines()
    blocks: list[Block] = []
    index = 0
    while index < len(lines):
        opening = FENCE.match(lines[index])
        if opening is None:
            index += 1
            continue
        indent = opening["indent"]
        body: list[str] = []
        end = index + 1
        while end < len(lines) and lines[end].strip() != "```":
            body.append(lines[end][len(indent) :] if lines[end].startswith(indent) else lines[end])
            end += 1
        previous = lines[index - 1] if index > 0 else ""
        skip = SKIP.match(previous)
        blocks.append(
            Block(
                page,
                index + 1,
                opening["language"],
                "\n".join(body) + "\n",
                skip and skip["reason"],
            )
        )
        index = end + 1
    return blocks


def python_blocks(page: Path) -> list[Block]:
    return [block for block in extract_blocks(page) if block.language == "python"]


PAGES_WITH_CODE = [page for page in PAGES if any(b.skip is None for b in python_blocks(page))]


@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=lambda page: page.name)
def test_the_python_blocks_of_a_page_run(page, tmp_path):
    blocks = [block for block in python_blocks(page) if block.skip is None]
    script = "".join(f"# --- {page.name}, line {block.line}\n{block.code}\n" for block in blocks)
    (tmp_path / "blocks.py").write_text(script, encoding="utf-8")
    environment = {
        **os.environ,
        "MPLBACKEND": "Agg",
        "PYTHONWARNINGS": "error::DeprecationWarning:__main__",
    }
    result = subprocess.run(
        [sys.executable, "blocks.py"],
        cwd=tmp_path,
        env=environment,
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert result.returncode == 0, f"{page.name}:\n{result.stderr[-3000:]}"
    assert result.stdout.strip(), f"{page.name}: the examples printed nothing"


def test_most_blocks_really_run():
    blocks = [block for page in PAGES for block in python_blocks(page)]
    skipped = [block for block in blocks if block.skip is not None]
    assert len(blocks) >= 15
    assert len(skipped) <= MAX_SKIPPED_FRACTION * len(blocks), [
        f"{b.page.name}:{b.line} ({b.skip})" for b in skipped
    ]


def test_every_skip_marker_is_before_a_block():
    for page in PAGES:
        lines = page.read_text(encoding="utf-8").splitlines()
        for number, line in enumerate(lines[:-1], start=1):
            if SKIP.match(line):
                assert FENCE.match(lines[number]), f"{page.name}:{number}: a skip marker, no block"


IMAGE = re.compile(r"!\[[^\]]*\]\((?P<path>[^)\s]+\.png)\)")
COMMAND = re.compile(
    r"(docs/make_\w+\.py|python examples/\w+\.py|`hic (paper|run|stability|sweep|bench|plot)\b)"
)


@pytest.mark.parametrize("page", PAGES, ids=lambda page: page.name)
def test_every_figure_exists_and_its_page_names_the_command_that_makes_it(page):
    text = page.read_text(encoding="utf-8")
    figures = IMAGE.findall(text)
    for path in figures:
        assert (page.parent / path).is_file(), f"{page.name}: {path} is missing"
    if figures:
        assert COMMAND.search(text), f"{page.name} shows a figure but names no command making it"


def test_the_readme_is_a_front_page():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= README_MAX_LINES
    for target in re.findall(r"\]\((docs/[^)#\s]+)", readme):
        assert (ROOT / target).is_file(), target
    assert "<!-- build-time -->" in readme and "<!-- /build-time -->" in readme


def test_every_page_is_on_the_site():
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    children = {"friction_notes", "mujoco_notes"}  # in the toctree of mujoco-and-friction
    for page in DOCS.glob("*.md"):
        if page.stem != "index" and page.stem not in children:
            assert re.search(rf"^{re.escape(page.stem)}$", index, re.M), page.name
