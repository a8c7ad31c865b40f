"""Simulator: steps, runs, the paper's four speed steps against docs/MODEL.md section 8, state
branching, determinism, falls, speed commands."""

from __future__ import annotations

import copy
import math
import pickle
import threading

import numpy as np
import pytest

import quadgait as qg

RATIO = 1.2
X_UP = RATIO + math.sqrt(RATIO**2 - 1)  # docs/MODEL.md section 8: x + 1/x = 2 ratio
V0 = {"walk": 1.0, "trot": 3.0, "gallop": 9.0}  # docs/MODEL.md section 10: sqrt(K2/K1)/rho
LADDER = ["walk", "trot", "gallop"]

# Switch speeds against docs/MODEL.md section 8's closed form (x_up v0 up, v0 / x_up down). Measured
# at dt = 1 ms over the four cases of test_the_four_speed_steps_...: worst relative error
# 1.48e-4 (walk-trot and trot-gallop; the down switches are off by 7.3e-5). The tolerance is
# 3x that, rounded up. The residual is the step: the measured speed moves by
# dt B_X / m |v_cmd - v| per step (6.1e-4 of the threshold going up, 3.8e-4 going down) and
# the rule switches on the first step beyond the threshold. A 0.5 % error in E_sw moves the
# switch speeds by 0.9 % (d ln x_up / d ln ratio = ratio / sqrt(ratio^2 - 1) = 1.8), 18x this.
SWITCH_SPEED_REL = 5e-4


def test_step_returns_the_step_s_diagnostics() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    before = sim.state.contact
    r = sim.step()
    assert isinstance(r, qg.StepResult)
    assert r.time == pytest.approx(0.001) and sim.time == r.time
    assert r.speed_command == 3.0 and r.gait_name == "trot"
    assert r.tau.shape == (4, 3) and r.force.shape == (4, 2) and r.hip_target.shape == (4,)
    # Force balance: from the steady start (trunk at Y_d, at rest vertically, level) the PD
    # wrench is the weight alone, and the stance legs deliver it exactly (docs/MODEL.md section 6):
    # the vertical forces add up to m g. Measured: exactly (0 error); 1e-12 leaves room for
    # rounding only.
    fy = sum(r.force[:, 1].tolist())
    assert fy == pytest.approx(500 * 9.81, rel=1e-12)
    # The trot stands on one diagonal pair (beta = 1/2): the legs in contact at the start
    # are active, two of them, and the two swing legs get no effort.
    assert r.active.tolist() == before.tolist() and before.sum() == 2
    assert before[0] == before[3] and before[1] == before[2], "a diagonal pair"
    assert r.tau[~r.active].tolist() == [[0.0, 0.0, 0.0]] * 2
    assert all(t.any() for t in r.tau[r.active])
    d = r.to_dict()
    assert d["gait_name"] == "trot" and d["halted"] is None
    r2 = sim.step(3.5)
    assert r2.speed_command == 3.5 and sim.speed == 3.5
    assert sim.step().speed_command == 3.5, "step() reuses the last command"


def test_run_returns_numpy_arrays_of_the_right_shapes() -> None:
    sim = qg.Simulator(gait="walk", speed=1.0)
    res = sim.run(2.0)
    n = 2001  # the start, then 2000 steps
    assert len(res) == n
    assert res.time.shape == (n,) and res.time[0] == 0.0 and res.time[-1] == pytest.approx(2.0)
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
    # One read-only matrix underneath: the columns and leg groups are views of it.
    assert res.trace is res.trace and not res.trace.flags.writeable
    assert res.trace.shape == (n, len(qg.TRACE_COLUMNS))
    assert np.shares_memory(res.theta, res.trace) and np.shares_memory(res.x, res.trace)
    assert res.summary["steps"] == n - 1 and res.summary["duration"] == pytest.approx(2.0)
    assert res.summary["final_gait"] == "walk" and res.fell is False and res.halted is None
    # A walk (beta = 3/4, the legs a quarter cycle apart) has one foot in the air at a
    # time: 3 feet down at every step, except where a touch-down and the next lift-off fall
    # one step apart, which can put at most one step per exchange off by one foot. (Measured:
    # one such step in 2 s.)
    feet = res.contact.sum(axis=1)
    off = np.flatnonzero(feet != 3)
    lift_offs = sum(e.kind == "lift_off" for e in res.events)
    assert lift_offs > 0 and len(off) <= lift_offs
    assert set(feet[off].tolist()) <= {2, 4}
    assert {e.kind for e in res.events} == {"touch_down", "lift_off"}
    assert sim.time == pytest.approx(2.0)


