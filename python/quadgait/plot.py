"""The paper's figures from Python, with matplotlib (``pip install quadgait[plot]``).

Every function draws on ``ax`` when given, else on a new figure made through pyplot
(``plt.subplots``), and returns the Axes (``transition`` returns its Figure; its
``.figure`` for the others). A pyplot figure is what a notebook shows: the inline backend
displays the figures a cell opened when the cell ends (end the line with ``;`` to hide the
Axes' text repr), and ``plt.show()`` shows them in a script. pyplot keeps every figure it
made open until it is closed: in a loop, ``plt.close(ax.figure)`` after saving (or pass
``ax=`` of a figure you made). Without a display, matplotlib falls back to Agg by itself.
matplotlib is imported when a function is called, so ``import quadgait`` and
``import quadgait.plot`` work without it.

- ``hip_angles(result)``: the four leg (hip) angles theta over time (Figs. 9-13).
- ``speed(result)``: measured and commanded speed with the gaits as coloured bands.
- ``footfall(result)``: stance phases per leg (footfall / gait diagram).
- ``energy_curves(params)``: eq (1) against speed for every gait, with E_sw, the v0 of
  each gait and the predicted switch speeds (Fig. 3).
- ``transition(result)``: speed above hip angles, the layout of Figs. 10-13.
- ``gait_map(sweep_result)``: gait against speed, the ramp up and the ramp down of every
  grid point (a ``quadgait.sweep`` transition map).
- ``energy_speed(sweep_result)``: energy per distance against speed per gait, measured
  (markers) beside eq (1) (lines), for one grid point of a cost table.
- ``animate(result)``: a matplotlib animation of the run, the side view of
  ``quadgait animate``'s page above a scrolling footfall diagram; shown inline in a
  notebook, ``.save("run.gif")`` through pillow (``.mp4`` where ffmpeg exists).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional, Sequence, Tuple, Union, cast

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import LEG_NAMES, Model, Params

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.animation import FuncAnimation
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ._run import RunResult
    from ._sweep import SweepResult

__all__ = ["hip_angles", "speed", "footfall", "energy_curves", "transition", "gait_bands",
           "gait_map", "energy_speed", "animate", "GAIT_COLORS"]

GAIT_COLORS: Tuple[str, ...] = tuple(_core.GAIT_COLORS)
"""Colours by ladder index, cycling (walk blue, trot green, gallop red, ...): the palette
of the Rust figures and sweep plots, read from the extension."""

# Left legs solid, right legs dashed; the colours are the Rust figures' (from the extension).
_LEG_STYLES = ("-", "--", "-", "--")
_LEG_COLORS: Tuple[str, ...] = tuple(_core.LEG_COLORS)
# The gait switches: the Rust figures' neutral grey (from the extension).
_SWITCH_COLOR: str = _core.SWITCH_COLOR


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError(
            "quadgait.plot needs matplotlib: pip install 'quadgait[plot]'"
        ) from e
    return plt


def _axes(ax: Optional["Axes"], figsize: Tuple[float, float] = (8.0, 3.5)) -> "Axes":
    if ax is not None:
        return ax
    # Through pyplot, so that a notebook's inline backend (and plt.show) sees the figure.
    _, axes = _pyplot().subplots(figsize=figsize, layout="constrained")
    return cast("Axes", axes)


def _legend_beside(ax: "Axes", **kwargs: Any) -> None:
    """The legend to the right of the Axes, outside it: never over the data (constrained
    layout makes room for it)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              fontsize="small", **kwargs)


def _gait_runs(gait: npt.NDArray[Any]) -> list[tuple[int, int, int]]:
    """(start index, end index exclusive, gait) of each run of equal gait values."""
    if len(gait) == 0:
        return []
    change = np.flatnonzero(np.diff(gait)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(gait)]])
    return [(int(s), int(e), int(gait[s])) for s, e in zip(starts, ends)]


