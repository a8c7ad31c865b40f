"""Run results as numpy arrays, ``Simulator.run`` and ``run_scenario``."""

from __future__ import annotations

import copy
import os
from functools import cached_property
from typing import (
    Any,
    Callable,
    Dict,
    Iterator,
    List,
    Mapping,
    NamedTuple,
    Optional,
    Tuple,
    Union,
)

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import Event, Params, SimulationError, SpeedProfile

SpeedArg = Union[float, int, SpeedProfile, Callable[[float], float], None]

_LEGS = tuple(_core.LEG_NAMES)


class Column(NamedTuple):
    """One entry of the trace's column table: a trace column, or a per-leg group of four
    (``NAME_LF NAME_RF NAME_LH NAME_RH``). The table is ``quadgait_scenario::COLUMNS`` in
    Rust, the one source of the trace.csv header, ``RunResult``'s attributes and
    ``RunResult.to_pandas()``; ``quadgait.COLUMNS`` lists it in trace order."""

    name: str
    """The column (or the group's prefix), also the ``RunResult`` attribute."""
    unit: str
    """SI symbol (``s``, ``m``, ``rad``, ``m/s``, ``rad/s``, ``N``, ``N m``, ``J/m``),
    ``1`` if dimensionless, empty for a flag or an index."""
    kind: str
    """``"float"``, ``"bool"`` (0 or 1 in the trace) or ``"int"``."""
    per_leg: bool
    """A group of four columns, legs LF, RF, LH, RH."""
    of_step: bool
    """True: a value of the step that ends at ``time`` (NaN in a run's first row, False
    for a flag, 0 for ``constraints``); False: the state at ``time``."""
    description: str
    """What it is."""

    def trace_names(self) -> List[str]:
        """The trace columns of this entry: its name, or the group's four ``NAME_LEG``."""
        if self.per_leg:
            return [f"{self.name}_{leg}" for leg in _LEGS]
        return [self.name]


COLUMNS: Tuple[Column, ...] = tuple(Column(**c) for c in _core._trace_column_table())
"""The trace's column table, in trace order (see ``Column``)."""

_BY_NAME: Dict[str, Column] = {c.name: c for c in COLUMNS}
# Trace column -> (its entry, leg index or None).
_TRACE: Dict[str, Tuple[Column, Optional[int]]] = {
    n: (c, (i if c.per_leg else None)) for c in COLUMNS for i, n in enumerate(c.trace_names())
}


def _typed(raw: npt.NDArray[Any], kind: str) -> npt.NDArray[Any]:
    """A trace slice as its kind's dtype: the float64 view itself, or a read-only copy."""
    if kind == "float":
        return raw
    out = raw != 0.0 if kind == "bool" else raw.astype(np.int64)
    out.flags.writeable = False
    return out


