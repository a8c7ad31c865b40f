"""quadgait.sweep: the same tables serially, on 2 processes, on any executor, on a real Dask
LocalCluster and from the CLI; the transition map of the default model at the speeds
docs/MODEL.md section 8 predicts; bad definitions rejected with the key named; the plots."""

from __future__ import annotations

import concurrent.futures as cf
import io
import math
import os
import pickle
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
import pytest

import quadgait as qg
from quadgait import _sweep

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
V0 = (1.0, 3.0, 9.0)  # docs/MODEL.md section 8 with the defaults: v0 of walk, trot, gallop, m/s
TIMEOUT = 120.0  # s: no sweep here may hang the test run

# Transition-map switch speeds against docs/MODEL.md section 8's closed form, over the 2 points x 2
# pairs of rungs of SMALL (ramps of 0.525 m/s^2): measured worst relative error 1.68e-4 up
# (ratio 1.3, walk -> trot), 2.29e-4 down (ratio 1.2, trot -> walk). The tolerance is 3x
# the worst, rounded up; a 0.5 % error in E_sw moves the switch speeds by 0.8 to 0.9 %.
SWITCH_SPEED_REL = 7e-4
# Steady runs start at the commanded speed and hold it: measured worst relative error of
# the mean speed 9.3e-14 (rounding in distance / time over 2000 steps); 3x, rounded up.
MEAN_SPEED_REL = 3e-13
# Basal energy per metre against eq (1)'s basal term K2 / (rho v) at the measured mean
# speed: measured worst relative error 5.5e-14 (the same rounding); 3x, rounded up.
BASAL_REL = 2e-13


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
    """The most trivial executor: runs each call at once, in this process, and keeps the
    arguments of each call."""

    def __init__(self, workers: Optional[int] = None) -> None:
        self.calls: list[tuple[Any, ...]] = []
        if workers is not None:
            self._max_workers = workers  # what concurrent.futures pools call it

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        self.calls.append(args)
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
    # Batched: fewer submissions than tasks, more than one, every task in exactly one.
    tasks = qg.Sweep(SMALL).tasks()
    shipped = [t for _, batch in inline.calls for t in batch]
    assert 1 < len(inline.calls) < len(tasks)
    assert sorted(map(repr, shipped)) == sorted(map(repr, tasks))
    assert {js for js, _ in inline.calls} == {qg.Sweep(SMALL).to_json()}
    with cf.ThreadPoolExecutor(2) as threads:  # the GIL is released while tasks run
        same_tables(qg.sweep(SMALL, executor=threads, progress=False, timeout=TIMEOUT),
                    serial)
    with cf.ProcessPoolExecutor(2, mp_context=_sweep._pool_context()) as procs:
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
    # Every batch ran on the cluster's worker processes (none here): as many run_sweep_tasks
    # calls there as the batches shipped to a cluster of 2 workers (threads).
    sw = qg.Sweep(SMALL)
    batches = _sweep._batches(sw.tasks(), _sweep._task_seconds(sw.to_dict(), sw.tasks()), 2,
                              _sweep._MIN_BATCH_SECONDS["dask"])
    assert sum(dask_client.nthreads().values()) == 2
    assert ran == len(batches) and len(batches) > 1, (ran, len(batches))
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
    assert names == ["cost_table.csv", "energy_speed.svg", "gait_map.svg", "sweep.json",
                     "transition_map.csv"]
    for n in names:
        assert (out_py / n).read_bytes() == (out_cli / n).read_bytes(), n
    written = serial.write(tmp_path / "again")
    assert sorted(Path(p).name for p in written) == names


# -- the numbers against independent truth -----------------------------------------------