def gait_bands(ax: "Axes", result: "RunResult", alpha: float = 0.15, labels: bool = True) -> None:
    """Shades the time axis of ``ax`` by the gait in force, one colour per gait."""
    t = result.time
    if len(t) == 0:
        return
    names = result.gait_names
    dt = float(result.params.dt)
    seen = set()
    for s, e, g in _gait_runs(result.gait):
        t0 = t[s] - dt if s == 0 else t[s - 1]
        t1 = t[e - 1]
        label = None
        if labels and g not in seen:
            label = names[g] if g < len(names) else f"gait {g}"
            seen.add(g)
        ax.axvspan(t0, t1, color=GAIT_COLORS[g % len(GAIT_COLORS)], alpha=alpha, lw=0,
                   label=label)


def hip_angles(
    result: "RunResult",
    ax: Optional["Axes"] = None,
    legs: Sequence[Union[int, str]] = (0, 1, 2, 3),
    degrees: bool = True,
    bands: bool = False,
) -> "Axes":
    """Leg (hip) angles theta of the chosen legs over time (0..3 or "LF", "RF", "LH",
    "RH"), in degrees (or rad), positive with the foot behind the hip."""
    ax = _axes(ax)
    th = np.degrees(result.theta) if degrees else result.theta
    for leg in legs:
        i = LEG_NAMES.index(leg) if isinstance(leg, str) else int(leg)
        ax.plot(result.time, th[:, i], _LEG_STYLES[i], color=_LEG_COLORS[i], lw=1.0,
                label=LEG_NAMES[i])
    if bands:
        gait_bands(ax, result, labels=False)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("hip angle θ [deg]" if degrees else "hip angle θ [rad]")
    _legend_beside(ax)
    return ax


def speed(result: "RunResult", ax: Optional["Axes"] = None, bands: bool = True) -> "Axes":
    """Measured forward speed and the speed command over time, with the gait in force
    as coloured bands."""
    ax = _axes(ax)
    if bands:
        gait_bands(ax, result)
    ax.plot(result.time, result.xdot, color="k", lw=1.0, label="measured Ẋ")
    ax.plot(result.time, result.speed_command, color="0.4", lw=1.0, ls=":",
            label="command")
    for e in result.switches:
        ax.axvline(e.time, color=_SWITCH_COLOR, lw=1.0, ls="--")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("speed [m/s]")
    _legend_beside(ax)
    return ax


def footfall(result: "RunResult", ax: Optional["Axes"] = None, bands: bool = False) -> "Axes":
    """Footfall diagram: a bar per leg over the time its foot is on the ground."""
    ax = _axes(ax, (8.0, 2.2))
    t = result.time
    if len(t) > 0:
        dt = float(np.median(np.diff(t))) if len(t) > 1 else float(result.params.dt)
        for i in range(4):
            c = result.contact[:, i].astype(np.int8)
            # Rising and falling edges of the contact flag: [start, end) row ranges.
            idx = np.flatnonzero(np.diff(np.concatenate([[0], c, [0]])))
            runs = [(t[s] - dt, t[e - 1] - t[s] + dt) for s, e in zip(idx[::2], idx[1::2])]
            ax.broken_barh(runs, (3 - i - 0.4, 0.8), facecolors="k")
        if bands:
            gait_bands(ax, result, labels=False)
    ax.set_yticks([3, 2, 1, 0], list(LEG_NAMES))
    ax.set_ylim(-0.6, 3.6)
    ax.set_xlabel("time [s]")
    ax.set_title("stance phases", fontsize="small")
    return ax


def energy_curves(
    params: Union[Params, Model, None] = None,
    ax: Optional["Axes"] = None,
    v: Optional[npt.NDArray[np.float64]] = None,
    switch_speeds: bool = True,
) -> "Axes":
    """Eq (1), energy per unit distance E(v, beta) = K1 rho v + K2 / (rho v), against speed
    for every gait of the ladder, with the threshold E_sw, each gait's v0 and (dashed)
    the predicted switch speeds: the paper's Fig. 3."""
    model = params if isinstance(params, Model) else Model(params)
    ax = _axes(ax, (7.0, 4.0))
    if v is None:
        top = max(model.optimal_speeds) * 2.5
        v = np.linspace(top / 400.0, top, 800)
    v = np.asarray(v, dtype=float)
    e_sw = model.switch_energy
    for i, (name, beta) in enumerate(zip(model.gait_names, model.betas)):
        color = GAIT_COLORS[i % len(GAIT_COLORS)]
        ax.plot(v, model.energy(v, beta), color=color, lw=1.5, label=f"{name} (β = {beta:g})")
        v0 = model.optimal_speeds[i]
        ax.plot([v0], [model.min_energy], "o", color=color, ms=4)
    ax.axhline(e_sw, color="k", lw=0.8, ls=":", label="E_sw")
    if switch_speeds:
        for i, (up, down) in enumerate(model.predicted_switch_speeds):
            color = GAIT_COLORS[i % len(GAIT_COLORS)]
            for s in (up, down):
                if s is not None:
                    ax.axvline(s, color=color, lw=0.6, ls="--")
    ax.set_ylim(0.0, 3.0 * model.min_energy)
    ax.set_xlim(0.0, float(v.max()))
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("energy per distance E [J/m]")
    _legend_beside(ax)
    return ax