def test_run_every_subsamples_and_keeps_the_last_step() -> None:
    res = qg.Simulator().run(1.0, every=300)
    np.testing.assert_allclose(res.time, [0.0, 0.3, 0.6, 0.9, 1.0])
    # A run of no steps is its start alone.
    sim = qg.Simulator(gait="trot", speed=3.0)
    none = sim.run(0.0)
    assert len(none) == 1 and none.time[0] == 0.0 and none.x[0] == sim.state.position[0]


@pytest.mark.parametrize("case", qg.paper_speed_steps(), ids=lambda c: c.name)
def test_the_four_speed_steps_switch_once_at_the_predicted_speed(case) -> None:
    sim = qg.Simulator(gait=case.gait, speed=case.before)
    res = sim.run(case.duration, speed=case.profile())
    assert not res.fell
    sw = res.switches
    assert len(sw) == 1, sw
    s = sw[0]
    assert (s.from_name, s.to_name) == (case.gait, case.to)
    up = LADDER.index(case.to) > LADDER.index(case.gait)
    predicted = X_UP * V0[case.gait] if up else V0[case.gait] / X_UP
    assert s.speed == pytest.approx(predicted, rel=SWITCH_SPEED_REL), (s.speed, predicted)
    assert s.time > case.at
    # The step it switches on. While a foot is down the forward speed obeys
    # m v' = B_X (v_cmd - v) exactly (the stance legs deliver the PD wrench, docs/MODEL.md section 6),
    # integrated by semi-implicit Euler (docs/MODEL.md section 9); in the gallop's flights it stays
    # put, which repeats values but not the sequence. The rule reads the speed at the start
    # of each step (README), so the switch speed is the first value of that recurrence
    # beyond the closed-form threshold, and in the walk and the trot (no flight) the switch
    # ends that step. Measured: equal to 9e-16 m/s, the same step.
    p = qg.Params()
    gain = p.dt * p.control.b_x / p.body.mass
    prof = case.profile()
    v, k = case.before, 0
    while not (v > predicted if up else v < predicted):
        v += gain * (prof.at(k * p.dt) - v)
        k += 1
    assert s.speed == pytest.approx(v, rel=1e-14, abs=0.0), (s.speed, v)
    if case.gait != "gallop":
        assert s.time == pytest.approx((k + 1) * p.dt, rel=1e-12), (s.time, k)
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
    xs = [b.state.position[0]]
    for k in range(1000):
        b.step(prof.at(k * 0.001))
        xs.append(b.state.position[0])
    np.testing.assert_array_equal(np.array(xs), res.x)
    assert a.state == b.state


def test_a_continued_run_equals_one_run_bit_for_bit() -> None:
    # Every front end reads the one clock, state.time = steps * dt: a run continued from
    # 0.7 s gives the rows of one 2.7 s run, and of the scenario runner (the CLI's code).
    dt = 0.001
    prof = qg.speed_step(1.0, 3.0, 1.5)
    whole = qg.Simulator(gait="walk", speed=1.0).run(2.7, speed=prof)
    sim = qg.Simulator(gait="walk", speed=1.0)
    first = sim.run(0.7, speed=prof)
    rest = sim.run(2.0, speed=prof)
    assert first.trace.shape == (701, len(qg.TRACE_COLUMNS))
    assert rest.trace.shape == (2001, len(qg.TRACE_COLUMNS))
    # The continued run starts with the state the first ended in (its step's values NaN).
    assert np.vstack([first.trace, rest.trace[1:]]).tobytes() == whole.trace.tobytes()
    state = [not c.of_step for c in qg.COLUMNS for _ in c.trace_names()]
    assert rest.trace[0, state].tobytes() == first.trace[-1, state].tobytes()
    # time is steps * dt on every row, not t0 + k dt.
    steps = np.arange(700, 2701, dtype=np.float64)
    assert rest.time.tobytes() == (steps * dt).tobytes()
    assert rest.summary["start_time"] == 700 * dt and rest.summary["steps"] == 2000
    scenario = qg.run_scenario({
        "name": "continued", "duration": 2.7, "initial": {"gait": "walk", "speed": 1.0},
        "speed": prof.to_dict(), "output": {"every": 1},
    })
    assert scenario.trace.tobytes() == whole.trace.tobytes()
    assert [e.time for e in first.events + rest.events] == [e.time for e in scenario.events]


