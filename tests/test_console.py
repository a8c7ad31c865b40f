"""The `quadgait` command that `pip install` puts on the path is the Rust CLI (run inside
the extension): the same subcommands, the same bytes as the cargo-built binary, the same
clean stop on SIGINT. Shipped scenarios and sweeps can be named instead of a path."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import quadgait as qg


def _script() -> Path:
    exe = Path(sys.executable).parent / ("quadgait.exe" if sys.platform == "win32" else "quadgait")
    assert exe.is_file(), f"pip did not install the quadgait command next to {sys.executable}"
    return exe


def _files(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir())}


def test_the_console_command_is_the_rust_cli(tmp_path: Path, cli: Path, scenarios: Path) -> None:
    script = _script()
    for args in (["--version"], ["presets"]):
        a = subprocess.run([str(script), *args], capture_output=True, text=True, check=True)
        b = subprocess.run([str(cli), *args], capture_output=True, text=True, check=True)
        assert a.stdout == b.stdout, args
    scen = str(scenarios / "walk-to-trot.toml")
    subprocess.run([str(script), "run", scen, "-o", "a"], cwd=tmp_path, check=True,
                   capture_output=True)
    subprocess.run([str(cli), "run", scen, "-o", "b"], cwd=tmp_path, check=True,
                   capture_output=True)
    a, b = _files(tmp_path / "a"), _files(tmp_path / "b")
    assert sorted(a) == ["events.csv", "scenario.toml", "summary.json", "trace.csv"]
    assert a == b
    # Errors and exit codes as the binary's: one line, status 1 (2 for usage).
    bad = subprocess.run([str(script), "run", "no-such.toml"], capture_output=True, text=True)
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1, bad.stderr
    usage = subprocess.run([str(script), "merge"], capture_output=True, text=True)
    assert usage.returncode == 2 and "quadgait merge --help" in usage.stderr, usage.stderr


def test_sigint_stops_the_console_command_cleanly(tmp_path: Path) -> None:
    (tmp_path / "long.toml").write_text(
        'name = "long"\nduration = 20000.0\n[initial]\ngait = "trot"\n'
        '[speed]\nprofile = "constant"\nvalue = 3.0\n[output]\nevery = 1000\n'
    )
    p = subprocess.Popen([str(_script()), "run", "long.toml", "-o", "out/long"], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not any(n.name.startswith(".long.staging-") for n in (tmp_path / "out").glob(".*")):
        assert time.monotonic() < deadline and p.poll() is None, "the run did not start"
        time.sleep(0.01)
    time.sleep(0.2)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, (p.returncode, err)
    assert "stopped by SIGINT" in err and "Traceback" not in err, err
    assert [n.name for n in (tmp_path / "out").iterdir()] == [], "an interrupted run leaves nothing"


def test_shipped_scenarios_and_sweeps_can_be_named(scenarios: Path) -> None:
    names = qg.scenarios()
    on_disk = sorted(p.stem for p in scenarios.glob("*.toml"))
    assert sorted(names) == on_disk and names[0] == "default-ramp"
    for name in names:
        assert qg.load_scenario(name) == qg.load_scenario(scenarios / f"{name}.toml"), name
    by_name = qg.run_scenario("walk-to-trot")
    by_path = qg.run_scenario(scenarios / "walk-to-trot.toml")
    assert by_name.trace.tobytes() == by_path.trace.tobytes()
    assert qg.sweeps() == ["animals", "default-map", "ratio-and-mass"]
    sweeps_dir = scenarios.parent / "sweeps"
    for name in qg.sweeps():
        a, b = qg.Sweep(name), qg.Sweep(sweeps_dir / f"{name}.toml")
        assert (a.name, a.num_points, a.grid_keys, a.friction_threshold) == (
            b.name, b.num_points, b.grid_keys, b.friction_threshold), name
        assert repr(a.tasks()) == repr(b.tasks()), name
    with pytest.raises(qg.ScenarioError) as e:
        qg.run_scenario("walk-to-tro")
    assert "neither a file nor a shipped scenario" in str(e.value) and "walk-to-trot" in str(e.value)
    with pytest.raises(qg.SweepError) as e2:
        qg.Sweep("default-mapp")
    assert "default-map" in str(e2.value)
