# Hand-written stubs of the extension module quadgait._core (crates/quadgait-py).
# Units are SI: m, s, kg, rad, N, J.

from __future__ import annotations

import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
TRACE_COLUMNS: List[str]
"""Names of the trace columns, in trace.csv's order (the column table expanded)."""
LEG_NAMES: List[str]
MAX_SPEED: float
"""Largest accepted speed of a command or a starting state, m/s (1000)."""
GAIT_COLORS: Tuple[str, ...]
POINT_COLORS: Tuple[str, ...]
INVALID_COLOR: str
LEG_COLORS: Tuple[str, ...]

Leg4 = Tuple[float, float, float, float]
Bool4 = Tuple[bool, bool, bool, bool]
ArrayLike = Union[float, Sequence[float], npt.NDArray[np.float64]]

class ParamError(ValueError):
    """An invalid parameter or input value."""

    field: str
    """Dotted key path, for example ``body.mass`` or ``gaits[1].beta``."""
    value: Optional[float]
    """The offending number, when there is one."""

class ScenarioError(ParamError):
    """An invalid scenario (file or dict)."""

class SweepError(ParamError):
    """An invalid sweep definition (file, TOML text or dict), or task results that do not
    belong to their sweep; ``field`` is the key path (``transition_map.v_max``,
    ``grid.body.mass``, ``cost_table.speeds[1]``)."""

class SimulationError(RuntimeError):
    """A fall under ``strict=True``, or a step asked of a stopped simulation."""

    reason: str
    time: Optional[float]
    result: Any

class Body:
    """Trunk and leg attachment points (read-only)."""

    @property
    def mass(self) -> float:
        """Trunk mass m, kg. Default 500."""
    @property
    def inertia(self) -> float:
        """Trunk pitch moment of inertia I, kg m^2. Default 130."""
    @property
    def hip_offset(self) -> Leg4:
        """Hip offsets l_i along the trunk axis, m (LF, RF, LH, RH). Default (0.6, 0.6, -0.6, -0.6)."""
    @property
    def gravity(self) -> float:
        """Gravitational acceleration g, m/s^2. Default 9.81."""
    @property
    def friction(self) -> Optional[float]:
        """Coefficient of friction mu between foot and ground, dimensionless. Default None:
        unlimited (no slip). With a value, a step in which a stance leg needs |F_X|/F_Y > mu
        stops the run with a slip halt."""
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Body:
        """The section from ``to_dict()`` output (how it unpickles); values unchecked."""
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Control:
    """Trunk controller of appendix B (read-only)."""

    @property
    def height(self) -> float:
        """Target trunk height Y_d, m. Default 1.2."""
    @property
    def pitch(self) -> float:
        """Target attitude psi_d, rad from the downward vertical. Default pi/2."""
    @property
    def b_x(self) -> float:
        """Forward damping B_X, N s/m. Default 500."""
    @property
    def k_y(self) -> float:
        """Vertical stiffness K_Y, N/m. Default 5.0e4."""
    @property
    def b_y(self) -> float:
        """Vertical damping B_Y, N s/m. Default 7.0e3."""
    @property
    def k_psi(self) -> float:
        """Pitch stiffness K_psi, N m/rad. Default 1.3e4."""
    @property
    def b_psi(self) -> float:
        """Pitch damping B_psi, N m s/rad. Default 1820."""
    @property
    def ankle_torque(self) -> bool:
        """Stance legs have an ankle torque. Default True."""
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Control:
        """The section from ``to_dict()`` output (how it unpickles); values unchecked."""
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Cpg:
    """Central pattern generator and swing legs (read-only)."""

    @property
    def swing_time(self) -> float:
        """Swing time T_sw, s. Default 0.35."""
    @property
    def coupling_gain(self) -> float:
        """Oscillator coupling gain K_c, rad/s. Default 5."""
    @property
    def diagonal_coupling(self) -> bool:
        """Also couple the diagonal pairs. Default False."""
    @property
    def k_d(self) -> float:
        """Time-scale factor k_D of the target dynamics, 1/s. Default 3."""
    @property
    def beta0(self) -> float:
        """Duty factor beta_0 where the D1 potential flips. Default 0.375."""
    @property
    def d_kick(self) -> float:
        """Nudge d_kick at a switch, rad. Default 0.1."""
    @property
    def swing_lag(self) -> float:
        """Swing lag time constant tau_sw, s. Default 0.01."""
    @property
    def swing_length_ratio(self) -> float:
        """Swing leg length / Y_d. Default 0.9."""
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Cpg:
        """The section from ``to_dict()`` output (how it unpickles); values unchecked."""
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Energy:
    """Energy model of section 3 (read-only)."""

    @property
    def viscosity(self) -> float:
        """Muscle viscosity b, N m s/rad. Default 60."""
    @property
    def basal(self) -> float:
        """Basal coefficient K2, J/s. Default 1500."""
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Energy:
        """The section from ``to_dict()`` output (how it unpickles); values unchecked."""
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Switching:
    """Energy-based switching rule (read-only)."""

    @property
    def enabled(self) -> bool:
        """Whether the rule runs. Default True."""
    @property
    def ratio(self) -> float:
        """E_sw / (2 sqrt(K1 K2)). Default 1.2."""
    @property
    def dwell_cycles(self) -> float:
        """Cycles of the new gait without a further switch. Default 1."""
    @property
    def speed_source(self) -> str:
        """"measured" or "commanded". Default "measured"."""
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Switching:
        """The section from ``to_dict()`` output (how it unpickles); values unchecked."""
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Gait:
    """One rung of the gait ladder."""

    @property
    def name(self) -> str: ...
    @property
    def beta(self) -> float:
        """Duty factor, in (0, 1)."""
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Gait:
        """The section from ``to_dict()`` output (how it unpickles); values unchecked."""
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