def test_a_profile_step_lands_on_the_same_step_from_every_front_end() -> None:
    # A step at T = 1279 dt: the command changes on the first step whose start time
    # k dt (the same double arithmetic) is >= T. Before the one clock, a run continued
    # from 0.7 s read t0 + k dt and took the new speed one step late.
    dt = 0.001
    big_t = 1279 * dt
    first = min(k for k in range(3000) if k * dt >= big_t)  # step index from 0
    prof = qg.speed_step(1.0, 1.2, big_t)

    def first_fast(commands: np.ndarray) -> int:
        # Step index of the first fast command (a run's row 0 is its start, no step).
        return int(np.flatnonzero(commands[1:] == 1.2)[0])

    fresh = qg.Simulator(gait="walk", speed=1.0).run(2.0, speed=prof)
    sim = qg.Simulator(gait="walk", speed=1.0)
    sim.run(0.7, speed=prof)
    continued = sim.run(1.3, speed=prof)
    called = qg.Simulator(gait="walk", speed=1.0)
    called.run(0.7, speed=prof)
    by_callable = called.run(1.3, speed=prof.at)
    stepped = qg.Simulator(gait="walk", speed=1.0)
    by_hand = [math.nan]
    for _ in range(2000):
        by_hand.append(stepped.step(prof.at(stepped.state.time)).speed_command)
    scenario = qg.run_scenario({
        "name": "step", "duration": 2.0, "initial": {"gait": "walk", "speed": 1.0},
        "speed": prof.to_dict(), "output": {"every": 1},
    })
    assert first_fast(fresh.speed_command) == first
    assert 700 + first_fast(continued.speed_command) == first
    assert 700 + first_fast(by_callable.speed_command) == first
    assert first_fast(np.array(by_hand)) == first
    assert first_fast(scenario.speed_command) == first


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
    assert set(saved.energy) == {"steps", "time", "distance", "model", "muscle_hip",
                                 "muscle_theta", "basal", "mechanical"}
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
    shallow = copy.copy(sim)
    assert isinstance(shallow, qg.Simulator) and shallow is not sim
    assert shallow.state == sim.state and shallow.run(0.1).trace.tobytes() == \
        sim.copy().run(0.1).trace.tobytes()
    # Parameters, strictness and the starting point travel with the copy.
    p = qg.Params(mass=450.0, enabled=False)
    strict = qg.Simulator(p, gait="trot", speed=3.0, strict=True)
    for twin in (strict.copy(), copy.copy(strict), copy.deepcopy(strict)):
        assert twin.params == p and twin.strict is True and twin.gait_name == "trot"
        twin.run(0.2, speed=2.0)
        twin.reset()
        assert twin.state == strict.state and twin.speed == 3.0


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


# -- a deterministic fall -----------------------------------------------------------------
#
# With the defaults, the trunk's vertical motion under the PD law is an exact linear damped
# oscillator: the controller compensates gravity and the stance legs, with ankle torque,
# deliver the PD wrench exactly (docs/MODEL.md section 6), so m y'' = -K_Y (y - Y_d) - B_Y y', with
# omega = sqrt(K_Y / m) = 10 rad/s and zeta = B_Y / (2 sqrt(K_Y m)) = 0.7. A trunk at Y_d
# given a downward speed v sags at most
#     x_max = v / omega * exp(-zeta phi / sqrt(1 - zeta^2)),  phi = atan(sqrt(1 - zeta^2) / zeta)
# (0.0459 s times v), so it reaches the ground iff v > v_crit = Y_d / (x_max / v) = 26.2 m/s.
# The tests kick a steady walk (switching off, so that nothing but the kick acts) through
# the State API and compare with that closed form and with its semi-implicit Euler steps
# (docs/MODEL.md section 9): nothing here depends on a chaotic trajectory.

