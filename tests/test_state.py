"""State as numpy (issue 9, item 2): `Simulator.get_state()` is a flat float64 vector of
documented slots, `set_state(vector)` continues bit for bit (the same steps as a branch
restored through `sim.state = saved`, and as an untouched copy), bad vectors are refused
naming the slot and value, `State.replace(**changes)` and `state.leg("LF")`; per-leg values
are read-only numpy arrays."""

from __future__ import annotations

import copy
import math
import pickle
import re
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import quadgait as qg

LAYOUT = qg.State.layout()
NAMES = [name for name, _, _ in LAYOUT]
SLOT = {name: k for k, name in enumerate(NAMES)}
LEGS = ["LF", "RF", "LH", "RH"]


def _at_switch_dwell() -> qg.Simulator:
    """A walk commanded to 3 m/s until just after its switch to trot: the dwell counts
    down, the CPG is off its locked pattern and the energy integrals are non-zero."""
    sim = qg.Simulator(gait="walk", speed=1.0)
    sim.run(0.3)
    while sim.step(3.0).switch is None:
        pass
    sim.run(0.05, speed=3.0)
    return sim


def _continue(sim: qg.Simulator, steps: int) -> List[qg.StepResult]:
    # No speed: each step uses the last commanded speed, which the state holds.
    return [sim.step() for _ in range(steps)]


def test_the_layout_names_every_slot_with_a_unit() -> None:
    assert isinstance(LAYOUT, tuple) and len(set(NAMES)) == len(NAMES)
    assert qg.Simulator.state_layout() == LAYOUT
    for entry in LAYOUT:
        assert len(entry) == 3 and all(isinstance(x, str) and x for x in entry), entry
    # Every per-leg State value has a slot per leg, in leg order.
    for group in ("phase", "theta", "length", "foot_x", "contact"):
        ks = [SLOT[f"{group}_{leg}"] for leg in LEGS]
        assert ks == list(range(ks[0], ks[0] + 4)), group


def test_get_state_is_a_fresh_float64_vector_of_every_state_value() -> None:
    sim = _at_switch_dwell()
    v = sim.get_state()
    assert isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (len(LAYOUT),)
    s = sim.state
    assert s.dwell_steps > 0 and s.energy["mechanical"] > 0, "a state where every slot matters"
    # Each slot against the State object's own attribute, bit for bit.
    want: Dict[str, Any] = {
        "time": s.time, "steps": s.steps, "speed_command": sim.speed, "gait": s.gait,
        "dwell_steps": s.dwell_steps, "d1": s.d1, "d2": s.d2, "halted": -1,
        "halted_leg": -1, "halted_ratio": 0.0,
    }
    want.update(zip(["X", "Y", "psi"], s.position.tolist()))
    want.update(zip(["Xdot", "Ydot", "psidot"], s.velocity.tolist()))
    for group in ("phase", "theta", "length", "foot_x", "contact"):
        want.update(zip([f"{group}_{leg}" for leg in LEGS], getattr(s, group).tolist()))
    want.update({f"energy_{k}": x for k, x in s.energy.items()})
    assert sorted(want) == sorted(NAMES)
    for name, x in want.items():
        assert v[SLOT[name]].tobytes() == np.float64(x).tobytes(), name
    assert np.array_equal(v, s.to_vector()) and v.tobytes() == s.to_vector().tobytes()
    # A fresh copy: writing to it leaves the simulator alone.
    v[SLOT["X"]] = 1e3
    assert sim.get_state()[SLOT["X"]] == s.position[0]


