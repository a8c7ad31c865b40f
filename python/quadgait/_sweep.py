"""``quadgait.sweep``: gait maps and cost tables over a parameter grid, on a process pool,
any ``concurrent.futures.Executor`` or a Dask cluster.

A sweep's work is a list of independent tasks (a transition map per grid point, a steady
run per grid point, gait and speed). They are shipped in batches as ``(sweep JSON, task
dicts)`` to :func:`run_sweep_tasks`, a module-level function of this installed package, so
any worker that can import ``quadgait`` can run them; results come back as exact JSON and
are assembled in Rust (:meth:`quadgait.SweepResult.assemble`). The tables are therefore
identical, bit for bit, whoever ran the tasks, and equal to the CLI's ``quadgait sweep``.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import sys
import time
from functools import cached_property, lru_cache
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import ParamError, Sweep

SweepSource = Union[str, "os.PathLike[str]", Mapping[str, Any], Sweep]

# Rough cost of one model step in a sweep task (s): the core steps in about 0.3 us. Only
# used to size batches; nothing depends on it being right.
_STEP_SECONDS = 3.5e-7
# Least estimated compute per submission (s): the last, smallest batches still outweigh
# the per-submission overhead (about 0.2 ms on a process pool, about 2 ms on Dask).
_MIN_BATCH_SECONDS = {"executor": 0.005, "dask": 0.02}


# -- the worker side ---------------------------------------------------------------------


@lru_cache(maxsize=8)
def _parsed(sweep_json: str) -> Sweep:
    # A worker gets the same definition with every batch; parse (and validate) it once.
    return Sweep.from_json(sweep_json)


def run_sweep_task(sweep_json: str, task: Dict[str, Any]) -> str:
    """Runs one task of a sweep and returns its result as exact JSON text.

    ``sweep_json`` is ``Sweep.to_json()``, ``task`` one dict of ``Sweep.tasks()``. This is
    the function shipped to workers (process pools, Dask): it only needs ``quadgait``
    installed where it runs. The model runs in Rust with the GIL released."""
    return _parsed(sweep_json).run_task(task)


def run_sweep_tasks(sweep_json: str, tasks: Sequence[Dict[str, Any]]) -> List[str]:
    """Runs several tasks of a sweep one after the other (one submission, one
    round trip); returns their results as JSON texts, in order. See
    :func:`run_sweep_task`."""
    return _parsed(sweep_json).run_tasks(list(tasks))


# -- results -----------------------------------------------------------------------------


class SweepFrames(NamedTuple):
    """``SweepResult.to_pandas()``: the two tables as pandas DataFrames (None for an
    experiment the sweep does not run)."""

    transition_map: Any
    """One row per grid point and pair of adjacent rungs (transition_map.csv)."""
    cost_table: Any
    """One row per grid point, gait and speed (cost_table.csv)."""


def _frozen(columns: Optional[Dict[str, Any]]) -> Optional[Dict[str, Any]]:
    if columns is None:
        return None
    for v in columns.values():
        if isinstance(v, np.ndarray):
            v.flags.writeable = False
    return columns


class SweepResult:
    """The tables of a finished sweep.

    - ``transition_map``: dict of columns (transition_map.csv's names): ``point``, the grid
      keys, ``lower``, ``upper`` (gait names), ``up_speed``, ``down_speed`` (measured speed
      at the first switch on the ramp up / down, m/s; NaN if none), ``hysteresis`` (m/s),
      ``predicted_up``, ``predicted_down`` (docs/MODEL.md section 8, m/s), ``switches``,
      ``halted``, ``peak_friction`` (largest |F_X| / F_Y of the run), ``valid`` (not halted
      and ``peak_friction`` at most the sweep's ``friction_threshold``, default 1.0).
      Numbers are read-only numpy arrays, names lists. None without a
      ``[transition_map]``.
    - ``cost_table``: dict of columns (cost_table.csv's names): ``point``, the grid keys,
      ``gait``, ``beta``, ``speed_command``, ``mean_speed`` (m/s), ``model_energy`` (eq (1)
      at the mean speed, J/m), ``muscle_hip_per_m``, ``muscle_theta_per_m``,
      ``basal_per_m``, ``measured_per_m`` (J/m), ``cost_of_transport``, ``peak_force``
      (N), ``friction_needed``, ``fell``, ``slipped``, ``valid`` (neither, and
      ``friction_needed`` at most ``friction_threshold``). None without a ``[cost_table]``.
    - ``transition_csv()``, ``cost_csv()``: the CLI's CSV files, byte for byte.
    - ``write(dir)``: the CLI's files (CSV tables, sweep.json, SVG plots).
    - ``to_pandas()``: both tables as DataFrames.
    - ``sweep`` (the definition used, a ``Sweep``), ``definition`` (as a dict),
      ``points`` (grid values per point), ``gait_names``.
    """

    def __init__(self, core: _core.SweepResult) -> None:
        self._core = core

    @classmethod
    def assemble(cls, sweep: Sweep, results: Sequence[str]) -> "SweepResult":
        """Tables from task results (JSON texts of ``run_sweep_task``), in any order;
        ``SweepError`` unless there is exactly one result per task of ``sweep``."""
        return cls(_core.SweepResult.assemble(sweep, list(results)))

    @property
    def sweep(self) -> Sweep:
        """The definition used."""
        return self._core.sweep

    @property
    def definition(self) -> Dict[str, Any]:
        """The definition as a dict (sweep.json's ``sweep``), every default filled in."""
        return self._core.definition

    @property
    def name(self) -> str:
        """The sweep's name."""
        return self._core.sweep.name

    @cached_property
    def points(self) -> List[Dict[str, Any]]:
        """Grid values of each point, ``{key: value}``, by point index."""
        return self._core.points

    @property
    def gait_names(self) -> List[str]:
        """The ladder's gait names, slowest first."""
        return self._core.gait_names

    @cached_property
    def transition_map(self) -> Optional[Dict[str, Any]]:
        """The transition map as a dict of columns (see the class docstring), or None."""
        return _frozen(self._core.transition_map)

    @cached_property
    def cost_table(self) -> Optional[Dict[str, Any]]:
        """The cost table as a dict of columns (see the class docstring), or None."""
        return _frozen(self._core.cost_table)

    def transition_csv(self) -> Optional[str]:
        """The exact text of the CLI's transition_map.csv (None without a transition map)."""
        return self._core.transition_csv()

    def cost_csv(self) -> Optional[str]:
        """The exact text of the CLI's cost_table.csv (None without a cost table)."""
        return self._core.cost_csv()

    def write(self, directory: Union[str, "os.PathLike[str]"]) -> List[str]:
        """Writes the CLI's files into ``directory`` (created if needed; each file
        atomically): transition_map.csv, cost_table.csv, sweep.json, gait_map.svg,
        energy_speed.svg, as the experiments allow. Returns the paths written."""
        return self._core.write(os.fspath(directory))

    def to_pandas(self) -> SweepFrames:
        """Both tables as ``pandas.DataFrame`` (needs pandas: ``pip install
        quadgait[pandas]``): ``tm, ct = result.to_pandas()``."""
        try:
            import pandas as pd  # type: ignore[import-untyped, unused-ignore]
        except ImportError as e:  # pragma: no cover - exercised without pandas only
            raise ImportError(
                "SweepResult.to_pandas needs pandas: pip install 'quadgait[pandas]'"
            ) from e

        def frame(cols: Optional[Dict[str, Any]]) -> Any:
            return None if cols is None else pd.DataFrame({k: list(v) if isinstance(v, list)
                                                           else np.asarray(v)
                                                           for k, v in cols.items()})

        return SweepFrames(frame(self.transition_map), frame(self.cost_table))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SweepResult):
            return NotImplemented
        return (self.sweep == other.sweep and self.transition_csv() == other.transition_csv()
                and self.cost_csv() == other.cost_csv())

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return repr(self._core)


# -- progress ----------------------------------------------------------------------------


class _Progress:
    """A tqdm bar when tqdm is installed, else a one-line counter on stderr; nothing when
    off."""

    def __init__(self, total: int, label: str, enabled: bool) -> None:
        self.total = total
        self.done = 0
        self._bar: Any = None
        self._plain = False
        self._last = 0.0
        self._label = label
        self._start = time.monotonic()
        if not enabled:
            return
        try:
            from tqdm.auto import tqdm  # type: ignore[import-untyped, unused-ignore]
        except ImportError:
            self._plain = True
            self._draw(force=True)
        else:
            self._bar = tqdm(total=total, desc=label, unit="task", file=sys.stderr)

    def _draw(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last < 0.2 and self.done < self.total:
            return
        self._last = now
        sys.stderr.write(f"\r{self._label}: {self.done}/{self.total} tasks, "
                         f"{now - self._start:.1f} s")
        sys.stderr.flush()

    def update(self, n: int) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        elif self._plain:
            self._draw()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self._plain:
            self._draw(force=True)
            sys.stderr.write("\n")
            sys.stderr.flush()


# -- scheduling --------------------------------------------------------------------------


def _task_seconds(definition: Dict[str, Any], tasks: List[Dict[str, Any]]) -> List[float]:
    """Estimated compute per task (s), from the simulated time and the base time step."""
    dt = float(definition.get("base", {}).get("dt", 0.001)) or 0.001
    tm = definition.get("transition_map")
    ct = definition.get("cost_table")
    per = {
        "transition": (3.0 * tm["hold"] + 2.0 * tm["ramp_time"]) if tm else 0.0,
        "cost": float(ct["duration"]) if ct else 0.0,
    }
    return [per[t["kind"]] / dt * _STEP_SECONDS for t in tasks]


def _batches(tasks: List[Dict[str, Any]], seconds: List[float], workers: int,
             min_seconds: float) -> List[List[Dict[str, Any]]]:
    """Splits the tasks into submissions by guided self-scheduling: longest tasks first,
    each batch worth about 1 / (2 workers) of the work still left, so that the first
    batches are large (few round trips) and the last ones small (the workers finish
    together), but none worth less than ``min_seconds`` of estimated compute."""
    order = sorted(range(len(tasks)), key=lambda k: -seconds[k])
    remaining = sum(seconds)
    out: List[List[Dict[str, Any]]] = []
    i = 0
    while i < len(order):
        target = max(min_seconds, remaining / (2 * max(1, workers)))
        batch: List[int] = []
        work = 0.0
        while i < len(order) and (not batch or work + seconds[order[i]] <= target):
            batch.append(order[i])
            work += seconds[order[i]]
            i += 1
        remaining -= work
        # Within a batch, the sweep's own order (nothing depends on it; it reads better).
        out.append([tasks[k] for k in sorted(batch)])
    return out


def _workers_of(executor: cf.Executor) -> int:
    n = getattr(executor, "_max_workers", None)
    return int(n) if isinstance(n, int) and n > 0 else (os.cpu_count() or 1)


def _param_error(field: str, value: Any, message: str) -> ParamError:
    err = ParamError(message)
    err.field = field
    err.value = value if isinstance(value, float) else None
    return err


def _run_on(executor: cf.Executor, sweep_json: str, batches: List[List[Dict[str, Any]]],
            bar: _Progress, timeout: Optional[float]) -> List[str]:
    futures = {executor.submit(run_sweep_tasks, sweep_json, b): len(b) for b in batches}
    out: List[str] = []
    try:
        for f in cf.as_completed(futures, timeout=timeout):
            out.extend(f.result())
            bar.update(futures[f])
    except BaseException as e:
        for f in futures:
            f.cancel()
        if isinstance(e, cf.TimeoutError) and not isinstance(e, TimeoutError):
            # Python < 3.11: concurrent.futures' own TimeoutError, not the builtin one
            # documented (the two are one class from 3.11).
            raise TimeoutError(str(e)) from e
        raise
    return out


def _pool_context() -> Any:
    """The start method of the default pool's workers: "forkserver" where the platform has
    it, else "spawn". Not "fork" (Linux's default before Python 3.14): forking a process
    that runs threads (tqdm's monitor, a Dask client, pool threads) can deadlock the
    child, and Python 3.12+ warns about it (DeprecationWarning)."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def sweep(
    definition: SweepSource,
    *,
    executor: Optional[cf.Executor] = None,
    client: Any = None,
    jobs: Optional[int] = None,
    output_dir: Union[str, "os.PathLike[str]", None] = None,
    progress: bool = True,
    timeout: Optional[float] = None,
) -> SweepResult:
    """Runs a sweep: a transition map (ramps up and down) and/or a cost table (steady runs
    in every gait) at every point of a parameter grid, the same definition as the CLI's
    ``quadgait sweep`` (see ``sweeps/``), with the same tables bit for bit.

    ``definition`` is a path (TOML, or JSON if it ends in ``.json``), the name of an
    example sweep shipped with the package (``sweeps()`` lists them: ``"default-map"``,
    ...), TOML text, a dict of the file schema or a ``Sweep``; an invalid one raises ``SweepError`` (a
    ``ParamError``) whose ``field`` names the key.

    Where the tasks run:

    - default: a ``concurrent.futures.ProcessPoolExecutor`` of ``jobs`` workers (default:
      every core); ``jobs=1`` runs them here, one after the other, without a pool. The
      workers start by "forkserver" where there is one (Linux, macOS), else "spawn", never
      by forking this process (threads here make a fork unsafe; Python 3.12 warns): so
      call from under ``if __name__ == "__main__":`` in a script.
    - ``executor=``: any ``concurrent.futures.Executor`` (a process pool you keep, a
      ``ThreadPoolExecutor``: the model runs with the GIL released, so threads scale too,
      ``client.get_executor()`` of Dask, ...). It is not shut down.
    - ``client=``: a ``dask.distributed.Client``; the tasks are spread over the cluster's
      workers (which need ``quadgait`` installed), visible on its dashboard.

    Tasks are shipped to :func:`run_sweep_tasks` in batches, longest tasks first: each
    batch holds about 1 / (2 workers) of the work still left (guided self-scheduling), so
    there are few round trips and the workers finish together. ``progress`` shows a tqdm bar if tqdm is installed, else a
    counter on stderr. ``timeout`` (s) bounds the wait for the results
    (``TimeoutError``). With ``output_dir``, the CLI's files are written there too
    (``SweepResult.write``). Returns a :class:`SweepResult`.
    """
    sw = definition if isinstance(definition, Sweep) else Sweep(
        dict(definition) if isinstance(definition, Mapping) else definition)
    if executor is not None and client is not None:
        raise TypeError("sweep: give executor= or client=, not both")
    if jobs is not None:
        if executor is not None or client is not None:
            raise TypeError("sweep: jobs= sizes the default process pool; with executor= or "
                            "client= the executor decides")
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise _param_error("jobs", jobs, f"jobs must be an integer >= 1, got {jobs!r}")
    if timeout is not None and not (isinstance(timeout, (int, float)) and timeout > 0):
        raise _param_error("timeout", timeout, f"timeout must be > 0 s, got {timeout!r}")

    tasks = sw.tasks()
    bar = _Progress(len(tasks), f"sweep {sw.name}", bool(progress))
    try:
        if executor is None and client is None and (jobs or os.cpu_count() or 1) == 1:
            results: List[str] = []
            deadline = None if timeout is None else time.monotonic() + timeout
            for t in tasks:
                if deadline is not None and time.monotonic() > deadline:
                    raise TimeoutError(f"sweep {sw.name}: not done after {timeout} s")
                results.append(sw.run_task(t))
                bar.update(1)
        else:
            sweep_json = sw.to_json()
            seconds = _task_seconds(sw.to_dict(), tasks)
            if client is not None:
                workers = max(1, sum(client.nthreads().values()))
                batches = _batches(tasks, seconds, workers, _MIN_BATCH_SECONDS["dask"])
                results = _run_on(client.get_executor(pure=False), sweep_json, batches, bar,
                                  timeout)
            elif executor is not None:
                batches = _batches(tasks, seconds, _workers_of(executor),
                                   _MIN_BATCH_SECONDS["executor"])
                results = _run_on(executor, sweep_json, batches, bar, timeout)
            else:
                workers = jobs or os.cpu_count() or 1
                batches = _batches(tasks, seconds, workers, _MIN_BATCH_SECONDS["executor"])
                pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context())
                try:
                    results = _run_on(pool, sweep_json, batches, bar, timeout)
                except BaseException:
                    # Do not wait for tasks still running (a timeout, Ctrl-C).
                    pool.shutdown(wait=False, cancel_futures=True)
                    raise
                pool.shutdown(wait=True)
    finally:
        bar.close()
    result = SweepResult.assemble(sw, results)
    if output_dir is not None:
        result.write(output_dir)
    return result
