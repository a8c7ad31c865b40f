"""One step of this model beside one MuJoCo step of a planar quadruped, in the same run.

    python scripts/bench_mujoco.py [--seconds 10] [--repeat 15]

Needs the quadgait wheel and `mujoco` (PyPI; the `mujoco` extra). Prints a Markdown
table for BENCHMARKS.md: the median and best time per step over `--repeat` runs of
`--seconds` of model time (1 ms steps) for

- quadgait's core step, timed inside Rust (`_core._native_run_seconds`: the
  `Simulator::run_for` loop, nothing recorded), in walk, trot and gallop at v0;
- `Simulator.run()` from Python (every step recorded into the trace array);
- one `Simulator.step()` call from Python, and one `Simulator.advance()` call (the same
  step, no `StepResult` built);
- `mujoco.mj_step(model, data, nstep)` (the loop in C) on the MJCF below: a planar trunk
  (slide x, slide z, pitch hinge) of the default body's mass and inertia, four legs of a
  hip hinge and a knee slide each (11 degrees of freedom), spherical feet in frictional
  contact with the ground, PD position servos holding a standing pose, timestep 1 ms. All
  four feet are in contact, so MuJoCo solves its contact constraints every step.

MuJoCo's model is not the same model (it has leg masses, soft contacts, a constraint
solver); the comparison answers "what does a step cost in the engine a user would
otherwise write this in", not "which is faster at the same physics".
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import mujoco
import quadgait as qg
from quadgait import _core

# The default body (docs/MODEL.md section 10): mass 400 kg, pitch inertia 100 kg m^2,
# hips 0.5 m fore and aft of the centre of mass, leg length 1.2 m. Leg segments are light
# (1 % of the body each), as in the paper's massless legs.
MJCF = """
<mujoco model="planar_quadruped">
  <option timestep="0.001" gravity="0 0 -9.8" integrator="implicitfast"/>
  <default>
    <joint damping="1"/>
    <geom friction="1 0.005 0.0001" contype="1" conaffinity="1"/>
    <position kp="20000" kv="400"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="100 5 0.1"/>
    <body name="trunk" pos="0 0 1.25">
      <joint name="x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="z" type="slide" axis="0 0 1" damping="0"/>
      <joint name="pitch" type="hinge" axis="0 1 0" damping="0"/>
      <inertial pos="0 0 0" mass="400" diaginertia="20 100 100"/>
      <geom type="box" size="0.6 0.2 0.1" contype="0" conaffinity="0"/>
      LEGS
    </body>
  </worldbody>
  <actuator>
    ACTUATORS
  </actuator>
</mujoco>
"""

LEG = """
      <body name="{n}" pos="{x} {y} 0">
        <joint name="{n}_hip" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 -0.3" mass="4" diaginertia="0.1 0.1 0.01"/>
        <body name="{n}_shank" pos="0 0 -0.6">
          <joint name="{n}_knee" type="slide" axis="0 0 1" range="-0.3 0.3"/>
          <inertial pos="0 0 -0.3" mass="0.5" diaginertia="0.01 0.01 0.001"/>
          <geom name="{n}_foot" type="sphere" pos="0 0 -0.62" size="0.03"/>
        </body>
      </body>"""


def mjcf() -> str:
    legs = []
    acts = []
    for n, x, y in [("LF", 0.5, 0.15), ("RF", 0.5, -0.15), ("LH", -0.5, 0.15),
                    ("RH", -0.5, -0.15)]:
        legs.append(LEG.format(n=n, x=x, y=y))
        acts.append(f'<position joint="{n}_hip"/>')
        acts.append(f'<position joint="{n}_knee" kp="100000" kv="2000"/>')
    return MJCF.replace("LEGS", "".join(legs)).replace("ACTUATORS", "\n    ".join(acts))


def per_step(times: list[float], steps: int) -> tuple[float, float]:
    """(median, best) seconds per step."""
    return statistics.median(times) / steps, min(times) / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="model time per run, s")
    ap.add_argument("--repeat", type=int, default=15, help="runs per figure")
    args = ap.parse_args()
    steps = round(args.seconds / 0.001)
    rows: list[tuple[str, float, float]] = []

    for gait, v in [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0)]:
        _core._native_run_seconds(args.seconds, gait, v)  # warm-up
        t = [_core._native_run_seconds(args.seconds, gait, v) for _ in range(args.repeat)]
        rows.append((f"quadgait core step, {gait} at {v:g} m/s (timed in Rust)",
                     *per_step(t, steps)))

    sim = qg.Simulator(gait="trot", speed=3.0)
    t = []
    for _ in range(args.repeat):
        sim.reset()
        t0 = time.perf_counter()
        sim.run(args.seconds)
        t.append(time.perf_counter() - t0)
    rows.append(("quadgait `Simulator.run()`, trot, every step recorded", *per_step(t, steps)))

    for name, what in [("step", "call"), ("advance", "call (no result built)")]:
        sim.reset()
        call = getattr(sim, name)
        t = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            for _ in range(steps):
                call(3.0)
            t.append(time.perf_counter() - t0)
            sim.reset()
        rows.append((f"quadgait `Simulator.{name}()` {what}, trot", *per_step(t, steps)))

    m = mujoco.MjModel.from_xml_string(mjcf())
    d = mujoco.MjData(m)
    assert m.nv == 11, m.nv
    mujoco.mj_step(m, d, nstep=2000)  # settle onto the feet
    assert d.ncon == 4, f"expected the four feet in contact, got {d.ncon} contacts"
    start = (d.qpos.copy(), d.qvel.copy())
    t = []
    for _ in range(args.repeat):
        d.qpos[:], d.qvel[:] = start
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=steps)
        t.append(time.perf_counter() - t0)
    assert d.ncon == 4 and abs(d.qpos[1]) < 0.2, "the MuJoCo quadruped did not stand"
    rows.append((f"MuJoCo {mujoco.__version__} `mj_step`, planar quadruped "
                 f"(nv = {m.nv}, {d.ncon} contacts)", *per_step(t, steps)))

    print(f"Machine: {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}, {args.repeat} runs of {steps} steps\n")
    print("| step | median | best |")
    print("|---|---|---|")
    for name, med, best in rows:
        print(f"| {name} | {med * 1e9:,.0f} ns | {best * 1e9:,.0f} ns |")


if __name__ == "__main__":
    main()
