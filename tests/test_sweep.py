"""quadgait.sweep: the same tables serially, on 2 processes, on any executor, on a real Dask
LocalCluster and from the CLI; the transition map of the default model at the speeds
SPEC section 8 predicts; bad definitions rejected with the key named; the plots."""

from __future__ import annotations

import concurrent.futures as cf
import io
import math
import pickle
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import quadgait as qg

# 2 grid points (the default E_sw ratio 1.2, and 1.3), short ramps, a 3-speed cost table of
# 4 s runs: 2 x (1 + 3 gaits x 3 speeds) = 20 tasks, about 0.1 s of work.
SMALL = """\
name = "small"

[grid]
"switching.ratio" = [1.2, 1.3]

[transition_map]
v_min = 0.5
v_max = 11.0
ramp_time = 20.0
hold = 2.0

[cost_table]
speeds = [1.0, 3.0, 9.0]
duration = 4.0
measure = 2.0
"""
RATIOS = (1.2, 1.3)
V0 = (1.0, 3.0, 9.0)  # SPEC section 8 with the defaults: v0 of walk, trot, gallop, m/s
TIMEOUT = 120.0  # s: no sweep here may hang the test run


@pytest.fixture(scope="module")
def small_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("sweep") / "small.toml"
    p.write_text(SMALL)
    return p


@pytest.fixture(scope="module")
def serial(small_file: Path) -> qg.SweepResult:
    """The reference: every task in this process, one after the other."""
    return qg.sweep(small_file, jobs=1, progress=False)


def same_tables(a: qg.SweepResult, b: qg.SweepResult) -> None:
    assert a.transition_csv() == b.transition_csv()
    assert a.cost_csv() == b.cost_csv()
    for name in ("transition_map", "cost_table"):
        ta, tb = getattr(a, name), getattr(b, name)
        assert list(ta) == list(tb)
        for k in ta:
            if isinstance(ta[k], np.ndarray):
                assert ta[k].dtype == tb[k].dtype, k
                # Bit for bit, NaN included.
                assert ta[k].tobytes() == tb[k].tobytes(), k
            else:
                assert ta[k] == tb[k], k


class InlineExecutor(cf.Executor):
    """The most trivial executor: runs each call at once, in this process."""

    def __init__(self) -> None:
        self.calls = 0

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        self.calls += 1
        f: cf.Future = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as e:  # pragma: no cover - only on failure
            f.set_exception(e)
        return f


# -- the same tables whoever runs the tasks ----------------------------------------------


def test_the_small_sweep_has_the_expected_shape(serial: qg.SweepResult) -> None:
    assert serial.sweep.num_points == 2
    assert len(serial.sweep.tasks()) == 2 * (1 + 3 * 3)
    assert serial.points == [{"switching.ratio": 1.2}, {"switching.ratio": 1.3}]
    tm, ct = serial.transition_map, serial.cost_table
    assert list(tm) == serial.transition_csv().splitlines()[0].split(",")
    assert list(ct) == serial.cost_csv().splitlines()[0].split(",")
    assert len(tm["point"]) == 2 * 2  # 2 points x 2 pairs of rungs
    assert len(ct["point"]) == 2 * 3 * 3
    assert ct["fell"].dtype == np.bool_ and tm["point"].dtype == np.int64
    assert tm["lower"] == ["walk", "trot"] * 2 and tm["upper"] == ["trot", "gallop"] * 2
    with pytest.raises(ValueError):
        tm["up_speed"][0] = 0.0  # read-only


def test_two_worker_processes_give_the_serial_tables(small_file: Path,
                                                     serial: qg.SweepResult) -> None:
    same_tables(qg.sweep(small_file, jobs=2, progress=False, timeout=TIMEOUT), serial)


def test_any_executor_gives_the_serial_tables(serial: qg.SweepResult) -> None:
    inline = InlineExecutor()
    same_tables(qg.sweep(SMALL, executor=inline, progress=False), serial)
    assert inline.calls >= 2  # batched, but more than one submission
    with cf.ThreadPoolExecutor(2) as threads:  # the GIL is released while tasks run
        same_tables(qg.sweep(SMALL, executor=threads, progress=False, timeout=TIMEOUT),
                    serial)
    with cf.ProcessPoolExecutor(2) as procs:
        same_tables(qg.sweep(SMALL, executor=procs, progress=False, timeout=TIMEOUT), serial)