def transition(result: "RunResult", fig: Optional["Figure"] = None,
               title: Optional[str] = None) -> "Figure":
    """Speed (with gait bands) above the four hip angles and the footfall diagram: the
    layout of the paper's Figs. 10-13."""
    if fig is None:
        fig = _pyplot().figure(figsize=(8.0, 7.0), layout="constrained")
    a, b, c = fig.subplots(3, 1, sharex=True, height_ratios=[2, 2, 1])
    speed(result, a)
    hip_angles(result, b)
    footfall(result, c)
    a.set_xlabel("")
    b.set_xlabel("")
    if title is None and result.switches:
        sw = result.switches
        title = ", ".join(
            f"{e.from_name} → {e.to_name} at {e.time:.3f} s, {e.speed:.3f} m/s" for e in sw
        )
    if title:
        # Wrapped to the figure's width (about 10 characters an inch at this size): a
        # ramp's four switches on one line ran off both edges.
        import textwrap

        width = max(30, int(fig.get_figwidth() * 10))
        fig.suptitle(textwrap.fill(title, width), fontsize="medium")
    return fig


_POINT_COLORS: Tuple[str, ...] = tuple(_core.POINT_COLORS)
"""Colours of a gait map's grid points, cycling: those of the Rust gait_map.svg."""

_INVALID_COLOR: str = _core.INVALID_COLOR
"""Colour of what lies outside the model's validity in a sweep's plots (Rust's too)."""


def _value_text(v: Any) -> str:
    """A grid value as a reader writes it: 400, 1.2 (not 400.0), a string as it is."""
    if isinstance(v, float):
        return f"{v:g}" if float(f"{v:g}") == v else repr(v)
    return str(v)


def _point_label(result: "SweepResult", point: int) -> str:
    vals = result.points[point]
    return ", ".join(f"{k} = {_value_text(v)}" for k, v in vals.items()) if vals else "base"


SAME_CURVE = 0.005
"""Two grid points' gait maps are drawn as one when their switch speeds differ by at most
this, m/s (as in the Rust gait_map.svg)."""


def _group_label(result: "SweepResult", group: Sequence[int]) -> str:
    """The points of one drawn line: each key with its values when the points are every
    combination of them, else the points one after the other."""
    if len(group) == 1:
        return _point_label(result, group[0])
    keys = list(result.points[group[0]].keys())
    per_key: List[List[str]] = [[] for _ in keys]
    for p in group:
        for j, k in enumerate(keys):
            t = _value_text(result.points[p][k])
            if t not in per_key[j]:
                per_key[j].append(t)
    if int(np.prod([len(v) for v in per_key])) == len(group):
        return "; ".join(f"{k} = {', '.join(v)}" for k, v in zip(keys, per_key))
    return " | ".join(_point_label(result, p) for p in group)


