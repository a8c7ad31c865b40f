//! The simulated plant (section 2.1, appendix A): a planar trunk with four massless legs.
//!
//! Stance legs keep their foot where it touched down; their length and angle are computed
//! from the hip and the stored foot every step (geometry, not integration, so nothing
//! drifts). Swing legs keep a constant length and follow their hip target with a
//! first-order lag, integrated exactly. Contacts follow the controller's schedule: a foot
//! is placed where the leg line at the current angle meets the ground, `r = H_y / cos th`;
//! at lift-off the length jumps to the swing length (kinematic only, at no cost).

use crate::controller::{Command, LegObservation, Observation};
use crate::events::{Event, Events, HaltReason};
use crate::kinematics::{attitude_sin_cos, hip_position, hip_position_with};
use crate::model::Model;
use crate::NUM_LEGS;
use core::f64::consts::FRAC_PI_2;

/// One leg of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegState {
    /// Leg angle theta, rad, positive with the foot behind the hip.
    pub theta: f64,
    /// Leg length r, m.
    pub length: f64,
    /// Foot position along X while in stance, m (the foot is on the ground, Y = 0).
    pub foot_x: f64,
    /// Whether the foot is on the ground.
    pub contact: bool,
}

/// The trunk and its legs.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Plant {
    /// Trunk pose `[X, Y, psi]`: m, m, rad.
    pub position: [f64; 3],
    /// Trunk velocity `[X', Y', psi']`: m/s, m/s, rad/s.
    pub velocity: [f64; 3],
    /// Legs LF, RF, LH, RH.
    pub legs: [LegState; NUM_LEGS],
}

impl Plant {
    /// A trunk at `X = 0`, the target height and attitude, moving forward at `speed` (m/s),
    /// with leg angles `theta` (rad) and contacts `contact`: stance feet are placed under
    /// the leg line, swing legs get the swing length.
    pub fn new(
        model: &Model,
        speed: f64,
        theta: [f64; NUM_LEGS],
        contact: [bool; NUM_LEGS],
    ) -> Self {
        let c = &model.params().control;
        let mut plant = Self {
            position: [0.0, c.height, c.pitch],
            velocity: [speed, 0.0, 0.0],
            ..Self::default()
        };
        for i in 0..NUM_LEGS {
            plant.legs[i] = LegState {
                theta: theta[i],
                length: model.swing_length(),
                foot_x: 0.0,
                contact: false,
            };
            if contact[i] {
                plant.touch_down(model, i);
            }
        }
        plant.update_stance_geometry(model);
        plant
    }

    /// What a controller would observe: the trunk state, leg angles, lengths and contacts.
    pub fn observe(&self) -> Observation {
        let mut legs = [LegObservation::default(); NUM_LEGS];
        for (o, l) in legs.iter_mut().zip(&self.legs) {
            *o = LegObservation {
                theta: l.theta,
                length: l.length,
                contact: l.contact,
            };
        }
        Observation {
            position: self.position,
            velocity: self.velocity,
            legs,
        }
    }

    /// What actuator efforts `tau` (`[T_h, T_k, T_a]` per leg: N m, N, N m) do to the
    /// trunk now: the wrench `sum J_i^T tau_i` (N, N, N m) over the legs in contact, and
    /// each leg's force on the trunk `[F_X, F_Y]` (N; the ground reaction; zero in swing,
    /// where a massless leg transmits nothing). Without `control.ankle_torque` the ankle
    /// torques have no effect. The same sums, in the same order, as the controller's own
    /// (`distribute`), so the controller's efforts give its wrench bit for bit.
    pub fn efforts_wrench(
        &self,
        model: &Model,
        tau: &[[f64; 3]; NUM_LEGS],
    ) -> ([f64; 3], [[f64; 2]; NUM_LEGS]) {
        let p = model.params();
        let (s, c) = attitude_sin_cos(self.position[2]);
        let mut total = nalgebra::Vector3::zeros();
        let mut force = [[0.0; 2]; NUM_LEGS];
        for i in 0..NUM_LEGS {
            let leg = &self.legs[i];
            if !leg.contact {
                continue;
            }
            let mut j =
                crate::kinematics::LegFrame::new(leg.theta, leg.length, s, c, p.body.hip_offset[i])
                    .jacobian();
            if !p.control.ankle_torque {
                j.row_mut(2).fill(0.0);
            }
            let w = j.tr_mul(&nalgebra::Vector3::from(tau[i]));
            total += w;
            force[i] = [w[0], w[1]];
        }
        ([total[0], total[1], total[2]], force)
    }

    /// Hip position `(x, y)` of leg `i`, m.
    #[inline]
    pub fn hip(&self, model: &Model, i: usize) -> [f64; 2] {
        hip_position(&self.position, model.params().body.hip_offset[i])
    }

    /// Foot position `(x, y)` of leg `i`, m (on the ground in stance; may be below it in
    /// swing, where the massless leg is kinematic only).
    pub fn foot(&self, model: &Model, i: usize) -> [f64; 2] {
        let h = self.hip(model, i);
        let l = &self.legs[i];
        let (s, c) = libm::sincos(l.theta);
        [h[0] - l.length * s, h[1] - l.length * c]
    }

