"""The paper's figures from Python, with matplotlib (``pip install quadgait[plot]``).

Every function draws on ``ax`` when given, else on a new ``matplotlib.figure.Figure``
(no pyplot, no GUI backend: safe under Agg, in scripts, on servers), and returns the Axes
(``transition`` returns its Figure). matplotlib is imported when a function is called,
so ``import quadgait`` and ``import quadgait.plot`` work without it.

- ``hip_angles(result)``: the four leg (hip) angles theta over time (Figs. 9-13).
- ``speed(result)``: measured and commanded speed with the gaits as coloured bands.
- ``footfall(result)``: stance phases per leg (footfall / gait diagram).
- ``energy_curves(params)``: eq (1) against speed for every gait, with E_sw, the v0 of
  each gait and the predicted switch speeds (Fig. 3).
- ``transition(result)``: speed above hip angles, the layout of Figs. 10-13.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Optional, Sequence, Tuple, Union

import numpy as np

from ._core import LEG_NAMES, Model, Params

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ._run import RunResult

__all__ = ["hip_angles", "speed", "footfall", "energy_curves", "transition", "gait_bands", "GAIT_COLORS"]

GAIT_COLORS: Tuple[str, ...] = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3",
                                "#937860", "#da8bc3", "#8c8c8c")
"""Band colours by ladder index (walk, trot, gallop, ...)."""

_LEG_STYLES = ("-", "--", "-", "--")
_LEG_COLORS = ("#1f77b4", "#1f77b4", "#d62728", "#d62728")


def _matplotlib() -> Any:
    try:
        import matplotlib  # noqa: F401
        from matplotlib.figure import Figure
    except ImportError as e:
        raise ImportError(
            "quadgait.plot needs matplotlib: pip install 'quadgait[plot]'"
        ) from e
    return Figure


def _axes(ax: Optional["Axes"], figsize: Tuple[float, float] = (8.0, 3.5)) -> "Axes":
    if ax is not None:
        return ax
    Figure = _matplotlib()
    fig = Figure(figsize=figsize, layout="constrained")
    axes: "Axes" = fig.add_subplot()
    return axes


def _gait_runs(gait: np.ndarray) -> list[tuple[int, int, int]]:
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
    v: Optional[np.ndarray] = None,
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
        Figure = _matplotlib()
        fig = Figure(figsize=(8.0, 7.0), layout="constrained")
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