class RunResult:
    """A simulated run: the trace as numpy arrays, the events and a summary.

    The first row is the state the run started from (``time`` 0 for a fresh simulator,
    else the time it continued from); then one row every ``every`` steps, the last step
    and a halting step, each after its step. Every front end records by this one rule
    (``Simulator.run``, ``run_scenario``, the CLI's trace.csv). Columns of a step
    (``Column.of_step``: the command, torques, forces, friction, hip targets, binding
    limits, eq (1), eq (15), the wrench shortfall) have no value in the first row: NaN
    there, False for ``active`` and 0 for ``constraints``; reduce them over ``[1:]`` or
    with ``np.nanmax`` and friends.

    One attribute per entry of ``quadgait.COLUMNS`` (the column table; each docstring
    gives the unit): 1-D arrays of shape ``(n,)``, per-leg groups ``(n, 4)`` with columns
    LF, RF, LH, RH; flags (``contact``, ``active``) as bool, ``gait`` and ``constraints``
    as int64, the rest float64. ``result["force_x_LF"]`` gives any trace column by its trace.csv name (see
    ``columns``), in its dtype. Arrays are read-only (float ones views of ``trace``).
    """

    def __init__(
        self,
        trace: npt.NDArray[Any],
        events: List[Event],
        summary: Dict[str, Any],
    ) -> None:
        # `trace` is the row-major (n, len(TRACE_COLUMNS)) array of the one recorder
        # (Simulator.run and run_scenario alike): columns and per-leg groups are views.
        trace.flags.writeable = False
        self._matrix = trace
        self._index = {name: j for j, name in enumerate(_core.TRACE_COLUMNS)}
        self._cache: Dict[str, npt.NDArray[Any]] = {}
        self.events: List[Event] = list(events)
        """Every touch-down, lift-off, switch and halt, in order (``Event``)."""
        self.summary: Dict[str, Any] = summary
        """Scalar results of this run (the CLI's summary.json keys): duration, steps,
        start_time, halted, switches, mean speeds, energies per metre, predicted switch
        speeds; the full parameters under ``params`` (Simulator.run) or inside
        ``scenario`` (run_scenario)."""

    def __reduce__(self) -> Any:
        # Pickles as its three pieces (the trace once, not its column views), so a
        # result travels through ProcessPoolExecutor.map and unpickles read-only again.
        return (RunResult, (self._matrix, self.events, self.summary))

    # -- columns ------------------------------------------------------------------------

    def _column(self, name: str) -> npt.NDArray[Any]:
        """The attribute of table entry ``name``: (n,) or (n, 4), in its kind's dtype."""
        out = self._cache.get(name)
        if out is None:
            c = _BY_NAME[name]
            j = self._index[c.trace_names()[0]]
            raw = self._matrix[:, j : j + len(_LEGS)] if c.per_leg else self._matrix[:, j]
            out = self._cache[name] = _typed(raw, c.kind)
        return out

    @property
    def columns(self) -> List[str]:
        """Trace column names, in the CLI's trace.csv order."""
        return list(_core.TRACE_COLUMNS)

    def __getitem__(self, name: str) -> npt.NDArray[Any]:
        try:
            c, leg = _TRACE[name]
        except KeyError:
            raise KeyError(
                f"no trace column {name!r}; columns are {', '.join(_core.TRACE_COLUMNS)}"
            ) from None
        key = f"{c.name}_{_LEGS[leg]}" if leg is not None else c.name
        out = self._cache.get(key)
        if out is None:
            out = self._column(c.name)
            if leg is not None:
                out = self._cache[key] = out[:, leg]
        return out

    def __len__(self) -> int:
        return int(self._matrix.shape[0])

    def __iter__(self) -> Iterator[str]:
        return iter(_core.TRACE_COLUMNS)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"RunResult(rows={len(self)}, duration={s.get('duration')} s, "
            f"switches={len(self.switches)}, final_gait={s.get('final_gait')!r}, "
            f"halted={self.halted!r})"
        )

    def _repr_html_(self) -> str:
        """A notebook's view of the run: its numbers, its switches beside their
        closed-form speeds, a strip of the measured and commanded speed over the gait
        bands (the palette of the figures), and a banner when it fell."""
        return _run_html(self)

    @property
    def trace(self) -> npt.NDArray[Any]:
        """The whole trace as one (n, len(columns)) float64 array, columns in the order of
        ``columns`` (flags 0/1, the gait index as a float)."""
        return self._matrix

    # BEGIN GENERATED COLUMNS by scripts/gen_columns.py: edit the table, not this block

    @property
    def time(self) -> npt.NDArray[np.float64]:
        """Simulated time, steps * dt: the end of the step the row follows, or the start of
        the run in its first row. Unit: s. Shape (n,), float64. The state at ``time``.
        """
        return self._column("time")

    @property
    def x(self) -> npt.NDArray[np.float64]:
        """Trunk position X, forward. Unit: m. Shape (n,), float64. The state at ``time``.
        """
        return self._column("x")

    @property
    def y(self) -> npt.NDArray[np.float64]:
        """Trunk height Y. Unit: m. Shape (n,), float64. The state at ``time``."""
        return self._column("y")

    @property
    def psi(self) -> npt.NDArray[np.float64]:
        """Trunk attitude psi, from the downward vertical (pi/2 = level). Unit: rad. Shape
        (n,), float64. The state at ``time``.
        """
        return self._column("psi")

    @property
    def xdot(self) -> npt.NDArray[np.float64]:
        """Forward speed Xdot of the trunk (measured). Unit: m/s. Shape (n,), float64. The
        state at ``time``.
        """
        return self._column("xdot")

    @property
    def ydot(self) -> npt.NDArray[np.float64]:
        """Vertical speed Ydot. Unit: m/s. Shape (n,), float64. The state at ``time``."""
        return self._column("ydot")

    @property
    def psidot(self) -> npt.NDArray[np.float64]:
        """Pitch rate psidot. Unit: rad/s. Shape (n,), float64. The state at ``time``."""
        return self._column("psidot")

    @property
    def speed_command(self) -> npt.NDArray[np.float64]:
        """Commanded forward speed Xdot_d of the step. Unit: m/s. Shape (n,), float64. Of
        the step that ends at ``time``: NaN in the first row.
        """
        return self._column("speed_command")

    @property
    def gait(self) -> npt.NDArray[np.int64]:
        """Ladder index of the gait in force (0 = the slowest; RunResult.gait_names names
        them). Unit: none. Shape (n,), int64. The state at ``time``.
        """
        return self._column("gait")

    @property
    def beta(self) -> npt.NDArray[np.float64]:
        """Duty factor of the gait in force. Unit: 1 (dimensionless). Shape (n,), float64.
        The state at ``time``.
        """
        return self._column("beta")

    @property
    def d1(self) -> npt.NDArray[np.float64]:
        """Phase-difference target D1 of the CPG (right minus left). Unit: rad. Shape (n,),
        float64. The state at ``time``.
        """
        return self._column("d1")

    @property
    def d2(self) -> npt.NDArray[np.float64]:
        """Phase-difference target D2 of the CPG (fore minus ipsilateral hind). Unit: rad.
        Shape (n,), float64. The state at ``time``.
        """
        return self._column("d2")

    @property
    def phase(self) -> npt.NDArray[np.float64]:
        """Oscillator phase phi, in [0, 2 pi). Unit: rad. Shape (n, 4), legs LF, RF, LH, RH
        (trace columns ``phase_LF`` ... ``phase_RH``), float64. The state at ``time``.
        """
        return self._column("phase")

    @property
    def theta(self) -> npt.NDArray[np.float64]:
        """Leg angle theta from the downward vertical, positive with the foot behind the
        hip. Unit: rad. Shape (n, 4), legs LF, RF, LH, RH (trace columns ``theta_LF`` ...
        ``theta_RH``), float64. The state at ``time``.
        """
        return self._column("theta")

    @property
    def length(self) -> npt.NDArray[np.float64]:
        """Leg length r. Unit: m. Shape (n, 4), legs LF, RF, LH, RH (trace columns
        ``length_LF`` ... ``length_RH``), float64. The state at ``time``.
        """
        return self._column("length")

    @property
    def contact(self) -> npt.NDArray[np.bool_]:
        """Foot on the ground. Unit: none. Shape (n, 4), legs LF, RF, LH, RH (trace columns
        ``contact_LF`` ... ``contact_RH``), bool. The state at ``time``.
        """
        return self._column("contact")

    @property
    def active(self) -> npt.NDArray[np.bool_]:
        """Leg in stance and producing force during the step (the unilateral active set).
        Unit: none. Shape (n, 4), legs LF, RF, LH, RH (trace columns ``active_LF`` ...
        ``active_RH``), bool. Of the step that ends at ``time``: False in the first row.
        """
        return self._column("active")

    @property
    def tau_hip(self) -> npt.NDArray[np.float64]:
        """Hip torque T_h. Unit: N m. Shape (n, 4), legs LF, RF, LH, RH (trace columns
        ``tau_hip_LF`` ... ``tau_hip_RH``), float64. Of the step that ends at ``time``: NaN
        in the first row.
        """
        return self._column("tau_hip")

    @property
    def tau_knee(self) -> npt.NDArray[np.float64]:
        """Knee (axial) force T_k. Unit: N. Shape (n, 4), legs LF, RF, LH, RH (trace columns
        ``tau_knee_LF`` ... ``tau_knee_RH``), float64. Of the step that ends at ``time``:
        NaN in the first row.
        """
        return self._column("tau_knee")

    @property
    def tau_ankle(self) -> npt.NDArray[np.float64]:
        """Ankle torque T_a. Unit: N m. Shape (n, 4), legs LF, RF, LH, RH (trace columns
        ``tau_ankle_LF`` ... ``tau_ankle_RH``), float64. Of the step that ends at ``time``:
        NaN in the first row.
        """
        return self._column("tau_ankle")

    @property
    def force_x(self) -> npt.NDArray[np.float64]:
        """Horizontal ground reaction F_X on the foot. Unit: N. Shape (n, 4), legs LF, RF,
        LH, RH (trace columns ``force_x_LF`` ... ``force_x_RH``), float64. Of the step that
        ends at ``time``: NaN in the first row.
        """
        return self._column("force_x")

    @property
    def force_y(self) -> npt.NDArray[np.float64]:
        """Vertical ground reaction F_Y on the foot. Unit: N. Shape (n, 4), legs LF, RF, LH,
        RH (trace columns ``force_y_LF`` ... ``force_y_RH``), float64. Of the step that ends
        at ``time``: NaN in the first row.
        """
        return self._column("force_y")

    @property
    def friction(self) -> npt.NDArray[np.float64]:
        """Friction ratio |F_X| / F_Y the leg needs not to slip (0 for a leg producing no
        vertical force). Unit: 1 (dimensionless). Shape (n, 4), legs LF, RF, LH, RH (trace
        columns ``friction_LF`` ... ``friction_RH``), float64. Of the step that ends at
        ``time``: NaN in the first row.
        """
        return self._column("friction")

    @property
    def hip_target(self) -> npt.NDArray[np.float64]:
        """Hip-angle target theta_d of eqs (20), (21) the step drove the leg toward. Unit:
        rad. Shape (n, 4), legs LF, RF, LH, RH (trace columns ``hip_target_LF`` ...
        ``hip_target_RH``), float64. Of the step that ends at ``time``: NaN in the first
        row.
        """
        return self._column("hip_target")

    @property
    def constraints(self) -> npt.NDArray[np.int64]:
        """Under control.distribution = contact_qp, the limits binding on the leg's force in
        the step, bits: min-vertical 1, friction forward 2, friction backward 4, heel 8, toe
        16 (0 under min_norm). Unit: none. Shape (n, 4), legs LF, RF, LH, RH (trace columns
        ``constraints_LF`` ... ``constraints_RH``), int64. Of the step that ends at
        ``time``: 0 in the first row.
        """
        return self._column("constraints")

    @property
    def energy_model(self) -> npt.NDArray[np.float64]:
        """Eq (1) at the speed the switching rule read, in the gait in force. Unit: J/m.
        Shape (n,), float64. Of the step that ends at ``time``: NaN in the first row.
        """
        return self._column("energy_model")

    @property
    def amplitude(self) -> npt.NDArray[np.float64]:
        """Eq (15) amplitude Theta at the speed the switching rule read. Unit: rad. Shape
        (n,), float64. Of the step that ends at ``time``: NaN in the first row.
        """
        return self._column("amplitude")

    @property
    def shortfall_x(self) -> npt.NDArray[np.float64]:
        """Forward force of the PD wrench plus gravity compensation the legs did not produce
        in the step (what the contact limits or a dropped leg cost). Unit: N. Shape (n,),
        float64. Of the step that ends at ``time``: NaN in the first row.
        """
        return self._column("shortfall_x")

    @property
    def shortfall_y(self) -> npt.NDArray[np.float64]:
        """Vertical force of the PD wrench plus gravity compensation the legs did not
        produce in the step. Unit: N. Shape (n,), float64. Of the step that ends at
        ``time``: NaN in the first row.
        """
        return self._column("shortfall_y")

    @property
    def shortfall_psi(self) -> npt.NDArray[np.float64]:
        """Pitch moment of the PD wrench the legs did not produce in the step. Unit: N m.
        Shape (n,), float64. Of the step that ends at ``time``: NaN in the first row.
        """
        return self._column("shortfall_psi")

    @property
    def muscle_hip_per_m(self) -> npt.NDArray[np.float64]:
        """Measured muscle energy at the hip joint rate theta + psi per distance, since time
        0 (NaN before the trunk has moved). Unit: J/m. Shape (n,), float64. The state at
        ``time``.
        """
        return self._column("muscle_hip_per_m")

    @property
    def muscle_theta_per_m(self) -> npt.NDArray[np.float64]:
        """Measured muscle energy at the leg angle rate theta per distance, since time 0
        (NaN before the trunk has moved). Unit: J/m. Shape (n,), float64. The state at
        ``time``.
        """
        return self._column("muscle_theta_per_m")

    @property
    def basal_per_m(self) -> npt.NDArray[np.float64]:
        """Measured basal energy (eq 14) per distance, since time 0 (NaN before the trunk
        has moved). Unit: J/m. Shape (n,), float64. The state at ``time``.
        """
        return self._column("basal_per_m")

    @property
    def cot(self) -> npt.NDArray[np.float64]:
        """Mechanical cost of transport, work / (m g distance), since time 0 (NaN before the
        trunk has moved). Unit: 1 (dimensionless). Shape (n,), float64. The state at
        ``time``.
        """
        return self._column("cot")
    # END GENERATED COLUMNS

    @property
    def speed(self) -> npt.NDArray[np.float64]:
        """Forward speed of the trunk, m/s: ``xdot`` under another name."""
        return self.xdot

    @cached_property
    def position(self) -> npt.NDArray[np.float64]:
        """Trunk pose (x, y, psi), shape (n, 3): m, m, rad."""
        out = np.column_stack([self.x, self.y, self.psi])
        out.flags.writeable = False
        return out

    @cached_property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Trunk velocity (xdot, ydot, psidot), shape (n, 3): m/s, m/s, rad/s."""
        out = np.column_stack([self.xdot, self.ydot, self.psidot])
        out.flags.writeable = False
        return out

    # -- events and summary -------------------------------------------------------------

    @property
    def switches(self) -> List[Event]:
        """The gait switches (``Event`` with kind ``"switch"``), in order."""
        return [e for e in self.events if e.kind == "switch"]

    @property
    def halted(self) -> Optional[str]:
        """Why the run stopped early (a fall or a diverged state), or None."""
        h = self.summary.get("halted")
        return None if h is None else h.get("reason")

    @property
    def fell(self) -> bool:
        """True if the run ended in a fall."""
        h = self.summary.get("halted")
        return bool(h is not None and h.get("fall"))

    @property
    def gait_names(self) -> List[str]:
        """Names of the ladder's gaits, slowest first (index = ``gait`` value)."""
        return [g["name"] for g in self.summary.get("gaits", [])]

    @cached_property
    def params(self) -> Params:
        """The full parameter set of the run (a scenario's summary holds it in its
        ``scenario``, beside the run plan)."""
        if "params" in self.summary:
            return Params.from_dict(self.summary["params"])
        sections = Params().to_dict().keys()
        scenario = self.summary["scenario"]
        return Params.from_dict({k: scenario[k] for k in sections})

    def to_dict(self) -> Dict[str, npt.NDArray[Any]]:
        """The trace columns as a dict of arrays: trace.csv names, each in its dtype (as
        ``result[name]``)."""
        return {name: self[name] for name in _core.TRACE_COLUMNS}

    def units(self) -> Dict[str, str]:
        """The unit of each trace column (trace.csv names; ``""`` for a flag or an
        index, ``"1"`` if dimensionless), from the column table."""
        return {n: _TRACE[n][0].unit for n in _core.TRACE_COLUMNS}

    def to_pandas(self) -> Any:
        """The trace as a ``pandas.DataFrame`` indexed by ``time`` (s), one column per
        other trace.csv column: ``contact_*`` and ``active_*`` bool, ``gait`` and
        ``constraints_*`` int64, the rest float64; ``df.attrs["units"]`` maps every column (and ``time``) to its unit.
        Needs pandas: ``pip install quadgait[pandas]``."""
        try:
            import pandas as pd  # type: ignore[import-untyped, unused-ignore]
        except ImportError as e:  # pragma: no cover - exercised without pandas only
            raise ImportError(
                "RunResult.to_pandas needs pandas: pip install 'quadgait[pandas]'"
            ) from e
        index = pd.Index(np.array(self.time), name="time")
        df = pd.DataFrame(
            {n: self[n] for n in _core.TRACE_COLUMNS if n != "time"}, index=index
        )
        df.attrs["units"] = self.units()
        return df

    def events_to_pandas(self) -> Any:
        """The events as a ``pandas.DataFrame`` (one row per event)."""
        import pandas as pd  # type: ignore[import-untyped, unused-ignore]

        return pd.DataFrame([e.to_dict() for e in self.events])


