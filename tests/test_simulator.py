"""Simulator: steps, runs, the paper's four speed steps against SPEC section 8, state
branching, determinism, falls, speed commands."""

from __future__ import annotations

import copy
import math
import pickle
import threading
import time

import numpy as np
import pytest

import quadgait as qg

RATIO = 1.2
X_UP = RATIO + math.sqrt(RATIO**2 - 1)  # SPEC section 8: x + 1/x = 2 ratio
V0 = {"walk": 1.0, "trot": 3.0, "gallop": 9.0}  # SPEC section 10: sqrt(K2/K1)/rho
LADDER = ["walk", "trot", "gallop"]


def test_step_returns_the_step_s_diagnostics() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    r = sim.step()
    assert isinstance(r, qg.StepResult)
    assert r.time == pytest.approx(0.001) and sim.time == r.time
    assert r.speed_command == 3.0 and r.gait_name == "trot"
    assert len(r.tau) == 4 and all(len(t) == 3 for t in r.tau)
    assert len(r.force) == 4 and len(r.hip_target) == 4
    # Force balance: the legs carry the weight (vertical forces near m g at steady state).
    fy = sum(f[1] for f in r.force)
    assert fy == pytest.approx(500 * 9.81, rel=0.2)
    # Swing legs get no torque.
    for c, t in zip(r.active, r.tau):
        if not c:
            assert t == (0.0, 0.0, 0.0)
    d = r.to_dict()
    assert d["gait_name"] == "trot" and d["halted"] is None
    r2 = sim.step(3.5)
    assert r2.speed_command == 3.5 and sim.speed == 3.5
    assert sim.step().speed_command == 3.5, "step() reuses the last command"


