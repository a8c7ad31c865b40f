"""Your own controller on the built-in plant (issue 9, item 4): a `Command` built in
Python drives `Plant.step`, and replaying the built-in controller's commands reproduces
the simulator's run bit for bit."""

from __future__ import annotations

import math
import struct
from typing import List, Tuple

import numpy as np
import pytest

import quadgait as qg

STEPS = 3000
SWITCH_AT = 800  # steps at 1 m/s, then 3 m/s: the rule switches walk -> trot


def _speed(k: int) -> float:
    return 1.0 if k < SWITCH_AT else 3.0


def _bits(values) -> Tuple[bytes, ...]:
    return tuple(struct.pack("<d", float(v)) for v in values)


def _plant_bits(p) -> Tuple[Tuple[bytes, ...], ...]:
    """Every float of a plant (or a State's body) by its bits, and the contacts."""
    return (_bits(p.position), _bits(p.velocity), _bits(p.theta), _bits(p.length),
            _bits(p.foot_x), tuple(p.contact))


def _recorded_run(params: qg.Params) -> Tuple[List[qg.Command], List[qg.State], int]:
    sim = qg.Simulator(params, gait="walk", speed=1.0)
    commands, states, switches = [], [], 0
    for k in range(STEPS):
        r = sim.step(_speed(k))
        commands.append(r.command)
        states.append(sim.state)
        switches += r.switch is not None
    return commands, states, switches


class Replay:
    """A Python controller: it commands what it is given, as a robot stack's own
    controller would, through the public `Command` constructor."""

    def __init__(self, commands: List[qg.Command]) -> None:
        self._commands = iter(commands)

    def update(self, observation: qg.Observation, speed: float) -> qg.Command:
        c = next(self._commands)
        return qg.Command(hip_target=np.array(c.hip_target), stance=list(c.stance),
                          tau=np.array(c.tau))


@pytest.mark.parametrize("ankle_torque", [True, False])
def test_a_python_controller_replaying_the_commands_reproduces_the_run(
        ankle_torque: bool) -> None:
    p = qg.Params(ankle_torque=ankle_torque)
    commands, states, switches = _recorded_run(p)
    assert switches == 1, "the run switched walk -> trot"
    plant = qg.Plant(p, gait="walk", speed=1.0)
    assert plant.observation() == qg.Simulator(p).state.observation()
    ctrl = Replay(commands)
    for k in range(STEPS):
        obs = plant.step(ctrl.update(plant.observation(), _speed(k)))
        want = states[k]
        assert obs == want.observation(), k
        assert _plant_bits(plant) == _plant_bits(want), k
        assert plant.time == want.time and plant.steps == want.steps
    assert plant.halted is None


def test_the_built_in_controller_on_the_plant_is_the_simulator() -> None:
    # The robot loop with the pieces: observe, control, actuate, bit for bit the
    # simulator's steps, and the plant's events are the step's (a switch aside).
    p = qg.Params()
    sim = qg.Simulator(p)
    ctrl, plant = qg.Controller(p), qg.Plant(p)
    touchdowns = 0
    for k in range(STEPS):
        cmd = ctrl.update(plant.observation(), _speed(k))
        plant.step(cmd)
        r = sim.step(_speed(k))
        assert cmd == r.command, k
        assert _plant_bits(plant) == _plant_bits(sim.state), k
        want = [e for e in r.events if e.kind != "switch"]
        assert plant.events == want, k
        touchdowns += sum(e.kind == "touch_down" for e in want)
    assert ctrl.gait == sim.gait == 1 and touchdowns > 10


def test_a_plant_starts_from_a_state_and_falls_like_the_simulator() -> None:
    sim = qg.Simulator(speed=1.0)
    sim.run(0.5)
    plant = qg.Plant(state=sim.state)
    assert _plant_bits(plant) == _plant_bits(sim.state) and plant.steps == sim.state.steps
    # No efforts at all: the trunk drops onto the ground.
    limp = qg.Command(plant.observation().theta, plant.contact, np.zeros((4, 3)))
    for _ in range(5000):
        plant.step(limp)
        if plant.halted:
            break
    assert plant.halted is not None and "fall" in plant.halted
    assert plant.events[-1].kind == "halt"
    with pytest.raises(qg.SimulationError):
        plant.step(limp)
    strict = qg.Plant(state=sim.state, strict=True)
    with pytest.raises(qg.SimulationError) as e:
        for _ in range(5000):
            strict.step(limp)
    assert e.value.reason == plant.halted
    plant.reset()
    assert plant.halted is None and plant.steps == 0
    assert plant.observation() == qg.Simulator().state.observation()


def test_a_command_accepts_sequences_and_arrays() -> None:
    a = qg.Command([0.1, 0.2, 0.3, 0.4], (True, False, 1, 0), [[1, 2, 3]] * 4)
    b = qg.Command(np.array([0.1, 0.2, 0.3, 0.4]), np.array([True, False, True, False]),
                   np.array([[1.0, 2.0, 3.0]] * 4))
    assert a == b and hash(a) == hash(b)
    assert a.hip_target.tolist() == [0.1, 0.2, 0.3, 0.4] and a.hip_target.dtype == np.float64
    assert a.stance.tolist() == [True, False, True, False] and a.stance.dtype == bool
    assert a.tau.tolist() == [[1.0, 2.0, 3.0]] * 4 and a.tau.shape == (4, 3)
    # A built command carries no telemetry.
    for name in ("force", "active", "joint_rate", "wrench", "gait", "gait_name", "switch",
                 "speed_read", "energy", "amplitude"):
        assert getattr(a, name) is None, name


@pytest.mark.parametrize("change, field, match", [
    ({"hip_target": [0.0, 0.0, 0.0]}, "hip_target", r"shape \(4,\), got 3"),
    ({"hip_target": np.zeros((4, 3))}, "hip_target[0]", r"shape \(4,\)"),
    ({"hip_target": [0.0, math.nan, 0.0, 0.0]}, "hip_target[1]", "finite, got NaN"),
    ({"stance": [True] * 5}, "stance", r"shape \(4,\), got 5"),
    ({"stance": [True, 2, True, True]}, "stance[1]", "bool"),
    ({"tau": np.zeros((3, 3))}, "tau", r"shape \(4, 3\), got 3"),
    ({"tau": np.zeros((4, 2))}, "tau[0]", r"shape \(3,\), got 2"),
    ({"tau": np.zeros(4)}, "tau[0]", r"shape \(4, 3\)"),
    ({"tau": [[0, 0, 0]] * 3 + [[0, 0, math.inf]]}, "tau[3][2]", "finite, got inf"),
])
def test_a_bad_command_names_the_field(change, field, match) -> None:
    args = {"hip_target": [0.0] * 4, "stance": [True] * 4, "tau": np.zeros((4, 3))}
    args.update(change)
    with pytest.raises(qg.ParamError, match=match) as e:
        qg.Command(**args)
    assert isinstance(e.value, ValueError) and e.value.field == field
    assert "Rust" not in str(e.value) and "serde" not in str(e.value)


def test_wrong_types_are_type_errors() -> None:
    with pytest.raises(TypeError, match="stance must be a sequence"):
        qg.Command([0.0] * 4, "abcd", np.zeros((4, 3)))
    with pytest.raises(TypeError, match=r"hip_target\[0\] must be a number"):
        qg.Command(["a", 0, 0, 0], [True] * 4, np.zeros((4, 3)))
    with pytest.raises(TypeError, match="command must be a quadgait.Command"):
        qg.Plant().step({"tau": 0})
    with pytest.raises(TypeError, match="state must be a quadgait.State"):
        qg.Plant(state=1)
