//! The controller on its own, as a robot stack would run it: an observation of the trunk
//! and legs and a commanded speed in; hip targets, the contact schedule and actuator
//! commands out. It holds the CPG, the gait and the switching rule's dwell timer; it knows
//! nothing of the plant, which may be [`crate::plant`], another simulator or a robot.

use crate::cpg::{self, CpgState, TargetConstants};
use crate::events::GaitSwitch;
use crate::kinematics::{attitude_sin_cos, LegFrame};
use crate::model::Model;
use crate::params::SpeedSource;
use crate::switching;
use crate::trunk_control::{distribute, pd_wrench};
use crate::NUM_LEGS;
use nalgebra::{Matrix3, Vector3};

/// What the controller is told about one leg.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegObservation {
    /// Leg angle theta from the downward vertical, rad, positive with the foot behind the hip.
    pub theta: f64,
    /// Leg length r (hip to foot), m.
    pub length: f64,
    /// Whether the foot is on the ground.
    pub contact: bool,
}

/// What the controller is told each step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Observation {
    /// Trunk pose `[X, Y, psi]`: m, m, rad (psi from the downward vertical, pi/2 level).
    pub position: [f64; 3],
    /// Trunk velocity `[X', Y', psi']`: m/s, m/s, rad/s.
    pub velocity: [f64; 3],
    /// Legs LF, RF, LH, RH.
    pub legs: [LegObservation; NUM_LEGS],
}

/// What the controller commands for one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Command {
    /// Hip-angle targets theta_d, rad: eq (21) for swing legs (to follow), eq (20) for
    /// stance legs (a reference to report tracking against).
    pub hip_target: [f64; NUM_LEGS],
    /// Contact schedule from the new phases: `true` = the leg should be in stance.
    pub stance: [bool; NUM_LEGS],
    /// Actuator efforts `[T_h, T_k, T_a]` per leg: N m, N, N m (zero in swing).
    pub tau: [[f64; 3]; NUM_LEGS],
    /// Force on the trunk (= ground reaction) `[F_X, F_Y]` per leg, N.
    pub force: [[f64; 2]; NUM_LEGS],
    /// Legs in contact kept by the unilateral active set.
    pub active: [bool; NUM_LEGS],
    /// Joint rates `J_i qdot` of legs in contact `[q_h', q_k', q_a']`: rad/s, m/s, rad/s.
    pub joint_rate: [[f64; 3]; NUM_LEGS],
    /// Wrench the legs produce on the trunk, `sum J_i^T tau_i`: N, N, N m (gravity excluded).
    pub wrench: [f64; 3],
    /// Ladder index of the gait in force after this step.
    pub gait: u8,
    /// The switch decided in this step, if any.
    pub switch: Option<GaitSwitch>,
    /// Speed the switching rule read, m/s.
    pub speed_read: f64,
    /// Eq (1) at that speed in the gait that was in force, J/m.
    pub energy: f64,
    /// Eq (15) at that speed in the gait that was in force, rad.
    pub amplitude: f64,
}

/// The controller's state: oscillators, gait and the dwell after a switch. It keeps no
/// clock of its own: time is the caller's step count times `dt` (`Data::time` in the
/// simulator), and the dwell is counted in steps.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Controller {
    /// Oscillator phases and phase-difference targets.
    pub cpg: CpgState,
    /// Ladder index of the current gait.
    pub gait: u8,
    /// Steps still to come before the switching rule may switch again: set to
    /// `round(dwell_cycles * T / dt)` of the new gait at a switch, one less each update.
    pub dwell_steps: u64,
}

impl Controller {
    /// A controller in ladder gait `gait`, locked at that gait's phase offsets with LF at
    /// phase 0 (touch-down side of mid-stance). `gait` must be a valid ladder index.
    pub fn new(model: &Model, gait: usize) -> Self {
        let beta = model.gait(gait).beta;
        Self {
            cpg: CpgState::locked(beta, model.params().cpg.beta0, 0.0),
            gait: gait as u8,
            dwell_steps: 0,
        }
    }

    /// One control step of `model.params().dt`: torques for the observed contacts, then the
    /// CPG, the switching rule, and the hip targets and contact schedule from the new
    /// phases. `speed` is the commanded forward speed, m/s (finite, >= 0: the caller checks).
    pub fn update(&mut self, model: &Model, obs: &Observation, speed: f64) -> Command {
        let p = model.params();
        let dt = p.dt;
        let mut cmd = Command::default();

        // Trunk control: PD wrench distributed over the legs on the ground.
        let (sin_psi, cos_psi) = attitude_sin_cos(obs.position[2]);
        let qd = Vector3::from(obs.velocity);
        let mut jac = [Matrix3::zeros(); NUM_LEGS];
        let mut contact = [false; NUM_LEGS];
        for i in 0..NUM_LEGS {
            let leg = &obs.legs[i];
            if leg.contact {
                let j = LegFrame::new(
                    leg.theta,
                    leg.length,
                    sin_psi,
                    cos_psi,
                    p.body.hip_offset[i],
                )
                .jacobian();
                let rate = j * qd;
                cmd.joint_rate[i] = [rate[0], rate[1], rate[2]];
                jac[i] = j;
                contact[i] = true;
            }
        }
        let mut rhs = pd_wrench(&p.control, &obs.position, &obs.velocity, speed);
        rhs[1] += p.body.mass * p.body.gravity;
        let efforts = distribute(&jac, contact, &rhs, p.control.ankle_torque);
        cmd.tau = efforts.tau;
        cmd.force = efforts.force;
        cmd.active = efforts.active;
        cmd.wrench = efforts.wrench;

        // Oscillators and targets, in the gait in force at the start of the step.
        let g = *model.gait(self.gait as usize);
        cpg::advance(
            &mut self.cpg,
            &g,
            p.cpg.coupling_gain,
            p.cpg.diagonal_coupling,
            p.cpg.k_d,
            dt,
        );
        self.dwell_steps = self.dwell_steps.saturating_sub(1);

        // Energy-based switching.
        cmd.speed_read = match p.switching.speed_source {
            SpeedSource::Measured => obs.velocity[0],
            SpeedSource::Commanded => speed,
        };
        let verdict = switching::evaluate(model, self.gait as usize, cmd.speed_read);
        cmd.energy = verdict.energy;
        cmd.amplitude = verdict.amplitude;
        if p.switching.enabled && self.dwell_steps == 0 {
            if let Some(next) = verdict.next {
                let from = self.gait;
                self.gait = next as u8;
                let ng = model.gait(next);
                cpg::kick_unstable(&mut self.cpg, ng, p.cpg.d_kick);
                // Saturating: an absurd dwell means "never again", not a wrapped count.
                self.dwell_steps = libm::round(p.switching.dwell_cycles * ng.period / dt) as u64;
                cmd.switch = Some(GaitSwitch {
                    from,
                    to: next as u8,
                    speed: cmd.speed_read,
                    energy: verdict.energy,
                    amplitude: verdict.amplitude,
                });
            }
        }
        cmd.gait = self.gait;

        // Hip targets and contact schedule from the new phases, in the gait now in force.
        let g = model.gait(self.gait as usize);
        let mut tc = TargetConstants::new(speed, g, model.hip_height[0]);
        for i in 0..NUM_LEGS {
            if i > 0 && model.hip_height[i] != model.hip_height[i - 1] {
                tc = TargetConstants::new(speed, g, model.hip_height[i]);
            }
            let phi = self.cpg.phase[i];
            cmd.hip_target[i] = cpg::hip_target(phi, g, &tc);
            cmd.stance[i] = g.in_stance(phi);
        }
        cmd
    }
}