GaitsArg = Union[Sequence[Union[Gait, Tuple[str, float], Dict[str, Any]]], Dict[str, float]]

class Params:
    """Every parameter of a run (docs/MODEL.md section 10 defaults), validated and immutable.

    Keywords: field names (unique across sections, e.g. ``mass=400, ratio=1.3``), whole
    sections as dicts (``body={"mass": 400}``), ``dt`` or ``gaits``.
    """

    def __init__(self, **changes: Any) -> None: ...
    def replace(self, **changes: Any) -> Params: ...
    @classmethod
    def preset(cls, name: str, **changes: Any) -> Params:
        """Animal preset `name` ("chipmunk", "dog", "horse" = the defaults, "pony"; the
        files presets/NAME.toml, docs/MODEL.md section 10) with `changes` on top. An
        unknown name raises ParamError with field "preset"."""
    @staticmethod
    def presets() -> List[str]:
        """Names of the animal presets, in alphabetical order."""
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Params: ...
    @classmethod
    def from_toml(cls, path: Union[str, os.PathLike[str]]) -> Params: ...
    @classmethod
    def from_toml_str(cls, text: str) -> Params: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_toml(self) -> str: ...
    @property
    def dt(self) -> float:
        """Fixed time step, s. Default 0.001."""
    @property
    def body(self) -> Body: ...
    @property
    def control(self) -> Control: ...
    @property
    def cpg(self) -> Cpg: ...
    @property
    def energy(self) -> Energy: ...
    @property
    def switching(self) -> Switching: ...
    @property
    def gaits(self) -> Tuple[Gait, ...]: ...
    @property
    def gait_names(self) -> List[str]: ...
    @property
    def model(self) -> Model: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Model:
    """Derived constants and the closed forms of section 3 (eqs 1, 2, 15, 16)."""

    def __init__(self, params: Optional[Params] = None) -> None: ...
    @property
    def k1(self) -> float:
        """K1 = 4 b / Y_d^2, J s/m^2."""
    @property
    def k2(self) -> float:
        """K2, J/s."""
    @property
    def min_energy(self) -> float:
        """2 sqrt(K1 K2), J/m."""
    @property
    def switch_energy(self) -> float:
        """E_sw, J/m."""
    @property
    def optimal_amplitude(self) -> float:
        """Theta0, rad."""
    @property
    def gait_names(self) -> List[str]: ...
    @property
    def betas(self) -> List[float]: ...
    @property
    def periods(self) -> List[float]:
        """T = T_sw / (1 - beta), s."""
    @property
    def optimal_speeds(self) -> List[float]:
        """v0 of each gait, m/s (eq 2)."""
    @property
    def switch_speed_ratios(self) -> Tuple[float, float]:
        """(x_up, 1 / x_up)."""
    @property
    def predicted_switch_speeds(self) -> List[Tuple[Optional[float], Optional[float]]]:
        """Per gait (up, down) switch speeds, m/s."""
    @property
    def params(self) -> Params: ...
    def __eq__(self, other: object) -> bool:
        """Models compare by their parameters (bit for bit)."""
    def __hash__(self) -> int: ...
    @overload
    def energy(self, v: float, beta: float) -> float: ...
    @overload
    def energy(self, v: Union[Sequence[float], npt.NDArray[np.float64]], beta: float) -> npt.NDArray[np.float64]: ...
    @overload
    def amplitude(self, v: float, beta: float) -> float: ...
    @overload
    def amplitude(self, v: Union[Sequence[float], npt.NDArray[np.float64]], beta: float) -> npt.NDArray[np.float64]: ...
    def speed_from_amplitude(self, theta: ArrayLike, beta: float) -> Any: ...
    def energy_from_amplitude(self, theta: ArrayLike) -> Any: ...

