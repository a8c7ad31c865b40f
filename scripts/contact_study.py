"""The contact-aware force distribution on the built-in plant: which gaits hold, and at
what cost, with forces a real foot can deliver (docs/MODEL.md section 6).

    python scripts/contact_study.py

Prints the Markdown tables of VALIDATION.md's section "Forces a real foot can deliver":
for the paper's law and for `control.distribution = "contact_qp"` with friction 0.8 on a
0.15 m foot and on point feet (no ankle torque), steady runs of 20 s at v0 and the four
speed steps of Figs. 10-13; then, for a gait that falls, the feet and friction it takes.
Every number is measured by stepping `quadgait.Simulator` (the default body otherwise).
"""

from __future__ import annotations

import numpy as np

import quadgait as qg

CASES = {
    "min_norm (the paper's)": {},
    "contact_qp, mu 0.8, 0.15 m foot": dict(distribution="contact_qp", friction=0.8,
                                            foot_length=0.15),
    "contact_qp, mu 0.8, point feet": dict(distribution="contact_qp", friction=0.8,
                                           ankle_torque=False),
}
STEADY = [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0)]
STEPS = [("walk", 1.0, 3.0, 2.0), ("trot", 3.0, 9.0, 2.0), ("gallop", 9.0, 3.0, 1.0),
         ("trot", 3.0, 1.0, 2.0)]


def run(p: qg.Params, gait: str, speed, duration: float) -> dict:
    """Steps a run, collecting what the summary does not hold: the shortfall (over steps
    with a leg in stance, as a fraction of body weight, the moment over the largest hip
    offset), pitch, centre of pressure and friction ratio."""
    sim = qg.Simulator(p, gait=gait, speed=speed(0.0))
    weight = p.body.mass * p.body.gravity
    lm = max(abs(x) for x in p.body.hip_offset)
    short, psi, cop, fr, switches = [], [], 0.0, 0.0, []
    x0 = sim.state.position[0]
    energy0 = None
    n = round(duration / p.dt)
    fell = None
    for _ in range(n):
        r = sim.step(speed(sim.time))
        c = r.command
        if r.contact.any():
            s = c.shortfall
            short.append(np.sqrt(s[0] ** 2 + s[1] ** 2 + (s[2] / lm) ** 2) / weight)
        psi.append(sim.state.position[2])
        act = r.active & (r.force[:, 1] > 0)
        if act.any():
            cop = max(cop, float(np.max(np.abs(r.tau[act, 2]) / r.force[act, 1])))
            fr = max(fr, float(np.max(r.friction_ratio[act])))
        if r.switch is not None:
            switches.append(f"{r.switch.from_name}->{r.switch.to_name} at {r.switch.speed:.3f} m/s, {r.switch.time:.2f} s")
        if r.halted is not None:
            fell = (r.halted, sim.time)
            break
    st = sim.get_state()
    slot = {s[0]: i for i, s in enumerate(qg.State.layout())}
    dist = st[slot["energy_distance"]]
    e = st[slot["energy_model"]] / dist if dist > 0 else float("nan")
    return dict(fell=fell, short=np.array(short), psi=np.array(psi), cop=cop, fr=fr,
                switches=switches, energy=e, speed=dist / sim.time)


def main() -> None:
    for name, kw in CASES.items():
        p = qg.Params(**kw)
        print(f"\n**{name}**\n")
        print("| run | held | mean speed, m/s | energy per distance, J/m | pitch range, rad "
              "| shortfall mean / max, of body weight | CoP max, m | friction ratio max | switches |")
        print("|---|---|---|---|---|---|---|---|---|")
        rows = [(f"{g} at {v:g} m/s, 20 s", g, (lambda t, v=v: v), 20.0) for g, v in STEADY]
        rows += [(f"step {g} {a:g} -> {b:g} m/s at {t0:g} s, 8 s", g, qg.speed_step(a, b, t0).at, 8.0)
                 for g, a, b, t0 in STEPS]
        for label, g, sp, dur in rows:
            r = run(p, g, sp, dur)
            held = "yes" if r["fell"] is None else f"no: {r['fell'][0]} at {r['fell'][1]:.2f} s"
            print(f"| {label} | {held} | {r['speed']:.3f} | {r['energy']:.1f} "
                  f"| {np.ptp(r['psi']):.4f} | {r['short'].mean():.2e} / {r['short'].max():.2f} "
                  f"| {r['cop']:.3f} | {r['fr']:.3f} | {'; '.join(r['switches']) or '-'} |")
    print("\n**What the gallop at 9 m/s takes (contact_qp, 20 s)**\n")
    print("| friction | foot length, m | held | mean speed, m/s | switches | shortfall mean, of body weight |")
    print("|---|---|---|---|---|---|")
    for mu in [0.8, 1.5]:
        for foot in [0.15, 0.3, 0.6, 1.2, 2.5]:
            p = qg.Params(distribution="contact_qp", friction=mu, foot_length=foot)
            r = run(p, "gallop", lambda t: 9.0, 20.0)
            held = "yes" if r["fell"] is None else f"no ({r['fell'][1]:.1f} s)"
            print(f"| {mu} | {foot} | {held} | {r['speed']:.3f} | {len(r['switches'])} "
                  f"| {r['short'].mean():.2e} |")


if __name__ == "__main__":
    main()