NO_SWITCH = qg.Params(enabled=False)

# Heights of the simulation against the Euler recurrence of the oscillator, from the kick to
# the lowest point: measured worst 3.3e-16 m (dt = 0.5 ms; 1.7e-16 m at 1 ms), a few ulps.
EULER_ABS = 1e-15
# The lowest point against the continuous closed form, after Richardson extrapolation of the
# runs at dt = 1 ms and 0.5 ms (the Euler error is first order: the sag is short by
# 1.249e-2 of x_max at 1 ms, 6.244e-3 at 0.5 ms, 3.122e-3 at 0.25 ms): measured
# 1.83e-6 of x_max, the O(dt^2) remainder; 3x, rounded up.
RICHARDSON_REL = 6e-6


def sag_per_speed(p: qg.Params) -> float:
    """x_max / v of the trunk's vertical oscillator (closed form above), s."""
    m, k, b = p.body.mass, p.control.k_y, p.control.b_y
    omega = math.sqrt(k / m)
    zeta = b / (2.0 * math.sqrt(k * m))
    wd = math.sqrt(1.0 - zeta * zeta)
    return math.exp(-zeta * math.atan2(wd, zeta) / wd) / omega


def v_crit(p: qg.Params) -> float:
    return p.control.height / sag_per_speed(p)


def kicked_walk(p: qg.Params, v_down: float, **kwargs) -> qg.Simulator:
    """1 s of steady walk at v0 = 1 m/s, then the trunk's vertical velocity set to -v_down."""
    sim = qg.Simulator(p, gait="walk", speed=1.0, **kwargs)
    sim.run(1.0)
    d = sim.state.to_dict()
    # The steady walk holds the trunk at Y_d, at rest vertically, level: the oscillator's
    # rest point (measured: exactly Y_d, |Ydot| 2e-17 m/s).
    assert d["plant"]["position"][1] == pytest.approx(p.control.height, abs=1e-12)
    assert d["plant"]["velocity"][1] == pytest.approx(0.0, abs=1e-12)
    d["plant"]["velocity"][1] = -v_down
    sim.state = qg.State.from_dict(d)
    assert sim.state.velocity[1] == -v_down and sim.time == 1.0
    return sim


def euler_heights(p: qg.Params, v_down: float, n: int) -> np.ndarray:
    """The oscillator from (Y_d, -v_down) by semi-implicit Euler: the height at the start
    and after each of n steps (n + 1 values, as a run's rows)."""
    m, k, b, yd, dt = p.body.mass, p.control.k_y, p.control.b_y, p.control.height, p.dt
    y, v = yd, -v_down
    out = np.empty(n + 1)
    out[0] = y
    for i in range(n):
        v += dt * (-(k / m) * (y - yd) - (b / m) * v)
        y += dt * v
        out[i + 1] = y
    return out


def test_the_vertical_oscillator_constants() -> None:
    # The numbers quoted above, from the defaults of docs/MODEL.md section 10.
    p = qg.Params()
    m, k, b = p.body.mass, p.control.k_y, p.control.b_y
    assert math.sqrt(k / m) == pytest.approx(10.0, rel=1e-15)
    assert b / (2.0 * math.sqrt(k * m)) == pytest.approx(0.7, rel=1e-15)
    assert sag_per_speed(p) == pytest.approx(0.045857, rel=1e-5)
    assert v_crit(p) == pytest.approx(26.168, rel=1e-4)