def x_up(r: float) -> float:
    """docs/MODEL.md section 8: the rule leaves a gait at x v0 with x + 1/x = 2 r."""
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
        assert tm["up_speed"][k] == pytest.approx(up, rel=SWITCH_SPEED_REL), (r, lo)
        assert tm["down_speed"][k] == pytest.approx(down, rel=SWITCH_SPEED_REL), (r, lo)
        assert tm["up_speed"][k] > tm["down_speed"][k]
        assert tm["hysteresis"][k] == tm["up_speed"][k] - tm["down_speed"][k]
        assert tm["predicted_up"][k] == pytest.approx(up, rel=1e-9)
        assert tm["predicted_down"][k] == pytest.approx(down, rel=1e-9)
        assert tm["halted"][k] is None
        assert tm["switches"][k] == 4  # walk->trot->gallop, gallop->trot->walk
    # The default parameters are point 0: the paper's four switch speeds.
    assert serial.points[0] == {"switching.ratio": qg.Params().switching.ratio}
    assert [serial.points[int(p)]["switching.ratio"] for p in tm["point"]] == [1.2, 1.2, 1.3, 1.3]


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
        assert v == pytest.approx(ct["speed_command"][k], rel=MEAN_SPEED_REL)
        assert ct["measured_per_m"][k] == pytest.approx(
            ct["muscle_theta_per_m"][k] + ct["basal_per_m"][k], rel=1e-12)
        # The basal power K2 (J/s, docs/MODEL.md section 7) per metre, eq (1)'s second term.
        assert ct["basal_per_m"][k] == pytest.approx(m.k2 / (rho * v), rel=BASAL_REL)
    # At a gait's v0, eq (1) is least: 2 sqrt(K1 K2). The mean speed is v0 to 6e-14, which
    # moves E only to second order: measured equal to 1 ulp; 1e-15 is a few ulps.
    v0_rows = [k for k in range(len(ct["point"]))
               if ct["speed_command"][k] == V0[serial.gait_names.index(ct["gait"][k])]]
    assert len(v0_rows) == 2 * 3  # one per gait and point
    for k in v0_rows:
        assert ct["model_energy"][k] == pytest.approx(2 * math.sqrt(m.k1 * m.k2), rel=1e-15)


def test_to_pandas_matches_the_csv(serial: qg.SweepResult) -> None:
    import pandas as pd

    tm, ct = serial.to_pandas()
    for df, text, cols in ((tm, serial.transition_csv(), serial.transition_map),
                           (ct, serial.cost_csv(), serial.cost_table)):
        # round_trip: the default float parser of pandas 2.x ("high") can be an ulp off
        # (pandas 2.3.3, the newest for Python 3.9); pandas 3 parses exactly by default and
        # deprecates the argument.
        exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        back = pd.read_csv(io.StringIO(text), keep_default_na=False, **exact)
        assert list(df.columns) == list(back.columns) == list(cols)
        assert len(df) == len(back) == len(cols["point"])
        for c in df.columns:
            # Every column, whatever its type, equals the table's and the CSV's.
            got = df[c].tolist()
            if isinstance(cols[c], np.ndarray):
                assert df[c].dtype == cols[c].dtype, c
                np.testing.assert_array_equal(df[c].to_numpy(), cols[c])  # NaN == NaN here
            else:
                assert got == cols[c], c
            if df[c].dtype.kind == "f":
                np.testing.assert_array_equal(df[c].to_numpy(), back[c].to_numpy(float))
            elif df[c].dtype.kind == "b":
                assert [int(x) for x in got] == back[c].tolist(), c  # 0 / 1 in the CSV
            elif df[c].dtype.kind == "i":
                assert got == back[c].tolist(), c
            else:  # names, and halted reasons (empty in the CSV when None)
                assert [("" if x is None else x) for x in got] == back[c].tolist(), c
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
         "grid.switching.ratio", "must be > 1.155, got 1.1"),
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
    # The same bound without a pool (jobs=1: the tasks run here, the deadline is checked
    # between them) and on the default pool.
    with pytest.raises(TimeoutError, match="sweep small: not done after 1e-06 s"):
        qg.sweep(SMALL, jobs=1, progress=False, timeout=1e-6)
    with pytest.raises(TimeoutError):
        qg.sweep(SMALL, jobs=2, progress=False, timeout=1e-6)