def test_set_state_continues_bit_for_bit_like_a_branch_and_a_copy() -> None:
    sim = _at_switch_dwell()
    v = sim.get_state()
    saved = sim.state
    twin = sim.copy()
    first = _continue(sim, 800)  # through the end of the dwell
    assert sim.state.dwell_steps == 0
    end = sim.get_state()
    sim.speed = 5.0  # a command that the restored state must replace
    sim.set_state(v)
    assert sim.speed == 3.0 and sim.get_state().tobytes() == v.tobytes()
    again = _continue(sim, 800)
    assert again == first, "every StepResult equal, by the bits of every value"
    assert sim.get_state().tobytes() == end.tobytes()
    # The State route and an untouched copy give the same steps.
    sim.state = saved
    assert _continue(sim, 800) == first
    assert _continue(twin, 800) == first
    # A fresh simulator of the same parameters takes the vector too: it holds everything.
    other = qg.Simulator(gait="gallop", speed=9.0)
    other.set_state(v.tolist())
    assert _continue(other, 800) == first
    # Through a State built from the vector, and the vector's pickle.
    other.state = qg.State.from_vector(v)
    assert other.state == saved
    other.set_state(pickle.loads(pickle.dumps(v)))
    assert _continue(other, 800) == first


def test_a_nan_speed_command_keeps_the_simulators_command() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    v = sim.get_state()
    v[SLOT["speed_command"]] = math.nan
    sim.speed = 2.5
    sim.set_state(v)
    assert sim.speed == 2.5
    state = qg.State.from_vector(v)
    assert state.speed_command is None
    assert math.isnan(state.to_vector()[SLOT["speed_command"]])


def _halted_by_a_slip() -> qg.Simulator:
    free = qg.Simulator(qg.Params(enabled=False), gait="walk", speed=1.0).run(1.0)
    p = qg.Params(enabled=False, friction=0.5 * free.summary["peak_friction"])
    sim = qg.Simulator(p, gait="walk", speed=1.0)
    sim.run(1.0)
    assert sim.halted is not None and sim.halted.startswith("slip")
    return sim


def test_a_halted_state_round_trips_with_its_halt() -> None:
    sim = _halted_by_a_slip()
    v = sim.get_state()
    halt = sim.state.to_dict()["halted"]["slip"]
    assert v[SLOT["halted"]] == 4.0
    assert v[SLOT["halted_leg"]] == halt["leg"] and v[SLOT["halted_ratio"]] == halt["ratio"]
    twin = qg.Simulator(sim.params)
    twin.set_state(v)
    assert twin.halted == sim.halted and twin.state == sim.state
    with pytest.raises(qg.SimulationError, match="slip"):
        twin.step()
    # Cleared by hand, the state runs again.
    running = v.copy()
    running[[SLOT["halted"], SLOT["halted_leg"], SLOT["halted_ratio"]]] = [-1.0, -1.0, 0.0]
    twin.set_state(running)
    assert twin.halted is None


def _slot_value(name: str, value: float) -> np.ndarray:
    v = qg.Simulator(gait="trot", speed=3.0).get_state()
    v[SLOT[name]] = value
    return v


BAD = [
    ("time", math.nan, "finite"),
    ("time", math.inf, "finite"),
    ("time", 0.5, "steps \\* dt"),  # off the one clock
    ("steps", 1.5, "integer"),
    ("steps", -1.0, "integer"),
    ("steps", 2.0**60, "integer"),
    ("speed_command", -1.0, "speed"),
    ("speed_command", math.inf, "speed"),
    ("gait", 3.0, "index below 3"),  # the default ladder has 3 gaits
    ("gait", 0.5, "integer"),
    ("gait", -1.0, "integer"),
    ("dwell_steps", 1e300, "integer"),
    ("dwell_steps", 2.5, "integer"),
    ("d1", math.nan, "finite"),
    ("phase_LH", math.nan, "finite"),
    ("phase_RF", -math.inf, "finite"),
    ("contact_RF", 0.5, "0 or 1"),
    ("contact_LF", 2.0, "0 or 1"),
    ("energy_model", math.inf, "finite"),
    ("energy_steps", -3.0, "integer"),
    ("halted", 7.0, "integer"),
    ("halted", 1.5, "integer"),
    ("halted_leg", 2.0, "-1"),  # no halt, but a leg
    ("halted_ratio", 0.25, "0"),  # no slip, but a ratio
    ("length_LF", 0.0, "> 0"),  # a stance leg of length 0
]


