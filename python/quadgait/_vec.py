"""``quadgait.VecSimulator``: many simulations stepped in lockstep in Rust."""

from __future__ import annotations

from typing import NamedTuple, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _core

SpeedsArg = Union[float, Sequence[float], "npt.NDArray[np.float64]", None]


class VecStep(NamedTuple):
    """What ``VecSimulator.step`` and ``run`` return: arrays over the members."""

    observation: npt.NDArray[np.float64]
    """Shape (n, k): one row per member, slots as ``VecSimulator.observation_layout()``."""
    energy_rate: npt.NDArray[np.float64]
    """Shape (n,): model energy rate over the last step, W (eq (1) E(v, beta) v)."""
    distance: npt.NDArray[np.float64]
    """Shape (n,): forward distance travelled since the start, m."""
    gait: npt.NDArray[np.int64]
    """Shape (n,): ladder index of each member's gait."""
    halted: npt.NDArray[np.bool_]
    """Shape (n,): True for a member that halted (fell, slipped, diverged) in or before
    the step; with ``autoreset`` it has already started again."""


class VecSimulator(_core.VecSimulator):
    """n simulations of the model stepped in lockstep in Rust, over the cores.

    ``VecSimulator(n, params=None, gait="walk", speed=1.0, *, autoreset=False)``: ``params``
    one ``Params`` for all or a list of ``n``; ``gait`` a name or ladder index (or a list
    of ``n``); ``speed`` in m/s, a number or an array of ``n``.

    - ``step(speeds=None)`` advances every member one ``params.dt`` (the GIL released) and
      returns a ``VecStep`` of arrays; no Python object per member.
    - ``run(duration, speeds=None)`` steps whole batches in Rust (``speeds``: a number,
      an array of ``n``, or a ``SpeedProfile`` read on each member's clock).
    - ``get_state(i)`` / ``set_state(i, v)`` / ``state(i)`` / ``reset(i=None)`` per member,
      as on ``Simulator``.

    Member ``i`` is, bit for bit, a ``Simulator`` started alike and given the same speeds.
    A member that halts stops (its row stays as it was) and the others go on; with
    ``autoreset=True`` it starts again from its start at the end of that step.
    """

    def step(self, speeds: SpeedsArg = None) -> VecStep:
        """One step of ``params.dt`` of every member at ``speeds`` (m/s; default: each
        member's last commanded speed). Raises ``ParamError`` naming ``speeds[i]`` for a
        speed outside [0, MAX_SPEED] or NaN, and for a wrong shape."""
        return VecStep(*self._step(speeds))

    def run(self, duration: float, speeds: Union[SpeedsArg, _core.SpeedProfile] = None) -> VecStep:
        """``duration`` seconds (rounded to whole steps) of every member; returns the
        ``VecStep`` of the last step. Nothing is recorded on the way."""
        return VecStep(*self._run(duration, speeds))


__all__ = ["VecSimulator", "VecStep"]
