"""Every ```python block of docs/api.md runs, as scikit-fem runs its examples.

The blocks run in the order of the page, in one empty folder (a later block may read the files an
earlier one wrote, as a reader following the page would), each in a fresh namespace: a block
carries its own imports. Each block is one test; selecting a later one runs the earlier ones
first. No block is timed here: a wall-clock budget depends on the machine's load (the page's
"seconds" are for a warm numba cache on an idle core; benchmarks/ measures speed).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "api.md"
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def python_blocks(text: str) -> list[tuple[int, str]]:
    """(first line number, code) of every ```python block of a Markdown text."""
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in FENCE.finditer(text)]


BLOCKS = python_blocks(PAGE.read_text(encoding="utf-8"))
_done: dict[int, BaseException | None] = {}


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("api_examples")


def _run_block(i: int, workdir: Path) -> None:
    """Run blocks 0..i once each (in order) in ``workdir``; raise block i's failure."""
    for j in range(i + 1):
        if j in _done:
            continue
        line, code = BLOCKS[j]
        here = os.getcwd()
        os.chdir(workdir)
        try:
            exec(compile(code, f"{PAGE}:{line}", "exec"), {"__name__": "__api_example__"})
            _done[j] = None
        except BaseException as err:  # noqa: BLE001 — recorded, re-raised below
            _done[j] = err
        finally:
            os.chdir(here)
    for j in range(i):
        if _done[j] is not None:
            pytest.fail(f"an earlier block of docs/api.md (block {j + 1}, line {BLOCKS[j][0]}) "
                        f"failed: {_done[j]!r}")
    if _done[i] is not None:
        raise _done[i]


def test_the_page_has_examples():
    assert len(BLOCKS) >= 8, "docs/api.md should carry its runnable examples"
    text = "\n".join(code for _, code in BLOCKS)
    for name in ("load_preset", "with_overrides", "spec_from_dict", "solve(",
                 "solve_dimensional", "regime_map", "simulate_to", "run(sp)",
                 "xr.open_dataset", "run_sweep"):
        assert name in text, f"docs/api.md has no example of {name}"


def test_the_extractor_finds_blocks_and_their_lines():
    text = "intro\n```python\nx = 1\n```\n\n```sh\nls\n```\n```python\ny = 2\nz = 3\n```\n"
    blocks = python_blocks(text)
    assert [c for _, c in blocks] == ["x = 1\n", "y = 2\nz = 3\n"]
    assert [n for n, _ in blocks] == [3, 10]


@pytest.mark.parametrize("i", range(len(BLOCKS)),
                         ids=[f"block{i + 1}-line{line}" for i, (line, _) in enumerate(BLOCKS)])
def test_api_example_runs(i, workdir):
    _run_block(i, workdir)
