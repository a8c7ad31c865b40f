"""pytest-benchmark figures for BENCHMARKS.md, and the cost of run() against the native
Rust run. In the normal test run (`--benchmark-disable`) each benchmark runs once."""

from __future__ import annotations

import time

import pytest

import quadgait as qg
from quadgait import _core


def test_bench_run_10s(benchmark) -> None:
    sim = qg.Simulator(gait="walk", speed=1.0)

    def run():
        sim.reset()
        return sim.run(10.0)

    res = benchmark.pedantic(run, rounds=20, iterations=1, warmup_rounds=2)
    assert len(res) == 10_000


def test_bench_run_10s_profile(benchmark) -> None:
    sim = qg.Simulator(gait="walk", speed=1.0)
    prof = qg.speed_step(1.0, 3.0, 2.0)

    def run():
        sim.reset()
        return sim.run(10.0, speed=prof)

    res = benchmark.pedantic(run, rounds=20, iterations=1, warmup_rounds=2)
    assert len(res.switches) == 1


def test_bench_native_core_10s(benchmark) -> None:
    # The same 10 000 steps through quadgait_core::Simulator::run_for, nothing recorded,
    # timed inside Rust (the number run() is held to).
    secs = benchmark.pedantic(lambda: _core._native_run_seconds(10.0, "walk", 1.0),
                              rounds=20, iterations=1, warmup_rounds=2)
    assert secs > 0


def test_bench_native_scenario_10s(benchmark) -> None:
    # quadgait_scenario::run of the same run recording every step (the CLI's loop).
    secs = benchmark.pedantic(lambda: _core._native_scenario_seconds(10.0, "walk", 1.0),
                              rounds=20, iterations=1, warmup_rounds=2)
    assert secs > 0


def test_bench_step_call(benchmark) -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    benchmark.pedantic(sim.step, rounds=2000, iterations=10, warmup_rounds=10)


def test_bench_step_loop_1000(benchmark) -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    step = sim.step

    def loop():
        for _ in range(1000):
            step(3.0)

    benchmark.pedantic(loop, rounds=20, iterations=1, warmup_rounds=1)


def best_of(f, n: int = 9) -> float:
    best = float("inf")
    for _ in range(n):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


@pytest.mark.parametrize("gait, speed", [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0)])
def test_run_costs_at_most_1_5x_the_native_rust_run(gait: str, speed: float) -> None:
    # Best of several, both sides, so that a busy machine slows both alike.
    sim = qg.Simulator(gait=gait, speed=speed)

    def run():
        sim.reset()
        sim.run(10.0)

    python = best_of(run)
    native = min(_core._native_run_seconds(10.0, gait, speed) for _ in range(9))
    assert python <= 1.5 * native, (python, native, python / native)
