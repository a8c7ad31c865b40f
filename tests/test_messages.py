"""What a Python user reads when something is wrong (issue 9, item 7): public names, no
serde wording, one wording for an invalid speed, hints for the usual slips, ``.value`` set
whenever the message shows a number."""

from __future__ import annotations

import math
from typing import Any, Callable

import pytest

import quadgait as qg


def message(f: Callable[[], Any], exc: type = Exception) -> BaseException:
    with pytest.raises(exc) as e:
        f()
    return e.value


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda: qg.Simulator(gaits="walk"),
         'Simulator() got an unexpected keyword argument "gaits" (did you mean gait?); '
         "its arguments are params, gait, speed, strict"),
        (lambda: qg.Plant(sped=1.0), '"sped" (did you mean speed?)'),
        (lambda: qg.Controller(gate="walk"), '"gate" (did you mean gait?)'),
    ],
)
def test_unknown_keywords_name_the_public_class(make: Callable[[], Any], words: str) -> None:
    e = message(make, TypeError)
    assert words in str(e)
    assert "__new__" not in str(e)


def test_the_gait_in_the_place_of_the_parameters_gets_a_hint() -> None:
    e = message(lambda: qg.Simulator("walk", 1.0), TypeError)
    assert 'name the gait and the speed, Simulator(gait="walk", speed=...)' in str(e)
    e = message(lambda: qg.Plant({"mass": 3.0}), TypeError)
    assert "quadgait.Params(**d)" in str(e) and "Params.from_dict(d)" in str(e)


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: qg.Simulator(speed=-1.0), "speed"),
        (lambda: qg.Simulator().step(-1.0), "speed"),
        (lambda: qg.Simulator().run(0.01, speed=-1.0), "speed"),
        (lambda: qg.Plant(speed=-1.0), "speed"),
        (lambda: qg.SpeedProfile.constant(-1.0), "speed.value"),
        (lambda: qg.run_scenario(
            {"name": "x", "duration": 1.0, "speed": {"profile": "constant", "value": -1.0}}),
         "speed.value"),
    ],
)
def test_one_wording_for_an_invalid_speed(make: Callable[[], Any], field: str) -> None:
    e = message(make, qg.ParamError)
    assert str(e).endswith(f"{field} must be in [0, 1000] m/s, got -1"), str(e)
    assert e.field == field  # type: ignore[attr-defined]
    assert e.value == -1.0  # type: ignore[attr-defined]


def test_value_is_set_when_the_message_shows_a_number() -> None:
    e = message(lambda: qg.SpeedProfile.constant(math.inf), qg.ParamError)
    assert str(e).endswith("got inf") and e.value == math.inf  # type: ignore[attr-defined]
    e = message(lambda: qg.Params(mass=-3), qg.ParamError)
    assert e.value == -3.0  # type: ignore[attr-defined]
    # No number in the message: no value.
    e = message(lambda: qg.Params(speed_source="fast"), qg.ParamError)
    assert e.value is None  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda: qg.run_scenario({"name": "x", "duration": 1.0,
                                  "speed": {"profile": "constant", "value": "fast"}}),
         'speed.value must be a number, got the string "fast"'),
        (lambda: qg.run_scenario({"name": "x", "duration": 1.0,
                                  "speed": {"profile": "constant", "value": 1.0},
                                  "body": {"mass": "heavy"}}),
         'body.mass must be a number, got the string "heavy"'),
        (lambda: qg.Params(mass="heavy"), "body.mass must be a number, got str 'heavy'"),
        (lambda: qg.State.from_dict(dict(qg.Simulator().state.to_dict(), steps="many")),
         "state.steps has the wrong type"),
    ],
)
def test_no_serde_wording(make: Callable[[], Any], words: str) -> None:
    e = message(make, TypeError)
    assert words in str(e), str(e)
    assert "invalid type" not in str(e) and "expected f64" not in str(e)


def test_reprs_are_python() -> None:
    sim = qg.Simulator()
    texts = [repr(sim.state), repr(sim.step()), repr(qg.Params(ankle_torque=False)),
             repr(qg.Params().control), repr(qg.Params(friction=0.5).body)]
    for t in texts:
        assert "true" not in t and "false" not in t, t
    assert "ankle_torque=False" in texts[2]
    assert "ankle_torque=True" in texts[3]