def _run_html(r: RunResult) -> str:
    from html import escape

    s = r.summary
    names = r.gait_names

    def num(v: Any, fmt: str = ".3f") -> str:
        return "n/a" if v is None or not np.isfinite(v) else format(float(v), fmt)

    rows = [
        ("rows", f"{len(r)}"),
        ("duration", f"{num(s.get('duration'))} s ({s.get('steps')} steps from "
                     f"t = {num(s.get('start_time'))} s)"),
        ("gait", f"{escape(str(s.get('initial_gait')))} → {escape(str(s.get('final_gait')))}"),
        ("distance", f"{num(s.get('distance'))} m"),
        ("mean speed", f"{num(s.get('mean_speed'))} m/s (last quarter "
                       f"{num(s.get('mean_speed_last_quarter'))} m/s)"),
    ]
    e = s.get("energy") or {}
    if e:
        rows.append(("energy per metre", f"measured {num(e.get('measured_per_m'), '.1f')} J/m, "
                     f"eq (1) {num(e.get('model_per_m'), '.1f')} J/m, cost of transport "
                     f"{num(e.get('cost_of_transport'))}"))
    out = ['<div class="quadgait-run" style="font-family: sans-serif; font-size: 13px">']
    h = s.get("halted")
    if h is not None:
        out.append('<div style="color: #b00000; font-weight: bold">'
                   f"{'fell' if h.get('fall') else 'halted'} at t = {num(r.time[-1])} s: "
                   f"{escape(str(h.get('reason')))}</div>")
    out.append(f"<b>RunResult</b>{_speed_strip(r)}<table>")
    out += [f'<tr><th style="text-align: left">{k}</th><td style="text-align: left">{v}'
            "</td></tr>" for k, v in rows]
    out.append("</table>")
    sw = s.get("switches") or []
    if sw:
        out.append('<table><tr><th>switch</th><th>time [s]</th><th>speed [m/s]</th>'
                   "<th>predicted [m/s]</th><th>command [m/s]</th></tr>")
        for w in sw:
            out.append(
                f"<tr><td>{escape(str(w.get('from_name')))} → {escape(str(w.get('to_name')))}"
                f"</td><td>{num(w.get('time'))}</td><td>{num(w.get('speed'))}</td>"
                f"<td>{num(w.get('predicted_speed'))}</td>"
                f"<td>{num(w.get('speed_command'))}</td></tr>")
        out.append("</table>")
    else:
        out.append("<div>no gait switch</div>")
    legend = " ".join(
        f'<span style="background: {_core.GAIT_COLORS[i % len(_core.GAIT_COLORS)]}40; '
        f'padding: 0 4px">{escape(n)}</span>' for i, n in enumerate(names))
    out.append(f"<div>gaits: {legend}; black: measured speed, grey dashed: command</div>")
    out.append("</div>")
    return "\n".join(out)


