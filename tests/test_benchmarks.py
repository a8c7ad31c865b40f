"""pytest-benchmark figures for BENCHMARKS.md, and the cost of run() against the native
Rust run. They measure, they do not pass or fail: tests/conftest.py deselects them unless
pytest is asked for them, with `--benchmark-only` (timed: scripts/test-python.sh --bench)
or `--benchmark-disable` (each runs once, untimed, on small grids: a smoke test)."""

from __future__ import annotations

import quadgait as qg
from quadgait import _core, _sweep


def test_bench_run_10s(benchmark) -> None:
    sim = qg.Simulator(gait="walk", speed=1.0)

    def run():
        sim.reset()
        return sim.run(10.0)

    res = benchmark.pedantic(run, rounds=20, iterations=1, warmup_rounds=2)
    assert len(res) == 10_001  # the start row, then 10,000 steps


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


def test_bench_vec_simulator_step(benchmark) -> None:
    import numpy as np

    for n in (256,):
        vec = qg.VecSimulator(n, gait="trot", speed=3.0)
        v = np.full(n, 3.0)
        benchmark.pedantic(vec.step, args=(v,), rounds=500, iterations=4, warmup_rounds=10)


def _gym_or_skip():
    import pytest

    return pytest.importorskip("quadgait.gym")


def test_bench_gym_env_step(benchmark) -> None:
    qgym = _gym_or_skip()
    env = qgym.QuadrupedEnv(task="gait")
    env.reset(seed=0)
    benchmark.pedantic(env.step, args=(1,), rounds=2000, iterations=4, warmup_rounds=10)


def test_bench_gym_vector_env_step_256(benchmark) -> None:
    import numpy as np

    qgym = _gym_or_skip()
    venv = qgym.QuadrupedVectorEnv(256, task="gait")
    venv.reset(seed=0)
    a = np.ones(256, dtype=np.int64)
    benchmark.pedantic(venv.step, args=(a,), rounds=500, iterations=4, warmup_rounds=10)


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


# -- sweeps (BENCHMARKS.md, "Sweeps"): grid points per second ------------------------------
#
# Two sweeps of independent grid points: a transition map (the default ramps 0.5 -> 12 ->
# 0.5 m/s, 30 s each way, 66 s of model time per point) over 24 values of the E_sw ratio,
# and a cost table (3 gaits x 15 speeds x 8 s runs per point) over 8 body masses, each
# about 0.5 to 1 s of work on one core. Each runs serially in this process, on a warm
# process pool of 1 and of 2 workers, on 2 threads, on a fresh default pool, and on the
# 2-worker LocalCluster; points/s = extra_info["points"] / median time. The CLI
# (`quadgait sweep -j 1`, `-j 2`) is timed on the same definitions, process start and
# output files included. With the benchmarks disabled (--benchmark-disable) each runs once
# on a grid of 2 points.

import concurrent.futures as _cf  # noqa: E402
import statistics  # noqa: E402
import subprocess as _sp  # noqa: E402
import time  # noqa: E402

import pytest  # noqa: E402

_TRANSITION_MAP = {"v_min": 0.5, "v_max": 12.0, "ramp_time": 30.0, "hold": 2.0}
_COST_TABLE = {
    "speeds": [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0],
    "duration": 8.0,
    "measure": 4.0,
}


def _bench_definition(kind: str, full: bool) -> dict:
    if kind == "transition":
        n = 24 if full else 2
        ratios = [round(1.16 + (1.7 - 1.16) * k / (n - 1), 6) for k in range(n)]
        return {"name": "bench-transition", "grid": {"switching.ratio": ratios},
                "transition_map": dict(_TRANSITION_MAP)}
    n = 8 if full else 2
    return {"name": "bench-cost", "grid": {"body.mass": [400.0 + 50.0 * k for k in range(n)]},
            "cost_table": dict(_COST_TABLE)}


def _toml(d: dict) -> str:
    def val(v):
        return "[" + ", ".join(repr(x) for x in v) + "]" if isinstance(v, list) else repr(v)

    lines = [f'name = "{d["name"]}"', "[grid]"]
    lines += [f'"{k}" = {val(v)}' for k, v in d["grid"].items()]
    for section in ("transition_map", "cost_table"):
        if section in d:
            lines.append(f"[{section}]")
            lines += [f"{k} = {val(v)}" for k, v in d[section].items()]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def pools():
    # Warm pools (their workers started and the package imported), so that the figures
    # are the sweep's throughput, not the pool's start-up (timed apart: "cold").
    ctx = _sweep._pool_context()  # as qg.sweep's own pool: never a fork
    out = {n: _cf.ProcessPoolExecutor(n, mp_context=ctx) for n in (1, 2)}
    js = qg.Sweep(_bench_definition("cost", False)).to_json()
    for n, p in out.items():
        list(p.map(qg.run_sweep_tasks, [js] * 2 * n, [[]] * 2 * n))  # no task: imports only
    yield out
    for p in out.values():
        p.shutdown()