def test_a_kick_below_v_crit_sags_as_the_closed_form_and_walks_on() -> None:
    # 0.8 v_crit: the trunk comes down to Y_d - x_max = 0.24 m, no lower, and the walk goes
    # on without a fall. (After the lowest point the trunk rebounds fast enough to leave
    # the legs unloaded for a while, and the oscillator stops being exact: nothing is
    # compared there.)
    lows = {}
    for dt in (0.001, 0.0005):
        p = NO_SWITCH.replace(dt=dt)
        v = 0.8 * v_crit(p)
        res = kicked_walk(p, v).run(2.0)
        assert not res.fell and res.halted is None and res.summary["falls"] == 0
        assert len(res) == 1 + round(2.0 / dt) and res.switches == []
        low = int(np.argmin(res.y))
        expected = euler_heights(p, v, low)
        assert int(np.argmin(expected)) == low, "the lowest point on the same step"
        np.testing.assert_allclose(res.y[: low + 1], expected, rtol=0, atol=EULER_ABS)
        lows[dt] = res.y[low]
    p = NO_SWITCH
    x_max = 0.8 * v_crit(p) * sag_per_speed(p)  # = 0.8 Y_d: the lowest point is 0.24 m
    exact = p.control.height - x_max
    # The Euler error is first order: halving dt halves it (measured ratio 1.99971, 1.5e-4
    # from 2; the tolerance is 3x that, rounded up) ...
    assert (lows[0.001] - exact) / (lows[0.0005] - exact) == pytest.approx(2.0, rel=5e-4)
    # ... so the extrapolation to dt = 0 meets the continuous closed form.
    richardson = 2.0 * lows[0.0005] - lows[0.001]
    assert richardson == pytest.approx(exact, abs=RICHARDSON_REL * x_max)


def test_a_kick_above_v_crit_is_a_fall_reported_and_strict_raises() -> None:
    # 1.1 v_crit: the closed form would sag 1.32 m from Y_d = 1.2 m, so the trunk reaches the
    # ground, on the first step at which the Euler recurrence is at or below 0.
    p = NO_SWITCH
    v = 1.1 * v_crit(p)
    heights = euler_heights(p, v, 1000)
    assert heights[0] > 0.0 and heights.min() <= 0.0
    n = int(np.argmax(heights <= 0.0))  # steps from the kick to the ground, halt included
    sim = kicked_walk(p, v)
    res = sim.run(5.0)
    assert res.fell and res.halted == "fall: the trunk reached the ground"
    assert res.summary["falls"] == 1 and res.summary["steps"] == n
    assert res.summary["duration"] == pytest.approx(n * p.dt, rel=1e-12)
    assert res.switches == [] and res.summary["final_gait"] == "walk"
    assert res.events[-1].kind == "halt" and res.events[-1].reason == res.halted
    assert res.events[-1].time == pytest.approx(1.0 + n * p.dt, rel=1e-12)
    assert sum(e.kind == "halt" for e in res.events) == 1
    assert len(res) == 1 + n, "the start, every step, the halting step the last row"
    np.testing.assert_allclose(res.y, heights[: n + 1], rtol=0, atol=EULER_ABS)
    assert res.y[-1] <= 0.0 < res.y[-2]
    # run(strict=True) raises, with the partial result.
    with pytest.raises(qg.SimulationError) as e:
        kicked_walk(p, v).run(5.0, strict=True)
    assert e.value.reason == res.halted and e.value.time == pytest.approx(1.0 + n * p.dt)
    assert e.value.result.fell and len(e.value.result) == 1 + n
    assert str(e.value).startswith(res.halted)
    # So does a strict simulator's run, and a non-strict run below v_crit does not.
    with pytest.raises(qg.SimulationError):
        kicked_walk(p, v, strict=True).run(5.0)
    assert not kicked_walk(p, 0.8 * v_crit(p), strict=True).run(1.0).fell
    # A stopped simulator refuses further steps until reset or restored.
    assert sim.halted is not None
    with pytest.raises(qg.SimulationError, match="reset"):
        sim.step()
    with pytest.raises(qg.SimulationError):
        sim.run(1.0)
    sim.reset()
    assert sim.halted is None and sim.time == 0.0
    sim.step()
    # step() under strict raises on the falling step, and not before.
    s2 = kicked_walk(p, v, strict=True)
    for _ in range(n - 1):
        s2.step()
    with pytest.raises(qg.SimulationError):
        s2.step()
    assert s2.state.steps == 1000 + n
    # advance() stops on the halting step, at the state a run reaches; strict, it raises.
    s3 = kicked_walk(p, v)
    s3.advance(steps=5000)
    assert s3.halted == res.halted and s3.state.steps == 1000 + n
    assert s3.state.position[1] == res.y[-1]
    with pytest.raises(qg.SimulationError, match="reset"):
        s3.advance()
    s4 = kicked_walk(p, v, strict=True)
    with pytest.raises(qg.SimulationError) as e:
        s4.advance(steps=5000)
    assert e.value.reason == res.halted and s4.state.steps == 1000 + n


