"""Each plot function draws, on the Agg backend, without pyplot."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import matplotlib  # in the test extra: a missing one is an error, not a skip

matplotlib.use("Agg")

from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import quadgait as qg  # noqa: E402
from quadgait import plot  # noqa: E402


@pytest.fixture(scope="module")
def result():
    return qg.Simulator(gait="walk", speed=1.0).run(5.0, speed=qg.speed_step(1.0, 3.0, 2.0))


def saved(fig: Figure, path: Path) -> int:
    fig.savefig(path, dpi=60)
    return path.stat().st_size


def test_hip_angles(result, tmp_path: Path) -> None:
    ax = plot.hip_angles(result)
    assert isinstance(ax, Axes) and len(ax.lines) == 4
    x, y = ax.lines[0].get_data()
    assert len(x) == len(result) and abs(y).max() < 90
    assert saved(ax.figure, tmp_path / "h.png") > 1000
    ax2 = plot.hip_angles(result, legs=["LF", "RH"], degrees=False, bands=True)
    assert len(ax2.lines) == 2


def test_speed_with_gait_bands(result, tmp_path: Path) -> None:
    ax = plot.speed(result)
    labels = [p.get_label() for p in ax.patches]
    assert sorted(set(labels)) == ["trot", "walk"], labels
    # The measured speed, the command, and a marker at each switch (one here).
    assert len(result.switches) == 1
    assert len(ax.lines) == 2 + len(result.switches)
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), result.xdot)
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), result.speed_command)
    assert ax.lines[2].get_xdata()[0] == result.switches[0].time
    assert saved(ax.figure, tmp_path / "s.png") > 1000


def test_footfall(result, tmp_path: Path) -> None:
    ax = plot.footfall(result)
    assert len(ax.collections) == 4  # one broken bar series per leg
    assert [t.get_text() for t in ax.get_yticklabels()] == ["LF", "RF", "LH", "RH"]
    assert saved(ax.figure, tmp_path / "f.png") > 1000


def test_energy_curves(tmp_path: Path) -> None:
    ax = plot.energy_curves()
    gait_lines = [l for l in ax.lines if l.get_label().startswith(("walk", "trot", "gallop"))]
    assert len(gait_lines) == 3
    # The curves are eq (1): check one point against the closed form.
    m = qg.Model()
    x, y = gait_lines[1].get_data()
    rho = 1.0
    assert y[100] == pytest.approx(m.k1 * rho * x[100] + m.k2 / (rho * x[100]), rel=1e-12)
    assert saved(ax.figure, tmp_path / "e.png") > 1000
    plot.energy_curves(qg.Params(ratio=1.3), ax=ax)


def test_transition_figure_and_given_axes(result, tmp_path: Path) -> None:
    fig = plot.transition(result)
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    assert "walk → trot" in fig._suptitle.get_text()
    assert saved(fig, tmp_path / "t.png") > 1000
    f2 = Figure()
    ax = f2.add_subplot()
    assert plot.speed(result, ax=ax) is ax


def test_the_palettes_are_the_rust_ones(tmp_path: Path) -> None:
    # The extension's constants, and what the Rust plots of a sweep actually draw
    # (SweepResult.write draws gait_map.svg and energy_speed.svg in Rust).
    assert plot.GAIT_COLORS == qg._core.GAIT_COLORS
    assert plot._POINT_COLORS == qg._core.POINT_COLORS
    assert plot._LEG_COLORS == qg._core.LEG_COLORS
    assert plot._LEG_COLORS == ("#dc1e1e", "#285ac8", "#289628", "#963caa")
    # The paper's figures: walk blue, trot green, gallop red.
    assert plot.GAIT_COLORS[:3] == ("#1f64b4", "#1e9632", "#d22828")
    res = qg.sweep({"name": "palette", "grid": {"switching.ratio": [1.2, 1.3]},
                    "transition_map": {"v_min": 0.5, "v_max": 11.0, "ramp_time": 20.0,
                                       "hold": 2.0},
                    "cost_table": {"speeds": [1.0, 3.0, 9.0], "duration": 2.0,
                                   "measure": 1.0}},
                   jobs=1, progress=False)
    res.write(tmp_path)

    def strokes(name: str) -> set:
        svg = (tmp_path / name).read_text()
        return {c.lower() for c in re.findall(r'stroke="(#[0-9A-Fa-f]{6})"', svg)}

    assert set(plot.GAIT_COLORS[:3]) <= strokes("energy_speed.svg")
    assert set(plot._POINT_COLORS[:2]) <= strokes("gait_map.svg")
    assert plot._POINT_COLORS[2] not in strokes("gait_map.svg")  # two points
