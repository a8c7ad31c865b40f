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
    assert plot._SWITCH_COLOR == qg._core.SWITCH_COLOR

    def rgb(h: str) -> np.ndarray:
        return np.array([int(h[k:k + 2], 16) for k in (1, 3, 5)], dtype=float)

    # Legs and switches are drawn over the gait bands: no leg or switch in a colour of walk,
    # trot or gallop (at least 80 apart in RGB), the switches grey.
    for c in (*plot._LEG_COLORS, plot._SWITCH_COLOR):
        for g in plot.GAIT_COLORS[:3]:
            assert np.linalg.norm(rgb(c) - rgb(g)) >= 80, (c, g)
    assert len(set(qg._core.SWITCH_COLOR[1:].lower()[k:k + 2] for k in (0, 2, 4))) == 1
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


# -- plot.animate and RunResult's notebook view -------------------------------------------

FALL = qg.Params(k_y=500.0, b_y=70.0, enabled=False)  # as tests/test_animate.py's falls.toml


@pytest.fixture(scope="module")
def fallen():
    r = qg.Simulator(FALL, gait="gallop", speed=9.0).run(20.0)
    assert r.fell
    return r


def animation(result, **kwargs):
    """plot.animate, its first frame drawn as a player would (matplotlib warns when an
    animation that never drew is collected)."""
    anim = plot.animate(result, **kwargs)
    anim._init_draw()
    return anim


def drawn(anim, k: int) -> dict:
    """Frame k drawn; the side view's artists by their gid."""
    anim._draw_frame(k)
    side = anim.figure.axes[0]
    return {a.get_gid(): a for a in side.get_children() if a.get_gid()}


def test_animate_draws_each_frames_trace_row(result) -> None:
    from matplotlib.animation import FuncAnimation

    anim = animation(result, fps=10.0)
    assert isinstance(anim, FuncAnimation)
    times, rows = anim.frame_times, anim.frame_rows
    # One frame per 0.1 s of model time from the start to the end of the run, each the last
    # trace row at or before its time.
    np.testing.assert_allclose(np.diff(times), 0.1, rtol=0, atol=1e-12)
    assert times[0] == result.time[0] and times[-1] == result.time[-1] and len(times) == 51
    t = result.time
    assert np.all(t[rows] <= times + 1e-9)
    assert np.all((rows == len(t) - 1) | (t[np.minimum(rows + 1, len(t) - 1)] > times + 1e-9))
    touch = {i: [(e.time, e.foot_x) for e in result.events
                 if e.kind == "touch_down" and e.leg == i] for i in range(4)}
    offsets = result.params.body.hip_offset
    seen_stance = seen_swing = 0
    for k in range(0, len(times), 3):
        art = drawn(anim, k)
        j = rows[k]
        for i, name in enumerate(qg.LEG_NAMES):
            leg = art[f"leg-{name}"]
            (hx, fx), (hy, fy) = leg.get_data()
            # The hip on the trunk axis at its offset.
            assert hx == pytest.approx(result.x[j] + offsets[i] * np.sin(result.psi[j]), abs=1e-12)
            assert hy == pytest.approx(result.y[j] - offsets[i] * np.cos(result.psi[j]), abs=1e-12)
            assert np.hypot(fx - hx, fy - hy) == pytest.approx(result.length[j, i], rel=1e-12)
            arrow = art[f"force-{name}"]
            if result.contact[j, i]:
                seen_stance += 1
                # A stance foot stays where the core put it down, on the ground.
                down = [x for (te, x) in touch[i] if te <= t[j] + 1e-9]
                if down:
                    assert fx == pytest.approx(down[-1], abs=1e-9)
                assert fy == pytest.approx(0.0, abs=1e-9)
                assert leg.get_linewidth() > 3 and leg.get_markerfacecolor() != "white"
                # The ground reaction pushes up, FORCE_SCALE m per body weight.
                (ax0, ay0), (ax1, ay1) = arrow._posA_posB
                w = result.params.body.mass * result.params.body.gravity
                assert (ax0, ay0) == (pytest.approx(fx), pytest.approx(fy))
                fy_drawn = np.nan_to_num(result.force_y[j, i])  # none in the start row
                assert ay1 - ay0 == pytest.approx(plot.FORCE_SCALE * fy_drawn / w, abs=1e-12)
                assert ay1 > ay0 or not arrow.get_visible()
            else:
                seen_swing += 1
                assert leg.get_linewidth() < 2 and leg.get_markerfacecolor() == "white"
                assert not arrow.get_visible()
        title = anim.figure.axes[0].get_title(loc="left")
        assert f"t = {times[k]:7.2f} s" in title
        assert result.gait_names[result.gait[j]] in title
        assert f"speed {result.xdot[j]:5.2f} m/s" in title
        # The camera on the trunk, the footfall window around the time drawn.
        lo, hi = anim.figure.axes[0].get_xlim()
        assert lo < result.x[j] < hi
        flo, fhi = anim.figure.axes[1].get_xlim()
        assert flo <= times[k] <= fhi
        assert art["banner"].get_visible() is False
    assert seen_stance > 20 and seen_swing > 10


