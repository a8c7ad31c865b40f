"""The tables of VALIDATION.md's section "The controller on a MuJoCo body".

    python scripts/mujoco_study.py [--seconds 20] [--jobs 2] [--only steady,steps,legs,feet,slips]

Needs the quadgait wheel and `mujoco` (`pip install 'quadgait[mujoco]'`). Prints Markdown:

1. steady walk 1, trot 3 and gallop 9 m/s for `--seconds` on the MuJoCo body (1 % of the
   body per leg, pinned feet) beside the built-in plant;
2. the four speed steps of Figs. 10-13 (the scenario files' runs): switch speed and time
   on both bodies and in closed form, mean speed, height, pitch, peak force, energy;
3. the leg-mass study: 0.2, 1 and 3 % of the body per leg in each steady gait, with no
   compensation, with the legs' mass in the controller's model ("model") and with that
   plus a feed-forward of the legs' measured reaction on the trunk ("feedforward").

4. (``--only feet``) real feet: the pinned foot (min_norm), a 0.15 m flat sole and a point
   foot in MuJoCo's frictional contact (mu 0.8, contact_qp): steady walk 1 and trot 3 m/s
   for `--seconds` and the walk-to-trot step; speed, height, pitch, peak force, energy,
   switches, slip and scuffs from MuJoCo's contact forces and ankle positions.

5. (``--only slips``) where the walk-to-trot step's slides on real feet come from: the
   three largest per foot, with MuJoCo's pyramidal cone (the body's) and with its
   elliptic cone at impratio 10, each with the foot's speed over the ground as it lands
   and the leg's angle, rate and target.

Every run is deterministic: the same command prints the same tables.
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Dict, List, Tuple

import numpy as np

import quadgait as qg
from quadgait import mujoco as qm

STEADY = [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0)]
FRACTIONS = [0.002, 0.01, 0.03]


def _steady(args: Tuple[str, float, float, float, str]) -> Dict[str, Any]:
    gait, v, seconds, frac, comp = args
    r = qm.run(seconds, qg.Params(), gait, v, leg_mass_fraction=frac, compensation=comp)
    s = dict(r.summary)
    # The bound's pitch drop in flight: the least psi over steps with no foot down.
    contact = np.stack([r[f"contact_{n}"] for n in qg.LEG_NAMES], axis=1) > 0.5
    flight = ~contact.any(axis=1)
    s["flight_pitch_min"] = float(r["psi"][flight].min()) if flight.any() else math.nan
    # The trunk's change of forward speed in the step a foot touches down.
    xdot = r["xdot"]
    td = [int(round(e.time / qg.Params().dt)) - 1 for e in r.events if e.kind == "touch_down"]
    jumps = [xdot[k] - xdot[k - 1] for k in td if 1 <= k < len(xdot)]
    s["touchdown_dxdot"] = float(np.mean(jumps)) if jumps else math.nan
    # In a periodic steady state the mean external force is zero, and the controller's
    # mean forward force is B_X (v_d - mean v): the speed lost is the mean of (commanded
    # minus weld) F_X over B_X. The legs' share of the trunk's forward force, per step.
    fx_w = sum(r[f"weld_fx_{n}"] for n in qg.LEG_NAMES)
    fx_c = sum(r[f"force_x_{n}"] * r[f"contact_{n}"] for n in qg.LEG_NAMES)
    s["deficit_from_forces"] = float(np.mean(fx_c - fx_w)) / qg.Params().control.b_x
    return s


FEET = [("pinned", {}),
        ("contact", {"distribution": "contact_qp", "friction": 0.8, "foot_length": 0.15}),
        ("point", {"distribution": "contact_qp", "friction": 0.8, "ankle_torque": False})]


def _feet(args: Tuple[Any, ...]) -> Dict[str, Any]:
    foot, gait, v, seconds = args[:4]
    kw = dict(dict(FEET)[foot])
    if len(args) > 4:  # the margins the controller is told, or another law
        qm.COP_MARGIN, qm.FRICTION_MARGIN, kw["distribution"] = args[4:]
    prof = qg.SpeedProfile.steps(1.0, [(2.0, 3.0)]) if v == "step" else v
    r = qm.run(seconds, qg.Params(**kw), gait, prof, foot=foot)
    s = dict(r.summary)
    # The speed loss by the momentum balance: mean (commanded - ground) F_X / B_X, the
    # ground's split into stance feet and feet out of stance (scuffs).
    legs = qg.LEG_NAMES
    stance = [np.concatenate([[c[0]], c[:-1]]) for c in (r[f"contact_{n}"] for n in legs)]
    fx_c = sum(r[f"force_x_{n}"] * st for n, st in zip(legs, stance))
    fx_st = sum(r[f"weld_fx_{n}"] * st for n, st in zip(legs, stance))
    fx_sw = sum(r[f"weld_fx_{n}"] * (1 - st) for n, st in zip(legs, stance))
    bx = qg.Params().control.b_x
    s["loss_stance"] = float(np.mean(fx_c - fx_st)) / bx
    s["loss_scuff"] = float(-np.mean(fx_sw)) / bx
    fy = sum(r[f"weld_fy_{n}"] for n in qg.LEG_NAMES)
    s["mean_fy_over_weight"] = float(np.mean(fy)) / (qg.Params().body.mass
                                                      * qg.Params().body.gravity * 1.04)
    return s


def _slides(args: Tuple[str, str]) -> List[Dict[str, Any]]:
    """The walk-to-trot step on real feet, stepped here to see each stance's slide: per
    stance, the largest distance of the ankle (MuJoCo's ``xpos``) from where it touched
    down, how much of it came in the first 20 ms, the foot's speed over the ground in
    its first millisecond of contact, and the leg's angle, angular rate and hip target at
    touch-down. ``friction`` "pyramidal" is the body's MuJoCo default (impratio 1),
    "elliptic" MuJoCo's elliptic cone with impratio 10 (stiffer friction)."""
    import mujoco

    foot, friction = args
    body = qm.MujocoBody(qg.Params(**dict(FEET)[foot]), "walk", 1.0, foot=foot)
    if friction == "elliptic":
        body.model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        body.model.opt.impratio = 10.0
    dt = body.dt
    open_: List[Any] = [None] * 4
    done: List[Dict[str, Any]] = []
    for k in range(int(round(8.0 / dt))):
        was = list(body.contact)
        cmd = body.step(1.0 if k * dt < 2.0 else 3.0)
        x = body.ankles()[:, 0]
        q, qv = body.data.qpos, body.data.qvel
        for i in range(4):
            if body.contact[i] and not was[i]:
                open_[i] = {"leg": qg.LEG_NAMES[i], "touch_down": body.time, "x0": x[i],
                            "slide": 0.0, "early": 0.0, "first_ms": None,
                            "theta": q[3 + 3 * i] - q[2], "theta_rate": qv[3 + 3 * i] - qv[2],
                            "target": cmd.hip_target[i]}
            elif body.contact[i] and open_[i] is not None:
                o = open_[i]
                d = abs(x[i] - o["x0"])
                if o["first_ms"] is None:
                    o["first_ms"] = d / dt
                o["slide"] = max(o["slide"], d)
                if body.time - o["touch_down"] <= 0.02 + 1e-9:
                    o["early"] = o["slide"]
            if was[i] and not body.contact[i] and open_[i] is not None:
                open_[i]["lift_off"] = body.time
                done.append(open_[i])
                open_[i] = None
        if body.halted is not None:
            break
    return sorted(done, key=lambda o: -o["slide"])[:3]


def _step_case(args: Tuple[Any, float]) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    case, frac = args
    prof = qg.SpeedProfile.steps(case.before, [(case.at, case.after)])
    r = qm.run(case.duration, qg.Params(), case.gait, prof, leg_mass_fraction=frac)
    ref = qg.Simulator(qg.Params(), gait=case.gait, speed=case.before).run(case.duration,
                                                                           speed=prof)
    return r.summary, qm.plant_summary(ref)


def _sw(s: Dict[str, Any]) -> str:
    if not s["switches"]:
        return "none"
    return "; ".join(f"{w['from_name']} -> {w['to_name']} at {w['speed']:.4f} m/s, "
                     f"{w['time']:.3f} s" for w in s["switches"])


def _row(name: str, s: Dict[str, Any]) -> str:
    return (f"| {name} | {s['mean_speed']:.4f} | {s['height_min']:.3f} - {s['height_max']:.3f}"
            f" | {s['pitch_min']:.4f} - {s['pitch_max']:.4f} | {s['peak_force']:.2f} | "
            f"{s['measured_per_m']:.0f} | {s['cost_of_transport']:.3f} |")


HEAD = ("| run | mean speed (m/s) | trunk height (m) | pitch psi (rad) | peak F_Y / mg | "
        "energy eq (3)+(14) (J/m) | cost of transport |\n|---|---|---|---|---|---|---|")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="steady runs, s")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--only", default="steady,steps,legs,feet", help="tables to print")
    a = ap.parse_args()
    only = set(a.only.split(","))
    pool = ProcessPoolExecutor(a.jobs)
    p = qg.Params()

    if "steady" in only:
        print(f"### Steady gaits, {a.seconds:g} s (1 % of the body per leg)\n")
        print(HEAD)
        mj = list(pool.map(_steady, [(g, v, a.seconds, 0.01, "none") for g, v in STEADY]))
        extra = []
        for (g, v), s in zip(STEADY, mj):
            ref = qm.plant_summary(qg.Simulator(p, gait=g, speed=v).run(a.seconds))
            print(_row(f"{g} {v:g} m/s, built-in", ref))
            print(_row(f"{g} {v:g} m/s, MuJoCo", s))
            extra.append((g, v, s))
        print("\n| run | halted | switches | least weld F_Y (N) | weld pulls | touch-down "
              "foot Y (m) | trunk speed change at a touch-down (m/s) |\n|---|---|---|---|---|"
              "---|---|")
        for g, v, s in extra:
            print(f"| {g} {v:g} m/s | {s['halted']} | {_sw(s)} | {s['weld_min_fy']:.0f} | "
                  f"{s['weld_pulls']} | {s['touchdown_height_min']:+.3f} to "
                  f"{s['touchdown_height_max']:+.3f} | {s['touchdown_dxdot']:+.4f} |")
        print()

    if "steps" in only:
        print("### The speed steps of Figs. 10-13 (1 % of the body per leg)\n")
        cases = qg.paper_speed_steps()
        model = qg.Model(p)
        names = list(p.gait_names)
        res = list(pool.map(_step_case, [(c, 0.01) for c in cases]))
        print("| step | closed form (m/s) | built-in: switch | MuJoCo: switch | MuJoCo weld "
              "pulls (least F_Y, N) |\n|---|---|---|---|---|")
        for c, (s, ref) in zip(cases, res):
            up, down = model.predicted_switch_speeds[names.index(c.gait)]
            want = up if names.index(c.to) > names.index(c.gait) else down
            print(f"| {c.name} ({c.before:g} -> {c.after:g} m/s at {c.at:g} s) | {want:.4f} | "
                  f"{_sw(ref)} | {_sw(s)} | {s['weld_pulls']} ({s['weld_min_fy']:.0f}) |")
        print()
        print(HEAD)
        for c, (s, ref) in zip(cases, res):
            print(_row(f"{c.name}, built-in", ref))
            print(_row(f"{c.name}, MuJoCo", s))
        print()

    if "legs" in only:
        print(f"### Leg mass, steady gaits, {a.seconds:g} s\n")
        jobs = [(g, v, a.seconds, f, comp) for g, v in STEADY for f in FRACTIONS
                for comp in qm.COMPENSATIONS]
        res2 = list(pool.map(_steady, jobs))
        print("| gait | leg mass per leg | compensation | mean speed / command - 1 | "
              "mean (commanded - weld) F_X / B_X | "
              "trunk height min (m) | pitch psi range (rad) | least psi in flight (rad) | "
              "speed change at a touch-down (m/s) |\n|---|---|---|---|---|---|---|---|---|")
        for (g, v, _, f, comp), s in zip(jobs, res2):
            if s["halted"]:
                print(f"| {g} {v:g} m/s | {f * 100:g} % | {comp} | halted: {s['halted']} "
                      "| | | | | |")
                continue
            fl = s["flight_pitch_min"]
            print(f"| {g} {v:g} m/s | {f * 100:g} % ({s['leg_mass']:g} kg) | {comp} | "
                  f"{(s['mean_speed'] / v - 1) * 100:+.2f} % | "
                  f"{-s['deficit_from_forces'] / v * 100:+.2f} % | {s['height_min']:.3f} | "
                  f"{s['pitch_min']:.4f} - {s['pitch_max']:.4f} | "
                  f"{'-' if math.isnan(fl) else f'{fl:.4f}'} | {s['touchdown_dxdot']:+.4f} |")
        print()
    if "feet" in only:
        print(f"### Real feet: steady gaits {a.seconds:g} s, the walk-to-trot step 8 s "
              "(1 % of the body per leg)\n")
        jobs3 = [(foot, g, v, a.seconds if v != "step" else 8.0) for foot, _ in FEET
                 for g, v in (("walk", 1.0), ("trot", 3.0), ("walk", "step"))]
        res3 = list(pool.map(_feet, jobs3))
        print("| foot | run | held | mean speed (m/s) | trunk height (m) | pitch psi (rad) | "
              "peak F_Y / mg | mean sum F_Y / robot weight | energy eq (3)+(14) (J/m) | "
              "switches | slip max / median (m) | scuff steps |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|")
        for (foot, g, v, sec), s in zip(jobs3, res3):
            run_name = "walk 1 -> 3 m/s at 2 s" if v == "step" else f"{g} {v:g} m/s"
            held = "yes" if s["halted"] is None else f"no: {s['halted']} at {s['duration']:.2f} s"
            print(f"| {foot} | {run_name}, {sec:g} s | {held} | {s['mean_speed']:.4f} | "
                  f"{s['height_min']:.3f} - {s['height_max']:.3f} | "
                  f"{s['pitch_min']:.4f} - {s['pitch_max']:.4f} | {s['peak_force']:.2f} | "
                  f"{s['mean_fy_over_weight']:.4f} | {s['measured_per_m']:.0f} | {_sw(s)} | "
                  f"{s['slip_max']:.3f} / {s['slip_median']:.3f} | {s['scuff_steps']} |")
        print()
        print("| foot | run | mean speed / command - 1 | mean (commanded - stance feet's) "
              "F_X / B_X, of the command | mean scuffing feet's -F_X / B_X, of the command |"
              "\n|---|---|---|---|---|")
        for (foot, g, v, sec), s in zip(jobs3, res3):
            if v == "step":
                continue
            print(f"| {foot} | {g} {v:g} m/s | {(s['mean_speed'] / v - 1) * 100:+.2f} % | "
                  f"{-s['loss_stance'] / v * 100:+.2f} % | {-s['loss_scuff'] / v * 100:+.2f} % |")
        print()
        print("### What the margins buy: the 0.15 m sole, mu 0.8, 10 s\n")
        jobs4 = [("contact", g, v, 10.0, cop, fr, law) for g, v in (("walk", 1.0), ("trot", 3.0))
                 for cop, fr, law in ((1.0, 1.0, "contact_qp"), (0.8, 0.9, "contact_qp"),
                                      (0.6, 0.75, "contact_qp"), (0.4, 0.6, "contact_qp"),
                                      (1.0, 1.0, "min_norm"))]
        res4 = list(pool.map(_feet, jobs4))
        print("| run | law | CoP margin | friction margin | held | mean speed (m/s) | pitch psi "
              "(rad) | peak F_Y / mg | slip max / median (m) | scuff steps |\n"
              "|---|---|---|---|---|---|---|---|---|---|")
        for (foot, g, v, sec, cop, fr, law), s in zip(jobs4, res4):
            held = "yes" if s["halted"] is None else f"no: {s['halted']} at {s['duration']:.2f} s"
            print(f"| {g} {v:g} m/s | {law} | {cop:g} | {fr:g} | {held} | "
                  f"{s['mean_speed']:.4f} | {s['pitch_min']:.4f} - {s['pitch_max']:.4f} | "
                  f"{s['peak_force']:.2f} | {s['slip_max']:.3f} / {s['slip_median']:.3f} | "
                  f"{s['scuff_steps']} |")
        print()
    if "slips" in only:
        print("### Where the speed step's slides come from: walk 1 -> 3 m/s at 2 s, 8 s\n")
        jobs5 = [(foot, fr) for foot in ("contact", "point") for fr in ("pyramidal", "elliptic")]
        print("| foot | MuJoCo friction | leg | touch-down (s) | stance (s) | slide (m) | of it "
              "in the first 20 ms (m) | foot speed over the ground, first ms (m/s) | leg angle "
              "(rad) | its rate (rad/s) | hip target (rad) |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|")
        for (foot, fr), rows in zip(jobs5, pool.map(_slides, jobs5)):
            for o in rows:
                stance = o.get("lift_off", float("nan")) - o["touch_down"]
                print(f"| {foot} | {fr} | {o['leg']} | {o['touch_down']:.3f} | {stance:.3f} | "
                      f"{o['slide']:.4f} | {o['early']:.4f} | {o['first_ms'] or 0.0:.1f} | "
                      f"{o['theta']:.3f} | {o['theta_rate']:.2f} | {o['target']:.3f} |")
        print()
    pool.shutdown()


if __name__ == "__main__":
    main()
