"""The pure-Python helpers: the paper's speed steps, the closed-form switch speeds, speed
steps as profiles."""

from __future__ import annotations

import math
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: the backport (tomli, in the test extra)
    import tomli as tomllib
from pathlib import Path

import pytest

import quadgait as qg
from quadgait import _core


def test_paper_speed_steps_are_figs_10_to_13() -> None:
    # docs/MODEL.md section 13 and the README: 1 -> 3 m/s (walk to trot, Fig. 10, at 2 s), 3 -> 9
    # (trot to gallop, Fig. 11, at 2 s), 9 -> 3 (gallop to trot, Fig. 12, at 1 s), 3 -> 1
    # (trot to walk, Fig. 13, at 2 s); each starts at its gait's v0 (1, 3, 9 m/s).
    # 8 s each.
    cases = qg.paper_speed_steps()
    assert [tuple(c) for c in cases] == [
        ("walk-trot", "walk", 1.0, 3.0, 2.0, "trot", 8.0),
        ("trot-gallop", "trot", 3.0, 9.0, 2.0, "gallop", 8.0),
        ("gallop-trot", "gallop", 9.0, 3.0, 1.0, "trot", 8.0),
        ("trot-walk", "trot", 3.0, 1.0, 2.0, "walk", 8.0),
    ]
    c = cases[2]
    assert (c.name, c.gait, c.before, c.after, c.at, c.to, c.duration) == (
        "gallop-trot", "gallop", 9.0, 3.0, 1.0, "trot", 8.0)
    assert qg.paper_speed_steps() == cases and qg.paper_speed_steps() is not cases


def test_the_speed_steps_are_the_repository_s_scenario_files(scenarios: Path) -> None:
    # Read here with the standard library's TOML parser, not the extension's.
    files = {"walk-trot": "walk-to-trot", "trot-gallop": "trot-to-gallop",
             "gallop-trot": "gallop-to-trot", "trot-walk": "trot-to-walk"}
    cases = qg.paper_speed_steps()
    assert [c.name for c in cases] == list(files)
    for c in cases:
        f = tomllib.loads((scenarios / f"{files[c.name]}.toml").read_text())
        assert f["speed"]["profile"] == "steps" and len(f["speed"]["steps"]) == 1
        step = f["speed"]["steps"][0]
        assert (c.gait, c.before, c.after, c.at, c.duration) == (
            f["initial"]["gait"], f["speed"]["initial"], step["speed"], step["time"],
            f["duration"])


def test_paper_experiments_are_the_seven_scenario_files_in_figure_order(scenarios: Path
                                                                       ) -> None:
    exps = _core.paper_experiments()
    assert [(e["name"], e["figure"], e["switches_to"]) for e in exps] == [
        ("steady-walk", 9, None), ("steady-trot", 9, None), ("steady-gallop", 9, None),
        ("walk-to-trot", 10, "trot"), ("trot-to-gallop", 11, "gallop"),
        ("gallop-to-trot", 12, "trot"), ("trot-to-walk", 13, "walk"),
    ]
    for e in exps:
        assert e["scenario"] == qg.load_scenario(scenarios / f"{e['name']}.toml")


def test_a_case_s_profile_is_its_speed_step() -> None:
    c = qg.paper_speed_steps()[1]
    p = c.profile()
    assert isinstance(p, qg.SpeedProfile)
    assert p == qg.speed_step(3.0, 9.0, 2.0) == qg.SpeedProfile.steps(3.0, [(2.0, 9.0)])
    assert (p.at(0.0), p.at(1.999), p.at(2.0), p.at(50.0)) == (3.0, 3.0, 9.0, 9.0)
    assert p.to_dict() == {"profile": "steps", "initial": 3.0,
                           "steps": [{"time": 2.0, "speed": 9.0}]}


def test_switch_speed_ratios_is_the_root_of_x_plus_1_over_x() -> None:
    # docs/MODEL.md section 8: x + 1/x = 2 ratio, the root above 1 and its inverse.
    for r in (1.0, 1.1547, 1.2, 1.3, 2.0, 7):
        up, down = qg.switch_speed_ratios(r)
        assert up + 1.0 / up == pytest.approx(2.0 * r, rel=1e-15)
        assert up >= 1.0 and down == pytest.approx(1.0 / up, rel=1e-15)
    assert qg.switch_speed_ratios() == qg.switch_speed_ratios(1.2)  # the default ratio
    assert qg.switch_speed_ratios(1.0) == (1.0, 1.0)  # no hysteresis at the bound
    assert qg.switch_speed_ratios(1.25) == (2.0, 0.5)  # 2 + 1/2 = 2.5, exactly


@pytest.mark.parametrize("bad", [0.999, 0.0, -1.2, math.nan, math.inf, -math.inf, "1.2", None,
                                 [1.2]])
def test_switch_speed_ratios_refuses_what_is_not_a_finite_ratio_of_at_least_1(bad) -> None:
    with pytest.raises(ValueError) as e:
        qg.switch_speed_ratios(bad)
    assert str(e.value) == f"ratio must be a finite number >= 1, got {bad!r}"
