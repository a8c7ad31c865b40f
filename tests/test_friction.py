"""body.friction and the validity marks, from Python: the parameter (None = unlimited), the
slip halt of a run, the summary's peak friction, and the sweep tables' and plots' marks of
rows outside the model's validity."""

from __future__ import annotations

import math

import numpy as np
import pytest

import quadgait as qg

# A walk at 7 m/s stands but needs a friction ratio above 100; a trot at 3 m/s about 0.014.
VALIDITY = """\
name = "validity"

[transition_map]
v_min = 0.5
v_max = 4.0
ramp_time = 8.0
hold = 1.0

[cost_table]
speeds = [3.0, 7.0]
duration = 3.0
measure = 1.5
gaits = ["walk", "trot"]
"""


def test_friction_is_unlimited_by_default_and_settable_and_resettable() -> None:
    p = qg.Params()
    assert p.body.friction is None
    assert "friction" not in p.to_dict()["body"] and "friction" not in p.to_toml()
    q = p.replace(friction=0.6)
    assert q.body.friction == 0.6 and q.to_dict()["body"]["friction"] == 0.6
    assert qg.Params.from_toml_str(q.to_toml()) == q
    # None restores the default, as a field and inside a section dict; a section object
    # replaces the whole section, its absent friction included.
    assert q.replace(friction=None) == p
    assert q.replace(body={"friction": None}) == p
    assert q.replace(body=p.body) == p
    assert q.replace(body={"mass": 400.0}).body.friction == 0.6
    assert "friction=0.6" in repr(q.body)


@pytest.mark.parametrize("bad", [0.0, -0.5, math.nan, math.inf])
def test_a_bad_friction_coefficient_names_the_field(bad: float) -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.Params(friction=bad)
    assert e.value.field == "body.friction"
    assert "body.friction" in str(e.value)
    with pytest.raises(ValueError):
        qg.Params(friction=bad)


def test_a_run_above_its_friction_stops_with_a_slip_naming_the_leg() -> None:
    free = qg.Simulator(qg.Params(enabled=False), gait="walk", speed=1.0).run(3.0)
    peak = free.summary["peak_friction"]
    # Independent of the summary: the largest friction cell of the trace (after the first
    # row, the start, which has no step and so NaN).
    assert np.isnan(free.friction[0]).all()
    assert peak == float(np.max(free.friction[1:])) and peak > 0.05
    assert not free.fell and free.halted is None

    sim = qg.Simulator(qg.Params(enabled=False, friction=0.5 * peak), gait="walk", speed=1.0)
    res = sim.run(3.0)
    assert res.halted is not None and res.halted.startswith("slip: leg ")
    assert not res.fell and res.summary["falls"] == 0
    code = res.summary["halted"]["code"]["slip"]
    assert code["ratio"] > 0.5 * peak and res.summary["peak_friction"] == code["ratio"]
    halt = res.events[-1]
    assert halt.kind == "halt" and halt.leg == code["leg"]
    assert halt.leg_name == ["LF", "RF", "LH", "RH"][code["leg"]]
    assert halt.leg_name in res.halted
    # Up to the slip, the run is the unlimited one; then the simulator refuses steps.
    n = len(res)
    np.testing.assert_array_equal(res.x, free.x[:n])
    with pytest.raises(qg.SimulationError):
        sim.step()
    with pytest.raises(qg.SimulationError, match="slip"):
        qg.Simulator(qg.Params(enabled=False, friction=0.5 * peak), gait="walk",
                     speed=1.0).run(3.0, strict=True)


def test_sweep_tables_mark_rows_outside_the_models_validity() -> None:
    r = qg.sweep(VALIDITY, jobs=1, progress=False)
    assert r.sweep.friction_threshold == 1.0
    ct = r.cost_table
    rows = {(g, v): k for k, (g, v) in enumerate(zip(ct["gait"], ct["speed_command"]))}
    walk7, trot3 = rows[("walk", 7.0)], rows[("trot", 3.0)]
    assert ct["friction_needed"][walk7] > 100 and not ct["fell"][walk7]
    assert not ct["valid"][walk7] and not ct["slipped"][walk7]
    assert ct["valid"][trot3] and ct["friction_needed"][trot3] < 0.1
    tm = r.transition_map
    assert tm["valid"].all() and (tm["peak_friction"] > 0).all()
    assert r.cost_csv().splitlines()[0].endswith(",fell,slipped,valid")

    slippery = VALIDITY.replace("[transition_map]", "[base.body]\nfriction = 0.5\n\n"
                                "[transition_map]")
    ct = qg.sweep(slippery, jobs=1, progress=False).cost_table
    assert ct["slipped"][walk7] and not ct["fell"][walk7] and not ct["valid"][walk7]
    assert ct["friction_needed"][walk7] > 0.5 and math.isnan(ct["measured_per_m"][walk7])

    strict = qg.sweep("friction_threshold = 0.001\n" + VALIDITY, jobs=1, progress=False)
    assert strict.sweep.friction_threshold == 0.001
    assert not strict.cost_table["valid"].any() and not strict.transition_map["valid"].any()


def test_the_plots_draw_invalid_rows_hollow_and_invalid_points_grey() -> None:
    pytest.importorskip("matplotlib")
    from matplotlib.colors import to_hex

    from quadgait import plot

    r = qg.sweep(VALIDITY, jobs=1, progress=False)
    ax = plot.energy_speed(r)
    hollow = [ln for ln in ax.lines if ln.get_label().startswith("walk invalid")]
    assert len(hollow) == 1 and hollow[0].get_markerfacecolor() == "none"
    assert 7.0 == pytest.approx(hollow[0].get_xdata()[0])
    walk = next(ln for ln in ax.lines if ln.get_label() == "walk measured")
    assert list(walk.get_xdata()) == pytest.approx([3.0])

    strict = qg.sweep("friction_threshold = 0.001\n" + VALIDITY, jobs=1, progress=False)
    ax = plot.gait_map(strict)
    up = next(ln for ln in ax.lines if ln.get_linestyle() == "-")
    assert to_hex(up.get_color()) == qg._core.INVALID_COLOR
    assert "(invalid: friction " in up.get_label()
