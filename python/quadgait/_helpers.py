"""Small pure-Python helpers: the paper's speed steps and the closed-form switch speeds."""

from __future__ import annotations

import math
from typing import NamedTuple

from . import _core
from ._core import SpeedProfile


def speed_step(before: float, after: float, at: float) -> SpeedProfile:
    """A speed command that jumps from ``before`` to ``after`` (m/s) at time ``at`` (s)."""
    return SpeedProfile.steps(before, [(at, after)])


def switch_speed_ratios(ratio: float = 1.2) -> tuple[float, float]:
    """Closed form of docs/MODEL.md section 8: the rule leaves a gait upward at ``x_up * v0`` and
    downward at ``v0 / x_up``, where ``x + 1/x = 2 ratio``, so
    ``x_up = ratio + sqrt(ratio**2 - 1)``. Returns ``(x_up, 1 / x_up)``."""
    if not (isinstance(ratio, (int, float)) and math.isfinite(ratio) and ratio >= 1.0):
        raise ValueError(f"ratio must be a finite number >= 1, got {ratio!r}")
    up = ratio + math.sqrt(ratio * ratio - 1.0)
    return up, 1.0 / up


class SpeedStepCase(NamedTuple):
    """One of the paper's speed-step experiments (Figs. 10-13), as its scenario file
    (``scenarios/*.toml``) defines it."""

    name: str
    """Short name, for example ``"walk-trot"`` (the starting gait and the gait reached)."""
    gait: str
    """Gait the run starts in."""
    before: float
    """Speed before the step, m/s (the starting gait's v0)."""
    after: float
    """Speed after the step, m/s."""
    at: float
    """Time of the step, s."""
    to: str
    """Gait the rule should switch to."""
    duration: float
    """Simulated time of the paper's run, s."""

    def profile(self) -> SpeedProfile:
        """The speed command of this case."""
        return speed_step(self.before, self.after, self.at)


def paper_speed_steps() -> list[SpeedStepCase]:
    """The four speed steps of Figs. 10-13, read from the scenario files embedded in the
    extension (the repository's ``scenarios/*.toml``, the same runs as the CLI's and the
    figures'): with the default parameters (v0 = 1, 3, 9 m/s for walk, trot, gallop),
    1 -> 3 m/s at 2 s (walk to trot), 3 -> 9 at 2 s (trot to gallop), 9 -> 3 at 1 s
    (gallop to trot), 3 -> 1 at 2 s (trot to walk), 8 s each."""
    cases = []
    for e in _core.paper_experiments():
        to = e["switches_to"]
        if to is None:
            continue  # a steady run (Fig. 9)
        s = e["scenario"]
        speed = s["speed"]
        (step,) = speed["steps"]
        gait = s["initial"]["gait"]
        cases.append(SpeedStepCase(f"{gait}-{to}", gait, float(speed["initial"]),
                                   float(step["speed"]), float(step["time"]), to,
                                   float(s["duration"])))
    return cases
