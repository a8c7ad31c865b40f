"""Env-steps per second of quadgait's Gymnasium environments beside Gymnasium's MuJoCo
environments, in the same run.

    python scripts/bench_gym.py [--seconds 1.0] [--repeat 5]

Needs the quadgait wheel with the gym extra and, for the comparison, `gymnasium[mujoco]`
(PyPI; not a test dependency: without it the MuJoCo rows are left out). Prints Markdown
tables for BENCHMARKS.md, each figure the best of `--repeat` runs of about `--seconds`
of wall time:

- one `QuadrupedEnv.step()` (the env itself, and through `gym.make`'s wrappers), speed and
  gait tasks, frame_skip 1 (one 1 ms model step per env step);
- `QuadrupedVectorEnv` (the native vector env: one Rust call per batch, members over the
  cores) at n = 1, 64, 256, gait task;
- `VecSimulator.step` at n = 64 and 256 (no rewards or episodes);
- `SyncVectorEnv` over n QuadrupedEnvs (the usual Python way, for comparison);
- HalfCheetah-v5 and Ant-v5: one env, and `gym.make_vec(..., vectorization_mode="sync")`
  at n = 1, 64, 256 and "async" at n = 2 (one process per core). Their env step is
  frame_skip 5 steps of MuJoCo (50 ms of model time); quadgait's is one 1 ms step.

The rows count env steps (one observation per env per call), not model time.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from typing import Any, Callable, List, Tuple

import gymnasium as gym
import numpy as np

import quadgait as qg
import quadgait.gym as qgym


def rate(fn: Callable[[int], None], per_call: int, seconds: float, repeat: int) -> float:
    """Best env-steps/s of `fn(k)` (k calls of `per_call` env steps each)."""
    k = 1
    while True:  # calibrate: k calls take about `seconds`
        t = time.perf_counter()
        fn(k)
        el = time.perf_counter() - t
        if el > 0.2 * seconds:
            break
        k *= 4
    k = max(1, int(k * seconds / el))
    best = 0.0
    for _ in range(repeat):
        t = time.perf_counter()
        fn(k)
        best = max(best, k * per_call / (time.perf_counter() - t))
    return best


def single(env: Any, actions: List[Any]) -> Callable[[int], None]:
    env.reset(seed=0)
    n = len(actions)

    def go(k: int) -> None:
        for j in range(k):
            _, _, term, trunc, _ = env.step(actions[j % n])
            if term or trunc:
                env.reset()

    return go


def vector(env: Any, actions: np.ndarray) -> Callable[[int], None]:
    env.reset(seed=0)
    n = len(actions)

    def go(k: int) -> None:
        for j in range(k):
            env.step(actions[j % n])

    return go


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    S, R = a.seconds, a.repeat
    rows: List[Tuple[str, int, float]] = []

    def add(name: str, n: int, per_s: float) -> None:
        rows.append((name, n, per_s))
        print(f"  {name:60s} n={n:4d} {per_s:14,.0f} env-steps/s", flush=True)

    rng = np.random.default_rng(0)
    for task in ["speed", "gait"]:
        env = qgym.QuadrupedEnv(task=task)
        acts = ([np.array([v]) for v in rng.uniform(0.5, 10.0, 64)] if task == "speed"
                else [int(g) for g in rng.integers(0, 3, 64)])
        # Hold an action for 500 steps (a gait request changes nothing during a dwell).
        acts = [x for x in acts for _ in range(500)]
        add(f"QuadrupedEnv.step, {task} task", 1, rate(single(env, acts), 1, S, R))
        wrapped = gym.make(qgym.ENV_ID, task=task)
        add(f"gym.make(quadgait/Quadruped-v0).step, {task} task", 1,
            rate(single(wrapped, acts), 1, S, R))
    for n in [1, 64, 256]:
        venv = qgym.QuadrupedVectorEnv(n, task="gait")
        acts = np.repeat(rng.integers(0, 3, (20, n)), 500, axis=0)
        add("QuadrupedVectorEnv.step, gait task (native)", n, rate(vector(venv, acts), n, S, R))
    for n in [64, 256]:
        sim = qg.VecSimulator(n, gait="trot", speed=3.0)
        v = np.full(n, 3.0)
        add("VecSimulator.step (no episodes)", n,
            rate(lambda k: [sim.step(v) for _ in range(k)] and None, n, S, R))
    for n in [64]:
        sync = gym.vector.SyncVectorEnv([lambda: qgym.QuadrupedEnv(task="gait")] * n)
        acts = np.repeat(rng.integers(0, 3, (20, n)), 500, axis=0)
        add("SyncVectorEnv over QuadrupedEnvs, gait task", n, rate(vector(sync, acts), n, S, R))

    try:
        import mujoco  # noqa: F401
    except ImportError:
        print("(gymnasium[mujoco] not installed: MuJoCo rows left out)")
        mujoco = None
    if mujoco is not None:
        for env_id in ["HalfCheetah-v5", "Ant-v5"]:
            env = gym.make(env_id)
            env.action_space.seed(0)
            acts = [env.action_space.sample() for _ in range(256)]
            add(f"{env_id} step (gym.make)", 1, rate(single(env, acts), 1, S, R))
            for mode, n in [("sync", 1), ("sync", 64), ("sync", 256), ("async", 2)]:
                venv = gym.make_vec(env_id, num_envs=n, vectorization_mode=mode)
                venv.action_space.seed(0)
                acts = np.array([venv.action_space.sample() for _ in range(64)])
                add(f"{env_id} make_vec {mode}", n, rate(vector(venv, acts), n, S, R))
                venv.close()

    cpu = "unknown"
    if os.path.exists("/proc/cpuinfo"):
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    print()
    print(f"Machine: {cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, "
          f"gymnasium {gym.__version__}, quadgait {qg.__version__}"
          + (f", mujoco {mujoco.__version__}" if mujoco is not None else "") + ".")
    print()
    print("| environment | n | env-steps/s | us per env step |")
    print("|---|---:|---:|---:|")
    for name, n, r in rows:
        print(f"| {name} | {n} | {r:,.0f} | {1e6 / r:.3f} |")


if __name__ == "__main__":
    main()
