"""quadgait.VecSimulator: n simulations in lockstep in Rust. Each member must be a single
Simulator bit for bit (whatever the batch size, so whether or not it is spread over
threads), a halted member must not touch the others, and bad arguments name themselves."""

from __future__ import annotations

import math

import numpy as np
import pytest

import quadgait as qg

LAYOUT = [s[0] for s in qg.State.layout()]
SLOT = {name: i for i, name in enumerate(LAYOUT)}


def start(i: int) -> tuple[str, float]:
    """A spread of starts over the ladder: gait and speed of member i."""
    gaits = [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0), ("walk", 1.6), ("trot", 5.0)]
    g, v = gaits[i % len(gaits)]
    return g, v + 0.01 * i


def speeds_at(k: int, n: int) -> np.ndarray:
    """Speeds of step k for n members: a ramp per member, so that some switch."""
    return np.array([start(i)[1] + 2e-4 * k * (1 if i % 2 else -1) for i in range(n)])


@pytest.mark.parametrize("n", [1, 5, 60])
def test_each_member_is_a_single_simulator_bit_for_bit(n: int) -> None:
    # 60 members are stepped over rayon's threads (from 48), 1 and 5 on the calling thread.
    masses = [400.0 + 10.0 * i for i in range(n)]
    params = [qg.Params(mass=m) for m in masses]
    starts = [start(i) for i in range(n)]
    vec = qg.VecSimulator(n, params=params, gait=[g for g, _ in starts],
                          speed=[v for _, v in starts])
    sims = [qg.Simulator(p, gait=g, speed=v) for p, (g, v) in zip(params, starts)]
    switched = 0
    for k in range(1500):
        v = speeds_at(k, n)
        out = vec.step(v)
        for i, s in enumerate(sims):
            r = s.step(float(v[i]))
            switched += r.switch is not None
        assert out.observation.shape == (n, len(qg.VecSimulator.observation_layout()))
    for i, s in enumerate(sims):
        assert vec.get_state(i).tobytes() == s.get_state().tobytes(), i
    # The arrays say what the singles say.
    assert list(out.gait) == [s.gait for s in sims]
    assert out.distance.tobytes() == np.array(
        [s.get_state()[SLOT["energy_distance"]] for s in sims]).tobytes()
    assert not out.halted.any()
    if n == 60:
        assert switched > 0


def test_the_observation_row_is_the_state_it_names() -> None:
    vec = qg.VecSimulator(3, gait=["walk", "trot", "gallop"], speed=[1.0, 3.0, 9.0])
    out = vec.run(0.25)
    names = [s[0] for s in qg.VecSimulator.observation_layout()]
    assert len(set(names)) == len(names)
    for i in range(3):
        st = vec.get_state(i)
        row = dict(zip(names, out.observation[i]))
        assert row["height"] == st[SLOT["Y"]]
        assert row["pitch"] == st[SLOT["psi"]]
        assert row["velocity_x"] == st[SLOT["Xdot"]]
        assert row["velocity_y"] == st[SLOT["Ydot"]]
        assert row["pitch_rate"] == st[SLOT["psidot"]]
        for leg in qg.LEG_NAMES:
            assert row[f"phase_{leg.lower()}"] == st[SLOT[f"phase_{leg}"]]
            assert row[f"contact_{leg.lower()}"] == st[SLOT[f"contact_{leg}"]]
        assert row["d1"] == st[SLOT["d1"]] and row["d2"] == st[SLOT["d2"]]
        assert row["gait"] == st[SLOT["gait"]] == out.gait[i]
        assert row["speed_command"] == st[SLOT["speed_command"]]
        dt = vec.params(i).dt
        assert row["dwell"] == st[SLOT["dwell_steps"]] * dt
        assert out.energy_rate[i] == row["energy_rate"]


def test_the_energy_rate_is_the_model_energys_increment_over_the_step() -> None:
    vec = qg.VecSimulator(2, gait=["trot", "gallop"], speed=[3.0, 9.0])
    vec.run(0.5)
    before = [vec.get_state(i)[SLOT["energy_model"]] for i in range(2)]
    out = vec.step()
    dt = vec.params(0).dt
    for i in range(2):
        after = vec.get_state(i)[SLOT["energy_model"]]
        assert out.energy_rate[i] == pytest.approx((after - before[i]) / dt, rel=1e-12)
        # Eq (1) E(v, beta) v at about the commanded speed.
        m = qg.Simulator(gait=["trot", "gallop"][i]).model
        v = [3.0, 9.0][i]
        beta = vec.params(i).gaits[out.gait[i]].beta
        assert out.energy_rate[i] == pytest.approx(m.energy(v, beta) * v, rel=0.05)


def test_run_is_repeated_steps_and_a_profile_is_read_on_each_members_clock() -> None:
    prof = qg.SpeedProfile.steps(1.0, [(0.3, 2.5)])
    a = qg.VecSimulator(2, gait="walk", speed=1.0)
    a.run(0.1)  # member clocks differ from here: member 1 is reset
    a.reset(1)
    a.run(0.8, prof)
    sims = [qg.Simulator(gait="walk", speed=1.0) for _ in range(2)]
    sims[0].run(0.1)
    for s in sims:
        for _ in range(800):
            s.step(prof.at(s.time))
    for i in range(2):
        assert a.get_state(i).tobytes() == sims[i].get_state().tobytes()
    # run() of a constant equals steps of it.
    b, c = qg.VecSimulator(3, speed=1.2), qg.VecSimulator(3, speed=1.2)
    rb = b.run(0.3, 1.5)
    for _ in range(300):
        rc = c.step(1.5)
    assert rb.observation.tobytes() == rc.observation.tobytes()