def _branches(up: Sequence[float], down: Sequence[float], lower: Sequence[int],
              v_min: float, v_max: float) -> Tuple[Tuple[List[float], List[int]], Tuple[List[float], List[int]]]:
    """Step lines (speeds, gait indices) of the ramp up (from v_min in the slowest gait) and
    the ramp down (from v_max in the gait the ramp up reached), from the switch speeds of
    each rung; a rung without a switch ends the branch."""
    order = sorted(range(len(lower)), key=lambda k: lower[k])
    ux, uy = [v_min], [0]
    for k in order:
        if not np.isfinite(up[k]):
            break
        ux += [up[k], up[k]]
        uy += [lower[k], lower[k] + 1]
    ux.append(v_max)
    uy.append(uy[-1])
    top = uy[-1]
    dx, dy = [v_max], [top]
    for k in reversed(order):
        if lower[k] + 1 > top:
            continue
        if not np.isfinite(down[k]):
            break
        dx += [down[k], down[k]]
        dy += [lower[k] + 1, lower[k]]
    dx.append(v_min)
    dy.append(dy[-1])
    return (ux, uy), (dx, dy)


def gait_map(result: "SweepResult", ax: Optional["Axes"] = None, predicted: bool = True,
             points: Optional[Sequence[int]] = None) -> "Axes":
    """The gait map of a sweep's transition map: gait (y, by ladder index) against
    measured speed, the ramp up (solid) and the ramp down (dashed) of every grid point (or
    of ``points``), one colour per point, up drawn slightly above down. With
    ``predicted``, docs/MODEL.md section 8's switch speeds are marked (``x`` up, ``+`` down)."""
    tm = result.transition_map
    if tm is None:
        raise ValueError("gait_map needs a sweep with a [transition_map]")
    ax = _axes(ax, (9.0, 4.0))
    names = result.gait_names
    index = {n: i for i, n in enumerate(names)}
    defn = result.definition["transition_map"]
    v_min, v_max = float(defn["v_min"]), float(defn["v_max"])
    pts = np.asarray(tm["point"])
    chosen = [p for p in (range(len(result.points)) if points is None else points)
              if np.any(pts == p)]
    valid_col = np.asarray(tm["valid"])

    def speeds(p: int) -> npt.NDArray[np.float64]:
        rows = np.flatnonzero(pts == p)
        # Typed through the variable: numpy 1.x's stubs make concatenate's result Any.
        out: npt.NDArray[np.float64] = np.concatenate(
            [np.asarray(tm["up_speed"])[rows], np.asarray(tm["down_speed"])[rows]]
        ).astype(float)
        return out

    # Points whose curves coincide (switch speeds within SAME_CURVE, both valid or both
    # not) are one line, named together: a grid over a parameter that does not move the
    # switches (the mass) would otherwise hide lines under each other.
    groups: List[List[int]] = []
    for p in chosen:
        for g in groups:
            a, b = speeds(g[0]), speeds(p)
            same = (a.shape == b.shape and bool(valid_col[pts == g[0]][0]) ==
                    bool(valid_col[pts == p][0]) and bool(np.all(
                        (np.isnan(a) & np.isnan(b)) | (np.abs(a - b) <= SAME_CURVE))))
            if same:
                g.append(p)
                break
        else:
            groups.append([p])
    for j, group in enumerate(groups):
        p = group[0]
        rows = np.flatnonzero(pts == p)
        lower = [index[tm["lower"][k]] for k in rows]
        (ux, uy), (dx, dy) = _branches(tm["up_speed"][rows], tm["down_speed"][rows], lower,
                                       v_min, v_max)
        color = _POINT_COLORS[j % len(_POINT_COLORS)]
        label = _group_label(result, group)
        if len(group) > 1:
            label += f" ({len(group)} points, same curves)"
        valid = bool(valid_col[rows[0]])
        if not valid:
            # Outside the model's validity (halted, or more friction than the threshold):
            # grey, with the reason, as in the Rust gait_map.svg.
            color = _INVALID_COLOR
            halted = tm["halted"][rows[0]]
            why = halted if halted else (
                f"friction {float(np.asarray(tm['peak_friction'])[rows[0]]):.2f} > "
                f"{result.sweep.friction_threshold:g}")
            label = f"{label} (invalid: {why})"
        # Wrapped: a legend beside the chart must fit the figure's width.
        import textwrap

        label = textwrap.fill(label, 36)
        ax.plot(ux, np.asarray(uy) + 0.04, "-", color=color, lw=1.6, label=label)
        ax.plot(dx, np.asarray(dy) - 0.04, "--", color=color, lw=1.6)
        if predicted:
            ax.plot(tm["predicted_up"][rows], np.asarray(lower) + 0.5, "x", color=color, ms=6)
            ax.plot(tm["predicted_down"][rows], np.asarray(lower) + 0.5, "+", color=color,
                    ms=7)
    if predicted:
        ax.plot([], [], "x", color="k", ms=6, label="predicted up-switch, x_up v0")
        ax.plot([], [], "+", color="k", ms=7, label="predicted down-switch, v0 / x_up")
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.5, len(names) - 0.5)
    ax.set_xlim(v_min, v_max)
    ax.set_xlabel("measured speed [m/s]")
    ax.set_ylabel("gait")
    ax.set_title("gait map: ramp up (solid), ramp down (dashed)", fontsize="small")
    _legend_beside(ax)
    return ax


