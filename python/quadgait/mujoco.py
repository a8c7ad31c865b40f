"""The controller on a MuJoCo body: the model's trunk on four legs with mass, feet pinned
or in MuJoCo's frictional contact.

``quadgait.mujoco`` (extra ``mujoco``, from PyPI) builds a MuJoCo model from ``Params``
and drives it with the unchanged ``Controller``::

    import quadgait as qg
    from quadgait import mujoco as qm

    run = qm.run(20.0, gait="trot", speed=3.0)            # 1 % of the body per leg
    run.summary["mean_speed"], run.halted, run.summary["weld_min_fy"]
    run = qm.run(10.0, gait="walk", speed=qg.SpeedProfile.steps(1.0, [(2.0, 3.0)]))
    run.switches                                          # [Event(kind='switch', ...)]
    xml = qm.mjcf(qg.Params(), leg_mass_fraction=0.01)    # the MJCF alone

**The body** (``mjcf``). MuJoCo's z is the model's Y, its x the model's X. A planar trunk
(slide x, slide z, a pitch hinge) with ``body.mass`` and ``body.inertia``; hips at
``body.hip_offset``; each leg a hip hinge, a length slide (the model's prismatic knee) and
an ankle hinge to a small foot body. Leg mass: ``leg_mass_fraction`` of ``body.mass`` per
leg (default 0.01), half in an upper segment (hip to half the nominal length ``Y_d``,
turning with the hip), 0.4 in a lower segment (the lowest ``Y_d / 2``, sliding with the
knee), 0.1 in the foot (at least ``FOOT_MIN_MASS``). The legs add to the trunk's mass: the trunk alone is the model's
body. Motors apply ``T_h``, ``T_k``, ``T_a``; the timestep is ``params.dt``; contacts are
off (the model's swing feet are not tested against the ground either).

**Joint signs.** ``psi = pi/2 + q_pitch`` (hinge axis -y: nose up positive), ``theta_i =
q_hip_i - q_pitch`` (hip axis +y: foot behind the hip positive), ``r_i = Y_d + q_knee_i``
(slide along the leg, positive lengthens), ``q_ankle_i = theta_i - foot angle`` (axis -y),
so the model's joint coordinates ``q_h = q_hip + pi/2``, ``q_k = r``, ``q_a = q_ankle``
(foot level) take the model's efforts as MuJoCo generalized forces unchanged.

**The pinned foot** (``foot="pinned"``, the paper's appendix A). At touch-down a weld
between the foot and a mocap anchor placed at the foot's current pose (``relpose`` the
identity, so MuJoCo does not weld at the model's starting offset) is switched on; at
lift-off it is released. The weld's force on the foot is the ground force; its vertical
part is recorded (``force``) and a pull (``F_Y < 0``) counted (``summary["weld_pulls"]``).

**Real feet** (``foot="contact"``, ``foot="point"``; issue 14). No weld: the foot is a
flat box sole of ``body.foot_length`` (``"contact"``, ``control.ankle_torque`` true) or a
sphere (``"point"``, ``control.ankle_torque`` false, ``body.foot_length`` unset),
``FOOT_SOLE`` below the ankle, in MuJoCo's frictional contact (condim 3; the point's 6,
rolling resisted as a sole of its radius) with ground and sole of friction
``body.friction`` (required), ``solref`` ``CONTACT_SOLREF``. A leg is in stance while the
schedule says so and its sole touches the ground. The controller is told a foot
``COP_MARGIN`` as long and a friction ``FRICTION_MARGIN`` as large (the margins a soft
contact and a light foot need); use ``control.distribution = "contact_qp"``.
``weld_forces`` then reads the contacts' forces (``mj_contactForce``), the trace holds
MuJoCo's ankle positions, and the summary the slip and scuffs measured from them.

**The loop** (``MujocoBody.step``). Each step the ``Observation`` is read from MjData,
the ``Controller`` is called, stance legs get the command's efforts, swing legs servo the
leg angle to ``hip_target``, the length to the swing length (extended back to the
ground by touch-down) and the foot level, with PD gains scaled by each joint's inertia
(``qM``), then ``mj_step``; touch-downs and lift-offs follow the command's schedule, and
falls end the run with the built-in plant's halt reasons.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import Controller, Event, Observation, ParamError, Params, SpeedProfile

import os as _os

# Headless (no display named): render offscreen through EGL unless told otherwise. MuJoCo
# reads MUJOCO_GL when it is first imported, so this only acts if it was not yet.
if not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY")) and _os.name == "posix" \
        and _os.uname().sysname == "Linux":
    _os.environ.setdefault("MUJOCO_GL", "egl")

try:  # MuJoCo ships no type stubs.
    import mujoco as _mj  # type: ignore[import-not-found, import-untyped, unused-ignore]
except ImportError as _e:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "quadgait.mujoco needs MuJoCo: pip install 'quadgait[mujoco]' (or pip install mujoco)"
    ) from _e

FOOT_MODELS: Tuple[str, ...] = ("pinned", "contact", "point")
"""Foot models ``mjcf`` and ``MujocoBody`` can build: the model's pinned foot (a weld);
``"contact"``, a flat sole of ``body.foot_length`` in MuJoCo's frictional contact with
the ground (friction ``body.friction``); ``"point"``, a small sphere in that contact, for
``control.ankle_torque = false``."""

REAL_FEET: Tuple[str, ...] = ("contact", "point")
"""The foot models in MuJoCo's contact (no weld): stance is the schedule's and touching."""

COP_MARGIN: float = 0.6
FRICTION_MARGIN: float = 0.75
"""What the controller of a real foot is told: a foot ``COP_MARGIN`` of the sole's length
and a friction ``FRICTION_MARGIN`` of the ground's. A centre of pressure asked at the
sole's end tips the foot (the sole's contact is soft and the foot light), and a force on
the friction cone's edge slides it; VALIDATION.md measures what the margins buy."""

LAND_CLEARANCE: float = 0.01
"""How high above the ground a real foot's swing ends, m: it then reaches for the ground
(``TOUCHDOWN_REACH``) once the schedule says stance, rather than landing in the swing's
last steps (the leg's angle lags its target, so a length planned on the target brings the
foot down early) and being dragged forward by the still swinging hip, which braked the
walk by 3 % (VALIDATION.md)."""

CONTACT_SOLREF: Tuple[float, float] = (0.004, 1.0)
"""The sole's contact: time constant (s) and damping ratio (MuJoCo's ``solref``), four
steps of the default 1 ms; MuJoCo's default (0.02 s) lets the foot sink and rock under
a body weight."""

LEG_MASS_FRACTION: float = 0.01
"""Default leg mass per leg, as a fraction of ``body.mass`` (1 %)."""

TOUCHDOWN_HEIGHT: float = 0.005
"""A leg the schedule puts in stance touches down once its foot is this low, m (the
model's foot is placed on the ground at once; a MuJoCo foot must get there)."""

TOUCHDOWN_REACH: float = 0.02
"""How far past the ground a swing leg reaches at the end of its swing, m: the servo's
lag leaves the foot short of its target, and the touch-down waits for the ground."""

FOOT_SOLE: float = 0.02
"""Height of a ``"contact"`` foot's sole (or the diameter of a point foot) below the
ankle, m."""

FOOT_MIN_MASS: float = 0.01
FOOT_MIN_INERTIA: float = 1e-3
"""The foot's least mass (kg) and pitch inertia (kg m^2). A MuJoCo weld is a soft
constraint: it leaves a body about 1e-4 of its unconstrained acceleration, so a pinned
foot much lighter than this, loaded through the ankle by T_a ~ 1e3 N m, turns and slides
off its anchor (a welded foot's mass does not move the trunk)."""