    /// Advances the plant by one step of `model.params().dt` under `cmd`, whose efforts
    /// produce `wrench` (`sum J_i^T tau_i`: N, N, N m) on the trunk: trunk dynamics
    /// (semi-implicit Euler), the swing lag, contact events, stance geometry; then checks for
    /// falls and non-finite values. Returns each leg's angle rate in swing (rad/s; 0 in
    /// stance). Events are appended to `events`; a halt reason is returned in `Err`.
    pub fn advance(
        &mut self,
        model: &Model,
        cmd: &Command,
        wrench: &[f64; 3],
        events: &mut Events,
    ) -> Result<[f64; NUM_LEGS], HaltReason> {
        let p = model.params();
        let dt = p.dt;
        let b = &p.body;

        // M qdd = sum J_i^T tau_i + G.
        let acc = [
            wrench[0] / b.mass,
            wrench[1] / b.mass - b.gravity,
            wrench[2] / b.inertia,
        ];
        for k in 0..3 {
            self.velocity[k] += acc[k] * dt;
            self.position[k] += self.velocity[k] * dt;
        }

        // Swing legs follow their targets: th = thd + (th - thd) exp(-dt / tau_sw).
        let mut swing_rate = [0.0; NUM_LEGS];
        for i in 0..NUM_LEGS {
            let leg = &mut self.legs[i];
            if !leg.contact {
                let target = cmd.hip_target[i];
                let new = target + (leg.theta - target) * model.lag_decay();
                swing_rate[i] = (new - leg.theta) / dt;
                leg.theta = new;
            }
        }

        // The attitude's sine and cosine at the step's end, once for the lift-offs, the
        // stance geometry and the fall check.
        let (s, c) = attitude_sin_cos(self.position[2]);
        // Contact events from the schedule.
        for i in 0..NUM_LEGS {
            match (self.legs[i].contact, cmd.stance[i]) {
                (true, false) => {
                    // The step was spent in stance: the angle at its end comes from the
                    // stored foot, as for every stance leg, before the leg swings.
                    self.stance_angle(model, i, s, c);
                    let leg = &mut self.legs[i];
                    leg.contact = false;
                    leg.length = model.swing_length();
                    let _ = events.push(Event::LiftOff { leg: i as u8 });
                }
                (false, true) => {
                    if let Some(x) = self.touch_down(model, i) {
                        let _ = events.push(Event::TouchDown {
                            leg: i as u8,
                            foot_x: x,
                        });
                    }
                }
                _ => {}
            }
        }
        self.stance_geometry_with(model, s, c);
        self.check_with(model, s, c).map(|()| swing_rate)
    }

    /// Places the foot of leg `i` where its line meets the ground; `None` (and no contact)
    /// when the hip is not above the ground or the leg points above the horizontal.
    fn touch_down(&mut self, model: &Model, i: usize) -> Option<f64> {
        let h = self.hip(model, i);
        let leg = &mut self.legs[i];
        let (s, c) = libm::sincos(leg.theta);
        if h[1] <= 0.0 || c <= 0.0 {
            return None;
        }
        leg.length = h[1] / c;
        leg.foot_x = h[0] - leg.length * s;
        leg.contact = true;
        Some(leg.foot_x)
    }

    /// Recomputes r and theta of every stance leg from its hip and stored foot.
    pub fn update_stance_geometry(&mut self, model: &Model) {
        let (s, c) = attitude_sin_cos(self.position[2]);
        self.stance_geometry_with(model, s, c);
    }

    /// [`Plant::update_stance_geometry`] with `(s, c)` the sine and cosine of the trunk
    /// attitude.
    #[inline]
    fn stance_geometry_with(&mut self, model: &Model, s: f64, c: f64) {
        for i in 0..NUM_LEGS {
            if self.legs[i].contact {
                self.stance_angle(model, i, s, c);
            }
        }
    }

    /// Sets r and theta of leg `i` from its hip and stored foot, with `(s, c)` the sine and
    /// cosine of the trunk attitude.
    #[inline]
    fn stance_angle(&mut self, model: &Model, i: usize, s: f64, c: f64) {
        let l = model.params().body.hip_offset[i];
        let dx = self.position[0] + l * s - self.legs[i].foot_x;
        let dy = self.position[1] - l * c;
        let leg = &mut self.legs[i];
        leg.length = libm::sqrt(dx * dx + dy * dy);
        leg.theta = crate::kinematics::leg_angle(dx, dy);
    }

    /// Falls and divergence: trunk or a hip at or below the ground, a leg at or beyond the
    /// horizontal, or any non-finite value.
    pub fn check(&self, model: &Model) -> Result<(), HaltReason> {
        let (s, c) = attitude_sin_cos(self.position[2]);
        self.check_with(model, s, c)
    }

    /// [`Plant::check`] with `(s, c)` the sine and cosine of the trunk attitude (not used
    /// before the values are known finite).
    #[inline]
    fn check_with(&self, model: &Model, s: f64, c: f64) -> Result<(), HaltReason> {
        let finite = self
            .position
            .iter()
            .chain(&self.velocity)
            .all(|v| v.is_finite())
            && self
                .legs
                .iter()
                .all(|l| l.theta.is_finite() && l.length.is_finite() && l.foot_x.is_finite());
        if !finite {
            return Err(HaltReason::NonFinite);
        }
        if self.position[1] <= 0.0 {
            return Err(HaltReason::TrunkOnGround);
        }
        for i in 0..NUM_LEGS {
            if hip_position_with(&self.position, model.params().body.hip_offset[i], s, c)[1] <= 0.0
            {
                return Err(HaltReason::HipOnGround(i as u8));
            }
            if libm::fabs(self.legs[i].theta) >= FRAC_PI_2 {
                return Err(HaltReason::LegHorizontal(i as u8));
            }
        }
        Ok(())
    }
}
