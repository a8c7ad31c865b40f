"""The README's ten-line example runs as printed."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib  # noqa: F401  (in the test extra: a missing one is an error, not a skip)
import pytest

EXAMPLE = '''
import quadgait as qg
from quadgait import plot

sim = qg.Simulator(gait="walk", speed=1.0)               # steady walk at v0 = 1 m/s
step = qg.SpeedProfile.steps(1.0, [(2.0, 3.0)])          # command 3 m/s from t = 2 s
result = sim.run(6.0, speed=step)                        # 6000 steps in Rust, numpy out
for s in result.switches:
    print(f"{s.time:.3f} s: {s.from_name} -> {s.to_name} at {s.speed:.3f} m/s")
plot.transition(result).savefig("walk-to-trot.png")      # speed, hip angles, footfall
'''


def test_readme_example_runs(tmp_path: Path, capsys) -> None:
    lines = [l for l in EXAMPLE.strip().splitlines() if l.strip()]
    assert len(lines) <= 10
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(EXAMPLE, "README example", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "walk -> trot at 1.86" in out
    assert (tmp_path / "walk-to-trot.png").stat().st_size > 10_000