COMPENSATIONS: Tuple[str, ...] = ("none", "model", "feedforward")
"""What the loop adds for the legs' mass: nothing (the paper's controller as it is), the
legs' mass and pitch inertia in the controller's ``Params`` (``model``), or that plus a
feed-forward of the legs' measured reaction on the trunk (``feedforward``)."""

_NAMES = tuple(_core.LEG_NAMES)
_SIDE_Y = (0.15, -0.15, 0.15, -0.15)  # drawing only: the model is planar
_F64 = npt.NDArray[np.float64]


def _error(field_: str, value: Any, message: str) -> ParamError:
    e = ParamError(message)
    e.field = field_
    e.value = float(value) if isinstance(value, (int, float)) else None
    return e


def _check_fraction(leg_mass_fraction: Any) -> float:
    try:
        f = float(leg_mass_fraction)
    except (TypeError, ValueError):
        raise TypeError("leg_mass_fraction must be a number, got "
                        f"{type(leg_mass_fraction).__name__}") from None
    if not (math.isfinite(f) and 0.0 < f <= 0.1):
        raise _error("leg_mass_fraction", f,
                     f"leg_mass_fraction must be in (0, 0.1] of body.mass per leg, got {f:g}")
    return f


def _check_foot(foot: Any) -> str:
    if foot not in FOOT_MODELS:
        raise _error("foot", None, f"foot must be one of {', '.join(FOOT_MODELS)}, got {foot!r}")
    return str(foot)


def _check_params(p: Params, foot: str) -> None:
    """What the builder needs beyond what Params validates itself."""
    if foot == "pinned":
        if p.body.friction is not None:
            raise _error("body.friction", p.body.friction,
                         "body.friction must be unset for the pinned foot (it takes any "
                         f"force), got {p.body.friction:g}")
        return
    if p.body.friction is None:
        raise _error("body.friction", None,
                     f"foot={foot!r} is in frictional contact: body.friction must be set")
    if foot == "contact":
        if p.body.foot_length is None:
            raise _error("body.foot_length", None,
                         "foot='contact' is a flat sole: body.foot_length must be set "
                         "(foot='point' for a point foot)")
        if not p.control.ankle_torque:
            raise _error("control.ankle_torque", None,
                         "foot='contact' is a flat sole driven by its ankle: "
                         "control.ankle_torque must be true")
    else:
        if p.body.foot_length is not None:
            raise _error("body.foot_length", p.body.foot_length,
                         "foot='point' has no sole: body.foot_length must be unset, got "
                         f"{p.body.foot_length:g}")
        if p.control.ankle_torque:
            raise _error("control.ankle_torque", None,
                         "foot='point' cannot take a moment: control.ankle_torque must be "
                         "false")


@dataclass(frozen=True)
class _Legs:
    """Mass properties of one leg (kg, m, kg m^2), from the leg mass and Y_d."""

    upper: float
    lower: float
    foot: float
    seg: float  # segment length, m

    @staticmethod
    def of(total: float, height: float) -> _Legs:
        return _Legs(0.5 * total, 0.4 * total, max(0.1 * total, FOOT_MIN_MASS), 0.5 * height)

    @property
    def foot_inertia(self) -> float:
        # A 0.12 m foot, and never below FOOT_MIN_INERTIA.
        return max(self.foot * 0.12 ** 2 / 12.0, FOOT_MIN_INERTIA)

    def rod_inertia(self, mass: float) -> float:
        return mass * self.seg ** 2 / 12.0


def mjcf(params: Optional[Params] = None, *, leg_mass_fraction: float = LEG_MASS_FRACTION,
         foot: str = "pinned") -> str:
    """The MJCF of the body: ``params`` (default ``Params()``) with ``leg_mass_fraction`` of
    ``body.mass`` per leg (in (0, 0.1]). Raises ``ParamError`` naming the field for a
    fraction out of range, an unknown ``foot``, a ``body.friction`` on the pinned foot (it
    takes any force), and for a real foot (``REAL_FEET``) a missing ``body.friction``, a
    sole without ``body.foot_length`` or ``control.ankle_torque``, a point with either."""
    p = Params() if params is None else params
    frac = _check_fraction(leg_mass_fraction)
    _check_foot(foot)
    _check_params(p, foot)
    m, inertia, g, yd = p.body.mass, p.body.inertia, p.body.gravity, p.control.height
    legs = _Legs.of(frac * m, yd)
    half_len = 0.5 * (max(p.body.hip_offset) - min(p.body.hip_offset)) + 0.1
    if foot in REAL_FEET:
        mu = float(p.body.friction or 0.0)
        fl = p.body.foot_length
        # The sole FOOT_SOLE below the ankle: a flat foot centred on the ankle, or a point.
        shape = (f'type="box" size="{fl / 2:.17g} 0.04 {FOOT_SOLE / 2:.17g}"' if fl is not None
                 else f'type="sphere" size="{FOOT_SOLE / 2:.17g}"')
        # A point foot's sphere resists rolling as a sole of its own radius would (condim
        # 6, rolling friction mu * radius): a free sphere, turned by the friction force at
        # its bottom, rolls its ankle along the ground.
        rolling = 0.0001 if fl is not None else mu * FOOT_SOLE / 2
        friction = f'friction="{mu:.17g} 0.005 {rolling:.17g}"'
        cond = f'condim="{3 if fl is not None else 6}" {friction}'
        foot_geom_xml = (f'<geom name="sole_{{n}}" {shape} pos="0 0 {-FOOT_SOLE / 2:.17g}" '
                         f'mass="0" {cond} '
                         f'solref="{CONTACT_SOLREF[0]:.17g} {CONTACT_SOLREF[1]:.17g}" '
                         'contype="1" conaffinity="0" rgba="0.2 0.2 0.2 1"/>')
        contact_flag = ""
        # MuJoCo takes the larger of two geoms' frictions: the ground's is the sole's too.
        ground_contact = f'contype="0" conaffinity="1" {friction}'
    else:
        foot_geom_xml = ('<geom type="box" size="0.06 0.04 0.015" pos="0 0 0" mass="0" '
                         'contype="0" conaffinity="0" rgba="0.2 0.2 0.2 1"/>')
        contact_flag = '<flag contact="disable"/>'
        ground_contact = 'contype="0" conaffinity="0"'
    # A stiff weld: time constant two steps (MuJoCo's least), impedance near 1.
    solref = f"{2.0 * p.dt:.9g} 1"
    body_xml: List[str] = []
    anchors: List[str] = []
    welds: List[str] = []
    acts: List[str] = []
    for i, (n, lx) in enumerate(zip(_NAMES, p.body.hip_offset)):
        fm, fi = legs.foot, legs.foot_inertia
        foot_geom = foot_geom_xml.replace("{n}", n)
        body_xml.append(f"""
      <body name="thigh_{n}" pos="{lx:.17g} {_SIDE_Y[i]} 0">
        <joint name="hip_{n}" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 {-legs.seg / 2:.17g}" mass="{legs.upper:.17g}"
                  diaginertia="{legs.rod_inertia(legs.upper):.17g} {legs.rod_inertia(legs.upper):.17g} {legs.rod_inertia(legs.upper) * 1e-2:.17g}"/>
        <geom type="capsule" fromto="0 0 0 0 0 {-legs.seg:.17g}" size="0.04" mass="0" contype="0" conaffinity="0" rgba="0.55 0.4 0.3 1"/>
        <body name="shank_{n}" pos="0 0 {-yd:.17g}">
          <joint name="knee_{n}" type="slide" axis="0 0 -1"/>
          <inertial pos="0 0 {legs.seg / 2:.17g}" mass="{legs.lower:.17g}"
                    diaginertia="{legs.rod_inertia(legs.lower):.17g} {legs.rod_inertia(legs.lower):.17g} {legs.rod_inertia(legs.lower) * 1e-2:.17g}"/>
          <geom type="capsule" fromto="0 0 0 0 0 {legs.seg:.17g}" size="0.03" mass="0" contype="0" conaffinity="0" rgba="0.45 0.32 0.25 1"/>
          <body name="foot_{n}">
            <joint name="ankle_{n}" type="hinge" axis="0 -1 0"/>
            <inertial pos="0 0 0" mass="{fm:.17g}" diaginertia="{fi:.17g} {fi:.17g} {fi:.17g}"/>
            {foot_geom}
          </body>
        </body>
      </body>""")
        for j in ("hip", "knee", "ankle"):
            acts.append(f'    <motor name="{j}_{n}" joint="{j}_{n}" gear="1"/>')
        if foot in REAL_FEET:
            continue
        anchors.append(f'    <body name="anchor_{n}" mocap="true" pos="0 0 0"/>')
        welds.append(f'    <weld name="pin_{n}" body1="foot_{n}" body2="anchor_{n}" '
                     f'relpose="0 0 0 1 0 0 0" active="false" solref="{solref}" '
                     'solimp="0.9999 0.9999 0.001"/>')
    equality = ("" if not welds else
                "<equality>\n" + "\n".join(welds) + "\n  </equality>")
    return f"""<mujoco model="quadgait">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p.dt:.17g}" gravity="0 0 {-g:.17g}" integrator="Euler">
    {contact_flag}
  </option>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.7 0.72 0.75" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true"/>
  </asset>
  <worldbody>
    <light pos="0 -4 6" dir="0 0.5 -1" directional="true"/>
    <geom name="ground" type="plane" size="0 0 0.1" material="grid" {ground_contact}/>
{chr(10).join(anchors)}
    <body name="trunk" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 0" mass="{m:.17g}" diaginertia="{inertia:.17g} {inertia:.17g} {inertia:.17g}"/>
      <geom type="box" size="{half_len:.6g} 0.2 0.12" mass="0" contype="0" conaffinity="0" rgba="0.6 0.45 0.3 1"/>
      <camera name="side" mode="trackcom" pos="0 -6 0.3" xyaxes="1 0 0 0 0 1"/>{"".join(body_xml)}
    </body>
  </worldbody>
  {equality}
  <actuator>
{chr(10).join(acts)}
  </actuator>
</mujoco>
"""