def energy_speed(result: "SweepResult", ax: Optional["Axes"] = None, point: int = 0,
                 model_curves: bool = True) -> "Axes":
    """Energy per distance against speed for each gait of a sweep's cost table at grid
    point ``point``: measured muscle plus basal energy (``measured_per_m``, markers, at
    the measured mean speed) beside eq (1) of the point's parameters (lines; with
    ``model_curves=False``, eq (1) only at the runs' mean speeds), the threshold E_sw
    dotted. Filled markers are valid rows; hollow ones needed more friction than the
    sweep's ``friction_threshold`` (outside the model's validity); runs that fell or
    slipped are marked with ``x`` on the speed axis."""
    ct = result.cost_table
    if ct is None:
        raise ValueError("energy_speed needs a sweep with a [cost_table]")
    pts = np.asarray(ct["point"])
    rows = np.flatnonzero(pts == point)
    if len(rows) == 0:
        raise ValueError(f"the cost table has no grid point {point}")
    ax = _axes(ax, (7.0, 4.0))
    model = Model(result.sweep.point_params(point))
    gait = [ct["gait"][k] for k in rows]
    beta = np.asarray(ct["beta"])[rows]
    vm = np.asarray(ct["mean_speed"])[rows]
    vc = np.asarray(ct["speed_command"])[rows]
    measured = np.asarray(ct["measured_per_m"])[rows]
    eq1 = np.asarray(ct["model_energy"])[rows]
    fell = np.asarray(ct["fell"])[rows] | np.asarray(ct["slipped"])[rows]
    valid = np.asarray(ct["valid"])[rows]
    top = float(np.nanmax(vc)) * 1.05
    e_cap = 4.0 * model.min_energy
    names = result.gait_names
    for name in [n for n in names if n in gait]:
        i = names.index(name)
        color = GAIT_COLORS[i % len(GAIT_COLORS)]
        sel = np.array([g == name for g in gait])
        b = float(beta[sel][0])
        if model_curves:
            v = np.linspace(top / 300.0, top, 300)
            e = np.asarray(model.energy(v, b))
            e = np.where(e <= e_cap * 1.1, e, np.nan)
            ax.plot(v, e, "-", color=color, lw=1.4, label=f"{name} eq (1) (β = {b:g})")
        else:
            ok = sel & ~fell
            ax.plot(vm[ok], eq1[ok], "-", color=color, lw=1.4, label=f"{name} eq (1)")
        ok = sel & valid
        ax.plot(vm[ok], measured[ok], "o", color=color, ms=5, label=f"{name} measured")
        beyond = sel & ~fell & ~valid
        if np.any(beyond):
            ax.plot(vm[beyond], measured[beyond], "o", mfc="none", color=color, ms=5,
                    label=f"{name} invalid (friction > {result.sweep.friction_threshold:g})")
        if np.any(sel & fell):
            ax.plot(vc[sel & fell], np.zeros(int(np.sum(sel & fell))), "x", color=color,
                    ms=7, clip_on=False)
    ax.axhline(model.switch_energy, color="k", lw=0.8, ls=":", label="E_sw")
    ax.set_xlim(0.0, top)
    ax.set_ylim(0.0, e_cap * 1.1)
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("energy per distance [J/m]")
    ax.set_title(f"measured (markers) and eq (1) (lines): {_point_label(result, point)}",
                 fontsize="small")
    _legend_beside(ax)
    return ax


# -- animation ------------------------------------------------------------------------

