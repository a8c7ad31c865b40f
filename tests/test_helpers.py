"""The pure-Python helpers: the paper's speed steps, the closed-form switch speeds, speed
steps as profiles."""

from __future__ import annotations

import math

import pytest

import quadgait as qg


def test_paper_speed_steps_are_figs_10_to_13() -> None:
    # SPEC section 12 and the README: 1 -> 3 m/s (walk to trot, Fig. 10, at 2 s), 3 -> 9
    # (trot to gallop, Fig. 11, at 2 s), 9 -> 3 (gallop to trot, Fig. 12, at 1 s), 3 -> 1
    # (trot to walk, Fig. 13, at 2 s); each starts at its gait's v0 (1, 3, 9 m/s).
    cases = qg.paper_speed_steps()
    assert [tuple(c) for c in cases] == [
        ("walk-trot", "walk", 1.0, 3.0, 2.0, "trot"),
        ("trot-gallop", "trot", 3.0, 9.0, 2.0, "gallop"),
        ("gallop-trot", "gallop", 9.0, 3.0, 1.0, "trot"),
        ("trot-walk", "trot", 3.0, 1.0, 2.0, "walk"),
    ]
    c = cases[2]
    assert (c.name, c.gait, c.before, c.after, c.at, c.to) == ("gallop-trot", "gallop", 9.0,
                                                               3.0, 1.0, "trot")
    assert qg.paper_speed_steps() == cases and qg.paper_speed_steps() is not cases


def test_a_case_s_profile_is_its_speed_step() -> None:
    c = qg.paper_speed_steps()[1]
    p = c.profile()
    assert isinstance(p, qg.SpeedProfile)
    assert p == qg.speed_step(3.0, 9.0, 2.0) == qg.SpeedProfile.steps(3.0, [(2.0, 9.0)])
    assert (p.at(0.0), p.at(1.999), p.at(2.0), p.at(50.0)) == (3.0, 3.0, 9.0, 9.0)
    assert p.to_dict() == {"profile": "steps", "initial": 3.0,
                           "steps": [{"time": 2.0, "speed": 9.0}]}


def test_switch_speed_ratios_is_the_root_of_x_plus_1_over_x() -> None:
    # SPEC section 8: x + 1/x = 2 ratio, the root above 1 and its inverse.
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
