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


def test_the_trace_carries_the_binding_limits_and_the_shortfall_of_each_step() -> None:
    # A trot stepped from 3 to 4.5 m/s on 0.15 m feet, every step recorded: the feet reach
    # their ends and the wrench falls short (the test above).
    p = qg.Params(**REAL_FEET)
    c, b = p.control, p.body
    res = qg.Simulator(p, gait="trot", speed=3.0).run(4.0, speed=qg.speed_step(3.0, 4.5, 1.0))
    bits = res.constraints
    assert bits.dtype == np.int64 and bits.shape == (len(res), 4)
    assert not bits[0].any() and np.isnan(res.shortfall_x[0])
    # Each bit names a limit the step's force sits on: the foot's ends, the cone's sides.
    fx, fy, ta = res.force_x, res.force_y, res.tau_ankle
    half, mu = 0.075, 0.8 * (1 - 1e-6)
    # (A leg at the least vertical force, here 0, sits on every limit at once: the solver
    # names an independent set of them, the cone's two sides and a foot's end.)
    scale = 1e-9 * b.mass * b.gravity
    for bit, gap in [(1, fy - c.min_vertical_force), (8, ta - half * fy),
                     (16, ta + half * fy), (2, fx - mu * fy), (4, fx + mu * fy)]:
        on = (bits & bit) != 0
        assert on.sum() > 20 or bit == 1, bit
        assert not on.any() or np.abs(gap[on]).max() <= scale, bit
    # Only legs on the ground at a step's start have limits; no other bits.
    assert not (bits & ~31).any() and not bits[1:][~res.contact[:-1]].any()
    # The shortfall columns are the PD wrench of the state the step started from, plus
    # gravity compensation, less the ground forces the step applied.
    prev = slice(0, -1)
    want_x = c.b_x * (res.speed_command[1:] - res.xdot[prev]) - fx[1:].sum(axis=1)
    want_y = (-c.b_y * res.ydot[prev] + c.k_y * (c.height - res.y[prev])
              + b.mass * b.gravity - fy[1:].sum(axis=1))
    assert np.abs(res.shortfall_x[1:] - want_x).max() <= scale
    assert np.abs(res.shortfall_y[1:] - want_y).max() <= scale
    # The summary's peak is the largest of them over body weight (moment over the largest
    # hip offset), on steps that began with a foot down.
    lever = np.abs(b.hip_offset).max()
    norm = np.sqrt(res.shortfall_x**2 + res.shortfall_y**2 + (res.shortfall_psi / lever)**2)
    standing = res.contact[prev].any(axis=1)
    peak = norm[1:][standing].max() / (b.mass * b.gravity)
    assert peak > 0.05
    assert res.summary["peak_shortfall"] == pytest.approx(peak, rel=1e-12)
    # The paper's law binds nothing and falls short by rounding only.
    paper = qg.Simulator(gait="trot", speed=3.0).run(1.0)
    assert not paper.constraints.any()
    assert np.nanmax(np.abs(paper.shortfall_y)) < 1e-9