def _controller_params(p: Params, frac: float, compensation: str) -> Params:
    """The controller's Params: the model's, or (``model``, ``feedforward``) the whole
    robot's mass and pitch inertia about the trunk's centre at the standing pose."""
    if compensation == "none":
        return p
    legs = _Legs.of(frac * p.body.mass, p.control.height)
    yd = p.control.height
    extra_m = 4.0 * (legs.upper + legs.lower + legs.foot)
    extra_i = 0.0
    for lx in p.body.hip_offset:
        for mass, depth in ((legs.upper, legs.seg / 2), (legs.lower, yd - legs.seg / 2),
                            (legs.foot, yd)):
            extra_i += mass * (lx * lx + depth * depth)
        extra_i += legs.rod_inertia(legs.upper) + legs.rod_inertia(legs.lower)
    return p.replace(mass=p.body.mass + extra_m, inertia=p.body.inertia + extra_i)


def clip(x: float, limit: float) -> float:
    """``x`` limited to [-limit, limit]."""
    return min(max(x, -limit), limit)


def _quat_y(angle: float) -> Tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of a rotation by ``angle`` about +y."""
    return (math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0)


def _jacobian(theta: float, r: float, l: float, psi: float) -> _F64:
    """Leg Jacobian of docs/MODEL.md section 2: rows (hip, knee, ankle), columns
    (Xdot, Ydot, psidot)."""
    c, s = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi + theta), math.sin(psi + theta)
    return np.array([[c / r, -s / r, l * cp / r + 1.0],
                     [s, c, l * sp],
                     [c / r, -s / r, l * cp / r]])


class MujocoBody:
    """The MuJoCo body with the controller: ``MujocoBody(params=None, gait="walk",
    speed=1.0, *, leg_mass_fraction=0.01, foot="pinned", compensation="none",
    servo_frequency=None)``.

    Starts in the built-in plant's starting state of ``gait`` at ``speed`` (trunk pose and
    velocity, leg angles and lengths, stance feet pinned where the built-in places them).
    ``step(speed)`` runs one ``params.dt`` and returns the step's ``Command``; ``halted``
    is the halt reason once a fall ended the run (then ``step`` raises
    ``SimulationError``). Swing servos have natural frequency ``servo_frequency`` rad/s
    (default ``1 / cpg.swing_lag``, the built-in swing lag's bandwidth) and damping ratio
    1, their gains scaled by each joint's inertia (``joint_inertia``) every step.
    ``compensation`` is one of ``COMPENSATIONS``; ``params`` is never changed."""

    def __init__(self, params: Optional[Params] = None, gait: Union[str, int] = "walk",
                 speed: float = 1.0, *, leg_mass_fraction: float = LEG_MASS_FRACTION,
                 foot: str = "pinned", compensation: str = "none",
                 servo_frequency: Optional[float] = None) -> None:
        self.params = Params() if params is None else params
        self.leg_mass_fraction = _check_fraction(leg_mass_fraction)
        self.foot = _check_foot(foot)
        if compensation not in COMPENSATIONS:
            raise _error("compensation", None, "compensation must be one of "
                         f"{', '.join(COMPENSATIONS)}, got {compensation!r}")
        self.compensation = compensation
        p = self.params
        self.dt = p.dt
        w = (1.0 / p.cpg.swing_lag) if servo_frequency is None else float(servo_frequency)
        if not (math.isfinite(w) and 0.0 < w <= 0.5 / self.dt):
            raise _error("servo_frequency", w, "servo_frequency must be in (0, 0.5 / dt] = "
                         f"(0, {0.5 / self.dt:g}] rad/s, got {w:g}")
        self.servo_frequency = w
        self.xml = mjcf(p, leg_mass_fraction=self.leg_mass_fraction, foot=foot)
        self.model = _mj.MjModel.from_xml_string(self.xml)
        self.data = _mj.MjData(self.model)
        cp = _controller_params(p, self.leg_mass_fraction, compensation)
        if self.foot in REAL_FEET:
            fl = p.body.foot_length
            cp = cp.replace(friction=FRICTION_MARGIN * float(p.body.friction or 0.0),
                            foot_length=None if fl is None else COP_MARGIN * fl)
        self.controller = Controller(cp, gait)
        m = self.model
        # The layout mjcf() writes: trunk x, z, pitch, then per leg hip, knee, ankle.
        names = ["x", "z", "pitch"] + [f"{j}_{n}" for n in _NAMES
                                       for j in ("hip", "knee", "ankle")]
        for k, n in enumerate(names):
            jid = _mj.mj_name2id(m, _mj.mjtObj.mjOBJ_JOINT, n)
            assert m.jnt_qposadr[jid] == k and m.jnt_dofadr[jid] == k, n
        assert m.nq == m.nv == 15 and m.nu == 12
        assert (m.neq, m.nmocap) == ((4, 4) if foot == "pinned" else (0, 0))
        self._foot_body = [_mj.mj_name2id(m, _mj.mjtObj.mjOBJ_BODY, f"foot_{n}")
                           for n in _NAMES]
        self._sole = [(_mj.mj_name2id(m, _mj.mjtObj.mjOBJ_GEOM, f"sole_{n}")
                       if foot in REAL_FEET else -1) for n in _NAMES]
        self._l = [float(v) for v in p.body.hip_offset]
        self._yd = p.control.height
        self._legs = _Legs.of(self.leg_mass_fraction * p.body.mass, self._yd)
        self._r_swing = p.cpg.swing_length_ratio * self._yd
        # Fractions of the swing to lift and to land: a real foot lifts faster (it scuffs
        # the ground while it rises).
        self._swing_edges = (0.15 if self.foot in REAL_FEET else 0.3, 0.3)
        lg = self._legs
        self._inertia_terms = (
            lg.rod_inertia(lg.upper) + lg.upper * (lg.seg / 2) ** 2
            + lg.rod_inertia(lg.lower) + lg.foot_inertia,
            lg.lower, lg.seg / 2, lg.foot, lg.lower + lg.foot, lg.foot_inertia)
        self._betas = [g.beta for g in p.gaits]
        # Swing servo limits: the target rates fed forward (a target that jumps, as at a
        # switch, is not a rate) and the accelerations asked of a joint, from the swing
        # time: pi / T_sw rad/s and (2 pi / T_sw)^2 rad/s^2 for the hip (a quarter turn
        # per swing; the fastest reversal at lift-off, the bound's, needs about 650 rad/s^2
        # at 9 m/s), the same times Y_d for the length.
        tsw = p.cpg.swing_time
        self._servo_limits = (math.pi / tsw, (2.0 * math.pi / tsw) ** 2,
                              math.pi / tsw * self._yd, (2.0 * math.pi / tsw) ** 2 * self._yd)
        self._gait0, self._speed0 = gait, float(speed)
        cp = self.controller.params
        self._cmass = (cp.body.mass, cp.body.mass, cp.body.inertia)
        self._cweight = cp.body.mass * cp.body.gravity
        self.reset()

    # --- state -------------------------------------------------------------------------

    def reset(self) -> None:
        """Back to the starting state (the built-in plant's, of the gait and speed given)."""
        p, d = self.params, self.data
        _mj.mj_resetData(self.model, d)
        self.controller.reset()
        start = _core.Plant(p, gait=self._gait0, speed=self._speed0)
        x, y, psi = (float(v) for v in start.position)
        vel = [float(v) for v in start.velocity]
        theta = [float(v) for v in start.theta]
        r = [float(v) for v in start.length]
        pitch = psi - math.pi / 2
        d.qpos[0:3] = (x, y + (FOOT_SOLE if self.foot in REAL_FEET else 0.0), pitch)
        d.qvel[0:3] = vel
        for i in range(4):
            d.qpos[3 + 3 * i: 6 + 3 * i] = (theta[i] + pitch, r[i] - self._yd, theta[i])
            if start.contact[i]:  # a stance leg moves as its pinned foot requires, J_i qdot
                rate = _jacobian(theta[i], r[i], self._l[i], psi) @ np.array(vel)
                d.qvel[3 + 3 * i: 6 + 3 * i] = rate
            if self.foot == "pinned":
                d.eq_active[i] = 0
        self.contact = [False] * 4
        q = d.qpos.tolist()
        for i in range(4):
            if start.contact[i]:
                if self.foot == "pinned":
                    self._pin(i, q)
                else:
                    self.contact[i] = True
        self.halted: Optional[str] = None
        self.steps = 0
        self.unloaded_lift_offs = 0
        self.events: List[Event] = []
        self._prev_target: Optional[List[float]] = None
        self._prev_length = [0.0] * 4
        self._was_swinging = [False] * 4
        self._lift_length = [self._yd] * 4
        self._disturbance = [0.0, 0.0, 0.0]
        self._ff_wrench = [0.0, 0.0, 0.0]
        self.applied_tau: List[List[float]] = [[0.0] * 3 for _ in range(4)]
        _mj.mj_forward(self.model, d)

    @property
    def time(self) -> float:
        """Simulated time, s: ``steps * dt``."""
        return self.steps * self.dt

    def observation(self) -> Observation:
        """The ``Observation`` of the current MjData, in the model's signs."""
        return self._observe(self.data.qpos.tolist(), self.data.qvel.tolist())[0]

    def _observe(self, q: List[float], v: List[float]) -> Tuple[Observation, List[float],
                                                                 List[float]]:
        pitch = q[2]
        theta = [q[3 + 3 * i] - pitch for i in range(4)]
        r = [self._yd + q[4 + 3 * i] for i in range(4)]
        obs = Observation(position=(q[0], q[1], math.pi / 2 + pitch), velocity=v[0:3],
                          theta=theta, length=r, contact=self.contact)
        return obs, theta, r

    def feet(self) -> _F64:
        """Foot positions (X, Y) per leg, shape (4, 2), m, from the joint coordinates."""
        q = self.data.qpos.tolist()
        return np.array([self._foot(i, q) for i in range(4)])

    def ankles(self) -> _F64:
        """MuJoCo's own ankle positions (X, Y) per leg, shape (4, 2), m: the foot bodies'
        origins in MjData (``xpos``), not the model's kinematics."""
        xp = self.data.xpos[self._foot_body]
        return np.stack([xp[:, 0], xp[:, 2]], axis=1)

    def _hip(self, i: int, q: List[float]) -> Tuple[float, float]:
        return q[0] + self._l[i] * math.cos(q[2]), q[1] + self._l[i] * math.sin(q[2])

    def _foot(self, i: int, q: List[float]) -> Tuple[float, float]:
        hx, hy = self._hip(i, q)
        th, r = q[3 + 3 * i] - q[2], self._yd + q[4 + 3 * i]
        return hx - r * math.sin(th), hy - r * math.cos(th)

    def _foot_vy(self, i: int, q: List[float], v: List[float]) -> float:
        """Vertical speed of foot i, m/s."""
        th, r = q[3 + 3 * i] - q[2], self._yd + q[4 + 3 * i]
        thd, rd = v[3 + 3 * i] - v[2], v[4 + 3 * i]
        hyd = v[1] + self._l[i] * math.cos(q[2]) * v[2]
        return hyd - rd * math.cos(th) + r * thd * math.sin(th)

    def _pin(self, i: int, q: List[float]) -> None:
        """Touch-down: the weld of leg i on, its anchor at the foot's current pose (the
        foot's angle about +y is the leg's, theta, minus the ankle's)."""
        d = self.data
        fx, fy = self._foot(i, q)
        d.mocap_pos[i] = (fx, _SIDE_Y[i], fy)
        d.mocap_quat[i] = _quat_y(q[3 + 3 * i] - q[2] - q[5 + 3 * i])
        d.eq_active[i] = 1
        self.contact[i] = True

    def _weld_fy(self, i: int) -> float:
        d = self.data
        n = d.nefc
        rows = np.nonzero((d.efc_type[:n] == _mj.mjtConstraint.mjCNSTR_EQUALITY)
                          & (d.efc_id[:n] == i))[0]
        return float(d.efc_force[rows[2]]) if len(rows) == 6 else 0.0

    def weld_forces(self) -> _F64:
        """The ground's force on each foot in the last step, (F_X, F_Y, M) per leg, shape
        (4, 3): N, N, N m (the moment about the ankle, counter-clockwise in the side view,
        X right, Y up; zeros for a foot in the air): the welds' for pinned feet, the
        contacts' for ``"contact"`` feet."""
        if self.foot in REAL_FEET:
            return self._contact_forces()
        d = self.data
        out = np.zeros((4, 3))
        n = d.nefc
        if n == 0:
            return out
        f = d.efc_force[:n]
        eq = np.nonzero(d.efc_type[:n] == _mj.mjtConstraint.mjCNSTR_EQUALITY)[0]
        ids = d.efc_id[eq]
        for i in range(4):
            rows = eq[ids == i]
            if len(rows) == 6:
                # Rows 0-2: the force on body1 (the foot) at its origin (the ankle), world
                # axes. The moment: the weld's generalized force on the ankle hinge
                # (axis -y, counter-clockwise), the only constraint on that joint; the
                # rotation rows are in the quaternion residual's own coordinates.
                out[i] = (f[rows[0]], f[rows[2]], d.qfrc_constraint[5 + 3 * i])
        return out

    def joint_inertia(self, r: float) -> Tuple[float, float, float]:
        """Diagonal of the joint-space inertia of a leg of length ``r`` (m) at its hip
        (kg m^2), knee (kg) and ankle (kg m^2): what MuJoCo's mass matrix holds for these
        joints, in closed form."""
        c0, lower, half, foot, knee, ankle = self._inertia_terms
        return c0 + lower * (r - half) ** 2 + foot * r * r, knee, ankle

    # --- the loop -----------------------------------------------------------------------

    def _swing_length(self, phase: float, beta: float, hy: float, target: float,
                      waiting: bool, i: int) -> float:
        """Length a swing leg servos to: from the lift-off length down to the swing
        length over the first 30 % of the swing, and back over the last 30 % (half-cosines)
        to the ground length (hip height over cos theta_d) plus ``TOUCHDOWN_REACH``, so
        that the foot meets the ground by touch-down; a leg the schedule has put in stance
        before its foot reached the ground (``waiting``) reaches for it. A ``"contact"``
        foot's ankle stands ``FOOT_SOLE`` above the ground, its swing starts from the
        length it lifted off at (a swing leg that pushed into the ground would scuff) and
        ends ``LAND_CLEARANCE`` above the ground."""
        sole = FOOT_SOLE if self.foot in REAL_FEET else 0.0
        ground = (hy - sole) / max(math.cos(target), 0.2)
        if waiting or not sole:
            ground += TOUCHDOWN_REACH
        else:
            ground -= LAND_CLEARANCE / max(math.cos(target), 0.2)
        if waiting:
            return ground
        s = (phase - math.pi * beta) / (2.0 * math.pi * (1.0 - beta))
        s = min(max(s, 0.0), 1.0)
        lift, land = self._swing_edges
        if s < 0.5:
            edge, start = s / lift, (self._lift_length[i] if sole else ground)
        else:
            edge, start = (1.0 - s) / land, ground
        if edge >= 1.0:
            return self._r_swing
        w = 0.5 * (1.0 + math.cos(math.pi * edge))
        return self._r_swing + (start - self._r_swing) * w

    def step(self, speed: float) -> Any:
        """One step of ``dt`` at commanded ``speed`` (m/s); returns the ``Command``. After
        a fall, raises ``SimulationError`` with the halt reason."""
        if self.halted is not None:
            err = _core.SimulationError(f"{self.halted} at t = {self.time} s")
            err.reason = self.halted
            err.time = self.time
            raise err
        m, d = self.model, self.data
        q, v = d.qpos.tolist(), d.qvel.tolist()
        # A state the controller would refuse (a leg at the horizontal, ...) is a fall
        # (or a divergence), reported as the built-in plant reports it.
        self._check_halt(q, v)
        if self.halted is None and not all(1e-3 <= self._yd + q[4 + 3 * i] <= 1e3
                                           for i in range(4)):
            e = Event._from_state({"time": self.time, "event": {"halt": "non_finite"}})
            self.halted = e.reason
            self.events = [e]
        if self.halted is not None:
            return self.step(speed)
        obs, theta, r = self._observe(q, v)
        cmd = self.controller.update(obs, speed)
        tau = cmd.tau.tolist()
        if self.compensation == "feedforward":
            self._add_feedforward(tau, theta, r, q[2] + math.pi / 2)
        self.applied_tau = tau  # the stance efforts sent (the command's, plus feed-forward)
        target = cmd.hip_target.tolist()
        prev = self._prev_target if self._prev_target is not None else target
        self._prev_target = target
        w, dt = self.servo_frequency, self.dt
        ww, w2 = w * w, 2.0 * w
        phase = self.controller.phase.tolist()
        beta = self._betas[self.controller.gait]
        psidot = v[2]
        stance_now = cmd.stance.tolist()
        rate_max, acc_max = self._servo_limits[0], self._servo_limits[1]
        len_rate_max, len_acc_max = self._servo_limits[2], self._servo_limits[3]
        ctrl = [0.0] * 12
        for i in range(4):
            if self.contact[i]:
                ctrl[3 * i: 3 * i + 3] = tau[i]
                self._was_swinging[i] = False
                self._lift_length[i] = r[i]
                continue
            mh, mk, ma = self.joint_inertia(r[i])
            th = theta[i]
            thd = v[3 + 3 * i] - psidot
            rate = min(max((target[i] - prev[i]) / dt, -rate_max), rate_max)
            ctrl[3 * i] = mh * clip(ww * (target[i] - th) + w2 * (rate - thd), acc_max)
            hy = q[1] + self._l[i] * math.sin(q[2])
            # A leg waiting for the ground reaches along its own line (its angle may lag
            # the stance reference); its target is then state-dependent, so no rate is
            # fed forward from it.
            waiting = stance_now[i]
            r_d = self._swing_length(phase[i], beta, hy, th if waiting else target[i], waiting,
                                     i)
            r_rate = ((r_d - self._prev_length[i]) / dt
                      if self._was_swinging[i] and not waiting else 0.0)
            r_rate = min(max(r_rate, -len_rate_max), len_rate_max)
            self._prev_length[i] = r_d
            ctrl[3 * i + 1] = mk * clip(ww * (r_d - r[i]) + w2 * (r_rate - v[4 + 3 * i]),
                                        len_acc_max)
            # Ankle: the foot level (q_ankle -> theta).
            ctrl[3 * i + 2] = ma * (-ww * (q[5 + 3 * i] - th) - w2 * (v[5 + 3 * i] - thd))
        for i in range(4):
            self._was_swinging[i] = not self.contact[i]
        d.ctrl[:] = ctrl
        _mj.mj_step(m, d)
        self.steps += 1
        self.last_observation, self.last_command = obs, cmd
        q, qv = d.qpos.tolist(), d.qvel.tolist()
        if self.compensation == "feedforward":
            self._observe_disturbance(v[0:3], d.qvel[0:3].tolist(), cmd)
        self.events = []
        # Contact events from the command's schedule, as the built-in plant's.
        stance = cmd.stance.tolist()
        if self.foot in REAL_FEET:
            self._contact_events(stance, q)
            self._check_halt(q, d.qvel.tolist())
            return cmd
        for i in range(4):
            if stance[i] and not self.contact[i]:
                hy = q[1] + self._l[i] * math.sin(q[2])
                if (hy > 0.0 and math.cos(q[3 + 3 * i] - q[2]) > 0.0
                        and self._foot(i, q)[1] <= TOUCHDOWN_HEIGHT
                        and self._foot_vy(i, q, qv) <= 0.0):
                    self._pin(i, q)
                    self.events.append(Event._from_state({"time": self.time, "event": {
                        "touch_down": {"leg": i, "foot_x": self._foot(i, q)[0]}}}))
            elif self.contact[i] and (not stance[i] or self._weld_fy(i) < 0.0):
                # Lift-off by the schedule, or a foot the weld had to pull (a real foot
                # would leave the ground): released; it touches down again when the
                # schedule says stance and it comes down onto the ground.
                self.unloaded_lift_offs += stance[i]
                d.eq_active[i] = 0
                self.contact[i] = False
                self.events.append(Event._from_state({"time": self.time,
                                                      "event": {"lift_off": {"leg": i}}}))
        self._check_halt(q, d.qvel.tolist())
        return cmd

    def _touching(self) -> List[bool]:
        """Feet whose sole touches the ground (a MuJoCo contact), ``"contact"`` feet."""
        d = self.data
        out = [False] * 4
        for k in range(d.ncon):
            c = d.contact[k]
            for i in range(4):
                if c.geom1 == self._sole[i] or c.geom2 == self._sole[i]:
                    out[i] = True
        return out

    def _contact_events(self, stance: List[bool], q: List[float]) -> None:
        """A ``"contact"`` foot is in stance while the schedule says stance and its sole
        touches the ground."""
        touching = self._touching()
        for i in range(4):
            now = bool(stance[i] and touching[i])
            if now and not self.contact[i]:
                self.events.append(Event._from_state({"time": self.time, "event": {
                    "touch_down": {"leg": i, "foot_x": self._foot(i, q)[0]}}}))
            elif self.contact[i] and not now:
                self.events.append(Event._from_state({"time": self.time,
                                                      "event": {"lift_off": {"leg": i}}}))
            self.contact[i] = now

    def _contact_forces(self) -> _F64:
        """The ground's force on each ``"contact"`` foot in the last step, (F_X, F_Y, M
        about the ankle, counter-clockwise), shape (4, 3)."""
        m, d = self.model, self.data
        out = np.zeros((4, 3))
        if d.ncon == 0:
            return out
        f6 = np.zeros(6)
        q = d.qpos.tolist()
        for k in range(d.ncon):
            c = d.contact[k]
            for i in range(4):
                if self._sole[i] not in (c.geom1, c.geom2):
                    continue
                _mj.mj_contactForce(m, d, k, f6)
                world = np.asarray(c.frame).reshape(3, 3).T @ f6[:3]
                # MuJoCo's contact force acts from geom1 on geom2.
                if c.geom1 == self._sole[i]:
                    world = -world
                ax, ay = self._foot(i, q)
                dx, dz = c.pos[0] - ax, c.pos[2] - ay
                out[i] += (world[0], world[2], dx * world[2] - dz * world[0])
        return out

    def _add_feedforward(self, tau: List[List[float]], theta: List[float], r: List[float],
                         psi: float) -> None:
        """Add to the stance efforts, through the minimum-norm law over the legs in
        contact, the negative of the legs' measured reaction on the trunk."""
        rows = [i for i in range(4) if self.contact[i]]
        if not rows:
            self._ff_wrench = [0.0, 0.0, 0.0]
            return
        js = [_jacobian(theta[i], r[i], self._l[i], psi) for i in rows]
        n = sum(j.T @ j for j in js)
        want = -np.array(self._disturbance)
        y = np.linalg.solve(n, want)
        for i, j in zip(rows, js):
            extra = (j @ y).tolist()
            tau[i] = [a + b for a, b in zip(tau[i], extra)]
        self._ff_wrench = want.tolist()

    def _observe_disturbance(self, v0: List[float], v1: List[float], cmd: Any) -> None:
        """The legs' reaction on the trunk in the last step: the trunk's measured
        acceleration times the controller's mass and inertia, less the wrench the efforts
        were meant to produce and the controller's gravity; a first-order filter of 10 ms."""
        wrench = cmd.wrench.tolist()
        a = self.dt / (self.dt + 0.01)
        for k in range(3):
            applied = wrench[k] + self._ff_wrench[k] - (self._cweight if k == 1 else 0.0)
            dist = self._cmass[k] * (v1[k] - v0[k]) / self.dt - applied
            self._disturbance[k] += a * (dist - self._disturbance[k])

    def _check_halt(self, q: List[float], v: List[float]) -> None:
        """The built-in plant's fall checks (docs/MODEL.md section 9, step 4.5), in its
        order, on the state after the step."""
        halt: Any = None
        # MuJoCo resets a state whose accelerations blew up (and warns): a divergence.
        bad = int(self.data.warning[_mj.mjtWarning.mjWARN_BADQACC].number)
        if bad or not math.isfinite(sum(q) + sum(v)):
            halt = "non_finite"
        elif q[1] <= 0.0:
            halt = "trunk_on_ground"
        else:
            for i in range(4):
                if not q[1] + self._l[i] * math.sin(q[2]) > 0.0:
                    halt = {"hip_on_ground": i}
                    break
                if not abs(q[3 + 3 * i] - q[2]) < math.pi / 2:
                    halt = {"leg_horizontal": i}
                    break
        if halt is not None:
            e = Event._from_state({"time": self.time, "event": {"halt": halt}})
            self.halted = e.reason
            self.events = [x for x in self.events if x.kind != "halt"] + [e]


TRACE_COLUMNS: Tuple[str, ...] = (
    ("time", "x", "y", "psi", "xdot", "ydot", "psidot", "speed_command", "gait")
    + tuple(f"theta_{n}" for n in _NAMES) + tuple(f"length_{n}" for n in _NAMES)
    + tuple(f"contact_{n}" for n in _NAMES)
    + tuple(f"weld_{c}_{n}" for c in ("fx", "fy", "m") for n in _NAMES)
    + tuple(f"force_{c}_{n}" for c in ("x", "y") for n in _NAMES)
    + tuple(f"tau_{j}_{n}" for j in ("hip", "knee", "ankle") for n in _NAMES)
    + tuple(f"ankle_{c}_{n}" for c in ("x", "y") for n in _NAMES)
)
"""Columns of ``MujocoRun.trace``, one row per step (the state after it; forces and
efforts of the step): s, m, m, rad, m/s, m/s, rad/s, m/s, ladder index, rad x 4, m x 4,
0/1 x 4, the ground's force on each foot (the weld's, or for a real foot MuJoCo's contact
forces by ``mj_contactForce``, moment about the ankle; N, N, N m), the command's ground
force (N), the stance efforts applied (the command's, plus any feed-forward; N m, N,
N m), MuJoCo's ankle positions (``MujocoBody.ankles``, m)."""


@dataclass
class MujocoRun:
    """A run on the MuJoCo body: ``trace`` (steps x ``TRACE_COLUMNS``, also by name:
    ``run["psi"]``), ``events`` (touch-downs, lift-offs, switches, halt), ``switches``,
    ``halted`` (the halt reason, or None) and ``summary`` (a dict; keys in ``run()``)."""

    trace: _F64
    events: List[Event]
    summary: Dict[str, Any]
    halted: Optional[str] = None
    switches: List[Event] = field(default_factory=list)

    def __getitem__(self, name: str) -> _F64:
        return np.asarray(self.trace[:, TRACE_COLUMNS.index(name)])


def _speed_at(speed: Union[float, SpeedProfile], t: float) -> float:
    return float(speed.at(t)) if isinstance(speed, SpeedProfile) else float(speed)


def run(duration: float, params: Optional[Params] = None, gait: Union[str, int] = "walk",
        speed: Union[float, SpeedProfile] = 1.0, *,
        leg_mass_fraction: float = LEG_MASS_FRACTION, foot: str = "pinned",
        compensation: str = "none", servo_frequency: Optional[float] = None) -> MujocoRun:
    """``duration`` seconds (whole steps) on a new ``MujocoBody`` started in ``gait`` at
    the starting speed, the speed (m/s; a number or a ``SpeedProfile``) read at each
    step's start time as the built-in simulator reads it. A fall ends the run early with
    ``halted`` set (no exception).

    ``summary``: ``duration``, ``distance`` (m), ``mean_speed`` (m/s, distance over
    duration), ``mean_speed_last_quarter``, ``height_min``/``height_max`` (m),
    ``pitch_min``/``pitch_max`` (psi, rad), ``peak_force`` (largest weld F_Y over
    ``body.mass * g``), ``weld_min_fy`` (N, the least vertical weld force over pinned
    feet, touch-down steps included), ``weld_pulls`` (steps with a pinned foot pulled,
    F_Y < 0), ``muscle_theta_per_m``, ``basal_per_m``, ``measured_per_m`` (their sum,
    J/m, the built-in's ``energy.measured_per_m``), ``cost_of_transport``, ``switches``
    (dicts: time, from_name, to_name, speed), ``final_gait``, ``halted``,
    ``touchdown_height_min``/``_max`` (foot Y at the touch-downs, m), ``leg_mass`` (kg per
    leg), ``compensation``, ``unloaded_lift_offs`` (feet released in stance because the
    weld pulled), ``foot``, ``slip_max``/``slip_median`` (m) and ``scuff_steps``/
    ``scuff_time`` (see ``_slip_and_scuff``: from MuJoCo's ankle positions and ground
    forces; for real feet the "weld" keys are the contacts')."""
    p = Params() if params is None else params
    d = float(duration)
    if not (math.isfinite(d) and d > 0.0):
        raise _error("duration", d, f"duration must be finite and > 0, got {d:g}")
    v0 = _speed_at(speed, 0.0)
    body = MujocoBody(p, gait, v0, leg_mass_fraction=leg_mass_fraction, foot=foot,
                      compensation=compensation, servo_frequency=servo_frequency)
    n = int(round(d / p.dt))
    trace = np.zeros((n, len(TRACE_COLUMNS)))
    events: List[Event] = []
    b_visc, k2 = p.energy.viscosity, p.energy.basal
    betas = body._betas
    muscle = basal = mech = 0.0
    td_lo, td_hi = math.inf, -math.inf
    steps = 0
    names = list(p.gait_names)
    x_start = float(body.data.qpos[0])
    for k in range(n):
        t = k * p.dt
        v_cmd = _speed_at(speed, t)
        gait_before = body.controller.gait
        contact_before = list(body.contact)
        vel = body.data.qvel.tolist()
        try:
            cmd = body.step(v_cmd)
        except _core.SimulationError:  # the state it was given was already a fall
            events.extend(body.events)
            break
        steps += 1
        f = body.weld_forces()
        q = body.data.qpos.tolist()
        qv = body.data.qvel.tolist()
        tau = body.applied_tau
        # Energies of docs/MODEL.md section 7 at the start-of-step rates, in the gait in
        # force at the start of the step.
        beta = betas[gait_before]
        basal += k2 * (1.0 - beta) / beta * p.dt
        for i in range(4):
            thd = vel[3 + 3 * i] - vel[2]
            muscle += b_visc * thd * thd * p.dt
            if contact_before[i]:
                tl = tau[i]
                mech += (abs(tl[0] * vel[3 + 3 * i]) + abs(tl[1] * vel[4 + 3 * i])
                         + abs(tl[2] * vel[5 + 3 * i])) * p.dt
        for e in body.events:
            if e.kind == "touch_down" and e.leg is not None:
                h = body._foot(e.leg, q)[1]
                td_lo, td_hi = min(td_lo, h), max(td_hi, h)
        events.extend(body.events)
        if cmd.switch is not None:
            sw = dict(cmd.switch)
            ev = Event._from_state({"time": body.time, "names": [sw["from_name"],
                                                                  sw["to_name"]],
                                    "event": {"switch": {
                                        "from": sw["from_gait"], "to": sw["to_gait"],
                                        "speed": sw["speed"], "energy": sw["energy"],
                                        "amplitude": sw["amplitude"]}}})
            events.append(ev)
        theta = [q[3 + 3 * i] - q[2] for i in range(4)]
        length = [body._yd + q[4 + 3 * i] for i in range(4)]
        force = cmd.force
        trace[k] = ([body.time, q[0], q[1], q[2] + math.pi / 2, qv[0], qv[1], qv[2], v_cmd,
                     body.controller.gait] + theta + length + [float(c) for c in body.contact]
                    + f.T.ravel().tolist() + force.T.ravel().tolist()
                    + np.asarray(tau).T.ravel().tolist()
                    + body.ankles().T.ravel().tolist())
        if body.halted is not None:
            break
    trace = trace[:steps]
    distance = float(body.data.qpos[0]) - x_start
    duration_run = steps * p.dt
    col = {c: i for i, c in enumerate(TRACE_COLUMNS)}
    fy = trace[:, [col[f"weld_fy_{nm}"] for nm in _NAMES]]
    pinned = trace[:, [col[f"contact_{nm}"] for nm in _NAMES]] > 0.5
    # A foot's force in the step it touched down is the weld's first (the row records
    # the contact after the step): take forces of feet pinned at the start of the step.
    pinned_during = np.vstack([body_start_contact(p, gait, v0), pinned[:-1]]) \
        if steps > 0 else pinned
    fy_pinned = fy[pinned_during]
    switches = [e for e in events if e.kind == "switch"]
    q4 = max(steps // 4, 1)
    xcol = trace[:, col["x"]]
    last_quarter = ((xcol[-1] - xcol[-q4 - 1]) / (q4 * p.dt)) if steps > q4 else float("nan")
    weight = p.body.mass * p.body.gravity
    summary: Dict[str, Any] = {
        "duration": duration_run,
        "distance": distance,
        "mean_speed": distance / duration_run if duration_run > 0 else float("nan"),
        "mean_speed_last_quarter": float(last_quarter),
        "height_min": float(trace[:, col["y"]].min()) if steps else float("nan"),
        "height_max": float(trace[:, col["y"]].max()) if steps else float("nan"),
        "pitch_min": float(trace[:, col["psi"]].min()) if steps else float("nan"),
        "pitch_max": float(trace[:, col["psi"]].max()) if steps else float("nan"),
        "peak_force": float(fy.max() / weight) if steps else float("nan"),
        "weld_min_fy": float(fy_pinned.min()) if fy_pinned.size else float("nan"),
        "weld_pulls": int((fy_pinned < 0.0).sum()),
        "muscle_theta_per_m": muscle / distance if distance > 0 else float("inf"),
        "basal_per_m": basal / distance if distance > 0 else float("inf"),
        "measured_per_m": (muscle + basal) / distance if distance > 0 else float("inf"),
        "cost_of_transport": mech / (weight * distance) if distance > 0 else float("inf"),
        "switches": [{"time": e.time, "from_name": e.from_name, "to_name": e.to_name,
                      "speed": e.speed} for e in switches],
        "final_gait": names[body.controller.gait],
        "halted": body.halted,
        "touchdown_height_min": td_lo,
        "touchdown_height_max": td_hi,
        "leg_mass": body.leg_mass_fraction * p.body.mass,
        "compensation": compensation,
        "unloaded_lift_offs": body.unloaded_lift_offs,
        "foot": body.foot,
        **_slip_and_scuff(trace, col, pinned, pinned_during, weight, p.dt),
    }
    return MujocoRun(trace=trace, events=events, summary=summary, halted=body.halted,
                     switches=switches)


def _slip_and_scuff(trace: _F64, col: Dict[str, int], stance: npt.NDArray[np.bool_],
                    stance_during: npt.NDArray[np.bool_], weight: float,
                    dt: float) -> Dict[str, Any]:
    """How far feet slid while in stance, from MuJoCo's ankle positions: ``slip_max`` (m,
    the largest horizontal distance of an ankle from where it touched down, over stance
    steps), ``slip_median`` (m, the median over stances of that distance at lift-off or
    at the end), and ``scuff_steps`` (steps x legs with a foot out of stance at the
    step's start pressed on the ground in the step by more than 1 % of
    ``body.mass * g``; ``scuff_time``: the same in s).
    Pinned feet do not slide (up to the weld's softness) and never scuff (contacts off)."""
    n = trace.shape[0]
    slip_max, ends = 0.0, []
    scuff = 0
    for i, nm in enumerate(_NAMES):
        x = trace[:, col[f"ankle_x_{nm}"]]
        fy = trace[:, col[f"weld_fy_{nm}"]]
        scuff += int(((~stance_during[:, i]) & (fy > 0.01 * weight)).sum())
        start: Optional[float] = None
        last = 0.0
        for k in range(n):
            if stance[k, i]:
                if start is None:
                    start = float(x[k])
                last = abs(float(x[k]) - start)
                slip_max = max(slip_max, last)
            elif start is not None:
                ends.append(last)
                start = None
        if start is not None:
            ends.append(last)
    return {"slip_max": slip_max,
            "slip_median": float(np.median(ends)) if ends else float("nan"),
            "scuff_steps": scuff, "scuff_time": scuff * dt}


def body_start_contact(params: Params, gait: Union[str, int], speed: float) -> List[bool]:
    """The legs in stance at the start of a run (the built-in plant's starting state)."""
    return [bool(c) for c in _core.Plant(params, gait=gait, speed=speed).contact]


def plant_summary(result: Any) -> Dict[str, Any]:
    """The keys of ``MujocoRun.summary`` that the built-in plant has, from a
    ``Simulator.run`` result: for the table of one body against the other."""
    s = result.summary
    p = result.params
    weight = p.body.mass * p.body.gravity
    e = s["energy"]
    return {
        "duration": s["duration"], "distance": s["distance"],
        "mean_speed": s["mean_speed"], "mean_speed_last_quarter": s["mean_speed_last_quarter"],
        "height_min": float(np.min(result.y)), "height_max": float(np.max(result.y)),
        "pitch_min": float(np.min(result.psi)), "pitch_max": float(np.max(result.psi)),
        "peak_force": float(np.nanmax(result.force_y) / weight),  # NaN: legs in swing
        "muscle_theta_per_m": e["muscle_theta_per_m"], "basal_per_m": e["basal_per_m"],
        "measured_per_m": e["measured_per_m"], "cost_of_transport": e["cost_of_transport"],
        "switches": [{"time": w.time, "from_name": w.from_name, "to_name": w.to_name,
                      "speed": w.speed} for w in result.switches],
        "final_gait": s["final_gait"], "halted": s["halted"],
    }


def _gl_error() -> Optional[str]:
    """None where ``mujoco.Renderer`` can draw, else why not."""
    try:
        m = _mj.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody>"
                                        "</mujoco>")
        r = _mj.Renderer(m, 8, 8)
        r.close()
    except Exception as e:  # noqa: BLE001 - any GL failure means "no renderer here"
        return (f"no OpenGL backend for mujoco.Renderer ({type(e).__name__}: {e}); set "
                "MUJOCO_GL=egl or MUJOCO_GL=osmesa with the library installed")
    return None


def frames(duration: float, params: Optional[Params] = None, gait: Union[str, int] = "walk",
           speed: Union[float, SpeedProfile] = 1.0, *, fps: float = 30.0, width: int = 640,
           height: int = 360, **body: Any) -> npt.NDArray[np.uint8]:
    """Offscreen frames of a run through ``mujoco.Renderer``: (n, height, width, 3) RGB,
    ``fps`` frames per second of model time, from the side camera that follows the trunk;
    ``body`` keyword arguments go to ``MujocoBody``. Raises ``RuntimeError`` naming the
    cause where no OpenGL backend exists (try ``MUJOCO_GL=egl`` or ``osmesa``)."""
    why = _gl_error()
    if why is not None:
        raise RuntimeError(why)
    p = Params() if params is None else params
    b = MujocoBody(p, gait, _speed_at(speed, 0.0), **body)
    renderer = _mj.Renderer(b.model, height, width)
    every = max(int(round(1.0 / (fps * p.dt))), 1)
    out = []
    try:
        for k in range(int(round(duration / p.dt))):
            if k % every == 0:
                renderer.update_scene(b.data, camera="side")
                out.append(renderer.render().copy())
            b.step(_speed_at(speed, k * p.dt))
            if b.halted is not None:
                break
    finally:
        renderer.close()
    return np.array(out, dtype=np.uint8)


def save_gif(path: str, images: npt.NDArray[np.uint8], fps: float = 30.0) -> None:
    """Write ``frames(...)`` as an animated GIF (needs pillow, the ``plot`` extra)."""
    from PIL import Image

    pics = [Image.fromarray(f) for f in images]
    pics[0].save(path, save_all=True, append_images=pics[1:], loop=0,
                 duration=int(round(1000.0 / fps)))


def view(duration: float = 20.0, params: Optional[Params] = None,
         gait: Union[str, int] = "walk", speed: Union[float, SpeedProfile] = 1.0,
         **body: Any) -> None:
    """Run in MuJoCo's interactive viewer (``mujoco.viewer.launch_passive``) in real time;
    closing the window ends the run. Needs a display: raises ``RuntimeError`` saying so
    where none exists (use ``frames`` there)."""
    import os
    import time

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
            or os.name == "nt" or os.uname().sysname == "Darwin"):
        raise RuntimeError("quadgait.mujoco.view needs a display (DISPLAY is unset); "
                           "quadgait.mujoco.frames renders offscreen instead")
    import mujoco.viewer  # type: ignore[import-not-found, import-untyped, unused-ignore]

    p = Params() if params is None else params
    b = MujocoBody(p, gait, _speed_at(speed, 0.0), **body)
    with mujoco.viewer.launch_passive(b.model, b.data) as v:
        t0 = time.perf_counter()
        for k in range(int(round(duration / p.dt))):
            if not v.is_running() or b.halted is not None:
                break
            b.step(_speed_at(speed, k * p.dt))
            v.sync()
            lag = k * p.dt - (time.perf_counter() - t0)
            if lag > 0:
                time.sleep(lag)


__all__ = [
    "COMPENSATIONS", "CONTACT_SOLREF", "COP_MARGIN", "FOOT_MODELS", "FOOT_SOLE",
    "FRICTION_MARGIN", "LAND_CLEARANCE", "LEG_MASS_FRACTION", "REAL_FEET", "TOUCHDOWN_HEIGHT",
    "TOUCHDOWN_REACH",
    "TRACE_COLUMNS", "MujocoBody", "MujocoRun", "frames", "mjcf", "plant_summary", "run",
    "save_gif", "view",
]