@pytest.mark.parametrize("name, value, match", BAD, ids=[f"{n}={v}" for n, v, _ in BAD])
def test_a_bad_vector_is_refused_naming_the_slot_and_value(
        name: str, value: float, match: str) -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    sim.run(0.1)
    before = sim.get_state()
    v = before.copy()
    v[SLOT[name]] = value
    with pytest.raises(qg.ParamError, match=match) as e:
        sim.set_state(v)
    assert isinstance(e.value, ValueError)
    assert e.value.field == name, (e.value.field, str(e.value))
    assert f"state[{SLOT[name]}] ({name})" in str(e.value)
    assert e.value.value is not None
    assert e.value.value == value or (math.isnan(value) and math.isnan(e.value.value))
    assert sim.get_state().tobytes() == before.tobytes(), "a refused vector changes nothing"


@pytest.mark.parametrize("code, leg, match", [
    (1.0, -1.0, "halted_leg"),  # a hip_on_ground halt names a leg
    (2.0, 4.0, "halted_leg"),
    (4.0, 0.5, "halted_leg"),
    (3.0, 1.0, "halted_leg"),  # non_finite names none
])
def test_a_halt_code_and_its_leg_must_agree(code: float, leg: float, match: str) -> None:
    v = _slot_value("halted", code)
    v[SLOT["halted_leg"]] = leg
    with pytest.raises(qg.ParamError, match=match) as e:
        qg.State.from_vector(v)
    assert e.value.field == "halted_leg"
    v = _slot_value("halted", 4.0)
    v[SLOT["halted_leg"]] = 1.0
    v[SLOT["halted_ratio"]] = math.nan
    with pytest.raises(qg.ParamError, match="halted_ratio"):
        qg.State.from_vector(v)


def test_vectors_of_the_wrong_shape_or_type_are_refused() -> None:
    sim = qg.Simulator()
    v = sim.get_state()
    for bad, field in [(v[:-1], "state"), (np.append(v, 0.0), "state"),
                       (v.reshape(4, -1), "state"), ([], "state")]:
        with pytest.raises(qg.ParamError, match=r"state") as e:
            sim.set_state(bad)
        assert e.value.field == field
    assert f"{len(LAYOUT)} values" in str(pytest.raises(qg.ParamError, sim.set_state, v[:3]).value)
    for bad in ("abc", {"time": 0.0}, None, ["a"] * len(LAYOUT)):
        with pytest.raises(TypeError, match="state"):
            sim.set_state(bad)
    # A State is accepted too, as `sim.state = saved`.
    state = sim.state
    sim.step(2.0)
    sim.set_state(state)
    assert sim.state == state
    with pytest.raises(TypeError, match="set_state"):
        sim.state = v  # the property takes a State: the message points to set_state()


def test_a_vector_from_another_ladder_names_the_gait_slot() -> None:
    gallop = qg.Simulator(gait="gallop", speed=9.0).get_state()
    small = qg.Simulator(qg.Params(gaits=[("walk", 0.75), ("trot", 0.5)], beta0=0.6))
    with pytest.raises(qg.ParamError, match=r"state\[9\] \(gait\) must be an index below 2") as e:
        small.set_state(gallop)
    assert e.value.field == "gait" and e.value.value == 2.0


def test_a_fallen_trunk_is_refused_unless_the_state_is_halted() -> None:
    v = _slot_value("Y", -1.0)
    with pytest.raises(qg.ParamError, match="not a state the model can step from") as e:
        qg.Simulator().set_state(v)
    assert e.value.field == "state"
    v[SLOT["halted"]] = 0.0  # trunk_on_ground: a halted state may hold a fallen plant
    sim = qg.Simulator()
    sim.set_state(v)
    assert sim.halted == "fall: the trunk reached the ground"


# -- State.replace and State.leg --------------------------------------------------------


def test_replace_changes_the_named_fields_only() -> None:
    s = _at_switch_dwell().state
    theta = s.theta + 0.01
    r = s.replace(theta=theta, dwell_steps=3, energy={"basal": 1.0})
    assert isinstance(r, qg.State) and r != s and s.replace() == s
    changed = {f"theta_{leg}" for leg in LEGS} | {"dwell_steps", "energy_basal"}
    a, b = s.to_vector(), r.to_vector()
    for k, name in enumerate(NAMES):
        same = a[k].tobytes() == b[k].tobytes()
        assert same != (name in changed), name
    assert r.theta.tobytes() == theta.tobytes() and r.dwell_steps == 3
    assert r.energy["basal"] == 1.0 and r.energy["model"] == s.energy["model"]
    assert r.speed_command == s.speed_command
    assert s.replace(speed_command=None).speed_command is None


