"""Everything pickles and copies (issue 9, item 3): results, events, steps, observations,
commands, parameters and models as values; simulators, controllers and plants through
their parameters and state. A restored object equals its original bit for bit, and a
restored simulator, controller or plant continues bit for bit like the original."""

from __future__ import annotations

import concurrent.futures as cf
import copy
import math
import multiprocessing
import pickle
import struct
from typing import Any, List

import numpy as np
import pytest

import quadgait as qg


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


def _roundtrips(obj: Any) -> List[Any]:
    """The object through every pickle protocol and both copies."""
    out = [pickle.loads(pickle.dumps(obj, protocol=p))
           for p in range(2, pickle.HIGHEST_PROTOCOL + 1)]
    return out + [copy.copy(obj), copy.deepcopy(obj)]


def _values() -> List[Any]:
    """One of each frozen value type, from a short run with a switch."""
    sim = qg.Simulator(gait="walk", speed=1.0)
    sim.run(0.3)
    step = sim.step(2.0)
    res = sim.run(1.5, speed=3.0)
    switch = res.switches[0]
    cmd = qg.Command([0.1, -0.1, 0.2, -0.2], [True, False, True, False],
                     np.arange(12.0).reshape(4, 3))
    p = qg.Params.preset("dog", friction=0.8)
    return [step, step.command, cmd, switch, res.events[0], sim.state, sim.state.leg("RH"),
            sim.state.observation(), p, p.body, p.control, p.cpg, p.energy, p.switching,
            p.gaits[1], qg.Model(p), qg.Params(),
            qg.SpeedProfile.steps(1.0, [(2.0, 3.0)])]


@pytest.mark.parametrize("obj", _values(), ids=lambda o: type(o).__name__)
def test_frozen_values_pickle_copy_compare_and_hash(obj: Any) -> None:
    for back in _roundtrips(obj):
        assert type(back) is type(obj)
        assert back == obj and not (back != obj)
        assert hash(back) == hash(obj)
        assert repr(back) == repr(obj)
    # Usable as dict keys and in sets.
    assert len({obj, *_roundtrips(obj)}) == 1


def test_equality_is_by_value_and_bitwise_nan_included() -> None:
    a = qg.Simulator().step(1.0)
    b = qg.Simulator().step(1.0)
    assert a is not b and a == b and hash(a) == hash(b)
    assert a != qg.Simulator().step(1.5)
    assert qg.Model() == qg.Model() and hash(qg.Model()) == hash(qg.Model())
    assert qg.Model() != qg.Model(qg.Params(mass=400))
    assert qg.Params().body != qg.Params(mass=400).body
    # Equality is on bits: a NaN equals itself (a halted state's values may be NaN), and
    # 0.0 differs from -0.0.
    nan_state = qg.State.from_dict({**qg.Simulator().state.to_dict(),
                                    "energy": {**qg.Simulator().state.energy,
                                               "model": float("nan")}})
    assert nan_state == pickle.loads(pickle.dumps(nan_state))
    assert math.isnan(pickle.loads(pickle.dumps(nan_state)).energy["model"])
    zero = qg.Command([0.0] * 4, [True] * 4, [[0.0] * 3] * 4)
    neg = qg.Command([-0.0] + [0.0] * 3, [True] * 4, [[0.0] * 3] * 4)
    assert zero != neg
    # A controller's command carries its telemetry; one built from the same actuator
    # values does not, so the two differ.
    c = a.command
    built = qg.Command(c.hip_target, c.stance, c.tau)
    assert built != c and built.gait is None and c.gait == 0


def test_floats_survive_pickling_bit_for_bit() -> None:
    step = qg.Simulator(gait="trot", speed=2.3).step()
    back = pickle.loads(pickle.dumps(step))
    for name in ("time", "speed_read", "energy", "amplitude"):
        assert _bits(getattr(back, name)) == _bits(getattr(step, name)), name
    for mine, theirs in zip(back.command.tau, step.command.tau):
        assert [_bits(x) for x in mine] == [_bits(x) for x in theirs]
    assert back.to_dict() == step.to_dict()


def test_a_run_result_pickles_whole_and_read_only() -> None:
    res = qg.Simulator().run(1.0, speed=qg.SpeedProfile.steps(1.0, [(0.2, 3.0)]))
    back = pickle.loads(pickle.dumps(res))
    assert back.trace.tobytes() == res.trace.tobytes()
    assert not back.trace.flags.writeable
    assert back.events == res.events and back.summary == res.summary
    assert back.theta.tobytes() == res.theta.tobytes()
    # The trace is stored once, not once more per column view.
    assert len(pickle.dumps(res)) < 1.2 * res.trace.nbytes + 50_000