def test_run_returns_numpy_arrays_of_the_right_shapes() -> None:
    sim = qg.Simulator(gait="walk", speed=1.0)
    res = sim.run(2.0)
    n = 2000
    assert len(res) == n
    assert res.time.shape == (n,) and res.time[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(np.diff(res.time), 0.001, rtol=1e-9)
    for name in ("phase", "theta", "length", "contact", "active", "tau_hip", "tau_knee",
                 "tau_ankle", "force_x", "force_y", "friction", "hip_target"):
        a = getattr(res, name)
        assert isinstance(a, np.ndarray) and a.shape == (n, 4), name
    assert res.position.shape == (n, 3) and res.velocity.shape == (n, 3)
    assert res.contact.dtype == bool and res.gait.dtype.kind == "i"
    assert res.columns == qg.TRACE_COLUMNS
    np.testing.assert_array_equal(res.theta[:, 2], res["theta_LH"])
    np.testing.assert_array_equal(res.x, res.position[:, 0])
    assert not res.theta.flags.writeable
    assert res.summary["steps"] == n and res.summary["duration"] == pytest.approx(2.0)
    assert res.summary["final_gait"] == "walk" and res.fell is False and res.halted is None
    # A walk has 3 feet down most of the time (beta = 0.75).
    assert res.contact.sum(axis=1).mean() == pytest.approx(3.0, abs=0.15)
    assert {e.kind for e in res.events} == {"touch_down", "lift_off"}
    assert sim.time == pytest.approx(2.0)


def test_run_every_subsamples_and_keeps_the_last_step() -> None:
    res = qg.Simulator().run(1.0, every=300)
    np.testing.assert_allclose(res.time, [0.3, 0.6, 0.9, 1.0])


@pytest.mark.parametrize("case", qg.paper_speed_steps(), ids=lambda c: c.name)
def test_the_four_speed_steps_switch_once_at_the_predicted_speed(case) -> None:
    sim = qg.Simulator(gait=case.gait, speed=case.before)
    res = sim.run(8.0, speed=case.profile())
    assert not res.fell
    sw = res.switches
    assert len(sw) == 1, sw
    s = sw[0]
    assert (s.from_name, s.to_name) == (case.gait, case.to)
    up = LADDER.index(case.to) > LADDER.index(case.gait)
    predicted = X_UP * V0[case.gait] if up else V0[case.gait] / X_UP
    assert s.speed == pytest.approx(predicted, rel=0.01), (s.speed, predicted)
    assert s.time > case.at
    assert res.summary["switches"][0]["predicted_speed"] == pytest.approx(predicted, rel=1e-12)
    # The gait column changes once, at the switch.
    changes = np.flatnonzero(np.diff(res.gait))
    assert len(changes) == 1 and res.time[changes[0] + 1] == pytest.approx(s.time)
    assert res.summary["final_gait"] == case.to


def test_runs_are_deterministic_bit_for_bit() -> None:
    prof = qg.speed_step(1.0, 3.0, 2.0)
    a = qg.Simulator(gait="walk", speed=1.0).run(4.0, speed=prof)
    b = qg.Simulator(gait="walk", speed=1.0).run(4.0, speed=prof)
    assert a.trace.tobytes() == b.trace.tobytes()
    assert a.events == b.events
    assert a.summary == b.summary


def test_run_equals_stepping_by_hand() -> None:
    prof = qg.speed_step(1.0, 3.0, 0.5)
    a = qg.Simulator(gait="walk", speed=1.0)
    res = a.run(1.0, speed=prof)
    b = qg.Simulator(gait="walk", speed=1.0)
    xs = []
    for k in range(1000):
        b.step(prof.at(k * 0.001))
        xs.append(b.state.position[0])
    np.testing.assert_array_equal(np.array(xs), res.x)
    assert a.state == b.state


def test_state_branching_restores_bit_for_bit() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    sim.run(1.0)
    saved = sim.state
    assert copy.copy(saved) == saved and copy.deepcopy(saved) == saved
    assert pickle.loads(pickle.dumps(saved)) == saved
    first = sim.run(1.5, speed=4.0)
    end_first = sim.state
    sim.state = saved
    assert sim.state == saved and sim.time == saved.time
    again = sim.run(1.5, speed=4.0)
    assert again.trace.tobytes() == first.trace.tobytes()
    assert sim.state == end_first
    # Another branch from the same point differs.
    sim.state = saved
    other = sim.run(1.5, speed=2.0)
    assert other.trace.tobytes() != first.trace.tobytes()
    # A state moves between simulators of the same parameters.
    twin = qg.Simulator(gait="walk")
    twin.state = saved
    assert twin.run(1.5, speed=4.0).trace.tobytes() == first.trace.tobytes()
    # Readable fields.
    assert saved.gait == 1 and len(saved.phase) == 4 and len(saved.theta) == 4
    assert set(saved.energy) >= {"distance", "basal", "muscle_hip"}
    assert qg.State.from_dict(saved.to_dict()) == saved


def test_copy_is_an_independent_simulator() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    sim.run(0.5)
    twin = sim.copy()
    assert isinstance(twin, qg.Simulator) and twin.state == sim.state
    a = sim.run(0.5)
    b = twin.run(0.5)
    assert a.trace.tobytes() == b.trace.tobytes()
    c = copy.deepcopy(sim)
    assert c.state == sim.state and c is not sim


def test_reset_goes_back_to_a_steady_start() -> None:
    sim = qg.Simulator(gait="walk", speed=1.0)
    start = sim.state
    sim.run(3.0, speed=qg.speed_step(1.0, 3.0, 1.0))
    assert sim.gait_name == "trot"
    sim.reset()
    assert sim.state == start and sim.speed == 1.0
    sim.reset(gait="gallop", speed=9.0)
    assert sim.gait_name == "gallop" and sim.time == 0.0 and sim.state.velocity[0] == 9.0


def test_speed_may_be_a_callable_of_time() -> None:
    seen = []

    def v(t: float) -> float:
        seen.append(t)
        return 1.0 if t < 2.0 else 3.0

    res = qg.Simulator(gait="walk", speed=1.0).run(4.0, speed=v)
    assert len(seen) == 4000 and seen[0] == 0.0 and seen[1] == 0.001
    assert [e.to_name for e in res.switches] == ["trot"]
    # The same command as a profile gives the same bits (and runs without the GIL).
    res2 = qg.Simulator(gait="walk", speed=1.0).run(4.0, speed=qg.speed_step(1.0, 3.0, 2.0))
    assert res.trace.tobytes() == res2.trace.tobytes()


def test_speed_profiles_mirror_the_scenario_profiles() -> None:
    s = qg.SpeedProfile.steps(1.0, [(2.0, 3.0), (5.0, 0.5)])
    assert (s.at(0.0), s.at(1.999), s.at(2.0), s.at(5.0), s.at(99.0)) == (1.0, 1.0, 3.0, 0.5, 0.5)
    r = qg.SpeedProfile.ramps(0.5, [(2.0, 12.0, 10.5)])
    assert r.at(7.0) == pytest.approx(5.5) and r.at(20.0) == 10.5 and r.at(1.0) == 0.5
    p = qg.SpeedProfile.points([(1.0, 2.0), (3.0, 6.0)])
    np.testing.assert_allclose(p.at(np.array([0.0, 2.0, 4.0])), [2.0, 4.0, 6.0])
    assert qg.SpeedProfile.constant(2.5).at(1e9) == 2.5
    assert p(2.0) == 4.0
    for prof in (s, r, p):
        assert qg.SpeedProfile.from_dict(prof.to_dict()) == prof
        assert pickle.loads(pickle.dumps(prof)) == prof
    assert s.to_dict() == {"profile": "steps", "initial": 1.0,
                           "steps": [{"time": 2.0, "speed": 3.0}, {"time": 5.0, "speed": 0.5}]}
    assert r.kind == "ramps" and r.max_speed == 10.5


def test_a_fall_is_reported_and_strict_raises() -> None:
    # Without ankle torque the bound cannot hold its pitch (SPEC section 6) and falls.
    weak = qg.Params(ankle_torque=False)
    res = qg.Simulator(weak, gait="gallop", speed=9.0).run(5.0)
    assert res.fell and res.halted.startswith("fall")
    assert res.summary["falls"] == 1 and res.summary["duration"] < 5.0
    assert res.events[-1].kind == "halt" and res.events[-1].reason == res.halted
    assert len(res) == res.summary["steps"], "the halting step is the last row"
    with pytest.raises(qg.SimulationError) as e:
        qg.Simulator(weak, gait="gallop", speed=9.0).run(5.0, strict=True)
    assert e.value.result.fell and "fall" in e.value.reason and e.value.time > 0
    strict = qg.Simulator(weak, gait="gallop", speed=9.0, strict=True)
    with pytest.raises(qg.SimulationError):
        strict.run(5.0)
    # A stopped simulator refuses further steps until reset or restored.
    sim = qg.Simulator(weak, gait="gallop", speed=9.0)
    sim.run(5.0)
    assert sim.halted is not None
    with pytest.raises(qg.SimulationError, match="reset"):
        sim.step()
    with pytest.raises(qg.SimulationError):
        sim.run(1.0)
    sim.reset()
    sim.step()
    # step() under strict raises on the falling step.
    s2 = qg.Simulator(weak, gait="gallop", speed=9.0, strict=True)
    with pytest.raises(qg.SimulationError):
        for _ in range(10000):
            s2.step()


def test_the_gil_is_released_during_a_run_without_callables() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    done = threading.Event()
    ticks = 0

    def count() -> None:
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0)

    worker = threading.Thread(target=count)
    worker.start()
    try:
        before = ticks
        t0 = time.perf_counter()
        sim.run(60.0, every=100)
        elapsed = time.perf_counter() - t0
        during = ticks - before
    finally:
        done.set()
        worker.join()
    # With the GIL held for the whole run the other thread would get ~ one switch
    # interval (5 ms) at most; released, it keeps counting.
    assert elapsed > 0.005
    assert during > 100, (during, elapsed)


def test_to_pandas_has_the_cli_columns_and_the_same_values() -> None:
    pd = pytest.importorskip("pandas")
    res = qg.Simulator(gait="trot", speed=3.0).run(1.0, every=10)
    df = res.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == qg.TRACE_COLUMNS
    assert len(df) == len(res) == 100
    np.testing.assert_array_equal(df["theta_RF"].to_numpy(), res.theta[:, 1])
    ev = res.events_to_pandas()
    assert set(ev["kind"]) == {"touch_down", "lift_off"} and len(ev) == len(res.events)