def test_a_replaced_state_steps_like_the_same_edit_of_the_vector() -> None:
    sim = _at_switch_dwell()
    s = sim.state
    v = sim.get_state()
    v[SLOT["Ydot"]] = -0.2
    v[[SLOT[f"phase_{leg}"] for leg in LEGS]] += 0.05
    v[SLOT["speed_command"]] = 2.0
    vel = s.velocity.copy()
    vel[1] = -0.2
    edited = s.replace(velocity=vel, phase=s.phase + 0.05, speed_command=2.0)
    a, b = sim.copy(), sim.copy()
    a.set_state(v)
    b.state = edited
    assert a.state == b.state
    assert _continue(a, 500) == _continue(b, 500)


@pytest.mark.parametrize("changes, exc, field", [
    ({"halted": {"hip_on_ground": 9}}, qg.ParamError, "state.halted"),
    ({"steps": 2**60}, qg.ParamError, "state.steps"),
    ({"steps": -1}, qg.ParamError, "state.steps"),
    ({"steps": 1.5}, TypeError, "state.steps"),
    ({"steps": True}, TypeError, "state.steps"),
    ({"gait": 99}, qg.ParamError, "state.gait"),
    ({"theta": [0.0] * 3}, TypeError, "state.theta"),
    ({"position": "abc"}, TypeError, "state.position"),
    ({"contact": [True, 2, True, True]}, qg.ParamError, "state.contact[1]"),
    ({"energy": {"calories": 1.0}}, qg.ParamError, "state.energy.calories"),
    ({"energy": 3.0}, TypeError, "state.energy"),
    ({"speed_command": -1.0}, qg.ParamError, "state.speed_command"),
])
def test_replace_checks_what_needs_no_model(changes, exc, field) -> None:
    with pytest.raises(exc) as e:
        qg.Simulator().state.replace(**changes)
    assert e.value.field == field, (e.value.field, str(e.value))


def test_replace_refuses_an_unknown_name_naming_it() -> None:
    with pytest.raises(TypeError, match="'thetta'") as e:
        qg.Simulator().state.replace(thetta=[0.0] * 4)
    assert "theta" in str(e.value), "the message lists the fields"
    # A halt given in the form of to_dict() is a state like any other; None clears it.
    s = qg.Simulator().state.replace(halted={"hip_on_ground": 3})
    assert s.halted == "fall: the hip of leg RH reached the ground"
    assert s.replace(halted=None).halted is None


def test_leg_gives_one_legs_values_by_name_or_index() -> None:
    s = _at_switch_dwell().state
    for i, name in enumerate(LEGS):
        leg = s.leg(name)
        assert leg == s.leg(i) == s.leg(np.int64(i)) and hash(leg) == hash(s.leg(i))
        assert (leg.name, leg.index) == (name, i)
        for field in ("theta", "length", "foot_x", "contact", "phase"):
            got, want = getattr(leg, field), getattr(s, field)[i]
            assert np.asarray(got).tobytes() == np.asarray(want).tobytes(), field
        assert isinstance(leg.theta, float) and isinstance(leg.contact, bool)
        assert pickle.loads(pickle.dumps(leg)) == leg and copy.deepcopy(leg) == leg
    assert s.leg("LF") != s.leg("RF")
    assert repr(s.leg("LH")).startswith("LegState(name='LH', theta=")
    for bad in ("lf", "XX", 4, -1):
        with pytest.raises(qg.ParamError, match="LF, RF, LH, RH") as e:
            s.leg(bad)
        assert e.value.field == "leg"
    for bad in (True, 1.0, None):
        with pytest.raises(TypeError, match="leg"):
            s.leg(bad)


# -- arrays -----------------------------------------------------------------------------