def test_tasks_shipped_as_json_assemble_in_any_order(serial: qg.SweepResult) -> None:
    sw = qg.Sweep(SMALL)
    js = pickle.loads(pickle.dumps(sw.to_json()))
    assert pickle.loads(pickle.dumps(sw)) == sw
    results = [qg.run_sweep_task(js, t) for t in reversed(sw.tasks())]
    same_tables(qg.SweepResult.assemble(sw, results[3:] + results[:3]), serial)
    assert qg.run_sweep_tasks(js, sw.tasks()[:2]) == [sw.run_task(t) for t in sw.tasks()[:2]]
    with pytest.raises(qg.SweepError) as e:
        qg.SweepResult.assemble(sw, results[1:])
    assert e.value.field == "results" and "do not match" in str(e.value)
    with pytest.raises(qg.SweepError):
        qg.SweepResult.assemble(sw, results + results[:1])


def test_definitions_from_a_dict_text_or_file_are_one_sweep(small_file: Path,
                                                            serial: qg.SweepResult) -> None:
    d = {
        "name": "small",
        "grid": {"switching.ratio": [1.2, 1.3]},
        "transition_map": {"v_min": 0.5, "v_max": 11.0, "ramp_time": 20.0, "hold": 2.0},
        "cost_table": {"speeds": [1.0, 3.0, 9.0], "duration": 4.0, "measure": 2.0},
    }
    assert qg.Sweep(d) == qg.Sweep(SMALL) == qg.Sweep(str(small_file)) == qg.Sweep(small_file)
    assert qg.Sweep.from_json(qg.Sweep(d).to_json()) == serial.sweep
    assert serial.definition == qg.Sweep(d).to_dict()
    same_tables(qg.sweep(d, jobs=1, progress=False), serial)


def _worker_calls() -> int:
    # Runs on the Dask workers: how many batches this worker process ran.
    from quadgait import _sweep

    info = _sweep._parsed.cache_info()
    return int(info.hits + info.misses)


def test_a_dask_local_cluster_gives_the_serial_tables(dask_client,
                                                      serial: qg.SweepResult) -> None:
    import cloudpickle

    # This test module is not importable on the workers: ship its functions by value.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    before = sum(dask_client.run(_worker_calls).values())
    same_tables(qg.sweep(SMALL, client=dask_client, progress=False, timeout=TIMEOUT), serial)
    ran = sum(dask_client.run(_worker_calls).values()) - before
    assert ran >= 2, "the batches ran on the cluster's worker processes"
    # client.get_executor() is a concurrent.futures.Executor like any other.
    same_tables(qg.sweep(SMALL, executor=dask_client.get_executor(), progress=False,
                         timeout=TIMEOUT), serial)


def test_the_cli_writes_the_same_bytes(cli: Path, small_file: Path, serial: qg.SweepResult,
                                       tmp_path: Path) -> None:
    out_cli, out_py = tmp_path / "cli", tmp_path / "py"
    subprocess.run([str(cli), "sweep", str(small_file), "-o", str(out_cli), "-j", "2"],
                   check=True, capture_output=True, timeout=TIMEOUT)
    assert (out_cli / "transition_map.csv").read_bytes() == serial.transition_csv().encode()
    assert (out_cli / "cost_table.csv").read_bytes() == serial.cost_csv().encode()
    # output_dir= writes the CLI's files (tables, sweep.json, plots), byte for byte.
    qg.sweep(small_file, jobs=2, output_dir=out_py, progress=False, timeout=TIMEOUT)
    names = sorted(p.name for p in out_cli.iterdir())
    assert names == sorted(p.name for p in out_py.iterdir())
    assert {"transition_map.csv", "cost_table.csv", "sweep.json", "gait_map.svg",
            "energy_speed.svg"} <= set(names)
    for n in names:
        assert (out_py / n).read_bytes() == (out_cli / n).read_bytes(), n
    written = serial.write(tmp_path / "again")
    assert sorted(Path(p).name for p in written) == names


# -- the numbers against independent truth -----------------------------------------------


def x_up(r: float) -> float:
    """SPEC section 8: the rule leaves a gait at x v0 with x + 1/x = 2 r."""
    return r + math.sqrt(r * r - 1.0)


def test_transition_map_matches_spec_section_8(serial: qg.SweepResult) -> None:
    tm = serial.transition_map
    names = serial.gait_names
    assert names == ["walk", "trot", "gallop"]
    for k in range(len(tm["point"])):
        r = serial.points[int(tm["point"][k])]["switching.ratio"]
        lo = names.index(tm["lower"][k])
        hi = names.index(tm["upper"][k])
        assert hi == lo + 1
        up, down = x_up(r) * V0[lo], V0[hi] / x_up(r)
        assert tm["up_speed"][k] == pytest.approx(up, rel=0.01), (r, lo)
        assert tm["down_speed"][k] == pytest.approx(down, rel=0.01), (r, lo)
        assert tm["up_speed"][k] > tm["down_speed"][k]
        assert tm["hysteresis"][k] == tm["up_speed"][k] - tm["down_speed"][k]
        assert tm["predicted_up"][k] == pytest.approx(up, rel=1e-9)
        assert tm["predicted_down"][k] == pytest.approx(down, rel=1e-9)
        assert tm["halted"][k] is None
        assert tm["switches"][k] == 4  # walk->trot->gallop, gallop->trot->walk
    # The default parameters are point 0: the paper's four switch speeds.
    assert serial.points[0] == {"switching.ratio": qg.Params().switching.ratio}