def _speed_strip(r: RunResult, width: int = 480, height: int = 90) -> str:
    """An inline SVG of the measured (black) and commanded (grey, dashed) speed over the
    gait bands, at most `width` points per line."""
    t = r.time
    if len(t) < 2 or not t[-1] > t[0]:
        return ""
    v = r.xdot
    c = r.speed_command
    top = float(np.nanmax(np.concatenate([v[np.isfinite(v)], c[np.isfinite(c)], [1e-9]])))
    top *= 1.1
    t0, span = float(t[0]), float(t[-1] - t[0])

    def px(tt: npt.NDArray[Any], vv: npt.NDArray[Any]) -> str:
        keep = np.isfinite(vv)
        xs = (tt[keep] - t0) / span * width
        ys = height - np.clip(vv[keep], 0.0, top) / top * height
        return " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(xs, ys))

    pick = np.unique(np.linspace(0, len(t) - 1, min(len(t), 2 * width)).astype(int))
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'style="display: block; margin: 4px 0; border: 1px solid #ccc">']
    g = r.gait
    change = np.flatnonzero(np.diff(g)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(g) - 1]])
    for a, b in zip(starts, ends):
        x0 = (t[a] - t0) / span * width
        x1 = (t[b] - t0) / span * width
        col = _core.GAIT_COLORS[int(g[a]) % len(_core.GAIT_COLORS)]
        parts.append(f'<rect x="{x0:.1f}" y="0" width="{max(x1 - x0, 0.5):.1f}" '
                     f'height="{height}" fill="{col}" fill-opacity="0.18"/>')
    parts.append(f'<polyline fill="none" stroke="#777" stroke-dasharray="4 3" '
                 f'points="{px(t[pick], c[pick])}"/>')
    parts.append(f'<polyline fill="none" stroke="#000" stroke-width="1.5" '
                 f'points="{px(t[pick], v[pick])}"/>')
    parts.append(f'<text x="4" y="{height - 4}" font-size="11">speed 0 to {top / 1.1:.2f} '
                 f"m/s, t = {t0:.2f} s</text>")
    parts.append(f'<text x="{width - 4}" y="{height - 4}" font-size="11" '
                 f'text-anchor="end">{float(t[-1]):.2f} s</text></svg>')
    return "".join(parts)


