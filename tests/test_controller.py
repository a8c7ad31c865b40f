"""The controller on its own reproduces what the simulator's controller does."""

from __future__ import annotations

import math

import numpy as np
import pytest

import quadgait as qg


def test_controller_alone_matches_the_simulator_bit_for_bit() -> None:
    # Both start from Controller::new(model, gait): the controller fed the simulator's
    # observations must command what the simulator did, step after step, through a
    # gait switch.
    p = qg.Params()
    sim = qg.Simulator(p, gait="walk", speed=1.0)
    ctrl = qg.Controller(p, gait="walk")
    switches = 0
    switch_step = 0
    for k in range(3000):
        v = 1.0 if k < 500 else 3.0
        obs = sim.state.observation()
        cmd = ctrl.update(obs, v)
        r = sim.step(v)
        # Bit for bit: the arrays' bytes.
        assert cmd.tau.tobytes() == r.tau.tobytes(), k
        assert cmd.force.tobytes() == r.force.tobytes(), k
        assert cmd.hip_target.tobytes() == r.hip_target.tobytes(), k
        assert cmd.active.tolist() == r.active.tolist(), k
        assert cmd.gait == r.gait and cmd.energy == r.energy and cmd.amplitude == r.amplitude
        assert (cmd.switch is not None) == (r.switch is not None)
        if cmd.switch is not None:
            switches += 1
            switch_step = k + 1
            assert cmd.switch["from_name"] == "walk" and cmd.switch["to_name"] == "trot"
            assert cmd.switch["speed"] == r.switch.speed
            # The dwell is counted in steps: one trot period, T = T_sw / (1 - beta) = 0.7 s,
            # is 700 steps of 1 ms, in the controller and in the simulator's state alike.
            assert ctrl.dwell_steps == sim.state.dwell_steps == 700
        assert ctrl.phase.tobytes() == sim.state.phase.tobytes()
    assert switches == 1 and ctrl.gait_name == "trot"
    # One clock: updates times dt.
    assert ctrl.steps == 3000 and ctrl.time == 3000 * p.dt
    assert ctrl.dwell_steps == max(0, 700 - (3000 - switch_step))


def test_observation_fields_and_command_shapes() -> None:
    obs = qg.Observation(
        position=(0.0, 1.2, math.pi / 2),
        velocity=np.array([1.0, 0.0, 0.0]),
        theta=[0.1, -0.1, 0.2, -0.2],
        length=[1.2, 1.1, 1.2, 1.1],
        contact=[True, False, np.bool_(True), 1],
    )
    assert obs.contact.tolist() == [True, False, True, True] and obs.contact.dtype == bool
    assert obs.position.tolist() == [0.0, 1.2, math.pi / 2]
    ctrl = qg.Controller()
    cmd = ctrl.update(obs, 1.0)
    assert cmd.tau.shape == (4, 3) and cmd.stance.shape == (4,) and cmd.joint_rate.shape == (4, 3)
    assert cmd.force.shape == (4, 2) and cmd.wrench.shape == (3,)
    assert cmd.tau[1].tolist() == [0.0, 0.0, 0.0], "swing leg: no effort"
    # The legs in contact carry the PD wrench plus the weight: for a trunk at the target
    # height, at rest vertically and level, the wrench's vertical part is m g (measured:
    # exactly; 1e-12 leaves room for rounding only); the forward part B_X (v - Xdot) and the
    # pitch moment are 0 at the commanded speed, level (measured 1.4e-13 N and 2.3e-13 N m,
    # rounding: 3x the worst, rounded up, is 1e-12).
    assert cmd.wrench[1] == pytest.approx(500 * 9.81, rel=1e-12)
    assert cmd.wrench[0] == pytest.approx(0.0, abs=1e-12)
    assert cmd.wrench[2] == pytest.approx(0.0, abs=1e-12)
    ctrl.reset()
    assert ctrl.time == 0.0 and ctrl.steps == 0
    twin = ctrl.copy()
    assert twin.update(obs, 1.0).tau.tobytes() == ctrl.update(obs, 1.0).tau.tobytes()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"position": (0.0, float("nan"), 1.5)}, "position[1]"),
        ({"velocity": (1e9, 0.0, 0.0)}, "velocity[0]"),
        ({"theta": [0.1, 0.1, 2.0, 0.1]}, "theta[2]"),
        ({"length": [1.2, 0.0, 1.2, 1.2]}, "length[1]"),
        ({"contact": [True, False, 2, True]}, "contact[2]"),
    ],
)
def test_bad_observations_raise_param_error_naming_the_field(kwargs, field) -> None:
    base = dict(position=(0.0, 1.2, 1.57), velocity=(1.0, 0.0, 0.0), theta=[0.0] * 4,
                length=[1.2] * 4, contact=[True] * 4)
    base.update(kwargs)
    with pytest.raises(qg.ParamError) as e:
        qg.Observation(**base)
    assert e.value.field == field and field in str(e.value)


def test_observation_type_errors() -> None:
    with pytest.raises(TypeError, match="position"):
        qg.Observation("abc", (0, 0, 0), [0] * 4, [1] * 4, [True] * 4)
    with pytest.raises(TypeError, match="theta"):
        qg.Observation((0, 1, 1.5), (0, 0, 0), [0] * 3, [1] * 4, [True] * 4)
    with pytest.raises(TypeError, match="observation"):
        qg.Controller().update({"position": (0, 1, 1.5)}, 1.0)
    obs = qg.Simulator().state.observation()
    with pytest.raises(qg.ParamError, match="speed"):
        qg.Controller().update(obs, -1.0)
    with pytest.raises(TypeError, match="speed"):
        qg.Controller().update(obs, "fast")


def test_observations_from_unchecked_states_are_checked_before_use() -> None:
    d = qg.Simulator().state.to_dict()
    d["plant"]["velocity"][0] = float("nan")
    obs = qg.State.from_dict(d).observation()
    with pytest.raises(qg.ParamError) as e:
        qg.Controller().update(obs, 1.0)
    assert e.value.field == "velocity[0]"
