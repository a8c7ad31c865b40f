"""Every error type where it belongs, and nothing that crashes the interpreter."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadgait as qg


def test_exception_hierarchy() -> None:
    assert issubclass(qg.ParamError, ValueError)
    assert issubclass(qg.ScenarioError, qg.ParamError)
    assert issubclass(qg.SimulationError, RuntimeError)
    assert qg.ParamError.__module__ == "quadgait"


@pytest.mark.parametrize(
    "kwargs, field, message",
    [
        ({"mass": -3}, "body.mass", "body.mass must be > 0, got -3"),
        ({"mass": math.nan}, "body.mass", "body.mass must be finite, got NaN"),
        ({"dt": 0.0}, "dt", "dt must be > 0, got 0"),
        ({"dt": 0.05}, "dt", "dt must be <= 0.01, got 0.05"),
        ({"ratio": 1.1}, "switching.ratio", "switching.ratio must be > "),
        ({"beta0": 0.6}, "cpg.beta0", "cpg.beta0 must be in ("),
        ({"hip_offset": [0.6, 0.0, -0.6, -0.6]}, "body.hip_offset[1]", "body.hip_offset[1] must be non-zero, got 0"),
        ({"gaits": [("walk", 0.5), ("trot", 0.75)]}, "gaits[1].beta", "gaits[1].beta must be < 0.5"),
        ({"pitch": math.inf}, "control.pitch", "control.pitch must be finite, got inf"),
    ],
)
def test_param_errors_name_the_field_and_value(kwargs, field, message) -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.Params(**kwargs)
    assert message in str(e.value)
    assert e.value.field == field
    assert "\n" not in str(e.value)


def test_param_error_carries_the_value() -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.Params(mass=-3.5)
    assert e.value.value == -3.5


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"mass": "heavy"}, "body.mass"),
        ({"mass": None}, "body.mass"),
        ({"mass": [1.0]}, "body.mass"),
        ({"ankle_torque": 1.0}, "control.ankle_torque"),
        ({"hip_offset": 0.6}, "body.hip_offset"),
        ({"body": 3}, "body"),
        ({"gaits": "walk"}, "gaits"),
        ({"wings": 2}, "wings"),
    ],
)
def test_wrong_types_raise_type_error_naming_the_field(kwargs, field) -> None:
    with pytest.raises(TypeError) as e:
        qg.Params(**kwargs)
    assert field in str(e.value)


def test_unknown_keys_and_wrong_lengths_are_param_errors() -> None:
    with pytest.raises(qg.ParamError, match="legs"):
        qg.Params(body={"legs": 4})
    with pytest.raises(qg.ParamError, match="hip_offset"):
        qg.Params(hip_offset=[0.6, 0.6, -0.6])
    with pytest.raises(qg.ParamError, match="speed_source"):
        qg.Params(speed_source="guessed")
    with pytest.raises(qg.ParamError, match="colour"):
        qg.Params.from_dict({"colour": "red"})
    with pytest.raises(TypeError):
        qg.Params.from_dict([("mass", 1.0)])


def test_simulator_argument_errors() -> None:
    with pytest.raises(qg.ParamError, match="gait must name a gait of the ladder"):
        qg.Simulator(gait="canter")
    with pytest.raises(qg.ParamError, match="gait must be an index below 3"):
        qg.Simulator(gait=7)
    with pytest.raises(TypeError, match="gait"):
        qg.Simulator(gait=1.5)
    with pytest.raises(qg.ParamError, match="speed") as e:
        qg.Simulator(speed=-1.0)
    assert e.value.field == "speed"
    with pytest.raises(qg.ParamError, match="speed"):
        qg.Simulator(speed=math.nan)
    with pytest.raises(TypeError, match="params"):
        qg.Simulator(params={"mass": 3})
    sim = qg.Simulator()
    with pytest.raises(qg.ParamError, match="speed") as e:
        sim.step(math.nan)
    assert e.value.field == "speed"
    with pytest.raises(qg.ParamError, match="speed"):
        sim.step(-2.0)
    with pytest.raises(TypeError, match="speed"):
        sim.step("fast")
    with pytest.raises(qg.ParamError, match="duration"):
        sim.run(-1.0)
    with pytest.raises(qg.ParamError, match="duration"):
        sim.run(math.inf)
    with pytest.raises(TypeError, match="duration"):
        sim.run("10 s")
    with pytest.raises(qg.ParamError, match="every"):
        sim.run(1.0, every=0)
    with pytest.raises(TypeError, match="every"):
        sim.run(1.0, every=1.5)
    with pytest.raises(qg.ParamError, match="duration"):
        sim.run(1e9)  # a trace that cannot fit in memory is refused up front
    with pytest.raises(TypeError, match="state"):
        sim.state = {"time": 0.0}
    with pytest.raises(qg.ParamError, match="speed"):
        sim.speed = -1.0
    assert sim.time == 0.0, "refused calls leave the state untouched"


def test_speed_callable_errors_propagate() -> None:
    sim = qg.Simulator()

    def boom(t: float) -> float:
        if t > 0.01:
            raise ZeroDivisionError("from the callable")
        return 1.0

    with pytest.raises(ZeroDivisionError, match="from the callable"):
        sim.run(1.0, speed=boom)
    with pytest.raises(qg.ParamError, match="speed"):
        qg.Simulator().run(1.0, speed=lambda t: math.nan)
    with pytest.raises(TypeError, match="speed"):
        qg.Simulator().run(1.0, speed=lambda t: "fast")
    with pytest.raises(qg.ParamError, match="speed"):
        qg.Simulator().run(1.0, speed=-3.0)


def test_speed_profile_errors_name_the_key() -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.SpeedProfile.steps(1.0, [(2.0, 3.0), (1.0, 1.0)])
    assert e.value.field == "speed.steps[1].time"
    with pytest.raises(qg.ParamError, match="speed.value"):
        qg.SpeedProfile.constant(-1.0)
    with pytest.raises(qg.ParamError, match="speed.value"):
        qg.SpeedProfile.constant(math.nan)
    with pytest.raises(qg.ParamError, match=r"speed.ramps\[0\].end"):
        qg.SpeedProfile.ramps(1.0, [(3.0, 3.0, 2.0)])
    with pytest.raises(qg.ParamError, match="speed.points"):
        qg.SpeedProfile.points([])
    with pytest.raises(TypeError, match=r"speed.steps\[0\]"):
        qg.SpeedProfile.steps(1.0, [(2.0,)])
    with pytest.raises(TypeError, match="speed.steps"):
        qg.SpeedProfile.steps(1.0, 5)
    with pytest.raises(qg.ParamError):
        qg.SpeedProfile.from_dict({"profile": "zigzag"})


def test_restoring_a_state_from_another_ladder_is_refused() -> None:
    big = qg.Simulator(gait="gallop", speed=9.0)
    small = qg.Simulator(qg.Params(gaits=[("walk", 0.75), ("trot", 0.5)], beta0=0.6))
    # The core's Data::validate names the field by its path in State.to_dict().
    with pytest.raises(qg.ParamError, match=r"state\.controller\.gait must be an index below 2, got 2") as e:
        small.state = big.state
    assert e.value.field == "state.controller.gait"
    d = big.state.to_dict()
    d["plant"]["position"][1] = -1.0  # trunk below the ground
    with pytest.raises(qg.ParamError, match="state.plant is not a state the model can step from"):
        big.state = qg.State.from_dict(d)
    d = big.state.to_dict()
    d["controller"]["cpg"]["phase"][0] = math.nan
    with pytest.raises(qg.ParamError, match=r"state\.controller\.cpg\.phase\[0\] must be finite") as e:
        big.state = qg.State.from_dict(d)
    assert e.value.field == "state.controller.cpg.phase[0]"
    d = big.state.to_dict()
    d["time"] = d["time"] + 1e-3  # off the one clock: time must be steps * dt
    with pytest.raises(qg.ParamError, match=r"state\.time must be steps \* dt"):
        big.state = qg.State.from_dict(d)


FIELDS = {
    "dt": (1e-5, 0.02),
    "mass": (1e-3, 1e5),
    "inertia": (1e-3, 1e5),
    "gravity": (0.0, 100.0),
    "height": (0.01, 10.0),
    "pitch": (0.0, math.pi),
    "b_x": (0.0, 1e6),
    "k_y": (0.0, 1e8),
    "b_y": (0.0, 1e6),
    "k_psi": (0.0, 1e7),
    "b_psi": (0.0, 1e6),
    "swing_time": (1e-3, 5.0),
    "coupling_gain": (0.0, 100.0),
    "k_d": (0.0, 50.0),
    "beta0": (0.2, 0.8),
    "d_kick": (0.0, 4.0),
    "swing_lag": (1e-4, 1.0),
    "swing_length_ratio": (0.1, 2.5),
    "viscosity": (0.0, 1e4),
    "basal": (0.0, 1e5),
    "ratio": (1.0, 3.0),
    "dwell_cycles": (-1.0, 10.0),
}

special = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e308, 5e-324])


@st.composite
def changes(draw):
    keys = draw(st.lists(st.sampled_from(sorted(FIELDS)), min_size=1, max_size=5, unique=True))
    out = {}
    for k in keys:
        lo, hi = FIELDS[k]
        out[k] = draw(st.one_of(st.floats(lo, hi), special))
    if draw(st.booleans()):
        out["hip_offset"] = draw(st.lists(st.one_of(st.floats(-3, 3), special), min_size=4, max_size=4))
    if draw(st.booleans()):
        out["ankle_torque"] = draw(st.booleans())
    return out


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(changes(), st.sampled_from(["walk", "trot", "gallop"]), st.floats(0.0, 15.0),
       st.one_of(st.floats(0.0, 20.0), special))
def test_any_parameters_give_a_result_or_a_clean_error(ch, gait, speed, later) -> None:
    try:
        p = qg.Params(**ch)
    except (qg.ParamError, TypeError) as e:
        assert str(e) and "\n" not in str(e)
        return
    try:
        sim = qg.Simulator(p, gait=gait, speed=speed)
    except qg.ParamError as e:
        assert str(e)
        return
    try:
        res = sim.run(0.3)
    except qg.ParamError as e:
        # Only a time step so small that 0.3 s cannot be held in memory is refused.
        assert e.field == "duration" and p.dt < 1e-7, (e, p.dt)
        return
    # The start, then every step.
    assert len(res) <= 1 + round(0.3 / p.dt)
    if res.halted is None:
        assert not res.fell and len(res) == 1 + round(0.3 / p.dt)
        # A valid command is taken (the step may halt the run, it does not raise); any
        # other is refused.
        if 0 <= later <= qg.MAX_SPEED:
            sim.step(later)
        else:
            with pytest.raises(qg.ParamError):
                sim.step(later)
    else:
        # A halt is a fall or a divergence, never both, and the run ends on it.
        assert res.fell == res.halted.startswith("fall: ")
        assert res.fell != ("non-finite" in res.halted)
        # The start row, then every step up to the halt.
        assert res.events[-1].kind == "halt" and len(res) == 1 + res.summary["steps"]
        with pytest.raises(qg.SimulationError):
            sim.step(1.0)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5)), min_size=17, max_size=17))
def test_any_observation_gives_a_command_or_a_clean_error(values) -> None:
    pos, vel, th, ln, ct = values[0:3], values[3:6], values[6:10], values[10:14], values[14:17] + [True]
    try:
        obs = qg.Observation(pos, vel, th, ln, [bool(c) if c in (0, 1) else c for c in ct])
    except (qg.ParamError, TypeError):
        return
    cmd = qg.Controller().update(obs, 1.0)
    assert len(cmd.tau) == 4


def test_huge_and_tiny_values_are_echoed_short() -> None:
    # 1e308 written out has 309 digits; messages show it in exponent form.
    sim = qg.Simulator(gait="trot", speed=3.0)
    with pytest.raises(qg.ParamError) as e:
        sim.step(1e308)
    assert "got 1e308" in str(e.value) and len(str(e.value)) < 120, str(e.value)
    with pytest.raises(qg.ParamError) as e:
        qg.Params(inertia=5e-324)
    assert "got 5e-324" in str(e.value) and len(str(e.value)) < 120, str(e.value)
    assert qg.MAX_SPEED == 1000.0
    sim.step(qg.MAX_SPEED)


def test_deep_nesting_is_an_error_not_a_crash(tmp_path) -> None:
    # A list nested 15,000 deep once overflowed the stack of the conversion (SIGSEGV). In
    # a child interpreter, so a crash fails this test instead of ending the run.
    import subprocess
    import sys

    deep_file = tmp_path / "deep.toml"
    deep_file.write_text(
        'name = "d"\nduration = 1.0\n[speed]\nprofile = "constant"\nvalue = '
        + "[" * 15000
        + "]" * 15000
        + "\n"
    )
    code = f"""
