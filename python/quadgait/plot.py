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
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional, Sequence, Tuple, Union, cast

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import LEG_NAMES, Model, Params

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ._run import RunResult
    from ._sweep import SweepResult

__all__ = ["hip_angles", "speed", "footfall", "energy_curves", "transition", "gait_bands",
           "gait_map", "energy_speed", "GAIT_COLORS"]

GAIT_COLORS: Tuple[str, ...] = tuple(_core.GAIT_COLORS)
"""Colours by ladder index, cycling (walk blue, trot green, gallop red, ...): the palette
of the Rust figures and sweep plots, read from the extension."""

# Left legs solid, right legs dashed; the colours are the Rust figures' (from the extension).
_LEG_STYLES = ("-", "--", "-", "--")
_LEG_COLORS: Tuple[str, ...] = tuple(_core.LEG_COLORS)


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
    ax.legend(loc="upper right", ncol=4, fontsize="small")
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
        ax.axvline(e.time, color="0.3", lw=0.6, ls="--")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("speed [m/s]")
    ax.legend(loc="best", fontsize="small")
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
    ax.legend(loc="upper right", fontsize="small")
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
        fig.suptitle(title, fontsize="medium")
    return fig


_POINT_COLORS: Tuple[str, ...] = tuple(_core.POINT_COLORS)
"""Colours of a gait map's grid points, cycling: those of the Rust gait_map.svg."""

_INVALID_COLOR: str = _core.INVALID_COLOR
"""Colour of what lies outside the model's validity in a sweep's plots (Rust's too)."""


def _point_label(result: "SweepResult", point: int) -> str:
    vals = result.points[point]
    return ", ".join(f"{k} = {v}" for k, v in vals.items()) if vals else "base"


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
    ax = _axes(ax, (8.0, 4.0))
    names = result.gait_names
    index = {n: i for i, n in enumerate(names)}
    defn = result.definition["transition_map"]
    v_min, v_max = float(defn["v_min"]), float(defn["v_max"])
    pts = np.asarray(tm["point"])
    chosen = range(len(result.points)) if points is None else points
    for j, p in enumerate(chosen):
        rows = np.flatnonzero(pts == p)
        if len(rows) == 0:
            continue
        lower = [index[tm["lower"][k]] for k in rows]
        (ux, uy), (dx, dy) = _branches(tm["up_speed"][rows], tm["down_speed"][rows], lower,
                                       v_min, v_max)
        color = _POINT_COLORS[j % len(_POINT_COLORS)]
        label = _point_label(result, p)
        valid = bool(np.asarray(tm["valid"])[rows[0]])
        if not valid:
            # Outside the model's validity (halted, or more friction than the threshold):
            # grey, with the reason, as in the Rust gait_map.svg.
            color = _INVALID_COLOR
            halted = tm["halted"][rows[0]]
            why = halted if halted else (
                f"friction {float(np.asarray(tm['peak_friction'])[rows[0]]):.2f} > "
                f"{result.sweep.friction_threshold:g}")
            label = f"{label} (invalid: {why})"
        ax.plot(ux, np.asarray(uy) + 0.04, "-", color=color, lw=1.6, label=label)
        ax.plot(dx, np.asarray(dy) - 0.04, "--", color=color, lw=1.6)
        if predicted:
            ax.plot(tm["predicted_up"][rows], np.asarray(lower) + 0.5, "x", color=color, ms=6)
            ax.plot(tm["predicted_down"][rows], np.asarray(lower) + 0.5, "+", color=color,
                    ms=7)
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.5, len(names) - 0.5)
    ax.set_xlim(v_min, v_max)
    ax.set_xlabel("measured speed [m/s]")
    ax.set_ylabel("gait")
    ax.set_title("gait map: ramp up (solid), ramp down (dashed)"
                 + (", MODEL.md section 8 prediction (x up, + down)" if predicted else ""),
                 fontsize="small")
    ax.legend(loc="lower right", fontsize="small")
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
    ax.legend(loc="upper right", fontsize="x-small", ncol=2)
    return ax
