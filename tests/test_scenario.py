"""run_scenario: the CLI's schema and code, the same numbers bit for bit."""

from __future__ import annotations

import csv
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import quadgait as qg


def read_trace_csv(path: Path) -> dict[str, np.ndarray]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert body, f"{path}: no data rows"
    assert all(len(r) == len(header) for r in body), f"{path}: a row of the wrong length"
    # float() of Rust's shortest round-trip form recovers the exact bits.
    cols = list(zip(*[[float(x) for x in r] for r in body]))
    return {name: np.array(c, dtype=np.float64) for name, c in zip(header, cols)}


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.view(np.uint64).tobytes() == b.view(np.uint64).tobytes()


def raw(res: qg.RunResult, col: str) -> np.ndarray:
    """Trace column ``col`` as the recorder stored it (float64; ``res[col]`` is typed)."""
    return np.ascontiguousarray(res.trace[:, res.columns.index(col)])


@pytest.mark.parametrize("name", ["walk-to-trot", "trot-to-walk", "steady-gallop"])
def test_same_arrays_bit_for_bit_as_the_cli_trace(name: str, cli: Path, scenarios: Path, tmp_path: Path) -> None:
    f = scenarios / f"{name}.toml"
    assert f.is_file(), f"{f} is not in the repository"
    out = tmp_path / name
    subprocess.run([str(cli), "run", str(f), "-o", str(out)], check=True, capture_output=True)
    cli_trace = read_trace_csv(out / "trace.csv")
    res = qg.run_scenario(f)
    assert res.columns == list(cli_trace)
    for col in res.columns:
        assert same_bits(raw(res, col), cli_trace[col]), col
    # The first row is the start, at t = 0, with no step's values (NaN).
    assert cli_trace["time"][0] == 0.0 and np.isnan(cli_trace["speed_command"][0])
    summary = json.loads((out / "summary.json").read_text())
    assert [s["time"] for s in summary["switches"]] == [e.time for e in res.switches]
    assert [s["speed"] for s in summary["switches"]] == [e.speed for e in res.switches]
    assert summary["final_gait"] == res.summary["final_gait"]
    assert summary["steps"] == res.summary["steps"]


def test_output_dir_writes_the_cli_files(scenarios: Path, tmp_path: Path) -> None:
    f = scenarios / "walk-to-trot.toml"
    res = qg.run_scenario(f, output_dir=tmp_path / "o")
    for name in ("trace.csv", "events.csv", "summary.json", "scenario.toml"):
        assert (tmp_path / "o" / name).is_file(), name
    back = read_trace_csv(tmp_path / "o" / "trace.csv")
    for col in res.columns:
        assert same_bits(raw(res, col), back[col]), col
    # The written scenario.toml repeats the run.
    again = qg.run_scenario(tmp_path / "o" / "scenario.toml")
    assert again.trace.tobytes() == res.trace.tobytes()


def test_a_dict_runs_like_the_file_and_json(scenarios: Path, tmp_path: Path) -> None:
    d = {
        "name": "walk-to-trot",
        "duration": 8.0,
        "initial": {"gait": "walk"},
        "speed": {"profile": "steps", "initial": 1.0, "steps": [{"time": 2.0, "speed": 3.0}]},
    }
    a = qg.run_scenario(d)
    b = qg.run_scenario(scenarios / "walk-to-trot.toml")
    assert a.trace.tobytes() == b.trace.tobytes()
    j = tmp_path / "s.json"
    j.write_text(json.dumps(d))
    assert qg.run_scenario(j).trace.tobytes() == a.trace.tobytes()
    assert qg.load_scenario(d)["output"]["every"] == 10
    assert [e.to_name for e in a.switches] == ["trot"]


def test_simulator_run_equals_run_scenario_bit_for_bit() -> None:
    # Two independent recorders (the scenario crate's and the binding's) of the same
    # steps must agree on every value of every row.
    prof = qg.speed_step(3.0, 9.0, 2.0)
    scen = {
        "name": "t",
        "duration": 6.0,
        "initial": {"gait": "trot", "speed": 3.0},
        "speed": prof.to_dict(),
        "output": {"every": 1},
    }
    a = qg.run_scenario(scen)
    b = qg.Simulator(gait="trot", speed=3.0).run(6.0, speed=prof)
    assert a.columns == b.columns
    for col in a.columns:
        assert same_bits(raw(a, col), raw(b, col)), col
        assert a[col].dtype == b[col].dtype and np.array_equal(a[col], b[col], equal_nan=True)
    assert [(e.time, e.kind) for e in a.events] == [(e.time, e.kind) for e in b.events]
    # The per-leg groups, views of one row-major matrix in both.
    for name in ("phase", "theta", "length", "contact", "active", "tau_hip", "tau_knee",
                 "tau_ankle", "force_x", "force_y", "friction", "hip_target"):
        ga, gb = getattr(a, name), getattr(b, name)
        assert ga.shape == gb.shape == (len(a), 4) and ga.dtype == gb.dtype, name
        assert same_bits(np.asarray(ga, dtype=np.float64), np.asarray(gb, dtype=np.float64)), name
        assert not ga.flags.writeable and not gb.flags.writeable, name
    assert same_bits(a.trace, b.trace) and a.trace.shape == (len(a), len(qg.TRACE_COLUMNS))
    assert a.to_dict().keys() == b.to_dict().keys() and list(a) == list(b) == a.columns
    sa, sb = a.summary, b.summary
    for key in ("steps", "duration", "mean_speed", "mean_speed_last_quarter", "distance",
                "start_time", "initial_gait", "final_gait", "switches", "energy",
                "predicted_switch_speeds", "gaits", "falls"):
        assert sa[key] == sb[key], key
    # One summary type: the simulator's adds the parameters, the scenario's holds them
    # (once) in its scenario.
    assert set(sa) - set(sb) == {"name", "scenario"} and set(sb) - set(sa) == {"params"}
    assert a.params == b.params
    # The speed rises from 3 m/s towards the 9 m/s command all run long without passing
    # it (a first-order lag while a foot is down, constant in flight), so the mean over the
    # last quarter is a number between the whole run's mean and the command.
    assert sa["mean_speed"] < sa["mean_speed_last_quarter"] < 9.0