def test_animate_thins_a_long_run_and_refuses_bad_arguments(result) -> None:
    anim = animation(result, fps=50.0, max_frames=40)
    assert len(anim.frame_times) == 40
    assert anim.frame_times[-1] == result.time[-1]
    anim = animation(result, start=1.0, end=2.0, fps=10.0)
    np.testing.assert_allclose(anim.frame_times, np.linspace(1.0, 2.0, 11), atol=1e-12)
    for bad in ({"fps": 0.0}, {"speed": -1.0}, {"fps": float("nan")}, {"max_frames": 1},
                {"start": 4.0, "end": 3.0}):
        with pytest.raises(ValueError):
            plot.animate(result, **bad)


def test_a_fallen_run_animates_to_its_fall_and_says_so(fallen) -> None:
    anim = animation(fallen, fps=25.0)
    assert anim.frame_times[-1] == fallen.time[-1] == pytest.approx(fallen.summary["duration"])
    assert anim.frame_rows[-1] == len(fallen) - 1
    art = drawn(anim, len(anim.frame_times) - 1)
    assert art["banner"].get_visible()
    assert art["banner"].get_text() == (
        f"fell at t = {fallen.time[-1]:.3f} s: fall: the trunk reached the ground")
    assert not drawn(anim, 0)["banner"].get_visible()


def test_an_animation_saves_as_gif_and_mp4_where_ffmpeg_is(result, tmp_path: Path) -> None:
    from matplotlib import animation as mpl_animation
    from PIL import Image  # matplotlib's own dependency

    anim = animation(result, fps=5.0, end=2.0)
    assert len(anim.frame_times) == 11
    anim.save(tmp_path / "run.gif", writer="pillow")
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames == 11
        first = np.asarray(gif.convert("RGB"))
        gif.seek(10)
        last = np.asarray(gif.convert("RGB"))
    assert (first != last).any(), "the animal moved"
    if mpl_animation.writers.is_available("ffmpeg"):
        anim.save(tmp_path / "run.mp4", writer="ffmpeg")
        assert (tmp_path / "run.mp4").stat().st_size > 1000


def test_an_animation_shows_in_a_notebook_as_its_player(result) -> None:
    import matplotlib.pyplot as plt

    anim = animation(result, fps=4.0, end=1.0)
    fig = anim.figure
    html = anim._repr_html_()
    # matplotlib's JavaScript player with every frame inline, nothing fetched.
    assert "<script" in html and html.count("data:image/png;base64") == len(anim.frame_times)
    assert "src=\"http" not in html
    assert not plt.fignum_exists(fig.number), "closed: no still copy under the player"


def test_a_run_result_shows_its_numbers_in_a_notebook(result, fallen) -> None:
    html = result._repr_html_()
    (sw,) = result.summary["switches"]
    for text in (f"{len(result)}", "walk → trot", f"{sw['time']:.3f}", f"{sw['speed']:.3f}",
                 f"{sw['predicted_speed']:.3f}", f"{result.summary['mean_speed']:.3f} m/s",
                 "<svg", "</svg>", "</table>"):
        assert text in html, text
    # The strip's gait bands in the figures' palette, one per stretch of a gait.
    assert html.count("<rect") == 2
    assert plot.GAIT_COLORS[0] in html and plot.GAIT_COLORS[1] in html
    assert "fell" not in html
    html = fallen._repr_html_()
    assert f"fell at t = {fallen.time[-1]:.3f} s: fall: the trunk reached the ground" in html
    assert "no gait switch" in html


