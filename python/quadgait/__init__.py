"""quadgait: the quadruped gait-transition model of Ito, Yuasa & Ito (1996).

Four phase oscillators steered by potential functions pick the gait pattern, a planar
trunk on four massless legs is driven by a pseudo-inverse trunk controller, and an
energy-based rule switches walk -> trot -> gallop (and back) when the energy per unit
distance of eq (1) exceeds a threshold. The model runs in Rust (``quadgait._core``); this
package gives it a numpy face.

Quick start::

    import quadgait as qg

    sim = qg.Simulator(gait="walk", speed=1.0)
    result = sim.run(5.0, speed=qg.SpeedProfile.steps(1.0, [(2.0, 3.0)]))
    result.switches          # [Event(time=..., kind='switch', from_name='walk', ...)]
    result.theta.shape       # (5001, 4): leg angles, rad, legs LF, RF, LH, RH (t = 0 first)
    result.to_pandas()       # indexed by time; units in df.attrs["units"]
    v = sim.get_state()      # the whole state, a float64 vector: qg.State.layout() names it
    qg.plot.transition(result).savefig("walk-to-trot.png")

    # Gait maps at scale: every core by default, any concurrent.futures.Executor, or Dask.
    res = qg.sweep("sweeps/default-map.toml")       # or client=dask.distributed.Client()
    res.transition_map["up_speed"]                  # switch speeds up, per point and rung
    qg.plot.gait_map(res)

Units are SI throughout (m, s, kg, rad, N, J); every attribute's docstring gives its unit.
"""

from __future__ import annotations

import importlib as _importlib
from typing import TYPE_CHECKING, Any

from . import _core
from ._core import (
    LEG_NAMES,
    MAX_SPEED,
    TRACE_COLUMNS,
    Body,
    Command,
    Control,
    Controller,
    Cpg,
    Energy,
    Event,
    Gait,
    LegState,
    Model,
    Observation,
    ParamError,
    Params,
    Plant,
    ScenarioError,
    SimulationError,
    SpeedProfile,
    State,
    StepResult,
    Sweep,
    SweepError,
    Switching,
    default_scenario,
    load_scenario,
    scenarios,
    sweeps,
)
from ._schema import install as _install_schema

_install_schema()

from ._helpers import paper_speed_steps, speed_step, switch_speed_ratios
from ._run import COLUMNS, Column, RunResult, Simulator, run_scenario
from ._sweep import SweepFrames, SweepResult, run_sweep_task, run_sweep_tasks, sweep
from ._vec import VecSimulator, VecStep

if TYPE_CHECKING:  # pragma: no cover
    from . import plot as plot

__version__: str = _core.__version__

__all__ = [
    "__version__",
    "COLUMNS",
    "LEG_NAMES",
    "MAX_SPEED",
    "TRACE_COLUMNS",
    "Body",
    "Column",
    "Command",
    "Control",
    "Controller",
    "Cpg",
    "Energy",
    "Event",
    "Gait",
    "LegState",
    "Model",
    "Observation",
    "ParamError",
    "Params",
    "Plant",
    "RunResult",
    "ScenarioError",
    "SimulationError",
    "Simulator",
    "SpeedProfile",
    "State",
    "StepResult",
    "Sweep",
    "SweepError",
    "SweepFrames",
    "SweepResult",
    "Switching",
    "VecSimulator",
    "VecStep",
    "default_scenario",
    "load_scenario",
    "paper_speed_steps",
    "plot",
    "run_scenario",
    "run_sweep_task",
    "run_sweep_tasks",
    "scenarios",
    "speed_step",
    "sweep",
    "sweeps",
    "switch_speed_ratios",
]


def __getattr__(name: str) -> Any:
    # `quadgait.plot` needs matplotlib (the optional extra `quadgait[plot]`): it is
    # imported on first use, so `import quadgait` works without matplotlib.
    if name == "plot":
        return _importlib.import_module(".plot", __name__)
    raise AttributeError(f"module 'quadgait' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | {"plot"})