def _bench_sweep(benchmark, kind: str, **kwargs) -> None:
    sw = qg.Sweep(_bench_definition(kind, not benchmark.disabled))
    benchmark.extra_info["points"] = sw.num_points
    benchmark.extra_info["tasks"] = len(sw.tasks())
    res = benchmark.pedantic(lambda: qg.sweep(sw, progress=False, timeout=600, **kwargs),
                             rounds=7, iterations=1, warmup_rounds=1)
    assert len(res.points) == sw.num_points


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_serial(benchmark, kind: str) -> None:
    _bench_sweep(benchmark, kind, jobs=1)


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_process_pool(benchmark, pools, kind: str, workers: int) -> None:
    _bench_sweep(benchmark, kind, executor=pools[workers])


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_threads_2(benchmark, kind: str) -> None:
    with _cf.ThreadPoolExecutor(2) as ex:
        _bench_sweep(benchmark, kind, executor=ex)


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_default_pool_cold(benchmark, kind: str) -> None:
    # jobs=2 without an executor: a fresh process pool every call (its start-up included).
    _bench_sweep(benchmark, kind, jobs=2)


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_dask_local_cluster(benchmark, dask_client, kind: str) -> None:
    _bench_sweep(benchmark, kind, client=dask_client)


@pytest.mark.parametrize("jobs", [1, 2])
@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_cli(benchmark, cli, tmp_path, kind: str, jobs: int) -> None:
    d = _bench_definition(kind, not benchmark.disabled)
    f = tmp_path / f"{kind}.toml"
    f.write_text(_toml(d))
    assert qg.Sweep(f) == qg.Sweep(d)
    out = tmp_path / "out"
    benchmark.extra_info["points"] = qg.Sweep(d).num_points
    benchmark.pedantic(lambda: _sp.run([str(cli), "sweep", str(f), "-j", str(jobs), "-o",
                                        str(out)], check=True, capture_output=True,
                                       timeout=600),
                       rounds=7, iterations=1, warmup_rounds=1)


def _interleaved(benchmark, one, two, pairs: int) -> None:
    # This machine's speed drifts by tens of per cent within seconds (other virtual
    # machines on the host), so a speed-up is measured on interleaved pairs of runs (the
    # order alternating), as the median of the pairs' ratios.
    ratios = []

    def pair() -> None:
        first, second = (one, two) if len(ratios) % 2 == 0 else (two, one)
        t0 = time.perf_counter()
        first()
        t1 = time.perf_counter()
        second()
        t2 = time.perf_counter()
        a, b = (t1 - t0, t2 - t1) if first is one else (t2 - t1, t1 - t0)
        ratios.append(a / b)

    benchmark.pedantic(pair, rounds=pairs, iterations=1, warmup_rounds=0)
    benchmark.extra_info["speedup_median"] = statistics.median(ratios)
    benchmark.extra_info["speedup_min"] = min(ratios)
    benchmark.extra_info["speedup_max"] = max(ratios)


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_speedup_2_processes(benchmark, pools, kind: str) -> None:
    sw = qg.Sweep(_bench_definition(kind, not benchmark.disabled))
    _interleaved(benchmark,
                 lambda: qg.sweep(sw, executor=pools[1], progress=False, timeout=600),
                 lambda: qg.sweep(sw, executor=pools[2], progress=False, timeout=600),
                 1 if benchmark.disabled else 10)


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_speedup_dask(benchmark, pools, dask_client, kind: str) -> None:
    # The 2-worker LocalCluster against one process worker.
    sw = qg.Sweep(_bench_definition(kind, not benchmark.disabled))
    _interleaved(benchmark,
                 lambda: qg.sweep(sw, executor=pools[1], progress=False, timeout=600),
                 lambda: qg.sweep(sw, client=dask_client, progress=False, timeout=600),
                 1 if benchmark.disabled else 10)


@pytest.mark.parametrize("kind", ["transition", "cost"])
def test_bench_sweep_speedup_cli(benchmark, cli, tmp_path, kind: str) -> None:
    f = tmp_path / f"{kind}.toml"
    f.write_text(_toml(_bench_definition(kind, not benchmark.disabled)))

    def run(jobs: int) -> None:
        _sp.run([str(cli), "sweep", str(f), "-j", str(jobs), "-o", str(tmp_path / "out")],
                check=True, capture_output=True, timeout=600)

    _interleaved(benchmark, lambda: run(1), lambda: run(2), 1 if benchmark.disabled else 10)
