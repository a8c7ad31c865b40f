"""docs/notebooks/quickstart.ipynb runs in a real Jupyter kernel (nbclient, ipykernel) and
every plot function shows its figure there: each cell tagged `plot` has exactly one
image/png output (not none: the figure went through pyplot; not two: shown once), and no
cell errs. The kernel runs with matplotlib's default backend, as a user's does (the suite's
MPLBACKEND=Agg removed), so the figures are what the inline backend displays."""

from __future__ import annotations

import base64
import os
import re
import sys
from pathlib import Path

import nbformat  # in the test extra: a missing one is an error, not a skip
import pytest
from nbclient import NotebookClient

from quadgait import plot

NOTEBOOK = Path(__file__).resolve().parents[1] / "docs" / "notebooks" / "quickstart.ipynb"
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def executed(tmp_path_factory: pytest.TempPathFactory) -> nbformat.NotebookNode:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # Appended here, not in the notebook: which interpreter and backend the kernel ran.
    nb.cells.append(nbformat.v4.new_code_cell(
        "import sys, matplotlib; print(sys.prefix); print(matplotlib.get_backend())"))
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    cwd = tmp_path_factory.mktemp("notebook")
    client = NotebookClient(nb, kernel_name="python3", timeout=300,
                            resources={"metadata": {"path": str(cwd)}})
    client.execute(env=env)  # raises CellExecutionError on a cell that errs
    return nb


def test_the_notebook_runs_in_this_environment_s_kernel(executed) -> None:
    (out,) = [o for o in executed.cells[-1].outputs if o.output_type == "stream"]
    prefix, backend = out.text.split()
    assert Path(prefix).resolve() == Path(sys.prefix).resolve()
    assert "inline" in backend.lower(), backend
    errors = [o for c in executed.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert errors == []


def test_every_plot_function_shows_one_image(executed, tmp_path: Path) -> None:
    cells = [c for c in executed.cells if "plot" in c.metadata.get("tags", [])]
    called = set()
    for c in cells:
        images = [o for o in c.outputs if "image/png" in o.get("data", {})]
        assert len(images) == 1, (c.source, [o.output_type for o in c.outputs])
        png = base64.b64decode(images[0].data["image/png"])
        assert png.startswith(PNG) and len(png) > 5_000, c.source
        called |= set(re.findall(r"plot\.(\w+)\(", c.source))
    # animate shows a player (HTML), not a PNG: docs/tutorial.ipynb shows it
    # (tests/test_tutorial.py).
    functions = {n for n in plot.__all__ if callable(getattr(plot, n))} - {"animate"}
    assert called == functions, functions - called
    # The figure of the first plot cell, for a look (kept by pytest under its basetemp).
    first = base64.b64decode(
        next(o for o in cells[0].outputs if "image/png" in o.get("data", {})).data["image/png"])
    (tmp_path / "transition.png").write_bytes(first)
