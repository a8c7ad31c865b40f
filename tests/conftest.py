"""Shared fixtures. The tests run against the *installed* quadgait package (see
scripts/test-python.sh): nothing here puts the source tree on sys.path."""

from __future__ import annotations

import logging
import os
import shutil
from pathlib import Path

import pytest

# Agg before anything imports matplotlib: the plot tests must not need a display.
os.environ.setdefault("MPLBACKEND", "Agg")

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root (for scenario files and the CLI binary; never imported)."""
    return REPO


@pytest.fixture(scope="session")
def scenarios(repo: Path) -> Path:
    d = repo / "scenarios"
    if not d.is_dir():
        pytest.skip(f"no scenarios/ folder in {repo}")
    return d


@pytest.fixture(scope="session")
def cli(repo: Path) -> Path:
    """The `quadgait` CLI binary: $QUADGAIT_CLI, else target/release/quadgait, else on
    PATH. scripts/test-python.sh builds it first."""
    env = os.environ.get("QUADGAIT_CLI")
    candidates = [Path(env)] if env else []
    candidates.append(repo / "target" / "release" / "quadgait")
    which = shutil.which("quadgait")
    if which:
        candidates.append(Path(which))
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.skip(
        "the quadgait CLI binary is not built (cargo build --release -p quadgait-cli, "
        "or set QUADGAIT_CLI); scripts/test-python.sh builds it"
    )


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