import quadgait as qg
deep = []
for _ in range(15000):
    deep = [deep]
cases = {{
    "Params(body=...)": lambda: qg.Params(body={{"mass": deep}}),
    "Params(mass=...)": lambda: qg.Params(mass=deep),
    "Params.from_dict": lambda: qg.Params.from_dict({{"body": {{"mass": deep}}}}),
    "run_scenario(dict)": lambda: qg.run_scenario(
        {{"name": "d", "duration": 1.0, "speed": {{"profile": "constant", "value": deep}}}}
    ),
    "Params.from_toml_str": lambda: qg.Params.from_toml_str("[body]\\nmass = " + "[" * 15000 + "]" * 15000),
    "run_scenario(file)": lambda: qg.run_scenario({str(deep_file)!r}),
}}
for name, case in cases.items():
    try:
        case()
    except (ValueError, TypeError) as e:
        print(name, type(e).__name__, str(e)[:300].replace(chr(10), " "))
    else:
        print(name, "accepted")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, (out.returncode, out.stderr[-2000:])
    lines = out.stdout.splitlines()
    assert len(lines) == 6, out.stdout
    for line in lines:
        assert "accepted" not in line, line
        assert len(line) < 400, line
    assert any("nested deeper than 32 levels" in l for l in lines), out.stdout


def test_a_deserialized_state_naming_leg_9_or_too_many_steps_is_refused() -> None:
    # Once accepted (then `.halted`, `repr` and `step()` raised pyo3's PanicException).
    sim = qg.Simulator(gait="trot", speed=3.0)
    sim.run(0.05)
    d = sim.state.to_dict()
    for key, value, field in [
        ("halted", {"hip_on_ground": 9}, "state.halted"),
        ("halted", {"slip": {"leg": 4, "ratio": 2.0}}, "state.halted"),
        ("steps", 2**60, "state.steps"),
    ]:
        bad = dict(d, **{key: value})
        with pytest.raises(qg.ParamError) as e:
            qg.State.from_dict(bad)
        assert e.value.field == field, (e.value.field, str(e.value))
    # A halt naming a real leg is a state like any other, its leg named.
    ok = qg.State.from_dict(dict(d, halted={"hip_on_ground": 3}))
    assert str(ok.halted) == "fall: the hip of leg RH reached the ground"
