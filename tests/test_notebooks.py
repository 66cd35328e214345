"""The notebooks run as tests: each executes from a clean kernel (its cells assert the claims they show), and its
committed outputs are the ones a fresh run prints (text outputs, without execution counts or timings).
Refresh them with ``python tools/notebooks.py``."""
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import notebooks as nbtools  # noqa: E402

SOURCES = nbtools.notebooks()


def test_every_source_has_a_committed_notebook():
    assert SOURCES
    for src in SOURCES:
        assert (nbtools.OUT / f"{src.stem}.ipynb").exists(), f"run python tools/notebooks.py for {src.stem}"


@pytest.mark.parametrize("src", SOURCES, ids=lambda p: p.stem)
def test_notebook_runs_and_its_committed_outputs_are_current(src):
    fresh = nbtools.execute(nbtools.build(src))  # a failing assert in a cell raises here
    committed = nbformat.read(nbtools.OUT / f"{src.stem}.ipynb", as_version=4)
    assert [c.source for c in committed.cells] == [c.source for c in fresh.cells], "sources changed: refresh"
    assert nbtools.text_outputs(committed) == nbtools.text_outputs(fresh)
