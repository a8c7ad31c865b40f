"""Gymnasium environments of the model (the extra ``quadgait[gym]``).

``import quadgait.gym`` registers ``quadgait/Quadruped-v0``::

    import gymnasium as gym
    import quadgait.gym

    env = gym.make("quadgait/Quadruped-v0", task="gait")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = gym.make_vec("quadgait/Quadruped-v0", num_envs=256, task="gait",
                        vectorization_mode="vector_entry_point")   # QuadrupedVectorEnv

Two tasks:

- ``task="speed"``: the action is the commanded forward speed (``Box([0], [max_speed])``,
  m/s); the paper's energy rule switches gaits. Reward: tracking the target speed.
- ``task="gait"``: the action is the gait (``Discrete(number of gaits)``, a ladder index:
  0 walk, 1 trot, 2 gallop), switched to with the rule's kick of the oscillators and its
  dwell (a request during a dwell waits for its end); the speed command is the target.
  Reward: minus the cost of transport, with a speed-tracking term, so that a learned
  policy can be compared with the energy rule as a policy
  (``examples/gait_baselines.py``).

Reward per env step, for both: ``healthy_reward`` (while the body stands) minus
``energy_weight * E / (m g v* t)`` (the model energy E of eq (1) spent in the step over
body weight, the target speed v* (at least 0.1 m/s) and the step's time t: the cost of
transport) minus ``speed_weight * (v - v*)^2`` (forward speed v at the step's end, m/s).

Observation (float64, ``OBSERVATION`` names each slot with its unit): trunk height,
pitch, velocities and pitch rate; the four oscillator phases; the phase-difference targets
D1 and D2; the gait; the speed command; the energy rate; the dwell left; the four
contacts; the target speed. Episodes end by termination when the body falls or a foot
slips (``info["halted"]`` says why), by truncation after ``episode_duration`` seconds.

``reset(seed=...)`` draws from the env's ``np_random``, in this order: the target speeds at
the boundaries of segments of ``segment_duration`` seconds (uniform in ``target_speed``;
the target ramps linearly between them: a random piecewise-linear speed profile), then
the start's
perturbation: each phase offset uniform in ``[-phase_noise, phase_noise]`` rad, the
forward speed scaled by ``1 + u``, u uniform in ``[-speed_noise, speed_noise]``, and the
vertical speed (m/s) and pitch rate (rad/s) each uniform in
``[-velocity_noise, velocity_noise]``. The start is the steady state of the gait the first
target is steady in (below its predicted upward switch speed), at that speed.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._core import MAX_SPEED, ParamError, Params, VecSimulator

ENV_ID = "quadgait/Quadruped-v0"
"""The registered id."""

TASKS = ("speed", "gait")

OBSERVATION: Tuple[Tuple[str, str, str], ...] = tuple(VecSimulator.observation_layout()) + (
    ("target_speed", "m/s", "the target forward speed of the next step"),
)
"""The observation's slots: ``(name, unit, description)``, in order."""

# Reward weights by task: (energy_weight, speed_weight).
_WEIGHTS = {"speed": (0.0, 1.0), "gait": (1.0, 0.1)}


def _error(field: str, value: Any, message: str) -> ParamError:
    e = ParamError(message)
    e.field = field
    e.value = value if isinstance(value, float) else None
    return e


def _nonnegative(field: str, v: Any) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise TypeError(f"{field} must be a number, got {type(v).__name__}") from None
    if not (np.isfinite(f) and f >= 0.0):
        raise _error(field, f, f"{field} must be finite and >= 0, got {f}")
    return f


