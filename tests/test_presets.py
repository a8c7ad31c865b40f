"""Animal presets: Params.preset / Params.presets, a scenario dict's `preset` key, and
the presets' values against the dynamic-similarity rule of docs/MODEL.md section 10
(recomputed here from the sources' masses and leg lengths, not read from the code)."""

from __future__ import annotations

import math
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: the backport (tomli, in the test extra)
    import tomli as tomllib
from pathlib import Path

import pytest

import quadgait as qg

PRESETS_DIR = Path(__file__).resolve().parent.parent / "presets"

# Herr, Huang & McMahon (2002), Table 1; the horse is the defaults.
SOURCES = {"horse": (500.0, 1.2), "pony": (134.0, 0.75), "dog": (23.9, 0.50),
           "chipmunk": (0.115, 0.048)}


def rule(mass: float, height: float) -> dict:
    L, M = height / 1.2, mass / 500.0
    s = math.sqrt(L)
    return {
        "dt": 0.001 if s >= 0.5 else 0.001 * s,
        "body": {"mass": mass, "inertia": 130.0 * M * L**2,
                 "hip_offset": [0.6 * L, 0.6 * L, -0.6 * L, -0.6 * L]},
        "control": {"height": height, "b_x": 500.0 * M / s, "k_y": 5e4 * M / L,
                    "b_y": 7e3 * M / s, "k_psi": 1.3e4 * M * L, "b_psi": 1820.0 * M * L**1.5},
        "cpg": {"swing_time": 0.35 * s, "coupling_gain": 5.0 / s, "k_d": 3.0 / s,
                "swing_lag": 0.01 * s},
        "energy": {"viscosity": 60.0 * M * L**1.5, "basal": 1500.0 * M * s},
    }


def test_presets_lists_the_four_names():
    assert qg.Params.presets() == ["chipmunk", "dog", "horse", "pony"]
    assert sorted(p.stem for p in PRESETS_DIR.glob("*.toml")) == qg.Params.presets()


def test_the_horse_is_the_defaults_and_each_preset_is_its_file():
    assert qg.Params.preset("horse") == qg.Params()
    for name in qg.Params.presets():
        text = (PRESETS_DIR / f"{name}.toml").read_text()
        assert qg.Params.preset(name) == qg.Params.from_toml_str(text), name


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_each_preset_follows_the_rule(name):
    d = qg.Params.preset(name).to_dict()
    want = rule(*SOURCES[name])
    assert d["dt"] == pytest.approx(want.pop("dt"), rel=1e-12)
    for section, fields in want.items():
        for key, value in fields.items():
            assert d[section][key] == pytest.approx(value, rel=1e-12), f"{name} {section}.{key}"
    # Dimensionless values are the defaults'.
    base = qg.Params().to_dict()
    for section, key in [("cpg", "beta0"), ("cpg", "d_kick"), ("cpg", "swing_length_ratio"),
                         ("switching", "ratio"), ("control", "pitch")]:
        assert d[section][key] == base[section][key]
    assert d["gaits"] == base["gaits"]


def test_preset_takes_changes_on_top():
    p = qg.Params.preset("dog", mass=30.0, ratio=1.3, cpg={"k_d": 2.0})
    dog = qg.Params.preset("dog")
    assert (p.body.mass, p.switching.ratio, p.cpg.k_d) == (30.0, 1.3, 2.0)
    assert p.control == dog.control
    assert p.cpg.swing_time == dog.cpg.swing_time
    assert p == dog.replace(mass=30.0, ratio=1.3, cpg={"k_d": 2.0})


def test_same_froude_numbers_in_closed_form():
    horse = qg.Params().model
    gh = math.sqrt(9.81 * 1.2)
    for name in SOURCES:
        p = qg.Params.preset(name)
        m = p.model
        scale = math.sqrt(p.body.gravity * p.control.height)
        for (a, b), (c, d) in zip(m.predicted_switch_speeds, horse.predicted_switch_speeds):
            for x, y in [(a, c), (b, d)]:
                if x is None:
                    assert y is None
                else:
                    assert x / scale == pytest.approx(y / gh, rel=1e-12), name


def test_unknown_preset_is_a_param_error_naming_the_known_ones():
    with pytest.raises(qg.ParamError) as e:
        qg.Params.preset("cat")
    assert str(e.value) == 'unknown preset "cat"; known: chipmunk, dog, horse, pony'
    assert e.value.field == "preset"
    assert isinstance(e.value, ValueError)
    with pytest.raises(qg.ParamError) as e:
        qg.Params.preset("dog", mass=-1.0)
    assert e.value.field == "body.mass"


def test_a_scenario_dict_names_a_preset():
    k = math.sqrt(0.5 / 1.2)
    result = qg.run_scenario({
        "name": "dog-trot", "preset": "dog", "duration": 3.0,
        "initial": {"gait": "trot"},
        "speed": {"profile": "constant", "value": 3.0 * k},
    })
    sc = result.summary["scenario"]
    assert sc["preset"] == "dog"
    assert sc["body"]["mass"] == 23.9
    assert result.summary["falls"] == 0
    with pytest.raises(qg.ScenarioError) as e:
        qg.run_scenario({"name": "x", "preset": "cat", "duration": 1.0,
                         "speed": {"profile": "constant", "value": 1.0}})
    assert e.value.field == "preset"
    assert "known: chipmunk, dog, horse, pony" in str(e.value)


def test_a_sweep_over_presets_from_python_equals_the_file_and_names_each_point() -> None:
    text = """\
name = "animals-small"
[base.switching]
ratio = 1.3
[grid]
"preset" = ["horse", "dog"]
[transition_map]
v_min = 0.3
v_max = 4.0
ramp_time = 10.0
hold = 1.0
"""
    r = qg.sweep(text, jobs=1, progress=False)
    tm = r.transition_map
    assert list(tm["preset"]) == ["horse", "horse", "dog", "dog"]
    assert r.sweep.point_params(1).body.mass == qg.Params.preset("dog").body.mass
    assert r.sweep.point_params(1).switching.ratio == 1.3
    # The dog's predicted walk -> trot speed is the horse's times sqrt(0.5 / 1.2).
    ratio = tm["predicted_up"][2] / tm["predicted_up"][0]
    assert abs(ratio - (0.5 / 1.2) ** 0.5) < 1e-12
    with pytest.raises(qg.ParamError, match="unknown preset"):
        qg.sweep(text.replace('"dog"]', '"cat"]'), jobs=1, progress=False)