def test_cost_table_model_column_is_eq_1(serial: qg.SweepResult) -> None:
    ct = serial.cost_table
    m = qg.Model()
    assert not ct["fell"].any()
    for k in range(len(ct["point"])):
        v, beta = ct["mean_speed"][k], ct["beta"][k]
        rho = beta / (1.0 - beta)
        assert ct["model_energy"][k] == pytest.approx(m.k1 * rho * v + m.k2 / (rho * v),
                                                      rel=1e-12)
        # Steady runs hold the commanded speed, and measured = muscle (theta) + basal.
        assert v == pytest.approx(ct["speed_command"][k], rel=0.01)
        assert ct["measured_per_m"][k] == pytest.approx(
            ct["muscle_theta_per_m"][k] + ct["basal_per_m"][k], rel=1e-12)
    # At a gait's v0, eq (1) is least: 2 sqrt(K1 K2).
    walk1 = [k for k in range(len(ct["point"]))
             if ct["gait"][k] == "walk" and ct["speed_command"][k] == 1.0]
    for k in walk1:
        assert ct["model_energy"][k] == pytest.approx(2 * math.sqrt(m.k1 * m.k2), rel=1e-3)


def test_to_pandas_matches_the_csv(serial: qg.SweepResult) -> None:
    pd = pytest.importorskip("pandas")
    tm, ct = serial.to_pandas()
    for df, text in ((tm, serial.transition_csv()), (ct, serial.cost_csv())):
        back = pd.read_csv(io.StringIO(text), keep_default_na=False)
        assert list(df.columns) == list(back.columns)
        assert len(df) == len(back)
        for c in df.columns:
            if df[c].dtype.kind == "f":
                np.testing.assert_array_equal(df[c].to_numpy(), back[c].to_numpy(float))
    assert ct["fell"].dtype == bool


# -- bad definitions ---------------------------------------------------------------------

BAD = [
    # (definition, field, part of the message)
    ({"name": "x", "transition_map": {"v_mx": 3.0}}, "transition_map.v_mx",
     "unknown field `v_mx`"),
    ({"name": "x", "bogus": 1, "transition_map": {}}, "bogus", "unknown field `bogus`"),
    ({"name": "x", "grid": {"body.mas": [1.0]}, "transition_map": {}}, "grid.body.mas",
     "not a parameter"),
    ({"name": "x", "grid": {"body": [1.0]}, "transition_map": {}}, "grid.body",
     "names a section"),
    ({"name": "x", "grid": {"body.mass": [500.0, -3.0]}, "transition_map": {}},
     "grid.body.mass", "body.mass must be > 0, got -3"),
    ({"name": "x", "grid": {"body.mass": [float("nan")]}, "transition_map": {}},
     "grid.body.mass", "must be finite, got NaN"),
    ({"name": "x", "transition_map": {"v_min": 5.0, "v_max": 2.0}}, "transition_map.v_max",
     "> v_min"),
    ({"name": "x", "transition_map": {"ramp_time": float("inf")}}, "transition_map.ramp_time",
     "must be finite"),
    ({"name": "x", "cost_table": {"speeds": [1.0, -2.0]}}, "cost_table.speeds[1]", "got -2"),
    ({"name": "x", "cost_table": {"gaits": ["canter"]}}, "cost_table.gaits[0]",
     "\"canter\" is not a gait"),
    ({"name": "x", "base": {"body": {"mass": 0.0}}, "transition_map": {}}, "base.body.mass",
     "body.mass must be > 0"),
    ({"transition_map": {}}, "name", "missing field `name`"),
]


@pytest.mark.parametrize("definition,field,shown", BAD, ids=[b[1] for b in BAD])
def test_bad_sweep_dicts_name_the_key(definition: dict, field: str, shown: str) -> None:
    with pytest.raises(qg.SweepError) as e:
        qg.sweep(definition, progress=False)
    assert isinstance(e.value, qg.ParamError) and isinstance(e.value, ValueError)
    assert e.value.field == field, str(e.value)
    assert shown in str(e.value) and "\n" not in str(e.value)


