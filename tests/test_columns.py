"""The trace's one column table (quadgait_scenario::COLUMNS): the trace.csv header, the
RunResult attributes and to_pandas() all follow it, its units are the quantities' own,
and every front end's first row is the state its run starts from."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

import quadgait as qg

LEGS = ("LF", "RF", "LH", "RH")


def generator(repo: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location("gen_columns", repo / "scripts" / "gen_columns.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_committed_generated_blocks_are_what_the_table_makes(repo: Path) -> None:
    # RunResult's attributes (python/quadgait/_run.py) and docs/COLUMNS.md are written by
    # scripts/gen_columns.py from the table the installed extension exports: a change of
    # the table without rerunning the generator fails here.
    gen = generator(repo)
    for path, (now, want) in gen.generated().items():
        assert now == want, f"{path} is stale: run python scripts/gen_columns.py"
    # The script's own check says the same, as a command.
    done = subprocess.run([sys.executable, str(repo / "scripts" / "gen_columns.py"), "--check"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    # The installed package is the repository's (the wheel under test has the block too).
    installed = Path(qg.__file__).with_name("_run.py").read_text(encoding="utf-8")
    assert installed == (repo / "python" / "quadgait" / "_run.py").read_text(encoding="utf-8")


def test_the_table_expands_to_the_trace_columns_and_names_every_attribute() -> None:
    expanded = []
    for c in qg.COLUMNS:
        expanded += [f"{c.name}_{leg}" for leg in LEGS] if c.per_leg else [c.name]
        assert c.trace_names() == expanded[-(4 if c.per_leg else 1):]
        assert c.kind in ("float", "bool", "int")
        # One attribute per entry, its docstring from the table (unit included).
        prop = getattr(qg.RunResult, c.name)
        assert isinstance(prop, property), c.name
        assert prop.__doc__ is not None, c.name
        doc = " ".join(prop.__doc__.split())
        assert doc.startswith(c.description + ". Unit: "), c.name
        unit = {"1": "1 (dimensionless)", "": "none"}.get(c.unit, c.unit)
        assert f". Unit: {unit}. " in doc, (c.name, doc)
    assert expanded == qg.TRACE_COLUMNS and len(expanded) == len(set(expanded)) == 73
    names = [c.name for c in qg.COLUMNS]
    assert names == [
        "time", "x", "y", "psi", "xdot", "ydot", "psidot", "speed_command", "gait", "beta",
        "d1", "d2", "phase", "theta", "length", "contact", "active", "tau_hip", "tau_knee",
        "tau_ankle", "force_x", "force_y", "friction", "hip_target", "constraints",
        "energy_model", "amplitude", "shortfall_x", "shortfall_y", "shortfall_psi",
        "muscle_hip_per_m", "muscle_theta_per_m", "basal_per_m", "cot",
    ]
    assert [c.name for c in qg.COLUMNS if c.of_step] == [
        "speed_command", "active", "tau_hip", "tau_knee", "tau_ankle", "force_x", "force_y",
        "friction", "hip_target", "constraints", "energy_model", "amplitude", "shortfall_x",
        "shortfall_y", "shortfall_psi",
    ]


@pytest.fixture(scope="module")
def trot() -> qg.RunResult:
    """2 s of steady trot at v0 = 3 m/s, every step."""
    return qg.Simulator(gait="trot", speed=3.0).run(2.0)


def test_attributes_have_the_tables_shapes_and_dtypes(trot: qg.RunResult) -> None:
    n = len(trot)
    assert n == 2001
    for c in qg.COLUMNS:
        a = getattr(trot, c.name)
        assert a.shape == ((n, 4) if c.per_leg else (n,)), c.name
        assert a.dtype == {"float": np.float64, "bool": np.bool_, "int": np.int64}[c.kind], c.name
        assert not a.flags.writeable, c.name
        # The raw trace holds what the kind promises: flags 0 or 1, integers whole.
        j = trot.columns.index(c.trace_names()[0])
        raw = trot.trace[:, j : j + (4 if c.per_leg else 1)]
        if c.kind == "bool":
            assert set(np.unique(raw).tolist()) <= {0.0, 1.0}, c.name
        if c.kind == "int":
            assert np.array_equal(raw, np.round(raw)), c.name
        np.testing.assert_array_equal(np.asarray(a, dtype=np.float64).reshape(raw.shape), raw)
        for k, name in enumerate(c.trace_names()):
            col = trot[name]
            assert col.dtype == a.dtype and col.shape == (n,), name
            np.testing.assert_array_equal(col, a[:, k] if c.per_leg else a)
    assert trot.contact.dtype == bool and trot.active.dtype == bool
    assert trot.gait.dtype == np.int64


def test_to_pandas_is_indexed_by_time_with_dtypes_and_units(trot: qg.RunResult) -> None:
    pd = pytest.importorskip("pandas")
    df = trot.to_pandas()
    assert isinstance(df.index, pd.Index) and df.index.name == "time"
    assert df.index.dtype == np.float64 and np.array_equal(df.index.to_numpy(), trot.time)
    assert list(df.columns) == qg.TRACE_COLUMNS[1:]
    units = df.attrs["units"]
    assert list(units) == qg.TRACE_COLUMNS and units["time"] == "s"
    for c in qg.COLUMNS:
        for name in c.trace_names():
            assert units[name] == c.unit, name
            if name == "time":
                continue
            want = {"float": np.dtype(np.float64), "bool": np.dtype(bool),
                    "int": np.dtype(np.int64)}[c.kind]
            assert df[name].dtype == want, name
            np.testing.assert_array_equal(df[name].to_numpy(), trot[name])
    assert units["force_x_LF"] == "N" and units["tau_hip_RH"] == "N m"
    assert units["contact_LF"] == "" and units["cot"] == "1" and units["xdot"] == "m/s"
    assert trot.units() == units


def test_the_units_are_the_quantities_own(trot: qg.RunResult) -> None:
    # Each check relates columns through their units, with numbers from elsewhere: the
    # step dt in s, mass in kg, gravity in m/s^2, the model's closed forms.
    p, m = qg.Params(), qg.Model()
    unit = {c.name: c.unit for c in qg.COLUMNS}
    dt = p.dt
    assert unit["time"] == "s"
    np.testing.assert_allclose(np.diff(trot.time), dt, rtol=1e-9)
    # Every position and its rate: unit U and U/s, and the rate is the position's change
    # per second (a mean over the run; semi-implicit Euler makes it exact step by step).
    for pos in ("x", "y", "psi"):
        rate = pos + "dot"
        assert unit[rate] == unit[pos] + "/s", pos
        a, b = getattr(trot, pos), getattr(trot, rate)
        assert np.mean(np.diff(a) / dt) == pytest.approx(np.mean(b[1:]), rel=1e-9, abs=1e-12)
    assert trot.xdot.mean() == pytest.approx(3.0, rel=0.02), "m/s at 3 m/s"
    assert trot.speed_command[1] == 3.0 and unit["speed_command"] == "m/s"
    # Angles in radians: level trunk at pi/2, phases in [0, 2 pi), whose rate is 2 pi / T
    # with the trot's period T (s) of the summary.
    assert unit["psi"] == unit["phase"] == unit["theta"] == "rad"
    assert np.all(np.abs(trot.psi - math.pi / 2) < 1e-3)
    assert trot.phase.min() >= 0.0 and trot.phase.max() < 2 * math.pi
    period = trot.summary["gaits"][1]["period"]
    unwrapped = np.unwrap(trot.phase[:, 0])
    rate = (unwrapped[-1] - unwrapped[0]) / (trot.time[-1] - trot.time[0])
    assert rate == pytest.approx(2 * math.pi / period, rel=1e-3)
    # The leg angle follows its target (both rad): within 0.05 rad on average.
    assert unit["hip_target"] == "rad"
    assert np.nanmean(np.abs(trot.theta[1:] - trot.hip_target[1:])) < 0.05
    # Heights and lengths in m: the trunk at Y_d, the legs about as long.
    assert unit["y"] == unit["length"] == "m"
    assert np.all(np.abs(trot.y - p.control.height) < 0.01)
    assert np.all((trot.length > 0.5 * p.control.height) & (trot.length < 1.5 * p.control.height))
    # Forces in N: the legs carry the weight m g (kg m/s^2) on average.
    assert unit["force_y"] == unit["force_x"] == "N"
    weight = p.body.mass * p.body.gravity
    assert np.mean(trot.force_y[1:].sum(axis=1)) == pytest.approx(weight, rel=0.01)
    # Friction is dimensionless: |F_X| / F_Y where a leg pushes, else 0.
    assert unit["friction"] == "1"
    fx, fy, act = trot.force_x[1:], trot.force_y[1:], trot.active[1:]
    pushing = act & (fy > 0)
    np.testing.assert_allclose(trot.friction[1:][pushing], np.abs(fx[pushing]) / fy[pushing],
                               rtol=1e-15)
    assert np.all(trot.friction[1:][~pushing] == 0.0)
    # Energies per distance in J/m: eq (1) of the Model at the speed read (the row
    # before's), and the last row's measured values are the summary's (J/m, and the
    # dimensionless cost of transport).
    assert unit["energy_model"] == unit["basal_per_m"] == "J/m" and unit["cot"] == "1"
    np.testing.assert_allclose(trot.energy_model[1:], m.energy(trot.xdot[:-1], 0.5), rtol=1e-15)
    e = trot.summary["energy"]
    assert trot.basal_per_m[-1] == pytest.approx(e["basal_per_m"], rel=1e-12)
    assert trot.cot[-1] == pytest.approx(e["cost_of_transport"], rel=1e-12)


def test_the_first_row_is_the_state_before_the_run() -> None:
    sim = qg.Simulator(gait="trot", speed=3.0)
    fresh = sim.state
    first = sim.run(0.5, speed=4.0)
    before = sim.state
    res = sim.run(0.25, every=7)
    for r, s in ((first, fresh), (res, before)):
        assert r.time[0] == s.time
        assert (r.x[0], r.y[0], r.psi[0]) == tuple(s.position)
        assert (r.xdot[0], r.ydot[0], r.psidot[0]) == tuple(s.velocity)
        assert r.gait[0] == s.gait and (r.d1[0], r.d2[0]) == (s.d1, s.d2)
        assert tuple(r.phase[0]) == tuple(s.phase) and tuple(r.theta[0]) == tuple(s.theta)
        assert tuple(r.length[0]) == tuple(s.length)
        assert tuple(r.contact[0]) == tuple(s.contact)
        # The columns of a step have no value there: NaN, no leg active, no limit bound.
        for c in qg.COLUMNS:
            if c.of_step and c.kind == "float":
                assert np.all(np.isnan(getattr(r, c.name)[0])), c.name
            if c.of_step and c.kind != "float":
                assert not getattr(r, c.name)[0].any(), c.name
            if not c.of_step and c.kind == "float" and c.name not in (
                    "muscle_hip_per_m", "muscle_theta_per_m", "basal_per_m", "cot"):
                assert not np.any(np.isnan(getattr(r, c.name))), c.name
    assert fresh.time == 0.0 and before.time == 0.5
    # Energies per metre since time 0: none before the trunk has moved; a continued run
    # carries them on.
    assert np.isnan(first.cot[0]) and res.cot[0] == first.cot[-1]
    # Then a row every 7 steps and the last: 1 + ceil(250 / 7) rows.
    assert len(res) == 1 + math.ceil(250 / 7)
    assert res.time.tolist()[-1] == pytest.approx(0.75)


def test_run_scenario_and_the_cli_begin_at_the_start_too(tmp_path: Path, cli: Path) -> None:
    scen = {"name": "s", "duration": 0.05, "initial": {"gait": "gallop", "speed": 9.0},
            "speed": {"profile": "constant", "value": 9.0}, "output": {"every": 1}}
    res = qg.run_scenario(scen, output_dir=tmp_path / "o")
    start = qg.Simulator(gait="gallop", speed=9.0).state
    assert len(res) == 51 and res.time[0] == 0.0 and res.x[0] == start.position[0]
    assert tuple(res.theta[0]) == tuple(start.theta)
    header = (tmp_path / "o" / "trace.csv").read_text().splitlines()[0]
    assert header.split(",") == qg.TRACE_COLUMNS
    toml = tmp_path / "s.toml"
    toml.write_text('name = "s"\nduration = 0.05\n[initial]\ngait = "gallop"\nspeed = 9.0\n'
                    '[speed]\nprofile = "constant"\nvalue = 9.0\n[output]\nevery = 1\n')
    subprocess.run([str(cli), "run", str(toml), "-o", str(tmp_path / "c")], check=True,
                   capture_output=True)
    lines = (tmp_path / "c" / "trace.csv").read_text().splitlines()
    assert lines[0].split(",") == qg.TRACE_COLUMNS and len(lines) == 1 + 51
    row = dict(zip(qg.TRACE_COLUMNS, lines[1].split(",")))
    assert float(row["time"]) == 0.0 and float(row["x"]) == start.position[0]
    assert row["speed_command"] == "NaN" and row["force_y_LF"] == "NaN" and row["active_LF"] == "0"
