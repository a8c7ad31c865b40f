"""pytest-benchmark figures for BENCHMARKS.md, and the cost of run() against the native
Rust run. In the normal test run (`--benchmark-disable`) each benchmark runs once."""

from __future__ import annotations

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

# The ratio run() / native (target: at most 1.5x) is read off these benchmarks and kept in
# BENCHMARKS.md; it is not asserted here, since a timed unit test fails on a busy machine
# for reasons that have nothing to do with the code.