def _raise_if_fell(result: RunResult) -> None:
    h = result.summary.get("halted")
    if h is not None:
        err = SimulationError(f"{h['reason']} at t = {h['time']} s")
        err.reason = h["reason"]
        err.time = h["time"]
        err.result = result
        raise err


class Simulator(_core.Simulator):
    """The model stepping in Rust.

    ``Simulator(params=None, gait="walk", speed=1.0, *, strict=False)`` starts in the
    steady state of ``gait`` (a name or a ladder index) at ``speed`` (m/s) with
    ``params`` (None: the defaults of docs/MODEL.md section 10).

    - ``step(speed=None)`` advances one ``params.dt`` and returns a ``StepResult``.
    - ``advance(speed=None, steps=1)`` advances ``steps`` steps and returns nothing
      (MuJoCo's ``mj_step``): the states of as many ``step()`` calls, bit for bit, for
      loops that read ``time``, ``state`` or ``get_state()`` rather than every step's
      diagnostics.
    - ``run(duration, speed=None, *, every=1, strict=None)`` runs in Rust and returns a
      ``RunResult`` of numpy arrays.
    - ``get_state()`` is the whole state as a flat float64 vector (slots and units:
      ``State.layout()``); ``set_state(v)`` restores it bit for bit (branching).
    - ``state`` is the same as a ``State`` snapshot; ``sim.state = saved`` restores it.
    - ``reset(gait=None, speed=None)`` goes back to a steady start at time 0.

    With ``strict=True`` a fall raises ``SimulationError``; otherwise results say so
    (``result.fell``, ``result.halted``). Simulators pickle and copy through their
    parameters and state (a restored one continues bit for bit), and so do their results,
    so runs travel through ``concurrent.futures.ProcessPoolExecutor.map``. To drive the
    same body with a controller of your own, see ``quadgait.Plant``.
    """

    def run(
        self,
        duration: float,
        speed: SpeedArg = None,
        *,
        every: int = 1,
        strict: Optional[bool] = None,
    ) -> RunResult:
        """Runs ``duration`` seconds (rounded to whole steps of ``params.dt``).

        ``speed`` is the forward speed command: a number (m/s), a ``SpeedProfile``
        (evaluated in Rust at the simulator's time ``state.time = steps * dt`` before each
        step, the clock every front end reads), a callable ``f(t) -> m/s`` of that same
        time (called once per step), or
        None for the last commanded speed. A number or a profile runs with the GIL
        released.

        The trace's first row is the state before the run (``sim.state`` as it was: time
        0 for a fresh simulator, else the time the run continues from), then one row
        every ``every`` steps and the last step, each after its step: ``len(result) ==
        1 + ceil(steps / every)`` unless the run halts (its halting step is then the last
        row). The CLI's trace.csv and ``run_scenario`` follow the same rule. The columns
        of a step (``Column.of_step``: the command, torques, forces, ...) are NaN in the
        first row (``active`` False, ``constraints`` 0): no step of this run ends there. A
        run continued from another so repeats the other's last state as its first row.

        A fall ends the run early: the result says so (``fell``, ``halted``), or, with
        ``strict`` (default: the simulator's), ``SimulationError`` is raised with the
        partial result as its ``result`` attribute.
        """
        trace, events, summary = self._run(duration, speed, every)
        result = RunResult(trace, events, summary)
        if self.strict if strict is None else strict:
            _raise_if_fell(result)
        return result

    def __copy__(self) -> "Simulator":
        return self.copy()

    def __deepcopy__(self, memo: Any) -> "Simulator":
        new = self.copy()
        new.__dict__.update(copy.deepcopy(self.__dict__, memo))
        return new

    def copy(self) -> "Simulator":
        """An independent simulator with the same parameters and state (and the same
        attributes of a subclass). Simulators also pickle: through their parameters and
        state, so a restored one continues bit for bit like the original."""
        new = type(self).__new__(type(self))
        new._assign(self)
        new.__dict__.update(self.__dict__)
        return new