class _Settings:
    """The keyword arguments of both envs, checked."""

    def __init__(
        self,
        task: str,
        params: Union[Params, Sequence[Params], None],
        num_envs: int,
        frame_skip: int = 1,
        episode_duration: float = 10.0,
        segment_duration: float = 2.5,
        target_speed: Tuple[float, float] = (0.5, 10.0),
        max_speed: float = 12.0,
        healthy_reward: float = 1.0,
        energy_weight: Optional[float] = None,
        speed_weight: Optional[float] = None,
        phase_noise: float = 0.05,
        speed_noise: float = 0.02,
        velocity_noise: float = 0.02,
    ) -> None:
        if task not in TASKS:
            raise _error("task", None, f'task must be "speed" or "gait", got {task!r}')
        if isinstance(frame_skip, bool) or not isinstance(frame_skip, (int, np.integer)):
            raise TypeError(f"frame_skip must be an int >= 1, got {type(frame_skip).__name__}")
        try:
            lo, hi = (float(x) for x in target_speed)
        except (TypeError, ValueError):
            raise TypeError("target_speed must be a pair (low, high) of speeds in m/s") from None
        if not (0.0 <= lo <= hi <= MAX_SPEED):
            raise _error(
                "target_speed", None,
                f"target_speed must be (low, high) with 0 <= low <= high <= {MAX_SPEED} m/s, "
                f"got ({lo}, {hi})",
            )
        ew, sw = _WEIGHTS[task]
        self.task = task
        self.target_speed = (lo, hi)
        self.phase_noise = _nonnegative("phase_noise", phase_noise)
        self.speed_noise = _nonnegative("speed_noise", speed_noise)
        self.velocity_noise = _nonnegative("velocity_noise", velocity_noise)
        if self.speed_noise >= 1.0:
            raise _error("speed_noise", self.speed_noise,
                         f"speed_noise must be below 1, got {self.speed_noise}")
        self.core = _core._EnvBatch(
            num_envs,
            task,
            params,
            frame_skip=int(frame_skip),
            episode_duration=float(episode_duration),
            segment_duration=float(segment_duration),
            healthy_reward=float(healthy_reward),
            energy_weight=float(ew if energy_weight is None else energy_weight),
            speed_weight=float(sw if speed_weight is None else speed_weight),
            max_speed=float(max_speed),
        )
        self.max_speed = float(max_speed)

    def spaces(self) -> Tuple[spaces.Space[Any], spaces.Space[Any]]:
        obs: spaces.Space[Any] = spaces.Box(
            -np.inf, np.inf, shape=(_core._EnvBatch.observation_size(),), dtype=np.float64
        )
        act: spaces.Space[Any]
        if self.task == "speed":
            act = spaces.Box(0.0, self.max_speed, shape=(1,), dtype=np.float64)
        else:
            act = spaces.Discrete(self.core.num_gaits(0))
        return obs, act

    def draw(self, rng: np.random.Generator) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The random start of an episode: targets, then the perturbation (module doc)."""
        lo, hi = self.target_speed
        targets = rng.uniform(lo, hi, size=self.core.num_targets)
        p = np.empty(7)
        p[:4] = rng.uniform(-self.phase_noise, self.phase_noise, size=4)
        p[4] = rng.uniform(-self.speed_noise, self.speed_noise)
        p[5:] = rng.uniform(-self.velocity_noise, self.velocity_noise, size=2)
        return targets, p

    def info(self, i: int) -> Dict[str, Any]:
        return dict(self.core.info_dict(i))


class QuadrupedEnv(gym.Env[npt.NDArray[np.float64], Any]):
    """The model as a Gymnasium environment (see the module doc for tasks and rewards).

    ``QuadrupedEnv(task="speed", params=None, *, frame_skip=1, episode_duration=10.0,
    segment_duration=2.5, target_speed=(0.5, 10.0), max_speed=12.0, healthy_reward=1.0,
    energy_weight=None, speed_weight=None, phase_noise=0.05, speed_noise=0.02,
    velocity_noise=0.02)``: ``frame_skip`` simulation steps of ``params.dt`` per env step;
    durations in s; speeds in m/s; weights None for the task's defaults (speed: 0 and 1;
    gait: 1 and 0.1). ``info`` holds the time (s), the gait index, whether the step
    switched, the distance (m) and the halt reason (or None).
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, task: str = "speed", params: Optional[Params] = None, **settings: Any) -> None:
        self._s = _Settings(task, params, 1, **settings)
        self._core = self._s.core
        self.observation_space, self.action_space = self._s.spaces()
        self._started = False

    @property
    def task(self) -> str:
        """The task: "speed" or "gait"."""
        return self._s.task

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[npt.NDArray[np.float64], Dict[str, Any]]:
        super().reset(seed=seed)
        targets, p = self._s.draw(self.np_random)
        obs = self._core.reset(0, targets, p)
        self._started = True
        return obs, self._s.info(0)

    def step(
        self, action: Any
    ) -> Tuple[npt.NDArray[np.float64], float, bool, bool, Dict[str, Any]]:
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        return self._core.step1(action)

    def get_state(self) -> npt.NDArray[np.float64]:
        """The simulator's state as a ``Simulator.get_state()`` vector."""
        return self._core.get_state(0)

    def rule_action(self) -> int:
        """The energy rule as a policy of the gait task: the gait the paper's rule would
        switch to in the next simulation step, else the gait in force (ladder index)."""
        return int(self._core.rule_actions()[0])