def test_advance_is_stepping_without_the_results() -> None:
    # The states of as many step() calls, bit for bit: the walk-to-trot step of Fig. 10
    # (one switch), in pieces of 1, 7 and 2000 steps, and with the last commanded speed.
    a, b = qg.Simulator(gait="walk", speed=1.0), qg.Simulator(gait="walk", speed=1.0)
    for _ in range(500):
        a.step(1.0)
    a.advance(1.0, steps=500)
    b.advance(1.0, steps=1000)
    assert a.get_state().tobytes() == b.get_state().tobytes()
    for _ in range(3000):
        a.step(3.0)
    b.advance(3.0)
    for _ in range(2):
        b.advance(steps=7)
    b.advance(steps=2985)
    assert a.get_state().tobytes() == b.get_state().tobytes()
    assert b.gait_name == "trot" and b.speed == 3.0 and b.time == 4.0
    # Bad arguments name themselves; a refused call changes nothing.
    before = b.get_state().tobytes()
    for steps, err in [(0, qg.ParamError), (-3, qg.ParamError), (True, TypeError),
                       (2.5, TypeError), ("3", TypeError)]:
        with pytest.raises(err, match="steps"):
            b.advance(steps=steps)  # type: ignore[arg-type]
    for speed in [-1.0, float("nan"), 1e9]:
        with pytest.raises(ValueError, match="speed"):
            b.advance(speed)
    with pytest.raises(TypeError, match="speed"):
        b.advance("fast")  # type: ignore[arg-type]
    assert b.get_state().tobytes() == before and b.speed == 3.0


@pytest.mark.parametrize("call", ["run", "advance"])
def test_the_gil_is_released_during_a_run_without_callables(call: str) -> None:
    # A probe thread reads `sim.time` in a loop. While `_run` is in progress the simulator
    # is mutably borrowed by it, so the read raises RuntimeError ("Already mutably
    # borrowed"); before and after a run, it succeeds. The probe can only see that error by
    # executing Python bytecode while the run is in progress, which needs the GIL: if a run
    # held the GIL from start to end, the probe could never see it and this test fails (it
    # cannot pass by luck). No clock is read: the run is repeated, up to 100 times, until the
    # probe has seen it busy. With the GIL released the probe spins on the other core and
    # sees it on the first run (each is 30 000 steps, about 10 ms); missing 100 in a row
    # would take the scheduler never running a runnable thread for a second.
    sim = qg.Simulator(gait="trot", speed=3.0)
    ready, stop = threading.Event(), threading.Event()
    seen: list[str] = []

    def probe() -> None:
        while not stop.is_set():
            try:
                sim.time
            except RuntimeError as e:
                seen.append(str(e))
                return
            ready.set()

    worker = threading.Thread(target=probe, daemon=True)
    worker.start()
    runs = 0
    try:
        assert ready.wait(60), "the probe thread did not start"
        while not seen and runs < 100:
            if call == "run":
                sim.run(30.0, every=1000)
            else:
                sim.advance(steps=30000)
            runs += 1
    finally:
        stop.set()
        worker.join(60)
    assert not worker.is_alive()
    assert seen, f"no other thread ran during {runs} runs: the GIL is held"
    assert "borrow" in seen[0], seen
    assert sim.time == pytest.approx(30.0 * runs)


def test_to_pandas_has_the_cli_columns_and_the_same_values() -> None:
    import pandas as pd

    res = qg.Simulator(gait="trot", speed=3.0).run(1.0, every=10)
    df = res.to_pandas()
    # Indexed by time; the other trace.csv columns, in order.
    assert isinstance(df, pd.DataFrame) and list(df.columns) == qg.TRACE_COLUMNS[1:]
    assert df.index.name == "time" and df.index.to_numpy().tobytes() == res.time.tobytes()
    assert len(df) == len(res) == 101
    np.testing.assert_array_equal(df["theta_RF"].to_numpy(), res.theta[:, 1])
    ev = res.events_to_pandas()
    assert set(ev["kind"]) == {"touch_down", "lift_off"} and len(ev) == len(res.events)