class SpeedProfile:
    """Forward speed command over time (a scenario's ``[speed]`` table). Times are the
    simulator's clock (``sim.time``), also in a run that continues an earlier one."""

    @classmethod
    def constant(cls, value: float) -> SpeedProfile: ...
    @classmethod
    def steps(cls, initial: float, steps: Sequence[Union[Tuple[float, float], Dict[str, float]]]) -> SpeedProfile: ...
    @classmethod
    def ramps(cls, initial: float, ramps: Sequence[Union[Tuple[float, float, float], Dict[str, float]]]) -> SpeedProfile: ...
    @classmethod
    def points(cls, points: Sequence[Union[Tuple[float, float], Dict[str, float]]]) -> SpeedProfile: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> SpeedProfile: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def kind(self) -> str: ...
    @property
    def max_speed(self) -> float: ...
    @overload
    def at(self, t: float) -> float: ...
    @overload
    def at(self, t: Union[Sequence[float], npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]: ...
    def __call__(self, t: Any) -> Any: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class Event:
    """A touch-down, lift-off, switch or halt with its time (s)."""

    @property
    def time(self) -> float: ...
    @property
    def kind(self) -> str: ...
    @property
    def leg(self) -> Optional[int]: ...
    @property
    def leg_name(self) -> Optional[str]: ...
    @property
    def foot_x(self) -> Optional[float]: ...
    @property
    def from_gait(self) -> Optional[int]: ...
    @property
    def to_gait(self) -> Optional[int]: ...
    @property
    def from_name(self) -> Optional[str]: ...
    @property
    def to_name(self) -> Optional[str]: ...
    @property
    def speed(self) -> Optional[float]: ...
    @property
    def energy(self) -> Optional[float]: ...
    @property
    def amplitude(self) -> Optional[float]: ...
    @property
    def reason(self) -> Optional[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...
    @staticmethod
    def _from_state(state: Dict[str, Any]) -> Event: ...

class Observation:
    """What the controller observes: trunk pose and rates, legs."""

    def __init__(
        self,
        position: Sequence[float],
        velocity: Sequence[float],
        theta: Sequence[float],
        length: Sequence[float],
        contact: Sequence[bool],
    ) -> None: ...
    @property
    def position(self) -> Tuple[float, float, float]: ...
    @property
    def velocity(self) -> Tuple[float, float, float]: ...
    @property
    def theta(self) -> Leg4: ...
    @property
    def length(self) -> Leg4: ...
    @property
    def contact(self) -> Bool4: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...
    @staticmethod
    def _from_state(state: Dict[str, Any]) -> Observation: ...

class Command:
    """What goes to the plant for one step, and what the controller reported about it.

    ``Command(hip_target, stance, tau)`` builds the actuator command of your own
    controller for ``Plant.step``: hip-angle targets per leg (rad), the contact schedule
    (True = stance) and efforts (T_h, T_k, T_a) per leg, shape (4, 3). A wrong shape or a
    non-finite value raises ``ParamError`` naming the field. A built command has no
    telemetry: its ``force`` ... ``amplitude`` are None."""

    def __init__(
        self,
        hip_target: Union[Sequence[float], npt.NDArray[np.float64]],
        stance: Union[Sequence[bool], npt.NDArray[np.bool_]],
        tau: Union[Sequence[Sequence[float]], npt.NDArray[np.float64]],
    ) -> None: ...
    @property
    def hip_target(self) -> Leg4: ...
    @property
    def stance(self) -> Bool4: ...
    @property
    def tau(self) -> List[Tuple[float, float, float]]: ...
    @property
    def force(self) -> Optional[List[Tuple[float, float]]]: ...
    @property
    def active(self) -> Optional[Bool4]: ...
    @property
    def joint_rate(self) -> Optional[List[Tuple[float, float, float]]]: ...
    @property
    def wrench(self) -> Optional[Tuple[float, float, float]]: ...
    @property
    def gait(self) -> Optional[int]: ...
    @property
    def gait_name(self) -> Optional[str]: ...
    @property
    def switch(self) -> Optional[Dict[str, Any]]: ...
    @property
    def speed_read(self) -> Optional[float]: ...
    @property
    def energy(self) -> Optional[float]: ...
    @property
    def amplitude(self) -> Optional[float]: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...
    @staticmethod
    def _from_state(state: Dict[str, Any]) -> Command: ...

class Controller:
    """The controller alone: observation in, command out."""

    def __init__(self, params: Optional[Params] = None, gait: Union[str, int, None] = None) -> None: ...
    def update(self, observation: Observation, speed: float) -> Command: ...
    def reset(self) -> None: ...
    def copy(self) -> Controller: ...
    @staticmethod
    def _restore(params: Params, state: Dict[str, Any]) -> Controller: ...
    @property
    def gait(self) -> int: ...
    @property
    def gait_name(self) -> str: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def dwell_steps(self) -> int: ...
    @property
    def phase(self) -> Leg4: ...
    @property
    def targets(self) -> Tuple[float, float]: ...
    @property
    def params(self) -> Params: ...

class State:
    """Immutable snapshot of everything that changes during a run, with the simulator's
    last commanded speed (``sim.state = saved`` restores both)."""

    @property
    def time(self) -> float: ...
    @property
    def speed_command(self) -> Optional[float]:
        """The simulator's last commanded speed when the snapshot was taken, m/s (None for
        a state built otherwise)."""
    @property
    def steps(self) -> int: ...
    @property
    def position(self) -> Tuple[float, float, float]: ...
    @property
    def velocity(self) -> Tuple[float, float, float]: ...
    @property
    def gait(self) -> int: ...
    @property
    def phase(self) -> Leg4: ...
    @property
    def d1(self) -> float: ...
    @property
    def d2(self) -> float: ...
    @property
    def dwell_steps(self) -> int: ...
    @property
    def theta(self) -> Leg4: ...
    @property
    def length(self) -> Leg4: ...
    @property
    def foot_x(self) -> Leg4: ...
    @property
    def contact(self) -> Bool4: ...
    @property
    def energy(self) -> Dict[str, float]: ...
    @property
    def halted(self) -> Optional[str]: ...
    def observation(self) -> Observation: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> State: ...
    def copy(self) -> State: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...

class StepResult:
    """Diagnostics and events of one step."""

    @property
    def time(self) -> float: ...
    @property
    def speed_command(self) -> float: ...
    @property
    def speed_read(self) -> float: ...
    @property
    def energy(self) -> float: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def gait(self) -> int: ...
    @property
    def gait_name(self) -> str: ...
    @property
    def contact(self) -> Bool4: ...
    @property
    def active(self) -> Bool4: ...
    @property
    def tau(self) -> List[Tuple[float, float, float]]: ...
    @property
    def force(self) -> List[Tuple[float, float]]: ...
    @property
    def friction_ratio(self) -> Leg4: ...
    @property
    def hip_target(self) -> Leg4: ...
    @property
    def events(self) -> List[Event]: ...
    @property
    def switch(self) -> Optional[Event]: ...
    @property
    def halted(self) -> Optional[str]: ...
    @property
    def fell(self) -> bool: ...
    @property
    def command(self) -> Command:
        """The controller's output of the step: the command that drove the plant, with
        its telemetry."""
    def to_dict(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0)."""
    def __hash__(self) -> int: ...
    @staticmethod
    def _from_state(state: Dict[str, Any]) -> StepResult: ...

class Simulator:
    """The model stepping in Rust (see quadgait.Simulator)."""

    def __init__(
        self,
        params: Optional[Params] = None,
        gait: Union[str, int, None] = None,
        speed: Optional[float] = None,
        *,
        strict: bool = False,
    ) -> None: ...
    def step(self, speed: Optional[float] = None) -> StepResult: ...
    def _run(
        self,
        duration: float,
        speed: Union[float, SpeedProfile, Callable[[float], float], None] = None,
        every: Optional[int] = None,
    ) -> Tuple[npt.NDArray[np.float64], List[Event], Dict[str, Any]]: ...
    def _assign(self, other: Simulator) -> None: ...
    @classmethod
    def _restore(
        cls,
        params: Params,
        state: State,
        initial_gait: int,
        initial_speed: float,
        speed: float,
        strict: bool,
    ) -> Any: ...
    @property
    def state(self) -> State: ...
    @state.setter
    def state(self, value: State) -> None: ...
    def reset(self, gait: Union[str, int, None] = None, speed: Optional[float] = None) -> None: ...
    def copy(self) -> Simulator: ...
    @property
    def params(self) -> Params: ...
    @property
    def model(self) -> Model: ...
    @property
    def time(self) -> float: ...
    @property
    def gait(self) -> int: ...
    @property
    def gait_name(self) -> str: ...
    @property
    def gait_names(self) -> Tuple[str, ...]: ...
    @property
    def speed(self) -> float: ...
    @speed.setter
    def speed(self, value: float) -> None: ...
    @property
    def strict(self) -> bool: ...
    @property
    def halted(self) -> Optional[str]: ...

class Plant:
    """The built-in body alone (trunk and four massless legs), for your own controller.

    ``Plant(params=None, gait="walk", speed=1.0, *, state=None, strict=False)`` starts as
    ``Simulator(params, gait, speed)`` does (or in the body of ``state``);
    ``step(command)`` advances ``params.dt`` under a ``Command`` and returns the new
    ``Observation``. A fall sets ``halted`` (raises ``SimulationError`` if strict). No
    energy integrals. Replaying ``StepResult.command`` from the same start reproduces a
    simulator run bit for bit."""

    def __init__(
        self,
        params: Optional[Params] = None,
        gait: Union[str, int, None] = None,
        speed: Optional[float] = None,
        *,
        state: Optional[State] = None,
        strict: bool = False,
    ) -> None: ...
    def step(self, command: Command) -> Observation: ...
    def observation(self) -> Observation: ...
    @property
    def events(self) -> List[Event]:
        """The touch-downs, lift-offs and halt of the last step."""
    def reset(self, gait: Union[str, int, None] = None, speed: Optional[float] = None) -> None: ...
    def copy(self) -> Plant: ...
    @staticmethod
    def _restore(params: Params, state: Dict[str, Any]) -> Plant: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def position(self) -> Tuple[float, float, float]: ...
    @property
    def velocity(self) -> Tuple[float, float, float]: ...
    @property
    def theta(self) -> Leg4: ...
    @property
    def length(self) -> Leg4: ...
    @property
    def foot_x(self) -> Leg4: ...
    @property
    def contact(self) -> Bool4: ...
    @property
    def halted(self) -> Optional[str]: ...
    @property
    def strict(self) -> bool: ...
    @property
    def params(self) -> Params: ...
    @property
    def gait_names(self) -> Tuple[str, ...]: ...

Task = Dict[str, Any]
"""One unit of a sweep's work: ``{"kind": "transition", "point": p}`` or
``{"kind": "cost", "point": p, "gait": g, "speed": s}`` (ladder and speed indices)."""

class Sweep:
    """A validated sweep definition (the CLI's sweep file schema, see ``sweeps/``).

    ``Sweep(source)``: a path (TOML, or JSON ending in ``.json``), TOML text (a str with a
    newline or ``=``), a dict of the schema, or a Sweep. Raises ``SweepError``."""

    def __init__(self, source: Union[str, os.PathLike[str], Dict[str, Any], Sweep]) -> None: ...
    @classmethod
    def from_toml(cls, text: str) -> Sweep: ...
    @classmethod
    def from_json(cls, text: str) -> Sweep: ...
    @classmethod
    def from_path(cls, path: Union[str, os.PathLike[str]]) -> Sweep: ...
    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> Sweep: ...
    @property
    def name(self) -> str:
        """Name (the CLI's default output folder is ``out/NAME``)."""
    @property
    def num_points(self) -> int:
        """Number of grid points (1 without a grid)."""
    @property
    def grid_keys(self) -> List[str]:
        """Grid keys in the grid's order (sorted; the last varies fastest)."""
    @property
    def gait_names(self) -> List[str]:
        """The ladder's gait names, slowest first."""
    @property
    def friction_threshold(self) -> float:
        """Friction ratio above which a table row is marked invalid. Default 1.0."""
    def tasks(self) -> List[Task]:
        """Every task, in the sweep's fixed order."""
    def run_task(self, task: Task) -> str:
        """Runs one task (GIL released); its result as exact JSON text."""
    def run_tasks(self, tasks: Sequence[Task]) -> List[str]:
        """Runs tasks one after the other (GIL released); results as JSON texts, in order."""
    def point(self, index: int) -> Dict[str, Any]:
        """Grid values ``{key: value}`` of point ``index``."""
    def point_params(self, index: int) -> Params:
        """The validated parameters at point ``index``."""
    def to_json(self) -> str:
        """The definition as pretty JSON (``Sweep.from_json`` reads it back equal)."""
    def to_dict(self) -> Dict[str, Any]:
        """The definition as a dict, every default filled in."""
    def __eq__(self, other: object) -> bool: ...

class SweepResult:
    """A finished sweep's tables, assembled in Rust (see quadgait.SweepResult, which wraps
    this class)."""

    @staticmethod
    def assemble(sweep: Sweep, results: Sequence[str]) -> SweepResult: ...
    @property
    def sweep(self) -> Sweep: ...
    @property
    def definition(self) -> Dict[str, Any]: ...
    @property
    def points(self) -> List[Dict[str, Any]]: ...
    @property
    def gait_names(self) -> List[str]: ...
    @property
    def transition_map(self) -> Optional[Dict[str, Any]]:
        """Columns of transition_map.csv: numpy arrays for numbers, lists for names."""
    @property
    def cost_table(self) -> Optional[Dict[str, Any]]:
        """Columns of cost_table.csv: numpy arrays for numbers, lists for names."""
    def transition_csv(self) -> Optional[str]: ...
    def cost_csv(self) -> Optional[str]: ...
    def write(self, dir: Union[str, os.PathLike[str]]) -> List[str]: ...

def _run_scenario(
    source: Union[str, os.PathLike[str], Dict[str, Any]],
    output_dir: Union[str, os.PathLike[str], None] = None,
) -> Tuple[npt.NDArray[np.float64], List[Event], Dict[str, Any]]: ...
def load_scenario(source: Union[str, os.PathLike[str], Dict[str, Any]]) -> Dict[str, Any]: ...
def default_scenario() -> Dict[str, Any]: ...
def paper_experiments() -> List[Dict[str, Any]]: ...
def scenarios() -> List[str]: ...
def _trace_column_table() -> List[Dict[str, Any]]: ...
def sweeps() -> List[str]: ...
def _cli_main(argv: List[str]) -> int: ...
def _native_run_seconds(duration: float, gait: str = "walk", speed: float = 1.0) -> float: ...
def _native_scenario_seconds(duration: float, gait: str = "walk", speed: float = 1.0) -> float: ...