SHAPES = {
    "State": {"position": (3,), "velocity": (3,), "phase": (4,), "theta": (4,),
              "length": (4,), "foot_x": (4,), "contact": (4,)},
    "StepResult": {"contact": (4,), "active": (4,), "tau": (4, 3), "force": (4, 2),
                   "friction_ratio": (4,), "hip_target": (4,)},
    "Observation": {"position": (3,), "velocity": (3,), "theta": (4,), "length": (4,),
                    "contact": (4,)},
    "Command": {"hip_target": (4,), "stance": (4,), "tau": (4, 3), "force": (4, 2),
                "active": (4,), "joint_rate": (4, 3), "wrench": (3,)},
    "Plant": {"position": (3,), "velocity": (3,), "theta": (4,), "length": (4,),
              "foot_x": (4,), "contact": (4,)},
    "Controller": {"phase": (4,), "targets": (2,)},
}
BOOLS = {"contact", "active", "stance"}


def test_per_leg_values_are_read_only_arrays_of_documented_shapes() -> None:
    sim = _at_switch_dwell()
    step = sim.step()
    ctrl = qg.Controller()
    ctrl.update(sim.state.observation(), 3.0)
    objects = {"State": sim.state, "StepResult": step, "Observation": sim.state.observation(),
               "Command": step.command, "Plant": qg.Plant(state=sim.state), "Controller": ctrl}
    for cls, fields in SHAPES.items():
        obj = objects[cls]
        for name, shape in fields.items():
            a = getattr(obj, name)
            where = f"{cls}.{name}"
            assert isinstance(a, np.ndarray) and a.shape == shape, where
            assert a.dtype == (np.bool_ if name in BOOLS else np.float64), where
            assert not a.flags.writeable, where
            with pytest.raises(ValueError, match="read-only"):
                a[0] = a[0]
            # Each read is a new array: nothing a user does to one reaches the value.
            assert getattr(obj, name) is not a
    assert objects["Command"].tau.tobytes() == step.tau.tobytes()


# -- the stubs and docs agree with the extension -------------------------------------------

ROOT = Path(__file__).resolve().parent.parent


def _stub_properties() -> Dict[str, Dict[str, str]]:
    import ast

    tree = ast.parse((ROOT / "python" / "quadgait" / "_core.pyi").read_text())
    out: Dict[str, Dict[str, str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            props = {}
            for f in node.body:
                if isinstance(f, ast.FunctionDef) and any(
                        isinstance(d, ast.Name) and d.id == "property" for d in f.decorator_list):
                    props[f.name] = ast.get_docstring(f, clean=False) or ""
            out[node.name] = props
    return out


@pytest.mark.parametrize("cls", ["State", "LegState", "StepResult", "Observation", "Command",
                                 "Event"])
def test_the_stubs_list_every_getter_with_its_docstring(cls: str) -> None:
    runtime = getattr(qg._core, cls)
    getters = {n: d.__doc__ for n, d in vars(runtime).items()
               if type(d).__name__ == "getset_descriptor"}
    stub = _stub_properties()[cls]
    assert sorted(stub) == sorted(getters)
    for name, doc in getters.items():
        assert " ".join(stub[name].split()) == " ".join((doc or "").split()), f"{cls}.{name}"


def test_the_docs_table_is_the_layout() -> None:
    text = (ROOT / "docs" / "PYTHON.md").read_text()
    # The state's table (the observation's, of quadgait.gym, comes after).
    text = text[: text.index("## Batches and Gymnasium")]
    rows = re.findall(r"^\| (\d+) \| `([^`]+)` \| ([^|]+) \| ([^|]+) \|$", text, re.M)
    assert [(int(k), n, u.strip(), d.strip()) for k, n, u, d in rows] == [
        (k, n, u, d) for k, (n, u, d) in enumerate(LAYOUT)]


def test_the_docs_example_runs() -> None:
    text = (ROOT / "docs" / "PYTHON.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    # The state's example, and quadgait.mujoco's (MuJoCo is a test dependency).
    assert len(blocks) == 2 and "quadgait.mujoco" not in blocks[0]
    for block in blocks:
        exec(compile(block, "docs/PYTHON.md", "exec"), {})