class QuadrupedVectorEnv(VectorEnv[npt.NDArray[np.float64], Any, npt.NDArray[Any]]):
    """``num_envs`` QuadrupedEnvs stepped together in Rust over the cores (not a Python
    loop over envs), with Gymnasium's next-step autoreset: the step after an episode ends
    resets that env (its action ignored; reward 0, not terminated or truncated). Env ``i``
    is, bit for bit, a ``QuadrupedEnv`` reset with seed ``seed + i`` and reset again
    whenever its episode ends. Same keyword arguments as ``QuadrupedEnv``; ``params`` may
    also be a list of ``num_envs``. ``info`` is empty, for speed (``env_info(i)`` gives
    one env's).
    """

    metadata: Dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        task: str = "speed",
        params: Union[Params, Sequence[Params], None] = None,
        **settings: Any,
    ) -> None:
        self._s = _Settings(task, params, num_envs, **settings)
        self._core = self._s.core
        self.num_envs = self._core.num_envs
        self.single_observation_space, self.single_action_space = self._s.spaces()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs: List[Optional[np.random.Generator]] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._any_autoreset = False
        self._started = False

    @property
    def task(self) -> str:
        """The task: "speed" or "gait"."""
        return self._s.task

    def _reset_one(self, i: int) -> None:
        rng = self._rngs[i]
        if rng is None:
            rng = self._rngs[i] = seeding.np_random()[0]
        self._core.reset(i, *self._s.draw(rng))

    def reset(
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[npt.NDArray[np.float64], Dict[str, Any]]:
        if seed is None:
            seeds: List[Optional[int]] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        elif isinstance(seed, bool):
            raise TypeError("seed must be an int, a list of ints or None, got bool")
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise _error("seed", None,
                             f"seed must be an int or a list of num_envs = {self.num_envs}, "
                             f"got a list of {len(seeds)}")
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i] = seeding.np_random(s)[0]
            self._reset_one(i)
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._any_autoreset = False
        self._started = True
        return self._core.observations(), {}

    def step(
        self, actions: Any
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_],
               npt.NDArray[np.bool_], Dict[str, Any]]:
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        skip = None
        if self._any_autoreset:
            for i in np.flatnonzero(self._autoreset):
                self._reset_one(int(i))
            skip = self._autoreset
        obs, rewards, terminated, truncated, self._autoreset, self._any_autoreset = (
            self._core.step(actions, skip)
        )
        return obs, rewards, terminated, truncated, {}

    def env_info(self, i: int) -> Dict[str, Any]:
        """The ``info`` a single env would give for env ``i``'s last step."""
        return self._s.info(i)

    def get_state(self, i: int) -> npt.NDArray[np.float64]:
        """Env ``i``'s simulator state as a ``Simulator.get_state()`` vector."""
        return self._core.get_state(i)

    def rule_actions(self) -> npt.NDArray[np.int64]:
        """The energy rule as a policy of the gait task, per env (``QuadrupedEnv.rule_action``)."""
        return self._core.rule_actions()


def _register() -> None:
    if ENV_ID not in gym.registry:
        gym.register(
            id=ENV_ID,
            entry_point="quadgait.gym:QuadrupedEnv",
            vector_entry_point="quadgait.gym:QuadrupedVectorEnv",
        )


_register()

__all__ = ["ENV_ID", "OBSERVATION", "TASKS", "QuadrupedEnv", "QuadrupedVectorEnv"]