def test_default_scenario_is_the_embedded_ramp() -> None:
    d = qg.default_scenario()
    assert d["name"] == "default-ramp" and d["duration"] == 74.0
    assert d["speed"]["profile"] == "ramps"


def test_scenario_errors_name_the_key(tmp_path: Path) -> None:
    bad = {"name": "x", "duration": 1.0, "body": {"mass": -3.0},
           "speed": {"profile": "constant", "value": 1.0}}
    with pytest.raises(qg.ScenarioError, match=r"body\.mass must be > 0, got -3") as e:
        qg.run_scenario(bad)
    assert e.value.field == "body.mass"
    assert isinstance(e.value, qg.ParamError) and isinstance(e.value, ValueError)
    nan = dict(bad, body={"mass": math.nan})
    with pytest.raises(qg.ScenarioError, match="finite"):
        qg.run_scenario(nan)
    with pytest.raises(qg.ScenarioError, match="speed"):
        qg.run_scenario({"name": "x", "duration": 1.0, "speed": {"profile": "constant"}})
    with pytest.raises(qg.ScenarioError, match="unknown field"):
        qg.run_scenario(dict(bad, body={}, colour="red"))
    with pytest.raises(TypeError, match="duration"):
        qg.run_scenario(dict(bad, body={}, duration="long"))
    f = tmp_path / "bad.toml"
    f.write_text('name = "x"\nduration = 1.0\n[body]\nmass = -3\n[speed]\nprofile = "constant"\nvalue = 1.0\n')
    with pytest.raises(qg.ScenarioError) as e:
        qg.run_scenario(f)
    assert "bad.toml:4" in str(e.value) and "body.mass" in str(e.value)
    with pytest.raises(FileNotFoundError):
        qg.run_scenario(tmp_path / "missing.toml")
    with pytest.raises(TypeError):
        qg.run_scenario(42)


def free_fall_scenario(**extra) -> dict:
    # An unsupported trunk: a bound (gallop, flights with no foot down) under a gravity of
    # 1000 m/s^2. Until the first flight the controller compensates gravity exactly, so the
    # run is the normal steady bound; in the flight nothing holds the trunk, which falls
    # from Y_d, at rest, by semi-implicit Euler (docs/MODEL.md section 9): k steps into the flight
    # it is at Y_d - g dt^2 k (k + 1) / 2, so it reaches the ground on the first k with
    # k (k + 1) >= 2 Y_d / (g dt^2) = 2400, k = 49, long before the flight (a quarter of
    # the 0.467 s cycle) ends.
    return {"name": "free-fall", "duration": 1.0, "body": {"gravity": 1000.0},
            "switching": {"enabled": False}, "initial": {"gait": "gallop"},
            "speed": {"profile": "constant", "value": 9.0}, "output": {"every": 1}, **extra}


def test_a_scenario_that_falls_is_reported_and_strict_raises() -> None:
    res = qg.run_scenario(free_fall_scenario())
    g, dt, yd = 1000.0, 0.001, 1.2
    flight = int(np.flatnonzero(res.contact.sum(axis=1) == 0)[0])  # first row with no foot down
    k = np.arange(1, 50)
    expected = yd - g * dt * dt * k * (k + 1) / 2
    assert expected[-1] <= 0.0 < expected[-2]
    assert res.fell and res.halted == "fall: the trunk reached the ground"
    # Rows: the start, then every step (so row k is after step k).
    assert len(res) == res.summary["steps"] + 1 == flight + 50, (flight, len(res))
    # Measured: equal to 6.7e-16 m (rounding); the tolerance is 3x that, rounded up.
    np.testing.assert_allclose(res.y[flight + 1:], expected, rtol=0, atol=2e-15)
    assert not res.contact[flight:].any(), "no foot touched down on the way"
    assert res.summary["falls"] == 1 and res.events[-1].kind == "halt"
    assert res.events[-1].time == pytest.approx(res.time[-1], rel=1e-12)
    assert res.time[-1] == pytest.approx(res.summary["steps"] * dt, rel=1e-12)
    with pytest.raises(qg.SimulationError) as e:
        qg.run_scenario(free_fall_scenario(), strict=True)
    assert e.value.reason == res.halted and e.value.time == pytest.approx(res.time[-1])
    assert e.value.result.trace.tobytes() == res.trace.tobytes()
    # The same scenario at normal gravity does not fall.
    normal = free_fall_scenario()
    normal["body"] = {}
    assert qg.run_scenario(normal, strict=True).halted is None


def test_any_mapping_is_a_scenario() -> None:
    import types

    d = free_fall_scenario(duration=0.1)
    proxy = types.MappingProxyType(d)
    assert qg.run_scenario(proxy).trace.tobytes() == qg.run_scenario(d).trace.tobytes()


def test_output_dir_of_other_files_is_refused_and_left_alone(scenarios: Path, tmp_path: Path) -> None:
    f = scenarios / "steady-walk.toml"
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notebook.ipynb").write_text("{}")
    with pytest.raises(OSError, match="not a quadgait run"):
        qg.run_scenario(f, output_dir=mine)
    assert (mine / "notebook.ipynb").read_text() == "{}"
    assert sorted(p.name for p in mine.iterdir()) == ["notebook.ipynb"]
