"""Baselines of the gait task (quadgait.gym, task="gait"): the paper's energy rule as a
policy beside simple policies, over fixed seeds, so that a learned policy has numbers to
beat.

    python examples/gait_baselines.py [--seeds 20] [--frame-skip 1 10]

Needs the wheel with the gym extra (pip install "quadgait[gym]"). Every policy is
evaluated on the same episodes (seed s gives the same targets and start to every policy):

- energy rule: ``env.rule_action()``, the gait the paper's switching rule would pick next
  (with frame_skip = 1 this is the built-in rule exactly);
- lowest energy: at each step, the gait whose eq (1) energy per distance is lowest at the
  target speed (the closed form ``Model.energy(v, beta)``), a greedy oracle of the reward's
  energy term;
- always walk / trot / gallop;
- random: a uniformly random gait each step (its own generator, seeded by the episode).

Reported per policy: the return (mean and standard deviation over seeds), the cost of
transport (model energy over body weight and distance), the mean absolute speed error,
switches per episode, and episodes that ended by a fall or slip.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Callable, Dict, List

import numpy as np

import quadgait as qg
import quadgait.gym as qgym

OBS = {s[0]: i for i, s in enumerate(qgym.OBSERVATION)}
STATE = {s[0]: i for i, s in enumerate(qg.State.layout())}
Policy = Callable[[qgym.QuadrupedEnv, np.ndarray, np.random.Generator], int]


def lowest_energy_policy() -> Policy:
    model = qg.Simulator().model
    betas = model.betas

    def act(env: qgym.QuadrupedEnv, obs: np.ndarray, rng: np.random.Generator) -> int:
        v = max(float(obs[OBS["target_speed"]]), 1e-3)
        return int(np.argmin([model.energy(v, b) for b in betas]))

    return act


def policies() -> Dict[str, Policy]:
    return {
        "energy rule": lambda env, obs, rng: env.rule_action(),
        "lowest energy": lowest_energy_policy(),
        "always walk": lambda env, obs, rng: 0,
        "always trot": lambda env, obs, rng: 1,
        "always gallop": lambda env, obs, rng: 2,
        "random": lambda env, obs, rng: int(rng.integers(3)),
    }


def episode(policy: Policy, seed: int, frame_skip: int) -> Dict[str, float]:
    env = qgym.QuadrupedEnv(task="gait", frame_skip=frame_skip)
    p = qg.Params()
    weight = p.body.mass * p.body.gravity
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(10_000 + seed)
    ret, err, steps, switches = 0.0, 0.0, 0, 0
    e0 = env.get_state()[STATE["energy_model"]]
    while True:
        obs, r, term, trunc, info = env.step(policy(env, obs, rng))
        ret += r
        err += abs(obs[OBS["velocity_x"]] - obs[OBS["target_speed"]])
        steps += 1
        switches += info["switched"]
        if term or trunc:
            break
    energy = env.get_state()[STATE["energy_model"]] - e0
    return {
        "return": ret,
        "cot": energy / (weight * max(info["distance"], 1e-9)),
        "speed_error": err / steps,
        "switches": switches,
        "ended": float(term),
    }


def evaluate(seeds: int, frame_skip: int) -> Dict[str, List[Dict[str, float]]]:
    return {
        name: [episode(pol, s, frame_skip) for s in range(seeds)]
        for name, pol in policies().items()
    }


def table(results: Dict[str, List[Dict[str, float]]], frame_skip: int, seeds: int) -> str:
    dt = qg.Params().dt * frame_skip
    lines = [
        f"Gait task, frame_skip = {frame_skip} ({dt * 1e3:g} ms per env step), "
        f"{seeds} seeds (0..{seeds - 1}), episodes of 10 s, default weights "
        "(healthy 1, energy 1, speed 0.1):",
        "",
        "| policy | return, mean ± sd | cost of transport | mean abs speed error, m/s "
        "| switches per episode | falls or slips |",
        "|---|---|---|---|---|---|",
    ]
    for name, runs in results.items():
        r = [x["return"] for x in runs]
        sd = statistics.stdev(r) if len(r) > 1 else 0.0
        lines.append(
            f"| {name} | {statistics.mean(r):.1f} ± {sd:.1f} "
            f"| {statistics.mean(x['cot'] for x in runs):.4f} "
            f"| {statistics.mean(x['speed_error'] for x in runs):.3f} "
            f"| {statistics.mean(x['switches'] for x in runs):.1f} "
            f"| {int(sum(x['ended'] for x in runs))} of {len(runs)} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--frame-skip", type=int, nargs="+", default=[1, 10])
    args = ap.parse_args()
    for fs in args.frame_skip:
        t = time.perf_counter()
        res = evaluate(args.seeds, fs)
        print(table(res, fs, args.seeds))
        print(f"\n({time.perf_counter() - t:.1f} s)\n")


if __name__ == "__main__":
    main()
