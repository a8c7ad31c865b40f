"""control.distribution = "contact_qp" from Python: the shortfall of a step rebuilt from
the trunk controller's PD law and the ground forces, the limits held in a run's trace, and
the summary's peak shortfall (docs/MODEL.md section 6)."""

from __future__ import annotations

import numpy as np
import pytest

import quadgait as qg

REAL_FEET = dict(distribution="contact_qp", friction=0.8, foot_length=0.15)


@pytest.mark.parametrize("kw", [{}, REAL_FEET], ids=["min_norm", "contact_qp"])
def test_the_shortfall_is_the_pd_wrench_less_what_the_feet_push(kw: dict) -> None:
    p = qg.Params(**kw)
    c, b = p.control, p.body
    sim = qg.Simulator(p, gait="trot", speed=3.0)
    for k in range(600):
        v = 3.0 + (0.5 if k > 200 else 0.0)
        (x, y, psi), (xd, yd, psid) = sim.state.position, sim.state.velocity
        r = sim.step(v)
        fx = c.b_x * (v - xd)
        fy = -c.b_y * yd + c.k_y * (c.height - y) + b.mass * b.gravity
        assert r.shortfall[0] == pytest.approx(fx - r.force[:, 0].sum(), abs=1e-9 * fy)
        assert r.shortfall[1] == pytest.approx(fy - r.force[:, 1].sum(), abs=1e-9 * fy)
        assert r.command.shortfall.tobytes() == r.shortfall.tobytes()


def test_a_run_on_real_feet_keeps_its_limits_and_says_what_it_could_not_do() -> None:
    # The steady trot: every limit held, the foot's end reached, nothing short.
    res = qg.Simulator(qg.Params(**REAL_FEET), gait="trot", speed=3.0).run(4.0)
    on = res.active & (res.force_y > 0)
    cop = np.abs(res.tau_ankle[on]) / res.force_y[on]
    assert cop.max() <= 0.075 * (1 + 1e-9) and cop.max() > 0.07
    assert res.friction[on].max() <= 0.8
    assert not res.fell and res.summary["peak_shortfall"] < 1e-6
    # A step to 4.5 m/s asks for pitching moments a 0.15 m foot cannot take: the run goes
    # on and the summary says by how much; the paper's law takes them (its centre of
    # pressure far off the foot).
    step = qg.speed_step(3.0, 4.5, 1.0)
    res = qg.Simulator(qg.Params(**REAL_FEET), gait="trot", speed=3.0).run(6.0, speed=step)
    on = res.active & (res.force_y > 0)
    assert not res.fell and res.friction[on].max() <= 0.8
    assert res.summary["peak_shortfall"] > 0.05
    paper = qg.Simulator(gait="trot", speed=3.0).run(6.0, speed=step)
    assert paper.summary["peak_shortfall"] < 1e-12
    on = paper.active & (paper.force_y > 0)
    assert (np.abs(paper.tau_ankle[on]) / paper.force_y[on]).max() > 0.3


def test_the_gallop_on_hooves_falls_short_and_says_by_how_much() -> None:
    sim = qg.Simulator(qg.Params(**REAL_FEET), gait="gallop", speed=9.0)
    res = sim.run(10.0)
    assert res.fell
    # More than a body weight the feet could not deliver, at some step with a foot down.
    assert res.summary["peak_shortfall"] > 1.0
    # Which limits bound: friction and the foot's ends in the gallop's steps.
    sim = qg.Simulator(qg.Params(**REAL_FEET), gait="gallop", speed=9.0)
    seen = 0
    for _ in range(1500):
        r = sim.step(9.0)
        seen |= int(np.bitwise_or.reduce(r.constraints))
        if r.halted:
            break
    assert seen & (2 | 4) and seen & (8 | 16) and not seen & ~31


def test_bad_contact_parameters_name_the_field() -> None:
    for kw, field in [({"foot_length": -0.1}, "body.foot_length"),
                      ({"foot_length": 0.0}, "body.foot_length"),
                      ({"min_vertical_force": -1.0}, "control.min_vertical_force"),
                      ({"distribution": "pinv"}, "control.distribution")]:
        with pytest.raises(qg.ParamError) as e:
            qg.Params(**kw)
        assert e.value.field == field, kw