FORCE_SCALE = 0.5
"""Length of the arrow of a ground-reaction force of one body weight, m of the side view
(the value of ``quadgait animate``'s page)."""

OVERHANG = 0.2
"""How far the drawn trunk reaches beyond the hindmost and foremost hips, m (as the page)."""


def _side_view(result: "RunResult", rows: Optional[npt.NDArray[np.int64]] = None
              ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                         npt.NDArray[np.float64]]:
    """Hips, feet and trunk ends of trace rows ``rows`` (all by default), in m, in the
    convention of docs/MODEL.md section 1 (X forward, Y up, the ground at Y = 0; psi from
    the downward vertical, pi/2 level; theta positive with the foot behind the hip):
    hip ``H_i = (X + l_i sin psi, Y - l_i cos psi)``, foot ``H_i + r_i (-sin theta_i,
    -cos theta_i)``, the ends on the trunk axis ``OVERHANG`` m beyond the outer hips.
    Returns ``(hips, feet, ends)`` of shapes (n, 4, 2), (n, 4, 2) and (n, 2, 2): the
    points the Rust ``figures::geometry`` computes for ``quadgait animate``."""
    idx = np.arange(len(result)) if rows is None else np.asarray(rows)
    x, y, psi = result.x[idx], result.y[idx], result.psi[idx]
    theta, r = result.theta[idx], result.length[idx]
    offsets = np.asarray(result.params.body.hip_offset, dtype=float)
    s, c = np.sin(psi)[:, None], np.cos(psi)[:, None]
    hips = np.stack([x[:, None] + offsets * s, y[:, None] - offsets * c], axis=-1)
    feet = np.stack([hips[..., 0] - r * np.sin(theta), hips[..., 1] - r * np.cos(theta)],
                    axis=-1)
    reach = np.array([min(0.0, offsets.min()) - OVERHANG, max(0.0, offsets.max()) + OVERHANG])
    ends = np.stack([x[:, None] + reach * s, y[:, None] - reach * c], axis=-1)
    return hips, feet, ends


