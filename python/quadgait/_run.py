"""Run results as numpy arrays, ``Simulator.run`` and ``run_scenario``."""

from __future__ import annotations

import copy
import os
from functools import cached_property
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Union

import numpy as np

from . import _core
from ._core import Event, Params, SimulationError, SpeedProfile

SpeedArg = Union[float, int, SpeedProfile, Callable[[float], float], None]

_LEGS = tuple(_core.LEG_NAMES)

# Python attribute -> trace column prefix of the per-leg groups.
_LEG_GROUPS = {
    "phase": "phase",
    "theta": "theta",
    "length": "r",
    "tau_hip": "tau_h",
    "tau_knee": "tau_k",
    "tau_ankle": "tau_a",
    "force_x": "FX",
    "force_y": "FY",
    "friction": "friction",
    "hip_target": "hip_target",
}


class RunResult:
    """A simulated run: the trace as numpy arrays, the events and a summary.

    Rows are the recorded steps (every ``every`` steps, plus the last one); ``time`` is
    the end of each recorded step. 1-D arrays have shape ``(n,)``; per-leg arrays have
    shape ``(n, 4)`` with columns LF, RF, LH, RH. ``result["theta_LF"]`` gives any trace
    column by its CLI name (see ``columns``). Arrays are read-only views of the data.
    """

    def __init__(
        self,
        trace: np.ndarray,
        events: List[Event],
        summary: Dict[str, Any],
    ) -> None:
        # `trace` is the row-major (n, len(TRACE_COLUMNS)) array of the one recorder
        # (Simulator.run and run_scenario alike): columns and per-leg groups are views.
        trace.flags.writeable = False
        self._matrix = trace
        self._index = {name: j for j, name in enumerate(_core.TRACE_COLUMNS)}
        columns = {name: trace[:, j] for name, j in self._index.items()}
        self._columns = columns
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

    @property
    def columns(self) -> List[str]:
        """Trace column names, in the CLI's trace.csv order."""
        return list(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError(
                f"no trace column {name!r}; columns are {', '.join(self._columns)}"
            ) from None

    def __len__(self) -> int:
        return len(self._columns["time"])

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"RunResult(rows={len(self)}, duration={s.get('duration')} s, "
            f"switches={len(self.switches)}, final_gait={s.get('final_gait')!r}, "
            f"halted={self.halted!r})"
        )

    def _legs(self, prefix: str) -> np.ndarray:
        j = self._index[f"{prefix}_{_LEGS[0]}"]
        return self._matrix[:, j : j + len(_LEGS)]

    @property
    def trace(self) -> np.ndarray:
        """The whole trace as one (n, len(columns)) float64 array, columns in the order of
        ``columns``."""
        return self._matrix

    @property
    def time(self) -> np.ndarray:
        """Time at the end of each recorded step, s."""
        return self._columns["time"]

    @property
    def x(self) -> np.ndarray:
        """Trunk position X (forward), m."""
        return self._columns["X"]

    @property
    def y(self) -> np.ndarray:
        """Trunk height Y, m."""
        return self._columns["Y"]

    @property
    def psi(self) -> np.ndarray:
        """Trunk attitude psi from the downward vertical, rad (pi/2 = level)."""
        return self._columns["psi"]

    @property
    def xdot(self) -> np.ndarray:
        """Forward speed Xdot (measured), m/s."""
        return self._columns["Xdot"]

    speed = xdot

    @property
    def ydot(self) -> np.ndarray:
        """Vertical speed Ydot, m/s."""
        return self._columns["Ydot"]

    @property
    def psidot(self) -> np.ndarray:
        """Pitch rate, rad/s."""
        return self._columns["psidot"]

    @cached_property
    def position(self) -> np.ndarray:
        """Trunk pose (X, Y, psi), shape (n, 3): m, m, rad."""
        out = np.column_stack([self.x, self.y, self.psi])
        out.flags.writeable = False
        return out

    @cached_property
    def velocity(self) -> np.ndarray:
        """Trunk velocity (Xdot, Ydot, psidot), shape (n, 3): m/s, m/s, rad/s."""
        out = np.column_stack([self.xdot, self.ydot, self.psidot])
        out.flags.writeable = False
        return out

    @property
    def speed_command(self) -> np.ndarray:
        """Commanded forward speed, m/s."""
        return self._columns["speed_command"]

    @cached_property
    def gait(self) -> np.ndarray:
        """Ladder index of the gait (int array)."""
        out = self._columns["gait"].astype(np.int64)
        out.flags.writeable = False
        return out

    @property
    def beta(self) -> np.ndarray:
        """Duty factor of the gait in force."""
        return self._columns["beta"]

    @property
    def d1(self) -> np.ndarray:
        """Phase-difference target D1 (right minus left), rad."""
        return self._columns["D1"]

    @property
    def d2(self) -> np.ndarray:
        """Phase-difference target D2 (fore minus ipsilateral hind), rad."""
        return self._columns["D2"]

    @cached_property
    def phase(self) -> np.ndarray:
        """Oscillator phases, (n, 4), rad in [0, 2 pi)."""
        return self._legs("phase")

    @cached_property
    def theta(self) -> np.ndarray:
        """Leg (hip) angles theta from the downward vertical, (n, 4), rad; positive with
        the foot behind the hip."""
        return self._legs("theta")

    @cached_property
    def length(self) -> np.ndarray:
        """Leg lengths r, (n, 4), m."""
        return self._legs("r")

    @cached_property
    def contact(self) -> np.ndarray:
        """Foot on the ground after the step, (n, 4), bool."""
        out = self._legs("contact") != 0.0
        out.flags.writeable = False
        return out

    @cached_property
    def active(self) -> np.ndarray:
        """Stance legs producing force during the step (unilateral active set), (n, 4),
        bool."""
        out = self._legs("active") != 0.0
        out.flags.writeable = False
        return out

    @cached_property
    def tau_hip(self) -> np.ndarray:
        """Hip torques T_h, (n, 4), N m."""
        return self._legs("tau_h")

    @cached_property
    def tau_knee(self) -> np.ndarray:
        """Knee (axial) forces T_k, (n, 4), N."""
        return self._legs("tau_k")

    @cached_property
    def tau_ankle(self) -> np.ndarray:
        """Ankle torques T_a, (n, 4), N m."""
        return self._legs("tau_a")

    @cached_property
    def force_x(self) -> np.ndarray:
        """Horizontal ground reactions F_X, (n, 4), N."""
        return self._legs("FX")

    @cached_property
    def force_y(self) -> np.ndarray:
        """Vertical ground reactions F_Y, (n, 4), N."""
        return self._legs("FY")

    @cached_property
    def friction(self) -> np.ndarray:
        """Friction ratio |F_X| / F_Y each leg needs not to slip, (n, 4)."""
        return self._legs("friction")

    @cached_property
    def hip_target(self) -> np.ndarray:
        """Hip-angle targets theta_d of eqs (20), (21), (n, 4), rad."""
        return self._legs("hip_target")

    @property
    def energy_model(self) -> np.ndarray:
        """Eq (1) at the speed the switching rule read, in the gait in force, J/m."""
        return self._columns["E_model"]

    @property
    def amplitude(self) -> np.ndarray:
        """Eq (15) amplitude Theta at the speed the rule read, rad."""
        return self._columns["amplitude"]

    @property
    def muscle_hip_per_m(self) -> np.ndarray:
        """Measured muscle energy at the hip joint rate per distance since the start, J/m."""
        return self._columns["muscle_hip_per_m"]

    @property
    def muscle_theta_per_m(self) -> np.ndarray:
        """Measured muscle energy at the leg angle rate per distance since the start, J/m."""
        return self._columns["muscle_theta_per_m"]

    @property
    def basal_per_m(self) -> np.ndarray:
        """Measured basal energy per distance since the start, J/m."""
        return self._columns["basal_per_m"]

    @property
    def cot(self) -> np.ndarray:
        """Mechanical cost of transport since the start (dimensionless)."""
        return self._columns["cot"]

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

    def to_dict(self) -> Dict[str, np.ndarray]:
        """The trace columns as a dict of arrays (CLI names)."""
        return dict(self._columns)

    def to_pandas(self) -> Any:
        """The trace as a ``pandas.DataFrame`` with the CLI's column names (needs pandas:
        ``pip install quadgait[pandas]``)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError as e:  # pragma: no cover - exercised without pandas only
            raise ImportError(
                "RunResult.to_pandas needs pandas: pip install 'quadgait[pandas]'"
            ) from e
        return pd.DataFrame({k: np.asarray(v) for k, v in self._columns.items()})

    def events_to_pandas(self) -> Any:
        """The events as a ``pandas.DataFrame`` (one row per event)."""
        import pandas as pd  # type: ignore[import-untyped]

        return pd.DataFrame([e.to_dict() for e in self.events])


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
        released. ``every`` keeps one trace row every ``every`` steps (and the last one).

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
    ``[output]``: note ``output.every`` defaults to 10 steps). With ``output_dir`` the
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