def kick(vec: qg.VecSimulator, i: int, v_down: float = 40.0) -> None:
    """Member i's trunk given a downward speed far above what the PD law can catch (the
    closed form of tests/test_simulator.py puts the limit at 26.2 m/s): it falls."""
    st = vec.get_state(i)
    st[SLOT["Ydot"]] = -v_down
    vec.set_state(i, st)


def test_a_member_that_falls_stops_and_the_others_do_not_notice() -> None:
    n = 50
    vec = qg.VecSimulator(n, gait="walk", speed=1.0)
    ref = qg.VecSimulator(n, gait="walk", speed=1.0)
    kick(vec, 7)
    fell_at = None
    for k in range(300):
        out = vec.step(1.0)
        ref.step(1.0)
        if out.halted[7] and fell_at is None:
            fell_at = k
    assert fell_at is not None and fell_at < 200
    assert vec.halt_reason(7) == "fall: the trunk reached the ground"
    assert list(np.flatnonzero(vec.halted)) == [7]
    for i in range(n):
        if i != 7:
            assert vec.get_state(i).tobytes() == ref.get_state(i).tobytes()
    # The halted member is not stepped any more: its clock stays.
    t7 = vec.time[7]
    vec.step(1.0)
    assert vec.time[7] == t7 and vec.time[0] > t7


def test_autoreset_starts_a_fallen_member_again_in_the_step_it_fell() -> None:
    vec = qg.VecSimulator(3, gait="trot", speed=3.0, autoreset=True)
    kick(vec, 1)
    for _ in range(300):
        out = vec.step(3.0)
        if out.halted[1]:
            break
    assert out.halted[1] and not out.halted[0]
    # Started again: at time 0 in the steady trot it began in, and running.
    fresh = qg.Simulator(gait="trot", speed=3.0)
    assert vec.get_state(1).tobytes() == fresh.get_state().tobytes()
    assert vec.halt_reason(1) is None
    assert out.observation[1].tobytes() == qg.VecSimulator(1, gait="trot", speed=3.0).observation()[0].tobytes()
    vec.step(3.0)
    assert vec.time[1] == vec.params(1).dt


def test_per_member_state_round_trips_and_restores_bit_for_bit() -> None:
    vec = qg.VecSimulator(4, gait="trot", speed=3.0)
    vec.run(0.2, [3.0, 3.5, 4.0, 4.5])
    saved = vec.get_state(2)
    snap = vec.state(2)
    vec.run(0.3)
    after = vec.get_state(2)
    vec.set_state(2, saved)
    vec.run(0.3)
    assert vec.get_state(2).tobytes() == after.tobytes()
    vec.set_state(2, snap)
    vec.run(0.3)
    assert vec.get_state(2).tobytes() == after.tobytes()
    assert vec.gait_name(-1) == "trot" and len(vec) == 4 and vec.n == 4


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"n": 0}, "n"),
        ({"n": -3}, "n"),
        ({"n": 2, "params": [qg.Params()]}, "params"),
        ({"n": 2, "gait": ["walk"]}, "gait"),
        ({"n": 2, "gait": "amble"}, "gait"),
        ({"n": 2, "speed": [1.0, 2.0, 3.0]}, "speed"),
        ({"n": 2, "speed": [1.0, math.nan]}, "speed[1]"),
        ({"n": 2, "speed": -1.0}, "speed[0]"),
    ],
)
def test_bad_construction_raises_a_param_error_naming_the_argument(kwargs: dict, field: str) -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.VecSimulator(**kwargs)
    assert e.value.field == field
    assert field.split("[")[0] in str(e.value)


def test_bad_types_raise_type_errors_naming_the_argument() -> None:
    with pytest.raises(TypeError, match="n must be an int"):
        qg.VecSimulator(True)
    with pytest.raises(TypeError, match="n must be an int"):
        qg.VecSimulator("4")
    with pytest.raises(TypeError, match=r"params\[1\]"):
        qg.VecSimulator(2, params=[qg.Params(), {"mass": 3}])
    with pytest.raises(TypeError, match="unexpected keyword argument .autorest. \\(did you mean autoreset"):
        qg.VecSimulator(2, autorest=True)


def test_bad_steps_raise_and_change_nothing() -> None:
    vec = qg.VecSimulator(3, speed=1.0)
    before = [vec.get_state(i).tobytes() for i in range(3)]
    for bad, field in [
        ([1.0, math.nan, 1.0], "speeds[1]"),
        ([1.0, 1.0, 1e9], "speeds[2]"),
        ([1.0, 1.0], "speeds"),
        (np.ones((3, 2)), "speeds"),
    ]:
        with pytest.raises(qg.ParamError) as e:
            vec.step(bad)
        assert e.value.field == field
    with pytest.raises(TypeError, match="speeds"):
        vec.step("fast")
    with pytest.raises(qg.ParamError) as e:
        vec.run(math.inf)
    assert e.value.field == "duration"
    with pytest.raises(qg.ParamError) as e:
        vec.get_state(3)
    assert e.value.field == "i"
    with pytest.raises(qg.ParamError):
        vec.set_state(0, np.zeros(4))
    assert [vec.get_state(i).tobytes() for i in range(3)] == before
