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
    # float() of Rust's shortest round-trip form recovers the exact bits.
    cols = list(zip(*[[float(x) for x in r] for r in body])) if body else [[] for _ in header]
    return {name: np.array(c, dtype=np.float64) for name, c in zip(header, cols)}


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.view(np.uint64).tobytes() == b.view(np.uint64).tobytes()


@pytest.mark.parametrize("name", ["walk-to-trot", "trot-to-walk", "steady-gallop"])
def test_same_arrays_bit_for_bit_as_the_cli_trace(name: str, cli: Path, scenarios: Path, tmp_path: Path) -> None:
    f = scenarios / f"{name}.toml"
    if not f.is_file():
        pytest.skip(f"{f} not in the repository")
    out = tmp_path / name
    subprocess.run([str(cli), "run", str(f), "-o", str(out)], check=True, capture_output=True)
    cli_trace = read_trace_csv(out / "trace.csv")
    res = qg.run_scenario(f)
    assert res.columns == list(cli_trace)
    for col in res.columns:
        assert same_bits(np.asarray(res[col]), cli_trace[col]), col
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
        assert same_bits(np.asarray(res[col]), back[col]), col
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
        assert same_bits(np.asarray(a[col]), np.asarray(b[col])), col
    assert [(e.time, e.kind) for e in a.events] == [(e.time, e.kind) for e in b.events]
    sa, sb = a.summary, b.summary
    for key in ("steps", "duration", "mean_speed", "distance", "final_gait", "switches",
                "energy", "predicted_switch_speeds", "gaits", "params", "falls"):
        assert sa[key] == sb[key], key
    ms = sa["mean_speed_last_quarter"], sb["mean_speed_last_quarter"]
    assert ms[0] == ms[1] or (ms[0] is None and ms[1] is None)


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
