"""The parameter schema has one source, the Rust doc comments and types of quadgait-core's
params.rs: the attributes of Params and its sections, their docstrings, the keywords and
the stubs all come from it; values of the wrong type are refused naming the field."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import quadgait as qg
from quadgait import _core

ROOT = Path(__file__).resolve().parent.parent
PARAMS_RS = ROOT / "crates" / "quadgait-core" / "src" / "params.rs"


def schema() -> List[Dict[str, Any]]:
    return list(_core._schema())


def sections() -> List[Dict[str, Any]]:
    return [c for c in schema() if c["key"] and c["name"] != "Gait"]


def rust_doc_of(field: str) -> str:
    """The doc comment above `pub FIELD:` in params.rs, read here from the source text
    (independently of the macro that hands it over)."""
    lines = PARAMS_RS.read_text().splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith(f"pub {field}:"):
            doc: List[str] = []
            j = i - 1
            while j >= 0 and not lines[j].strip().startswith("///"):
                j -= 1  # attributes between the comment and the field
            while j >= 0 and lines[j].strip().startswith("///"):
                doc.insert(0, lines[j].strip()[3:].strip())
                j -= 1
            return "\n".join(doc)
    raise AssertionError(f"pub {field}: not found in params.rs")


def test_every_field_is_an_attribute_whose_docstring_is_its_rust_doc_comment() -> None:
    p = qg.Params()
    d = p.to_dict()
    n = 0
    for c in sections():
        cls = getattr(qg, c["name"])
        section = getattr(p, c["key"])
        assert isinstance(section, cls)
        for f in c["fields"]:
            prop = getattr(cls, f["name"])
            assert isinstance(prop, property), (c["name"], f["name"])
            assert prop.__doc__ == rust_doc_of(f["name"]), f["name"]
            assert "Default" in prop.__doc__
            value = getattr(section, f["name"])
            want = d[c["key"]].get(f["name"])
            if isinstance(want, list):
                assert value == tuple(want)
            else:
                assert value == want
            n += 1
    assert n == 30  # the fields of the five sections today (6 + 10 + 8 + 2 + 4)
    assert qg.Params.dt.__doc__ == rust_doc_of("dt")


def test_every_field_is_a_keyword_and_round_trips() -> None:
    base = qg.Params(friction=0.9)
    for c in sections():
        for f in c["fields"]:
            value = getattr(getattr(base, c["key"]), f["name"])
            assert qg.Params(**{"friction": 0.9, f["name"]: value}) == base, f["name"]
            assert base.replace(**{c["key"]: {f["name"]: value}}) == base


def test_a_value_of_the_wrong_type_names_the_field_and_the_value() -> None:
    for c in sections():
        for f in c["fields"]:
            with pytest.raises(TypeError) as e:
                qg.Params(**{f["name"]: {"no": 1}})
            assert f"{c['key']}.{f['name']}" in str(e.value), str(e.value)
            assert "{'no': 1}" in str(e.value)
            assert "invalid type" not in str(e.value)  # no serde wording


@pytest.mark.parametrize(
    "changes, exc, words",
    [
        ({"mass": "heavy"}, TypeError, "body.mass must be a number, got str 'heavy'"),
        ({"mass": True}, TypeError, "body.mass must be a number, got bool True"),
        # A truthy string is not a bool (pythonize alone would read "no" as True).
        ({"enabled": "no"}, TypeError, "switching.enabled must be True or False, got str 'no'"),
        ({"ankle_torque": 1}, TypeError, "control.ankle_torque must be True or False"),
        ({"hip_offset": [0.6, 0.6, -0.6]}, qg.ParamError, "body.hip_offset must be 4 numbers"),
        ({"hip_offset": [0.6, "a", -0.6, -0.6]}, TypeError, "body.hip_offset[1] must be a number"),
        ({"speed_source": "fast"}, qg.ParamError, "one of 'measured', 'commanded', got str 'fast'"),
        ({"mas": 400}, TypeError, "did you mean mass?"),
        ({"body": {"mas": 400}}, qg.ParamError, "unknown field body.mas: did you mean mass?"),
        ({"body": 400}, TypeError, "body must be a dict of its fields, got int 400"),
        ({"gaits": [("walk", 0.75), ("trot", "half")]}, TypeError, "gaits[1].beta must be a number"),
        ({"gaits": [{"name": "walk"}]}, qg.ParamError, "gaits[0] needs a beta"),
        ({"gaits": [("a-very-long-gait-name", 0.5)]}, qg.ParamError, "at most 16 bytes"),
    ],
)
def test_messages(changes: Dict[str, Any], exc: type, words: str) -> None:
    with pytest.raises(exc) as e:
        qg.Params(**changes)
    assert words in str(e.value), str(e.value)


def test_from_dict_takes_the_toml_layout_and_says_where_a_field_belongs() -> None:
    with pytest.raises(qg.ParamError, match=r'unknown key "mass": did you mean body\.mass\?'):
        qg.Params.from_dict({"mass": 400})
    assert qg.Params.from_dict({"body": {"mass": 400}}) == qg.Params(mass=400)
    # Missing keys take their defaults, as in a TOML file.
    assert qg.Params.from_dict({}) == qg.Params()


def test_numpy_values_are_numbers_and_bools() -> None:
    p = qg.Params(
        mass=np.float32(400.0),
        inertia=np.int64(120),
        ankle_torque=np.bool_(False),
        hip_offset=np.array([0.5, 0.5, -0.5, -0.5]),
    )
    assert p.body.mass == 400.0 and type(p.body.mass) is float
    assert p.body.inertia == 120.0 and p.control.ankle_torque is False
    assert p.body.hip_offset == (0.5, 0.5, -0.5, -0.5)
    # A one-element array is not a number.
    with pytest.raises(TypeError, match="body.mass must be a number"):
        qg.Params(mass=np.array([400.0]))


def test_nan_reaches_the_validation_and_none_restores_an_optional_default() -> None:
    with pytest.raises(qg.ParamError, match="body.mass must be finite, got NaN"):
        qg.Params(mass=math.nan)
    assert qg.Params(friction=0.5).replace(friction=None) == qg.Params()
    assert qg.Params(friction=0.5).replace(body={"friction": None}).body.friction is None


def test_section_classes_take_their_doc_from_rust() -> None:
    assert qg.Body.__doc__ is not None
    assert qg.Body.__doc__.startswith("The trunk and the leg attachment points.")
    assert "Fields: mass, inertia, hip_offset, gravity, friction, foot_length." in qg.Body.__doc__


def test_the_stubs_are_those_the_schema_generates() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "gen_stubs.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr


def test_a_change_that_makes_a_kept_value_invalid_is_blamed() -> None:
    # Two gaits: beta0 = 0.375 (the default) no longer lies between the last two rungs.
    with pytest.raises(qg.ParamError) as e:
        qg.Params(gaits=[("walk", 0.75), ("trot", 0.5)])
    msg = str(e.value)
    assert msg.startswith("cpg.beta0 must be in (0.5, 0.75), got 0.375")
    assert "the change of gaits makes invalid; set cpg.beta0 as well" in msg
    assert e.value.field == "cpg.beta0" and e.value.value == 0.375
    # The field the user set is not blamed on another change.
    with pytest.raises(qg.ParamError) as e:
        qg.Params(mass=-3)
    assert str(e.value) == "body.mass must be > 0, got -3"
    # Both changed together: fine.
    assert qg.Params(gaits=[("walk", 0.75), ("trot", 0.5)], beta0=0.6).cpg.beta0 == 0.6


def test_toml_text_errors_name_the_line_validation_included(tmp_path: Path) -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.Params.from_toml_str("dt = 0.001\n[body]\nmass = -3\n")
    assert str(e.value) == "<string>:3: body.mass must be > 0, got -3"
    assert e.value.field == "body.mass" and e.value.value == -3.0
    f = tmp_path / "p.toml"
    f.write_text("[control]\nheight = 1.2\nk_y = 0\n")
    with pytest.raises(qg.ParamError) as e:
        qg.Params.from_toml(f)
    assert str(e.value) == f"{f}:3: control.k_y must be > 0, got 0"


def test_from_toml_reads_the_parameters_of_a_scenario_file(tmp_path: Path) -> None:
    f = tmp_path / "s.toml"
    f.write_text(
        'name = "s"\nduration = 1.0\npreset = "dog"\n[speed]\nprofile = "constant"\n'
        "value = 1.0\n[body]\nmass = 30.0\n"
    )
    # The preset with the file's keys on top, as `quadgait run` reads it.
    assert qg.Params.from_toml(f) == qg.Params.preset("dog", mass=30.0)
    f.write_text(
        'name = "s"\nduration = 1.0\n[speed]\nprofile = "constant"\nvalue = 1.0\n'
        "[body]\nmass = -3.0\n"
    )
    with pytest.raises(qg.ScenarioError) as e:
        qg.Params.from_toml(f)
    assert str(e.value).startswith(f"{f}:7:")
    assert "body.mass must be > 0, got -3" in str(e.value)


def test_a_misspelt_section_of_a_parameter_file_is_not_read_as_a_scenario() -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.Params.from_toml_str("[bdy]\nmass = 3.0\n")
    assert "bdy" in str(e.value) and "duration" not in str(e.value), str(e.value)
    assert str(e.value).startswith("<string>:1")


def test_closed_forms_broadcast_over_speed_and_duty_factor() -> None:
    m = qg.Model()
    v = np.array([1.0, 2.0, 4.0])
    beta = np.array([[0.75], [0.5], [0.25]])
    e = m.energy(v, beta)
    assert e.shape == (3, 3)
    for i in range(3):
        for j in range(3):
            assert e[i, j] == m.energy(float(v[j]), float(beta[i, 0]))
    # Eq (1) by hand: E = K1 rho v + K2 / (rho v), rho = beta / (1 - beta).
    rho = 0.5 / 0.5
    assert m.energy(2.0, 0.5) == pytest.approx(m.k1 * rho * 2.0 + m.k2 / (rho * 2.0), rel=1e-12)
    assert isinstance(m.energy(2.0, 0.5), float)
    theta = m.amplitude(v, 0.5)
    assert np.allclose(m.speed_from_amplitude(theta, 0.5), v, rtol=1e-12)
    with pytest.raises(qg.ParamError, match="v and beta do not broadcast together"):
        m.energy(np.ones(3), np.ones(2))
    with pytest.raises(TypeError, match="beta must be a number or an array"):
        m.energy(1.0, "walk")
