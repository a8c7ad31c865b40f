"""Shared fixtures. The tests run against the *installed* quadgait package (see
scripts/test-python.sh): nothing here puts the source tree on sys.path."""

from __future__ import annotations

import logging
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

# Agg before anything imports matplotlib: the plot tests must not need a display.
os.environ.setdefault("MPLBACKEND", "Agg")

REPO = Path(__file__).resolve().parents[1]


# Python 3.12+ warns (DeprecationWarning) when a process that runs threads forks: the child
# can deadlock. The sweep's pools start their workers by forkserver or spawn; a fork
# anywhere in the suite fails the run. (A filterwarnings "error" cannot do it: os.fork
# drops the exception its warning would raise.)
_FORK_WARNING = "is multi-threaded, use of fork()"
_FORKED_IN: list[str] = []


def pytest_warning_recorded(warning_message, when, nodeid, location) -> None:  # noqa: ANN001
    if _FORK_WARNING in str(warning_message.message):
        _FORKED_IN.append(nodeid or when)


@pytest.hookimpl(tryfirst=True)
def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if _FORKED_IN:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter) -> None:  # noqa: ANN001
    if _FORKED_IN:
        terminalreporter.write_line(
            f"FAILED: a multi-threaded process forked (Python's DeprecationWarning) in: "
            f"{', '.join(sorted(set(_FORKED_IN)))}", red=True)


@pytest.fixture(autouse=True)
def _close_pyplot_figures():
    """The plot functions make their figures through pyplot (so that a notebook shows
    them), which keeps each open until closed: close them after every test, so that the
    suite does not pile up figures (and matplotlib's more-than-20-figures warning)."""
    yield
    plt = sys.modules.get("matplotlib.pyplot")  # never imported here for a test that did not
    if plt is not None:
        plt.close("all")


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root (for scenario files and the CLI binary; never imported)."""
    return REPO


@pytest.fixture(scope="session")
def scenarios(repo: Path) -> Path:
    d = repo / "scenarios"
    if not d.is_dir():
        pytest.fail(f"no scenarios/ folder in {repo}: the tests need the repository's "
                    "scenario files")
    return d


def _executable(p: Path) -> bool:
    return p.is_file() and os.access(p, os.X_OK)


@pytest.fixture(scope="session")
def cli(repo: Path) -> Path:
    """The `quadgait` CLI binary, for the bit-for-bit tests against the Python package:
    $QUADGAIT_CLI if set (scripts/test-python.sh builds it and sets it); else, where cargo
    and the CLI crate are there, target/release/quadgait built (or brought up to date) with
    cargo here, so that it is the binary of this source tree; else target/release/quadgait
    or `quadgait` on PATH. Never skipped: without a binary the tests that need it fail,
    saying how to get one."""
    env = os.environ.get("QUADGAIT_CLI")
    if env:
        if not _executable(Path(env)):
            pytest.fail(f"QUADGAIT_CLI={env} is not an executable file")
        return Path(env)
    built = repo / "target" / "release" / "quadgait"
    cargo = shutil.which("cargo")
    if cargo and (repo / "crates" / "quadgait-cli").is_dir():
        proc = subprocess.run([cargo, "build", "--release", "-p", "quadgait-cli"], cwd=repo,
                              capture_output=True, text=True)
        if proc.returncode != 0:
            pytest.fail("cargo build --release -p quadgait-cli failed, so the CLI tests cannot "
                        f"run:\n{proc.stderr[-3000:]}")
        if not _executable(built):
            pytest.fail(f"cargo built the CLI but {built} is not there")
        return built
    for c in (built, Path(shutil.which("quadgait") or "")):
        if _executable(c):
            return c
    pytest.fail(
        "the quadgait CLI binary is needed by the bit-for-bit tests and none was found: "
        "install Rust (cargo) so that the tests build it, build it with "
        "`cargo build --release -p quadgait-cli`, or set QUADGAIT_CLI to its path"
    )


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Benchmarks (the tests that take pytest-benchmark's `benchmark` fixture) measure, they
    do not pass or fail: they are deselected from every run unless asked for, with
    `--benchmark-only` (timed: scripts/test-python.sh --bench) or `--benchmark-disable`
    (each run once, untimed, on small grids: a smoke test of the benchmark code)."""
    try:
        asked = bool(config.getoption("benchmark_only") or config.getoption("benchmark_disable"))
    except ValueError:  # pytest-benchmark not installed: no benchmark can run anyway
        asked = False
    if asked:
        return
    bench = [it for it in items if "benchmark" in getattr(it, "fixturenames", ())]
    if bench:
        config.hook.pytest_deselected(items=bench)
        items[:] = [it for it in items if "benchmark" not in getattr(it, "fixturenames", ())]


@pytest.fixture(scope="session")
def dask_client():
    """A real dask.distributed.LocalCluster with two worker processes (one thread each)
    and a Client on it, closed at the end of the session; every wait is bounded, so a
    cluster that cannot start fails the tests instead of hanging them."""
    import dask
    from dask import distributed

    with dask.config.set({"distributed.comm.timeouts.connect": "30s"}):
        cluster = distributed.LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        try:
            client = distributed.Client(cluster, timeout="60s")
            try:
                client.wait_for_workers(2, timeout=60)
                yield client
            finally:
                client.close(timeout=30)
        finally:
            cluster.close(timeout=30)