def test_a_generous_timeout_changes_nothing(serial: qg.SweepResult) -> None:
    same_tables(qg.sweep(SMALL, jobs=1, progress=False, timeout=TIMEOUT), serial)


def test_argument_errors_name_the_argument_and_value() -> None:
    for jobs in (0, -1, True, 1.5, "2"):
        with pytest.raises(qg.ParamError) as e:
            qg.sweep(SMALL, jobs=jobs, progress=False)
        assert e.value.field == "jobs" and e.value.value == (jobs if jobs == 1.5 else None)
        assert str(e.value) == f"jobs must be an integer >= 1, got {jobs!r}"
    for timeout, value in ((0, None), (-1.0, -1.0), (0.0, 0.0), ("1", None)):
        with pytest.raises(qg.ParamError) as e:
            qg.sweep(SMALL, timeout=timeout, progress=False)
        assert e.value.field == "timeout" and e.value.value == value
        assert str(e.value) == f"timeout must be > 0 s, got {timeout!r}"
    for kwargs in ({"client": object()}, {"executor": InlineExecutor()}):
        with pytest.raises(TypeError) as t:
            qg.sweep(SMALL, jobs=1, **kwargs)
        assert str(t.value) == ("sweep: jobs= sizes the default process pool; with executor= "
                                "or client= the executor decides")
    with pytest.raises(TypeError) as t:
        qg.sweep(SMALL, executor=InlineExecutor(), client=object())
    assert str(t.value) == "sweep: give executor= or client=, not both"


def test_a_sweep_object_or_any_mapping_is_a_definition(serial: qg.SweepResult) -> None:
    import types

    same_tables(qg.sweep(qg.Sweep(SMALL), jobs=1, progress=False), serial)
    d = types.MappingProxyType(qg.Sweep(SMALL).to_dict())  # a Mapping, not a dict
    same_tables(qg.sweep(d, jobs=1, progress=False), serial)


def test_results_compare_by_definition_and_tables(serial: qg.SweepResult) -> None:
    again = qg.sweep(SMALL, jobs=1, progress=False)
    assert again == serial and not (again != serial) and again is not serial
    # Another name: the same tables, another definition.
    renamed = qg.sweep(SMALL.replace('name = "small"', 'name = "other"'), jobs=1, progress=False)
    assert renamed.name == "other" and renamed.cost_csv() == serial.cost_csv()
    assert renamed.transition_csv() == serial.transition_csv() and renamed != serial
    # Other ramps: another definition and transition map, the same cost table.
    ramps = qg.sweep(SMALL.replace("v_max = 11.0", "v_max = 10.0"), jobs=1, progress=False)
    assert ramps.cost_csv() == serial.cost_csv() and ramps != serial
    assert serial.__eq__(object()) is NotImplemented and serial != "small"
    with pytest.raises(TypeError):
        hash(serial)
    assert repr(serial) == 'SweepResult(name="small", points=2, transition_rows=4, cost_rows=18)'
    assert serial.name == "small"


def test_a_sweep_may_run_one_experiment(tmp_path: Path) -> None:
    import pandas as pd

    only_map = qg.sweep({"name": "m", "transition_map": {"v_min": 0.5, "v_max": 11.0,
                                                         "ramp_time": 20.0, "hold": 2.0}},
                        jobs=1, progress=False)
    assert only_map.cost_table is None and only_map.cost_csv() is None
    assert len(only_map.transition_map["point"]) == 2
    tm, ct = only_map.to_pandas()
    assert isinstance(tm, pd.DataFrame) and len(tm) == 2 and ct is None
    written = sorted(Path(p).name for p in only_map.write(tmp_path / "m"))
    assert written == ["gait_map.svg", "sweep.json", "transition_map.csv"]
    only_cost = qg.sweep({"name": "c", "cost_table": {"speeds": [3.0], "gaits": ["trot"],
                                                      "duration": 2.0, "measure": 1.0}},
                         jobs=1, progress=False)
    assert only_cost.transition_map is None and only_cost.transition_csv() is None
    tm, ct = only_cost.to_pandas()
    assert tm is None and list(ct["gait"]) == ["trot"] and ct["speed_command"].tolist() == [3.0]
    assert ct["fell"].dtype == bool and ct["point"].dtype == np.int64