def run_scenario(
    source: Union[str, "os.PathLike[str]", Mapping[str, Any]],
    *,
    output_dir: Union[str, "os.PathLike[str]", None] = None,
    strict: bool = False,
) -> RunResult:
    """Runs a scenario of the CLI's schema, with the same Rust code as ``quadgait run``,
    so the arrays equal the CLI's trace.csv bit for bit.

    ``source`` is a path (TOML; JSON if it ends in ``.json``), the name of a scenario
    shipped with the package (``scenarios()`` lists them: ``"walk-to-trot"``,
    ``"default-ramp"``, ...) or a dict of the same schema (``name``, ``duration``, ``[speed]``, parameter sections, ``[initial]``,
    ``[output]``: note ``output.every`` defaults to 10 steps). The trace's first row is
    the starting state at t = 0, as in ``Simulator.run``. With ``output_dir`` the
    CLI's files (trace.csv, events.csv, summary.json, scenario.toml) are written there
    too, as one folder: swapped in whole, so the folder holds this run or the previous
    one, never a mix; a folder that holds other files is refused (``OSError``),
    never replaced. Invalid scenarios raise ``ScenarioError`` (a ``ParamError``) naming the key;
    with ``strict`` a fall raises ``SimulationError``.
    """
    if isinstance(source, Mapping) and not isinstance(source, dict):
        source = dict(source)
    trace, events, summary = _core._run_scenario(source, output_dir)
    result = RunResult(trace, events, summary)
    if strict:
        _raise_if_fell(result)
    return result