def _frame_rows(time: npt.NDArray[np.float64], t0: float, t1: float, step: float
                ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Frame times t0, t0 + step, ... up to t1 (t1 itself the last), and for each the last
    trace row at or before it."""
    n = int(np.floor((t1 - t0) / step + 1e-9)) + 1
    times = np.asarray(t0 + step * np.arange(n), dtype=np.float64)
    if times[-1] < t1 - 1e-9:
        times = np.asarray(np.append(times, t1), dtype=np.float64)
    rows = np.searchsorted(time, times + 1e-9, side="right") - 1
    return times, np.clip(rows, 0, len(time) - 1).astype(np.int64)


_ANIMATION_CLASS: Any = None


def _animation_class() -> Any:
    """FuncAnimation with a notebook representation: shown inline as matplotlib's
    JavaScript player (``to_jshtml``) whatever ``rcParams["animation.html"]`` says, unless
    it names a format (``"html5"``: a video through ffmpeg); the figure is closed once
    shown, so the inline backend does not add its first frame as a still picture."""
    global _ANIMATION_CLASS
    if _ANIMATION_CLASS is None:
        import matplotlib as mpl
        from matplotlib.animation import FuncAnimation as _FA

        class RunAnimation(_FA):  # type: ignore[misc, unused-ignore]
            figure: "Figure"
            frame_times: npt.NDArray[np.float64]
            frame_rows: npt.NDArray[np.int64]

            def _repr_html_(self) -> str:
                fmt = mpl.rcParams["animation.html"]
                html = self.to_html5_video() if fmt == "html5" else self.to_jshtml()
                _pyplot().close(self.figure)
                return str(html)

        _ANIMATION_CLASS = RunAnimation
    return _ANIMATION_CLASS


def animate(
    result: "RunResult",
    fps: float = 20.0,
    speed: float = 1.0,
    start: Optional[float] = None,
    end: Optional[float] = None,
    max_frames: int = 400,
    window: float = 3.0,
    figsize: Tuple[float, float] = (8.0, 5.0),
    dpi: float = 72.0,
) -> "FuncAnimation":
    """A matplotlib animation of ``result``: the side view of ``quadgait animate``'s page
    (the trunk, the legs from the hips to the feet, stance legs thick with a filled foot,
    swing legs thin with an open one, left legs solid and right legs dashed in the leg
    colours; the ground-reaction force on each foot as an arrow ``FORCE_SCALE`` m long per
    body weight; the ground with a mark every metre; the camera on the trunk) above a
    footfall diagram scrolling in step (``window`` s wide, a line at the time drawn), with
    the time, gait and speed as text. A run that fell plays to its fall and says so.

    One frame every ``speed / fps`` s of model time from ``start`` (the first row) to
    ``end`` (the last), each the last trace row at or before its time (trace a run with
    ``every`` at most ``1 / fps`` s of steps for every frame to be a new row); more than
    ``max_frames`` frames are thinned to ``max_frames`` over the same span, which then
    plays faster. ``.frame_times`` and ``.frame_rows`` say what each frame draws, ``.figure``
    is the Figure it draws on.

    Returns a ``FuncAnimation`` (interval ``1000 / fps`` ms): a notebook shows it inline
    (matplotlib's JavaScript player, or a video with ``rcParams["animation.html"] =
    "html5"``); ``anim.save("run.gif", writer="pillow")`` writes a GIF, ``.mp4`` needs
    ffmpeg. Keep a reference to it while a window shows it (``plt.show()``)."""
    if len(result) == 0:
        raise ValueError("animate needs a result with at least one trace row")
    if not (fps > 0 and np.isfinite(fps)) or not (speed > 0 and np.isfinite(speed)):
        raise ValueError(f"fps and speed must be positive, got fps={fps}, speed={speed}")
    if max_frames < 2:
        raise ValueError(f"max_frames must be at least 2, got {max_frames}")
    plt = _pyplot()
    from matplotlib.patches import FancyArrowPatch
    from matplotlib.ticker import MultipleLocator

    time = result.time
    t0 = float(time[0]) if start is None else max(float(start), float(time[0]))
    t1 = float(time[-1]) if end is None else min(float(end), float(time[-1]))
    if not t1 >= t0:
        raise ValueError(f"start {t0} s lies after end {t1} s")
    step = speed / fps
    if (t1 - t0) / step + 1 > max_frames:
        step = (t1 - t0) / (max_frames - 1)
    times, rows = _frame_rows(time, t0, t1, step)
    hips, feet, ends = _side_view(result, rows)
    weight = float(result.params.body.mass) * float(result.params.body.gravity)
    force = np.stack([result.force_x[rows], result.force_y[rows]], axis=-1) / weight
    force = np.where(np.isfinite(force), force, 0.0)
    contact = result.contact[rows]
    names = result.gait_names
    gaits = result.gait[rows]
    xdot = result.xdot[rows]
    command = result.speed_command[rows]
    h = result.summary.get("halted")
    fall_text = None
    if h is not None:
        fall_text = (f"{'fell' if h.get('fall') else 'halted'} at t = {float(time[-1]):.3f} s"
                     f": {h.get('reason')}")

    fig = plt.figure(figsize=figsize, dpi=dpi, layout="constrained")
    side, foot_ax = fig.subplots(2, 1, height_ratios=[3, 1])
    top = max(float(np.nanmax(hips[..., 1])), float(np.nanmax(ends[..., 1]))) + 0.4
    half = max(2.0, 0.5 * (top + 0.3) * figsize[0] / (figsize[1] * 0.75))
    side.set_ylim(-0.3, top)
    side.set_aspect("equal", adjustable="box")
    side.xaxis.set_major_locator(MultipleLocator(1.0))
    side.set_xlabel("X [m], a mark every metre; left legs solid, right legs dashed, "
                    "thick in stance")
    side.set_yticks([])
    for spine in ("left", "right", "top"):
        side.spines[spine].set_visible(False)
    x_all = result.x[rows]
    lo, hi = float(np.nanmin(x_all)) - half - 1.0, float(np.nanmax(x_all)) + half + 1.0
    side.axhspan(-0.3, 0.0, color="0.85", lw=0)
    side.plot([lo, hi], [0.0, 0.0], color="0.3", lw=1.2)
    marks = np.arange(np.floor(lo), np.ceil(hi) + 1.0)
    side.vlines(marks, -0.12, 0.0, color="0.3", lw=1.0)
    trunk, = side.plot([], [], color="0.15", lw=7, solid_capstyle="round", zorder=3,
                     gid="trunk")
    legs = []
    for i in range(4):
        # Right legs dashed (the far side): under the trunk; left legs over it.
        leg, = side.plot([], [], _LEG_STYLES[i], color=_LEG_COLORS[i], marker="o",
                         markevery=[1], zorder=2 if i % 2 else 4, gid=f"leg-{LEG_NAMES[i]}")
        legs.append(leg)
    arrows = []
    for i in range(4):
        a = FancyArrowPatch((0, 0), (0, 0), arrowstyle="-|>", mutation_scale=12,
                            color="0.25", lw=1.5, zorder=5, gid=f"force-{LEG_NAMES[i]}")
        side.add_patch(a)
        arrows.append(a)
    label = side.set_title(" ", loc="left", family="monospace", fontsize="medium")
    banner = side.text(0.5, 0.5, "", transform=side.transAxes, ha="center", va="center",
                       color="#b00000", fontsize="large", weight="bold",
                       bbox={"facecolor": "white", "edgecolor": "#b00000"}, zorder=6,
                       gid="banner")

    footfall(result, foot_ax)
    foot_ax.set_title("")
    foot_ax.set_xlabel("time [s]")
    for tick, color in zip(foot_ax.get_yticklabels(), _LEG_COLORS):
        tick.set_color(color)
    cursor = foot_ax.axvline(t0, color="k", lw=1.2, gid="cursor")
    span = min(window, max(t1 - float(time[0]), 1e-3))

    def draw(k: int) -> list[Any]:
        xc = float(hips[k, :, 0].mean())
        side.set_xlim(xc - half, xc + half)
        trunk.set_data(ends[k, :, 0], ends[k, :, 1])
        for i in range(4):
            stance = bool(contact[k, i])
            leg = legs[i]
            leg.set_data([hips[k, i, 0], feet[k, i, 0]], [hips[k, i, 1], feet[k, i, 1]])
            leg.set_linewidth(3.5 if stance else 1.5)
            leg.set_markersize(8 if stance else 6)
            leg.set_markerfacecolor(_LEG_COLORS[i] if stance else "white")
            fx, fy = force[k, i] * FORCE_SCALE
            p = (float(feet[k, i, 0]), float(feet[k, i, 1]))
            arrows[i].set_positions(p, (p[0] + fx, p[1] + fy))
            arrows[i].set_visible(stance and (fx * fx + fy * fy) > 1e-6)
        g = int(gaits[k])
        name = names[g] if 0 <= g < len(names) else f"gait {g}"
        cmd = "" if not np.isfinite(command[k]) else f"  command {command[k]:5.2f} m/s"
        label.set_text(f"t = {times[k]:7.2f} s  {name:<7}  speed {xdot[k]:5.2f} m/s{cmd}")
        label.set_color(GAIT_COLORS[g % len(GAIT_COLORS)])
        banner.set_text(fall_text if fall_text and k == len(times) - 1 else "")
        banner.set_visible(bool(fall_text) and k == len(times) - 1)
        lo_t = min(max(times[k] - span / 2, float(time[0])), float(time[-1]) - span)
        foot_ax.set_xlim(lo_t, lo_t + span)
        cursor.set_xdata([times[k], times[k]])
        return [trunk, *legs, *arrows, label, banner, cursor]

    draw(0)
    # Lay the figure out once: every frame has the same limits' extent and text lengths,
    # and constrained layout on each of them would be most of a frame's time.
    fig.canvas.draw()
    if hasattr(fig, "set_layout_engine"):  # matplotlib >= 3.6
        fig.set_layout_engine("none")
    else:  # pragma: no cover - matplotlib 3.5
        fig.set_constrained_layout(False)
    cls = _animation_class()
    anim = cls(fig, draw, frames=len(times), interval=1000.0 / fps, blit=False,
               cache_frame_data=False)
    anim.figure = fig
    anim.frame_times = times
    anim.frame_rows = rows
    return cast("FuncAnimation", anim)