def test_a_long_run_is_thinned_to_max_frames() -> None:
    # 100 s traced every step: 100,001 rows, 2001 frames at 20 per second, thinned to the
    # 400 of max_frames over the same span; each still the row at or before its time.
    long = qg.Simulator(gait="trot", speed=3.0).run(100.0)
    assert len(long) == 100_001
    anim = animation(long)
    times, rows = anim.frame_times, anim.frame_rows
    assert len(times) == 400 and times[0] == 0.0 and times[-1] == long.time[-1]
    np.testing.assert_allclose(np.diff(times), 100.0 / 399, rtol=1e-9)
    assert np.all(np.diff(rows) > 0) and rows[-1] == len(long) - 1
    assert np.all(long.time[rows] <= times + 1e-9) and np.all(long.time[rows] > times - 1e-3)


# -- one standard: legends off the data, titles inside the figure ---------------------------


def legend_covers(ax) -> int:
    """Data points of ax's lines (display coordinates) inside its legend's box."""
    fig = ax.figure
    fig.canvas.draw()
    leg = ax.get_legend()
    assert leg is not None
    box = leg.get_window_extent()
    page = fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 + 0.5 and page.y0 <= box.y0 \
        and box.y1 <= page.y1 + 0.5, ("the legend leaves the figure", box, page)
    n = 0
    for line in ax.lines:
        xy = np.column_stack(line.get_data()).astype(float)
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if len(xy) == 0:
            continue
        d = line.get_transform().transform(xy)
        n += int(np.sum((d[:, 0] >= box.x0) & (d[:, 0] <= box.x1)
                        & (d[:, 1] >= box.y0) & (d[:, 1] <= box.y1)))
    return n


def test_no_legend_covers_data_and_no_title_is_cut(result) -> None:
    ramp = qg.run_scenario("default-ramp")
    axes = [plot.hip_angles(result), plot.speed(result), plot.energy_curves(),
            plot.hip_angles(ramp), plot.speed(ramp)]
    for ax in axes:
        assert legend_covers(ax) == 0, ax.get_ylabel()
    # The ramp's four switches in the title of its transition figure: inside the figure.
    fig = plot.transition(ramp)
    fig.canvas.draw()
    title = fig._suptitle
    assert title.get_text().count("→") == 4
    box, page = title.get_window_extent(), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and box.y1 <= page.y1, (box, page)
    for ax in fig.axes[:2]:
        assert legend_covers(ax) == 0


@pytest.fixture(scope="module")
def mass_grid():
    return qg.sweep({"name": "mass", "grid": {"switching.ratio": [1.2, 1.5],
                                             "body.mass": [400.0, 500.0]},
                     "transition_map": {"v_min": 0.5, "v_max": 11.0, "ramp_time": 20.0,
                                        "hold": 2.0},
                     "cost_table": {"speeds": [1.0, 3.0, 9.0], "duration": 2.0,
                                    "measure": 1.0}},
                    jobs=1, progress=False)


def test_a_gait_map_draws_coinciding_points_once_named_by_their_values(mass_grid) -> None:
    # The mass does not move the switches (checked on the table: under 1e-3 m/s apart at
    # one ratio), so four points are two lines, each named by both masses.
    tm = mass_grid.transition_map
    up = np.asarray(tm["up_speed"]).reshape(4, 2)
    ratio = [p["switching.ratio"] for p in mass_grid.points]
    for a in range(4):
        for b in range(a + 1, 4):
            assert (ratio[a] == ratio[b]) == bool(np.all(np.abs(up[a] - up[b]) < 1e-3))
    ax = plot.gait_map(mass_grid)
    labels = [ln.get_label().replace("\n", " ") for ln in ax.lines
              if not ln.get_label().startswith("_")]
    assert labels[:2] == [
        "switching.ratio = 1.2; body.mass = 400, 500 (2 points, same curves)",
        "switching.ratio = 1.5; body.mass = 400, 500 (2 points, same curves)",
    ] or labels[:2] == [
        "body.mass = 400, 500; switching.ratio = 1.2 (2 points, same curves)",
        "body.mass = 400, 500; switching.ratio = 1.5 (2 points, same curves)",
    ], labels
    assert "predicted up-switch, x_up v0" in labels
    assert not any("400.0" in lab for lab in labels)
    assert legend_covers(ax) == 0
    assert legend_covers(plot.energy_speed(mass_grid)) == 0