def test_run_result_lookups_repr_and_dict() -> None:
    res = qg.Simulator(gait="walk", speed=1.0).run(0.5, speed=qg.speed_step(1.0, 3.0, 0.1))
    assert list(res) == res.columns == qg.TRACE_COLUMNS
    d = res.to_dict()
    assert list(d) == qg.TRACE_COLUMNS and d["x"] is res["x"] is res.x
    assert res["theta_LH"] is res["theta_LH"] and np.shares_memory(res["theta_LH"], res.trace)
    with pytest.raises(KeyError) as e:
        res["theta_XX"]
    assert e.value.args[0] == ("no trace column 'theta_XX'; columns are "
                               + ", ".join(qg.TRACE_COLUMNS))
    for old in ("X", "Xdot", "FX_LF", "r_LF", "tau_h_RH", "E_model", "D1", "theta"):
        with pytest.raises(KeyError):
            res[old]
    assert repr(res) == ("RunResult(rows=501, duration=0.5 s, switches=0, final_gait='walk', "
                         "halted=None)")
    assert res.gait_names == ["walk", "trot", "gallop"] and res.params == qg.Params()


def test_the_package_s_lazy_plot_attribute_and_dir() -> None:
    import importlib
    import sys

    plot = qg.plot  # through the module's __getattr__ on first use
    assert plot is sys.modules["quadgait.plot"] is importlib.import_module("quadgait.plot")
    assert qg.__getattr__("plot") is plot
    with pytest.raises(AttributeError) as e:
        qg.__getattr__("plots")
    assert str(e.value) == "module 'quadgait' has no attribute 'plots'"
    with pytest.raises(AttributeError):
        qg.no_such_name  # noqa: B018
    names = dir(qg)
    assert names == sorted(names) and "plot" in names and "Simulator" in names
    assert set(qg.__all__) <= set(names)


def test_dir_lists_plot_before_it_is_imported(monkeypatch: pytest.MonkeyPatch) -> None:
    # As in a fresh interpreter, where `quadgait.plot` is not imported yet (no attribute).
    monkeypatch.delattr(qg, "plot", raising=False)
    assert "plot" not in vars(qg)
    names = dir(qg)
    assert "plot" in names and names == sorted(names) and "Simulator" in names