def test_to_pandas_without_pandas_says_how_to_get_it(serial: qg.SweepResult,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    res = qg.Simulator().run(0.01)
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas raises ImportError
    with pytest.raises(ImportError) as e:
        serial.to_pandas()
    assert str(e.value) == "SweepResult.to_pandas needs pandas: pip install 'quadgait[pandas]'"
    with pytest.raises(ImportError) as e:
        res.to_pandas()
    assert str(e.value) == "RunResult.to_pandas needs pandas: pip install 'quadgait[pandas]'"


# -- scheduling ---------------------------------------------------------------------------


def test_batches_follow_guided_self_scheduling() -> None:
    # Hand-worked from the rule (_sweep._batches): longest first; each batch takes tasks
    # while they fit in max(min_seconds, remaining / (2 workers)), at least one; within a
    # batch, the sweep's order.
    tasks = [{"id": k} for k in range(5)]
    secs = [1.0, 5.0, 3.0, 2.0, 4.0]
    ids = lambda bs: [[t["id"] for t in b] for b in bs]  # noqa: E731
    # 1 worker: targets 7.5, 5, 3, 1.5, 0.5: one task each, longest first.
    assert ids(_sweep._batches(tasks, secs, 1, 0.0)) == [[1], [4], [2], [3], [0]]
    # At least 4 s: the last two (2 + 1 <= 4) go together.
    assert ids(_sweep._batches(tasks, secs, 1, 4.0)) == [[1], [4], [2], [0, 3]]
    # A target reached exactly still takes the task (<=): 5 + 4 = 9 <= 9.
    assert ids(_sweep._batches(tasks, secs, 1, 9.0)) == [[1, 4], [0, 2, 3]]
    # Equal tasks, 1 worker: half of what is left each time (4, 2, 1, 1 of 8).
    eight = [{"id": k} for k in range(8)]
    assert ids(_sweep._batches(eight, [1.0] * 8, 1, 0.0)) == [[0, 1, 2, 3], [4, 5], [6], [7]]
    # 2 workers: a quarter of what is left (2 of 8, then one each).
    assert ids(_sweep._batches(eight, [1.0] * 8, 2, 0.0)) == [[0, 1]] + [[k] for k in range(2, 8)]
    # 2 workers, 16 equal tasks: a quarter of what is left each time (4 of 16, 3 of 12, 2 of
    # 9, then one each).
    sixteen = [{"id": k} for k in range(16)]
    sizes = [len(b) for b in _sweep._batches(sixteen, [1.0] * 16, 2, 0.0)]
    assert sizes == [4, 3, 2] + [1] * 7
    # No worker count below 1.
    assert _sweep._batches(eight, [1.0] * 8, 0, 0.0) == _sweep._batches(eight, [1.0] * 8, 1, 0.0)
    assert _sweep._batches([], [], 2, 0.0) == []


def test_task_estimates_are_the_simulated_steps() -> None:
    # A transition task simulates 3 holds and 2 ramps (sweeps/: hold at v_min, ramp up, hold
    # at v_max, ramp down, hold), a cost task `duration`: estimates in proportion, and in
    # inverse proportion to the base time step; the cost per step is the core's (README:
    # 230-310 ns), taken as a rough figure.
    sw = qg.Sweep(SMALL)
    tasks = sw.tasks()
    est = _sweep._task_seconds(sw.to_dict(), tasks)
    kinds = [t["kind"] for t in tasks]
    tr = {e for e, k in zip(est, kinds) if k == "transition"}
    co = {e for e, k in zip(est, kinds) if k == "cost"}
    assert len(tr) == 1 and len(co) == 1
    steps_tr, steps_co = (3 * 2.0 + 2 * 20.0) / 0.001, 4.0 / 0.001
    assert tr.pop() / co.pop() == pytest.approx(steps_tr / steps_co, rel=1e-12)
    assert 1e-7 < est[kinds.index("cost")] / steps_co < 1e-6
    # Another base dt, and a definition without a base (dt = 1 ms, the default).
    halved = sw.to_dict()
    halved["base"]["dt"] = 0.002
    assert _sweep._task_seconds(halved, tasks) == pytest.approx([e / 2 for e in est], rel=1e-12)
    bare = {k: v for k, v in sw.to_dict().items() if k != "base"}
    assert _sweep._task_seconds(bare, tasks) == pytest.approx(est, rel=1e-12)
    # A sweep of one experiment estimates its own tasks.
    only_cost = qg.Sweep({"name": "c", "cost_table": {"speeds": [1.0], "duration": 4.0,
                                                      "measure": 2.0}})
    est_c = _sweep._task_seconds(only_cost.to_dict(), only_cost.tasks())
    assert est_c == pytest.approx([est[kinds.index("cost")]] * 3, rel=1e-12)
    only_map = qg.Sweep({"name": "m", "transition_map": {"ramp_time": 20.0, "hold": 2.0}})
    est_m = _sweep._task_seconds(only_map.to_dict(), only_map.tasks())
    assert est_m == pytest.approx([est[kinds.index("transition")]], rel=1e-12)


def test_an_executor_s_worker_count(monkeypatch: pytest.MonkeyPatch) -> None:
    assert _sweep._workers_of(InlineExecutor(3)) == 3
    assert _sweep._workers_of(InlineExecutor(1)) == 1
    with cf.ThreadPoolExecutor(5) as ex:
        assert _sweep._workers_of(ex) == 5
    # Without a usable _max_workers: every core.
    for ex in (InlineExecutor(), InlineExecutor(0), InlineExecutor("2")):  # type: ignore[arg-type]
        assert _sweep._workers_of(ex) == os.cpu_count()
    monkeypatch.setattr(_sweep.os, "cpu_count", lambda: None)
    assert _sweep._workers_of(InlineExecutor()) == 1


class FakeClient:
    """What quadgait.sweep uses of a dask.distributed.Client: nthreads() (threads per worker
    address) and get_executor(**kwargs), a concurrent.futures.Executor."""

    def __init__(self, threads: list[int]) -> None:
        self.threads = threads
        self.executor = InlineExecutor(workers=99)  # not what sizes the batches
        self.kwargs: list[dict[str, Any]] = []

    def nthreads(self) -> dict[str, int]:
        return {f"tcp://127.0.0.1:{9000 + k}": n for k, n in enumerate(self.threads)}

    def get_executor(self, **kwargs: Any) -> InlineExecutor:
        self.kwargs.append(kwargs)
        return self.executor


def test_a_client_runs_batches_sized_for_its_threads(serial: qg.SweepResult) -> None:
    sw = qg.Sweep(SMALL)
    seconds = _sweep._task_seconds(sw.to_dict(), sw.tasks())
    for threads in ([1, 2], [2], []):
        client = FakeClient(threads)
        same_tables(qg.sweep(SMALL, client=client, progress=False), serial)
        # Not pure: Dask must not merge submissions with equal arguments.
        assert client.kwargs == [{"pure": False}]
        workers = max(1, sum(threads))
        expected = _sweep._batches(sw.tasks(), seconds, workers, _sweep._MIN_BATCH_SECONDS["dask"])
        assert [b for _, b in client.executor.calls] == expected
    # A client's wait is bounded like any other.
    stuck = FakeClient([2])
    stuck.executor = PendingExecutor()
    with pytest.raises(TimeoutError):
        qg.sweep(SMALL, client=stuck, progress=False, timeout=0.01)
    assert stuck.executor.futures and all(f.cancelled() for f in stuck.executor.futures)
    # Dask's batches are at least 20 ms of work, a pool's 5 ms: fewer, larger batches.
    pool = _sweep._batches(sw.tasks(), seconds, 3, _sweep._MIN_BATCH_SECONDS["executor"])
    dask = _sweep._batches(sw.tasks(), seconds, 3, _sweep._MIN_BATCH_SECONDS["dask"])
    assert len(dask) < len(pool)


# -- progress ----------------------------------------------------------------------------


def test_progress_is_a_bar_a_counter_or_nothing(monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    import tqdm  # noqa: F401  (in the test extra)

    qg.sweep(SMALL, jobs=1, progress=False)
    assert capsys.readouterr().err == ""
    qg.sweep(SMALL, jobs=1)
    assert "20/20" in capsys.readouterr().err
    # Without tqdm: a one-line counter on stderr.
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    qg.sweep(SMALL, jobs=1)
    err = capsys.readouterr().err
    assert "sweep small: 20/20 tasks" in err and err.endswith("\n")


class FakeClock:
    """Stands in for the `time` module in quadgait._sweep: monotonic() reads `now`."""

    def __init__(self) -> None:
        self.now = 0.0

    def monotonic(self) -> float:
        return self.now


def test_the_plain_counter_redraws_at_most_every_0_2_s_and_at_the_end(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    clock = FakeClock()
    monkeypatch.setattr(_sweep, "time", clock)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # no tqdm: the plain counter
    bar = _sweep._Progress(5, "sweep s", enabled=True)  # drawn at once
    clock.now = 0.1
    bar.update(1)  # 0.1 s after the last draw: not drawn
    clock.now = 0.25
    bar.update(1)  # 0.25 s: drawn
    clock.now = 0.45
    bar.update(1)  # exactly 0.2 s later: drawn
    clock.now = 0.5
    bar.update(1)  # 0.05 s: not drawn
    clock.now = 0.55
    bar.update(1)  # the last task: drawn whatever the time
    clock.now = 0.625
    bar.close()  # drawn once more, and the line ended
    assert capsys.readouterr().err == ("\rsweep s: 0/5 tasks, 0.0 s"
                                      "\rsweep s: 2/5 tasks, 0.2 s"
                                      "\rsweep s: 3/5 tasks, 0.5 s"
                                      "\rsweep s: 5/5 tasks, 0.6 s"
                                      "\rsweep s: 5/5 tasks, 0.6 s\n")
    assert bar.done == 5 and bar.total == 5
    # A sweep stopped early (a timeout) still ends with the count it reached.
    clock.now = 10.0
    bar = _sweep._Progress(3, "sweep t", enabled=True)
    clock.now = 10.05
    bar.update(1)
    bar.close()
    assert capsys.readouterr().err == ("\rsweep t: 0/3 tasks, 0.0 s"
                                      "\rsweep t: 1/3 tasks, 0.1 s\n")
    # Off: nothing at all.
    bar = _sweep._Progress(3, "sweep u", enabled=False)
    bar.update(3)
    bar.close()
    assert capsys.readouterr().err == "" and bar.done == 3


def test_the_tqdm_bar_shows_the_label_and_tasks(capsys: pytest.CaptureFixture[str]) -> None:
    import tqdm  # noqa: F401  (in the test extra)

    bar = _sweep._Progress(4, "sweep v", enabled=True)
    bar.update(4)
    bar.close()
    err = capsys.readouterr().err
    assert "sweep v" in err and "4/4" in err and "task/s" in err, err


# -- plots -------------------------------------------------------------------------------


def test_gait_map_draws_both_branches(serial: qg.SweepResult, tmp_path: Path) -> None:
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


class PendingExecutor(cf.Executor):
    """An executor whose work never starts: every future stays pending."""

    def __init__(self, max_workers: Optional[int] = None) -> None:
        self.max_workers = max_workers
        self.futures: list[cf.Future] = []
        self.shutdowns: list[tuple[Any, Any]] = []

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        f: cf.Future = cf.Future()
        self.futures.append(f)
        return f

    def shutdown(self, wait: Any = True, *, cancel_futures: Any = False) -> None:
        self.shutdowns.append((wait, cancel_futures))


class InlinePool(InlineExecutor):
    """Stands in for concurrent.futures.ProcessPoolExecutor in quadgait._sweep: records how
    it was made and shut down, and runs each call at once."""

    made: list["InlinePool"] = []

    def __init__(self, max_workers: Optional[int] = None, mp_context: Any = None) -> None:
        super().__init__(max_workers)
        self.max_workers = max_workers
        self.mp_context = mp_context
        self.shutdowns: list[tuple[Any, Any]] = []
        InlinePool.made.append(self)

    def shutdown(self, wait: Any = True, *, cancel_futures: Any = False) -> None:
        self.shutdowns.append((wait, cancel_futures))


class PendingPool(PendingExecutor):
    made: list["PendingPool"] = []

    def __init__(self, max_workers: Optional[int] = None, mp_context: Any = None) -> None:
        super().__init__(max_workers)
        PendingPool.made.append(self)


def test_the_default_pool_has_a_worker_per_core_or_jobs(serial: qg.SweepResult,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_sweep.cf, "ProcessPoolExecutor", InlinePool)
    monkeypatch.setattr(InlinePool, "made", [])
    monkeypatch.setattr(_sweep.os, "cpu_count", lambda: 3)
    sw = qg.Sweep(SMALL)
    seconds = _sweep._task_seconds(sw.to_dict(), sw.tasks())
    for jobs, workers in ((None, 3), (2, 2), (5, 5)):
        same_tables(qg.sweep(SMALL, jobs=jobs, progress=False), serial)
        pool = InlinePool.made[-1]
        assert pool.max_workers == workers
        # Workers never forked from this (threaded) process: forkserver, or spawn.
        assert pool.mp_context.get_start_method() in ("forkserver", "spawn")
        assert [b for _, b in pool.calls] == _sweep._batches(
            sw.tasks(), seconds, workers, _sweep._MIN_BATCH_SECONDS["executor"])
        assert pool.shutdowns == [(True, False)], "waited for, once the results are in"
    assert len(InlinePool.made) == 3
    # With one core (or an unknown count) the default is to run here, without a pool...
    for cores in (1, None):
        monkeypatch.setattr(_sweep.os, "cpu_count", lambda: cores)
        same_tables(qg.sweep(SMALL, progress=False), serial)
        assert len(InlinePool.made) == 3
    # ... but an explicit executor is still used.
    ex = InlineExecutor(2)
    same_tables(qg.sweep(SMALL, executor=ex, progress=False), serial)
    assert len(ex.calls) > 1 and len(InlinePool.made) == 3


def test_a_timeout_on_the_default_pool_does_not_wait_for_it(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_sweep.cf, "ProcessPoolExecutor", PendingPool)
    monkeypatch.setattr(PendingPool, "made", [])
    with pytest.raises(TimeoutError):
        qg.sweep(SMALL, jobs=2, progress=False, timeout=0.01)
    (pool,) = PendingPool.made
    assert pool.max_workers == 2
    # Not waited for, the queued work cancelled.
    assert pool.shutdowns == [(False, True)]
    assert pool.futures and all(f.cancelled() for f in pool.futures)


def test_an_executor_s_batches_are_sized_for_its_workers(serial: qg.SweepResult) -> None:
    sw = qg.Sweep(SMALL)
    seconds = _sweep._task_seconds(sw.to_dict(), sw.tasks())
    for workers in (1, 3):
        ex = InlineExecutor(workers)
        same_tables(qg.sweep(SMALL, executor=ex, progress=False), serial)
        assert [b for _, b in ex.calls] == _sweep._batches(
            sw.tasks(), seconds, workers, _sweep._MIN_BATCH_SECONDS["executor"])
