"""docs/tutorial.ipynb, executed in a real Jupyter kernel (nbclient, ipykernel) with
matplotlib's default backend, as a reader runs it: no cell errs or warns, and each tagged
cell shows what the text around it says it shows. The tutorial cannot rot: a change of the
package that breaks a cell, or changes what a cell shows, fails here."""

from __future__ import annotations

import base64
import math
import os
import re
from pathlib import Path

import nbformat  # in the test extra: a missing one is an error, not a skip
import pytest
from nbclient import NotebookClient

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.ipynb"
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory):
    nb = nbformat.read(TUTORIAL, as_version=4)
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    cwd = tmp_path_factory.mktemp("tutorial")
    client = NotebookClient(nb, kernel_name="python3", timeout=300,
                            resources={"metadata": {"path": str(cwd)}})
    client.execute(env=env)  # raises CellExecutionError on a cell that errs
    return nb, cwd


def tagged(nb, tag: str) -> list:
    return [c for c in nb.cells if tag in c.metadata.get("tags", [])]


def data(cell, kind: str) -> list:
    return [o.data[kind] for o in cell.outputs if kind in o.get("data", {})]


def test_no_cell_errs_or_warns(run) -> None:
    nb, _ = run
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.execution_count for c in code)
    bad = [(c.source[:40], o.get("name", o.output_type)) for c in code for o in c.outputs
           if o.output_type == "error" or (o.output_type == "stream" and o.name == "stderr")]
    assert bad == []


def test_the_first_run_switches_where_the_closed_form_says(run) -> None:
    nb, _ = run
    (summary,) = tagged(nb, "summary")
    (html,) = data(summary, "text/html")
    assert "RunResult" in html and "walk → trot" in html and "<svg" in html
    (check,) = tagged(nb, "check")
    text = "".join(o.text for o in check.outputs if o.output_type == "stream")
    m = re.search(r"walk -> trot at t = [\d.]+ s, ([\d.]+) m/s; closed form ([\d.]+) m/s", text)
    assert m, text
    # x_up v0 with x_up + 1/x_up = 2 ratio (ratio 1.2) and v0 = 1 m/s (eqs 1, 2).
    x_up = 1.2 + math.sqrt(1.2 ** 2 - 1.0)
    assert float(m.group(2)) == pytest.approx(x_up, abs=1e-4)
    assert float(m.group(1)) == pytest.approx(x_up, abs=5e-4)  # TESTING.md's bound


def test_the_animation_shows_as_a_player_and_saves_as_a_gif(run) -> None:
    nb, cwd = run
    (cell,) = tagged(nb, "animation")
    (html,) = data(cell, "text/html")
    # matplotlib's JavaScript player, the 31 frames of 1.5 ... 4.5 s at 10 per second
    # inline; no still picture of the figure beside it.
    assert "<script" in html and html.count("data:image/png;base64") == 31
    assert data(cell, "image/png") == []
    from PIL import Image

    with Image.open(cwd / "walk_to_trot.gif") as gif:
        assert gif.n_frames == 31
    (fall,) = tagged(nb, "fall")
    (html,) = data(fall, "text/html")
    assert "fell at t = 0.790 s: fall: the trunk reached the ground" in html


def test_the_plots_gait_map_and_cost_table_are_shown(run) -> None:
    nb, _ = run
    plots = tagged(nb, "plot")
    assert [re.findall(r"plot\.(\w+)\(", c.source) for c in plots] == [
        ["transition"], ["gait_map"], ["energy_speed"]]
    for c in plots:
        (png,) = data(c, "image/png")
        assert base64.b64decode(png).startswith(PNG) and len(png) > 5_000
    (table,) = tagged(nb, "map-table")
    (html,) = data(table, "text/html")
    assert html.split("<tbody>")[1].count("<tr") == 4  # two points x two rungs
    (cost,) = tagged(nb, "cost-table")
    (text,) = data(cost, "text/plain")
    # The least costly gait by eq (1) at each speed, as the text after the table says.
    least = [line.split()[-1] for line in text.splitlines() if re.match(r"^\d+\.0\s", line)]
    assert least[-5:] == ["walk", "trot", "trot", "gallop", "gallop"], text