def test_the_scalar_columns_are_what_their_names_say() -> None:
    # mutmut leaves properties alone, so each accessor is checked here against an
    # independent fact about the quantity it names (steady walk at v0 = 1 m/s, 2 s).
    p, m = qg.Params(), qg.Model()
    dt, beta = p.dt, 0.75
    res = qg.Simulator(gait="walk", speed=1.0).run(2.0)
    assert res.speed is res.xdot
    # Semi-implicit Euler (docs/MODEL.md section 9): each position moves by dt times the new rate
    # (measured: to 1.1e-16 m; 3x, rounded up).
    for pos, rate in ((res.x, res.xdot), (res.y, res.ydot), (res.psi, res.psidot)):
        np.testing.assert_allclose(np.diff(pos), dt * rate[1:], rtol=0, atol=4e-16)
    np.testing.assert_array_equal(res.position, np.column_stack([res["x"], res["y"], res["psi"]]))
    np.testing.assert_array_equal(res.velocity,
                                  np.column_stack([res["xdot"], res["ydot"], res["psidot"]]))
    # The walk's CPG targets sit on their stable fixed points (docs/MODEL.md section 4): D1 = pi
    # (beta > beta0), D2 = 2 pi beta.
    np.testing.assert_array_equal(res.d1, np.full(len(res), math.pi))
    np.testing.assert_array_equal(res.d2, np.full(len(res), 2 * math.pi * beta))
    assert set(res.beta.tolist()) == {beta} and set(res.gait.tolist()) == {0}
    # The first row is the start: no step, so no command (NaN); then 1 m/s on every step.
    assert math.isnan(res.speed_command[0]) and set(res.speed_command[1:].tolist()) == {1.0}
    # Eq (1) and eq (15) at the speed the rule read, the speed at the start of each step:
    # the row before's (measured: exact; 1e-15 leaves room for rounding).
    read = res.xdot[:-1]
    assert read[0] == 1.0, "the start's speed"
    np.testing.assert_allclose(res.energy_model[1:], m.energy(read, beta), rtol=1e-15)
    np.testing.assert_allclose(res.amplitude[1:], m.amplitude(read, beta), rtol=1e-15)
    assert np.isnan(res.energy_model[0]) and np.isnan(res.amplitude[0])
    # Basal energy per metre since the start: eq (1)'s basal power K2 / rho over the
    # distance from the start at x = 0 (measured to 2.2e-16; 1e-15 is a few ulps); none at
    # the start itself, before any distance.
    rho = beta / (1 - beta)
    assert res.x[0] == 0.0 and np.isnan(res.basal_per_m[0])
    np.testing.assert_allclose(res.basal_per_m[1:], m.k2 / rho * res.time[1:] / res.x[1:],
                               rtol=1e-15)
    # The trunk stays level (psidot 6e-17 rad/s), so the hip joint rate theta + psi is the
    # leg rate: the two muscle energies agree.
    assert np.abs(res.psidot).max() < 1e-15
    np.testing.assert_array_equal(res.muscle_hip_per_m, res.muscle_theta_per_m)
    assert (res.muscle_hip_per_m[-1] > 0) and (res.cot[-1] > 0)
    e = res.summary["energy"]
    assert (res.muscle_hip_per_m[-1], res.muscle_theta_per_m[-1], res.cot[-1]) == (
        e["muscle_hip_per_m"], e["muscle_theta_per_m"], e["cost_of_transport"])
    assert res.basal_per_m[-1] == pytest.approx(e["basal_per_m"], rel=1e-15)


def test_profile_times_are_the_simulators_clock_in_a_continued_run() -> None:
    # One meaning, stated in SpeedProfile's docstring: absolute time, not time since the
    # call. After 1 s, a step at 1.5 s lands half a second into the second run.
    sim = qg.Simulator(gait="walk", speed=1.0)
    sim.run(1.0)
    r = sim.run(1.0, speed=qg.SpeedProfile.steps(1.0, [(1.5, 2.0)]), every=1)
    t, v = r.time, r.speed_command
    # Row 0 is the start (t = 1 s, no step, NaN); row k ends the step that began at
    # t[k] - dt, commanded with the profile there.
    assert t[0] == 1.0 and math.isnan(v[0])
    t, v = t[1:], v[1:]
    began = t - sim.params.dt
    assert np.all(v[began < 1.5 - 1e-9] == 1.0) and np.all(v[began > 1.5 + 1e-9] == 2.0)
    assert 0.49 < t[np.argmax(v == 2.0)] - 1.0 < 0.51
    assert "simulator's clock" in qg.SpeedProfile.__doc__


def test_restoring_a_state_restores_the_commanded_speed_too() -> None:
    # A branch taken at 3 m/s continues at 3 m/s after the simulator was commanded 5.
    sim = qg.Simulator(gait="trot", speed=3.0)
    sim.run(0.5)
    saved = sim.state
    assert saved.speed_command == 3.0
    reference = sim.copy()
    sim.run(0.5, speed=5.0)
    assert sim.speed == 5.0
    sim.state = saved
    assert sim.speed == 3.0
    a, b = sim.run(0.5), reference.run(0.5)
    assert a.trace.tobytes() == b.trace.tobytes()
    # Through a dict and a pickle the command comes along; a dict without it (a state
    # written before) leaves the simulator's command as it is.
    d = saved.to_dict()
    assert d["speed_command"] == 3.0 and qg.State.from_dict(d) == saved
    assert pickle.loads(pickle.dumps(saved)) == saved
    del d["speed_command"]
    old = qg.State.from_dict(d)
    assert old.speed_command is None and old != saved
    sim.speed = 4.0
    sim.state = old
    assert sim.speed == 4.0
    with pytest.raises(qg.ParamError) as e:
        qg.State.from_dict(dict(saved.to_dict(), speed_command=-1.0))
    assert e.value.field == "state.speed_command"