def test_bad_sweep_files_name_the_file_line_and_key(tmp_path: Path) -> None:
    cases = [
        ("name = \"x\"\n[transition_map]\nv_mx = 3.0\n", "transition_map.v_mx", ":3: "),
        ("name = \"x\"\n[transition_map]\n[grid]\n\"body.mas\" = [1.0]\n", "grid.body.mas",
         "not a parameter"),
        ("name = \"x\"\n[transition_map]\n[grid]\n\"switching.ratio\" = [1.1]\n",
         "grid.switching.ratio", "must be > 1.1547"),
    ]
    for i, (text, field, shown) in enumerate(cases):
        p = tmp_path / f"bad{i}.toml"
        p.write_text(text)
        with pytest.raises(qg.SweepError) as e:
            qg.sweep(p, progress=False)
        assert e.value.field == field
        assert str(e.value).startswith(str(p)) and shown in str(e.value), str(e.value)
        with pytest.raises(qg.SweepError) as e2:
            qg.Sweep(text)  # the same text, not from a file: the line, no file name
        assert e2.value.field == field
    with pytest.raises(FileNotFoundError):
        qg.sweep(tmp_path / "missing.toml")
    with pytest.raises(TypeError):
        qg.Sweep(42)  # type: ignore[arg-type]


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(qg.ParamError) as e:
        qg.sweep(SMALL, jobs=0)
    assert e.value.field == "jobs"
    with pytest.raises(TypeError):
        qg.sweep(SMALL, jobs=2, executor=InlineExecutor())
    with pytest.raises(TypeError):
        qg.sweep(SMALL, executor=InlineExecutor(), client=object())
    with pytest.raises(qg.ParamError):
        qg.sweep(SMALL, timeout=-1.0)
    with pytest.raises(TypeError):
        qg.Sweep(SMALL).run_task("transition")  # type: ignore[arg-type]
    with pytest.raises(qg.ParamError) as e:
        qg.Sweep(SMALL).run_task({"kind": "transition", "point": 7})
    assert "grid point 7 does not exist" in str(e.value)


def test_a_timeout_stops_the_wait() -> None:
    with cf.ThreadPoolExecutor(1) as ex:
        with pytest.raises(TimeoutError):
            qg.sweep(SMALL, executor=ex, progress=False, timeout=1e-6)


# -- progress ----------------------------------------------------------------------------


def test_progress_is_a_bar_a_counter_or_nothing(monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    qg.sweep(SMALL, jobs=1, progress=False)
    assert capsys.readouterr().err == ""
    try:
        import tqdm  # noqa: F401
    except ImportError:  # pragma: no cover - tqdm is in the test extra
        pass
    else:
        qg.sweep(SMALL, jobs=1)
        assert "20/20" in capsys.readouterr().err
    # Without tqdm: a one-line counter on stderr.
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    qg.sweep(SMALL, jobs=1)
    err = capsys.readouterr().err
    assert "sweep small: 20/20 tasks" in err and err.endswith("\n")


# -- plots -------------------------------------------------------------------------------


def test_gait_map_draws_both_branches(serial: qg.SweepResult, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from quadgait import plot

    ax = plot.gait_map(serial)
    solid = [ln for ln in ax.lines if ln.get_linestyle() == "-"]
    dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    assert len(solid) == 2 and len(dashed) == 2  # up and down of each grid point
    tm = serial.transition_map
    x = solid[0].get_xdata()
    assert tm["up_speed"][0] in x and tm["up_speed"][1] in x
    assert tm["down_speed"][0] in dashed[0].get_xdata()
    assert [t.get_text() for t in ax.get_yticklabels()] == ["walk", "trot", "gallop"]
    ax.figure.savefig(tmp_path / "map.png", dpi=60)
    assert (tmp_path / "map.png").stat().st_size > 1000


def test_energy_speed_draws_measured_beside_eq_1(serial: qg.SweepResult,
                                                 tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from quadgait import plot

    ax = plot.energy_speed(serial)
    labels = [ln.get_label() for ln in ax.lines]
    for g in ("walk", "trot", "gallop"):
        assert any(lab.startswith(f"{g} eq (1)") for lab in labels), labels
        assert f"{g} measured" in labels
    # The eq (1) curve of the trot is eq (1) of the point's parameters.
    trot = next(ln for ln in ax.lines if ln.get_label().startswith("trot eq (1)"))
    v, e = trot.get_data()
    m = qg.Model()
    k = int(np.nanargmin(e))
    assert e[k] == pytest.approx(m.k1 * v[k] + m.k2 / v[k], rel=1e-12)  # rho = 1 at beta 1/2
    ax.figure.savefig(tmp_path / "energy.png", dpi=60)
    assert (tmp_path / "energy.png").stat().st_size > 1000
    plot.energy_speed(serial, point=1, model_curves=False)
    with pytest.raises(ValueError):
        plot.energy_speed(serial, point=5)