def _continue_equal(a: Any, b: Any, steps: int, speed: float) -> None:
    for k in range(steps):
        ra, rb = a.step(speed), b.step(speed)
        assert ra == rb, k
    assert a.state == b.state


def test_a_restored_simulator_continues_bit_for_bit() -> None:
    sim = qg.Simulator(qg.Params(ratio=1.25), gait="walk", speed=1.0, strict=True)
    sim.run(0.4, speed=2.9)
    sim.extra = "kept"  # a subclass instance's attributes go along
    for back in _roundtrips(sim):
        assert type(back) is qg.Simulator
        assert back.state == sim.state and back.params == sim.params
        assert back.speed == sim.speed and back.strict and back.extra == "kept"
        twin = sim.copy()
        _continue_equal(twin, back, 600, 2.9)
        # reset() goes back to the same initial gait and speed.
        back.reset()
        twin.reset()
        assert back.state == twin.state
    plain = qg._core.Simulator(gait="trot", speed=2.0)
    plain.step()
    back = pickle.loads(pickle.dumps(plain))
    assert type(back) is qg._core.Simulator and back.state == plain.state


def test_a_restored_controller_continues_bit_for_bit() -> None:
    sim = qg.Simulator()
    ctrl = qg.Controller(gait="walk")
    for _ in range(300):
        ctrl.update(sim.state.observation(), 2.5)
        sim.step(2.5)
    for back in _roundtrips(ctrl):
        assert (back.steps, back.gait, back.dwell_steps) == (
            ctrl.steps, ctrl.gait, ctrl.dwell_steps)
        assert back.phase.tobytes() == ctrl.phase.tobytes()
        assert back.targets.tobytes() == ctrl.targets.tobytes()
        twin, obs = ctrl.copy(), sim.state.observation()
        for k in range(200):
            assert twin.update(obs, 2.5) == back.update(obs, 2.5), k
        back.reset()
        assert back.steps == 0 and back.phase.tobytes() == qg.Controller().phase.tobytes()


def test_a_restored_plant_continues_bit_for_bit() -> None:
    sim = qg.Simulator()
    plant = qg.Plant()
    for _ in range(200):
        plant.step(sim.step(1.5).command)
    for back in _roundtrips(plant):
        assert back.observation() == plant.observation() and back.steps == plant.steps
        assert back.foot_x.tobytes() == plant.foot_x.tobytes()
        twin, s = plant.copy(), sim.copy()
        for k in range(200):
            c = s.step(1.5).command
            assert twin.step(c) == back.step(c), k


def test_a_damaged_pickle_is_refused_naming_the_field() -> None:
    ctrl = qg.Controller()
    fn, (params, state) = ctrl.__reduce__()
    state["controller"]["gait"] = 7
    with pytest.raises(qg.ParamError, match="controller.gait"):
        fn(params, state)
    with pytest.raises(TypeError, match="event state must be a dict"):
        qg.Event._from_state([1, 2])


# -- through a real process pool (spawn: everything crosses as a pickle) -----------------

# The function the workers run, in a module of its own: under pytest's importlib mode
# this test module is not importable by name in a fresh (spawned) interpreter, a module
# on sys.path is (spawned workers start with the parent's sys.path).
WORKER = """
import quadgait as qg


def run_in_worker(job):
    sim, duration = job
    res = sim.run(duration, speed=3.0)
    step = sim.step()
    return res, res.events, step, step.command, sim.state, sim
"""


def test_results_travel_through_a_spawned_process_pool(tmp_path, monkeypatch) -> None:
    (tmp_path / "qg_pickle_worker.py").write_text(WORKER)
    monkeypatch.syspath_prepend(str(tmp_path))
    import qg_pickle_worker as w

    sims = [qg.Simulator(gait="walk", speed=v) for v in (1.0, 1.5)]
    for s in sims:
        s.run(0.1)
    jobs = [(s, 0.6) for s in sims]
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        remote = list(pool.map(w.run_in_worker, jobs))
    for (sim, duration), got in zip(jobs, remote):
        want = w.run_in_worker((sim.copy(), duration))
        res, events, step, cmd, state, moved = got
        assert type(res) is qg.RunResult and type(moved) is qg.Simulator
        assert res.trace.tobytes() == want[0].trace.tobytes()
        assert res.summary == want[0].summary
        assert events == want[1] and any(e.kind == "switch" for e in events)
        assert step == want[2] and cmd == want[3] and state == want[4]
        # The simulator came back as it ended there: it continues like the local one.
        assert moved.state == want[5].state
        _continue_equal(moved, want[5], 100, 3.0)
