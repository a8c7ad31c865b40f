//! The controller on its own, as a robot stack would run it: an observation of the trunk
//! and legs and a commanded speed in; hip targets, the contact schedule and actuator
//! commands out. It holds the CPG, the gait and the switching rule's dwell timer; it knows
//! nothing of the plant, which may be [`crate::plant`], another simulator or a robot.
//!
//! One update is four named stages, in this order: trunk efforts ([`efforts`], stateless),
//! CPG advance, switching, and schedule (hip targets and contact phases), the last three in
//! [`Controller::advance`]. The output splits what goes to the actuators ([`Command`])
//! from what is reported ([`Telemetry`]).

use crate::contact_qp::{distribute_qp, ContactLimits};
use crate::cpg::{self, CpgState, TargetConstants};
use crate::error::{ParamError, Rule, StepError};
use crate::events::GaitSwitch;
use crate::gait::GaitIndex;
use crate::kinematics::{attitude_sin_cos, LegFrame};
use crate::model::Model;
use crate::params::{Distribution, SpeedSource};
use crate::switching;
use crate::trunk_control::{distribute, pd_wrench};
use crate::NUM_LEGS;
use nalgebra::{Matrix3, Vector3};

/// Who chooses the gait in a step: the paper's energy rule, or a policy of the caller's
/// (a learned one, a schedule, a person).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum GaitChoice {
    /// The energy-based switching rule of section 5.2.1 (when `switching.enabled`).
    #[default]
    EnergyRule,
    /// The gait of this ladder index, in place of the rule: when it differs from the gait
    /// in force and no dwell is running, the controller switches to it as the rule would
    /// (the same kick of the CPG toward the new gait and the same dwell after it, even two
    /// rungs at once); otherwise the gait stays. The rule does not run, whatever
    /// `switching.enabled` says (its energy and amplitude are still reported).
    Policy(GaitIndex),
}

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

/// Largest accepted |value| of an observed position (m, rad) or rate (m/s, rad/s): beyond
/// anything physical, small enough that the torque solve stays finite.
pub const MAX_OBSERVED: f64 = 1e6;
/// Shortest accepted leg length, m (the Jacobian divides by it).
pub const MIN_LEG_LENGTH: f64 = 1e-3;
/// Longest accepted leg length, m.
pub const MAX_LEG_LENGTH: f64 = 1e3;

impl Observation {
    /// Checks that the controller can act on this observation: positions and rates finite
    /// with |value| <= [`MAX_OBSERVED`], |theta| < pi/2 rad, leg lengths in
    /// [[`MIN_LEG_LENGTH`], [`MAX_LEG_LENGTH`]] m. The error names the field
    /// (`position[1]`, `legs[2].theta`) and its value.
    pub fn validate(&self) -> Result<(), ParamError> {
        let bound = Rule::ClosedInterval {
            lo: -MAX_OBSERVED,
            hi: MAX_OBSERVED,
        };
        for i in 0..3 {
            for (field, v) in [
                ("position", self.position[i]),
                ("velocity", self.velocity[i]),
            ] {
                if !(v.is_finite() && libm::fabs(v) <= MAX_OBSERVED) {
                    return Err(ParamError::new(field, v, bound).at(i));
                }
            }
        }
        let half = core::f64::consts::FRAC_PI_2;
        for (i, leg) in self.legs.iter().enumerate() {
            if !(leg.theta.is_finite() && libm::fabs(leg.theta) < half) {
                let rule = Rule::OpenInterval {
                    lo: -half,
                    hi: half,
                };
                return Err(ParamError::new("legs.theta", leg.theta, rule).at(i));
            }
            let in_range = leg.length >= MIN_LEG_LENGTH && leg.length <= MAX_LEG_LENGTH;
            if !in_range {
                let rule = Rule::ClosedInterval {
                    lo: MIN_LEG_LENGTH,
                    hi: MAX_LEG_LENGTH,
                };
                return Err(ParamError::new("legs.length", leg.length, rule).at(i));
            }
        }
        Ok(())
    }
}

/// What goes to the actuators for one step.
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
}

/// What the controller reports about one step besides the command (telemetry).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Telemetry {
    /// Force on the trunk (= ground reaction) `[F_X, F_Y]` per leg, N.
    pub force: [[f64; 2]; NUM_LEGS],
    /// Legs in contact kept by the unilateral active set.
    pub active: [bool; NUM_LEGS],
    /// Joint rates `J_i qdot` of legs in contact `[q_h', q_k', q_a']`: rad/s, m/s, rad/s.
    pub joint_rate: [[f64; 3]; NUM_LEGS],
    /// Wrench the legs produce on the trunk, `sum J_i^T tau_i`: N, N, N m (gravity excluded).
    pub wrench: [f64; 3],
    /// The PD wrench plus gravity compensation minus `wrench`: what the legs did not
    /// produce, N, N, N m (zero to rounding under "min_norm" unless legs were dropped or
    /// the stance set cannot produce some direction).
    pub shortfall: [f64; 3],
    /// Under "contact_qp", the binding constraints of each leg, bits of
    /// [`crate::contact_qp::ActiveConstraint`]; 0 under "min_norm".
    pub constraints: [u8; NUM_LEGS],
    /// Ladder index of the gait in force after this step.
    pub gait: GaitIndex,
    /// The switch decided in this step, if any.
    pub switch: Option<GaitSwitch>,
    /// Speed the switching rule read, m/s.
    pub speed_read: f64,
    /// Eq (1) at that speed in the gait that was in force, J/m.
    pub energy: f64,
    /// Eq (15) at that speed in the gait that was in force, rad.
    pub amplitude: f64,
}

/// One control step's output: the actuator command and the telemetry.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ControlOutput {
    /// What goes to the actuators.
    pub command: Command,
    /// Everything else the step computed.
    pub telemetry: Telemetry,
}

/// Stage 1's result: the leg efforts for the observed contacts.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Efforts {
    /// Actuator efforts `[T_h, T_k, T_a]` per leg: N m, N, N m (zero off the active set).
    pub tau: [[f64; 3]; NUM_LEGS],
    /// Force on the trunk `[F_X, F_Y]` per leg, N.
    pub force: [[f64; 2]; NUM_LEGS],
    /// Legs kept by the unilateral active set.
    pub active: [bool; NUM_LEGS],
    /// Joint rates `J_i qdot` of legs in contact: rad/s, m/s, rad/s.
    pub joint_rate: [[f64; 3]; NUM_LEGS],
    /// `sum J_i^T tau_i`: N, N, N m.
    pub wrench: [f64; 3],
}

/// The controller's state: oscillators, gait and the dwell after a switch. It keeps no
/// clock of its own: time is the caller's step count times `dt` (`Data::time` in the
/// simulator), and the dwell is counted in steps. Its fields are private so that no
/// edit can put the gait off the ladder; a deserialized one is checked by
/// [`Controller::validate`] (or `Data::validate`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Controller {
    cpg: CpgState,
    gait: GaitIndex,
    dwell_steps: u64,
}

impl Controller {
    /// A controller in ladder gait `gait`, locked at that gait's phase offsets with LF at
    /// phase 0 (touch-down side of mid-stance). Errs (field `gait`) off the ladder.
    pub fn new(model: &Model, gait: usize) -> Result<Self, ParamError> {
        let gait = model.gait_index(gait)?;
        Ok(Self::locked(model, gait))
    }

    /// The locked start of a gait known to be on the ladder.
    pub(crate) fn locked(model: &Model, gait: GaitIndex) -> Self {
        let beta = model.gait(gait).beta;
        Self {
            cpg: CpgState::locked(beta, model.params().cpg.beta0, 0.0),
            gait,
            dwell_steps: 0,
        }
    }

    /// Oscillator phases and phase-difference targets.
    #[inline]
    pub fn cpg(&self) -> &CpgState {
        &self.cpg
    }

    /// Replaces the oscillator state (for perturbation experiments: a phase pushed off
    /// the locked pattern). Phases and targets must be finite (fields `cpg.phase[i]`,
    /// `cpg.d1`, `cpg.d2`); they are used as given, so keep them in [0, 2 pi).
    pub fn set_cpg(&mut self, cpg: CpgState) -> Result<(), ParamError> {
        for (i, &p) in cpg.phase.iter().enumerate() {
            if !p.is_finite() {
                return Err(ParamError::new("cpg.phase", p, Rule::Finite).at(i));
            }
        }
        for (field, v) in [("cpg.d1", cpg.d1), ("cpg.d2", cpg.d2)] {
            if !v.is_finite() {
                return Err(ParamError::new(field, v, Rule::Finite));
            }
        }
        self.cpg = cpg;
        Ok(())
    }

    /// Ladder index of the current gait.
    #[inline]
    pub fn gait(&self) -> GaitIndex {
        self.gait
    }

    /// Steps still to come before the switching rule may switch again: set to
    /// `round(dwell_cycles * T / dt)` of the new gait at a switch, one less each update.
    #[inline]
    pub fn dwell_steps(&self) -> u64 {
        self.dwell_steps
    }

    /// Checks a controller that did not come from [`Controller::new`] (deserialized):
    /// its gait on `model`'s ladder (field `controller.gait`), phases and targets finite
    /// (`controller.cpg.phase[i]`, `controller.cpg.d1`, `controller.cpg.d2`).
    pub fn validate(&self, model: &Model) -> Result<(), ParamError> {
        let g = self.gait.index();
        if g >= model.num_gaits() {
            let rule = Rule::Index {
                len: model.num_gaits(),
            };
            return Err(ParamError::new("controller.gait", g as f64, rule));
        }
        for (i, &p) in self.cpg.phase.iter().enumerate() {
            if !p.is_finite() {
                return Err(ParamError::new("controller.cpg.phase", p, Rule::Finite).at(i));
            }
        }
        for (field, v) in [
            ("controller.cpg.d1", self.cpg.d1),
            ("controller.cpg.d2", self.cpg.d2),
        ] {
            if !v.is_finite() {
                return Err(ParamError::new(field, v, Rule::Finite));
            }
        }
        Ok(())
    }

    /// One control step of `model.params().dt`: the four stages in order, [`efforts`]
    /// (trunk control for the observed contacts), then [`Controller::advance`] (CPG,
    /// switching, schedule). `speed` is the commanded forward speed, m/s. Refuses, leaving
    /// the controller untouched, a speed outside [0, MAX_SPEED], an observation that
    /// fails [`Observation::validate`], or a controller whose gait is off `model`'s ladder.
    pub fn update(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
    ) -> Result<ControlOutput, StepError> {
        self.check(model, obs, speed)?;
        Ok(self.update_valid(model, obs, speed))
    }

    /// [`Controller::update`] with the gait chosen by `choice` instead of always by the
    /// energy rule. Also refuses a policy's gait off `model`'s ladder.
    pub fn update_choosing(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
        choice: GaitChoice,
    ) -> Result<ControlOutput, StepError> {
        self.check(model, obs, speed)?;
        check_choice(model, choice)?;
        let mut out = ControlOutput::default();
        self.update_valid_into(model, obs, speed, choice, &mut out);
        Ok(out)
    }

    /// The refusals of [`Controller::update`] and [`Controller::advance`].
    fn check(&self, model: &Model, obs: &Observation, speed: f64) -> Result<(), StepError> {
        if !(0.0..=crate::MAX_SPEED).contains(&speed) {
            return Err(StepError::InvalidSpeed(speed));
        }
        if self.gait.index() >= model.num_gaits() {
            return Err(StepError::GaitOutOfRange(self.gait));
        }
        obs.validate().map_err(StepError::InvalidObservation)
    }

    /// [`Controller::update`] for inputs the caller has checked (the simulator: its
    /// state is checked after every step).
    #[inline]
    pub(crate) fn update_valid(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
    ) -> ControlOutput {
        let mut out = ControlOutput::default();
        self.update_valid_into(model, obs, speed, GaitChoice::EnergyRule, &mut out);
        out
    }

    /// [`Controller::update_valid`] writing into `out`, which must start as
    /// `ControlOutput::default()` (the stages leave the joint rates of swing legs and the
    /// switch as they find them).
    #[inline]
    pub(crate) fn update_valid_into(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
        choice: GaitChoice,
        out: &mut ControlOutput,
    ) {
        write_efforts(model, obs, speed, out);
        self.advance_into(model, obs, speed, choice, out);
    }

    /// Stages 2 to 4 (what a robot runs after applying [`efforts`], like MuJoCo's
    /// `mj_step2` after `mj_step1`): the CPG advance in the gait in force, the switching
    /// rule at the speed it reads, and the hip targets and contact schedule from the new
    /// phases. Returns the command without efforts (`tau` zero) and the telemetry of these
    /// stages. Refuses, leaving the controller untouched, what [`Controller::update`]
    /// refuses: a bad speed, a gait off `model`'s ladder, an invalid observation.
    pub fn advance(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
    ) -> Result<(Command, Telemetry), StepError> {
        self.check(model, obs, speed)?;
        let mut out = ControlOutput::default();
        self.advance_into(model, obs, speed, GaitChoice::EnergyRule, &mut out);
        Ok((out.command, out.telemetry))
    }

    /// Stages 2 to 4 writing into `out` (its efforts, forces and rates are left as they
    /// are).
    #[inline]
    fn advance_into(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
        choice: GaitChoice,
        out: &mut ControlOutput,
    ) {
        self.advance_cpg(model);
        self.switch(model, obs, speed, choice, &mut out.telemetry);
        out.telemetry.gait = self.gait;
        self.schedule(model, speed, &mut out.command);
    }

    /// Stage 2: the oscillators, in the gait in force at the start of the step; the
    /// dwell counts one step down.
    #[inline]
    fn advance_cpg(&mut self, model: &Model) {
        let p = model.params();
        let g = *model.gait(self.gait);
        cpg::advance(
            &mut self.cpg,
            &g,
            p.cpg.coupling_gain,
            p.cpg.diagonal_coupling,
            p.cpg.k_d,
            p.dt,
        );
        self.dwell_steps = self.dwell_steps.saturating_sub(1);
    }

    /// Stage 3: the energy-based switching rule at the speed it reads (measured or
    /// commanded), or the gait a policy chose; a switch kicks the CPG toward the new gait
    /// and starts the dwell.
    #[inline]
    fn switch(
        &mut self,
        model: &Model,
        obs: &Observation,
        speed: f64,
        choice: GaitChoice,
        t: &mut Telemetry,
    ) {
        let p = model.params();
        t.speed_read = match p.switching.speed_source {
            SpeedSource::Measured => obs.velocity[0],
            SpeedSource::Commanded => speed,
        };
        let verdict = switching::evaluate(model, self.gait, t.speed_read);
        t.energy = verdict.energy;
        t.amplitude = verdict.amplitude;
        let target = match choice {
            GaitChoice::EnergyRule => verdict.next.filter(|_| p.switching.enabled),
            GaitChoice::Policy(g) => (g != self.gait).then_some(g),
        };
        if self.dwell_steps == 0 {
            if let Some(next) = target {
                let from = self.gait;
                self.gait = next;
                let ng = model.gait(next);
                cpg::kick_unstable(&mut self.cpg, ng, p.cpg.d_kick);
                // Saturating: an absurd dwell means "never again", not a wrapped count.
                self.dwell_steps = libm::round(p.switching.dwell_cycles * ng.period / p.dt) as u64;
                t.switch = Some(GaitSwitch {
                    from,
                    to: next,
                    speed: t.speed_read,
                    energy: verdict.energy,
                    amplitude: verdict.amplitude,
                });
            }
        }
    }

    /// Stage 4: hip targets and contact schedule from the new phases, in the gait now in
    /// force.
    #[inline]
    fn schedule(&self, model: &Model, speed: f64, cmd: &mut Command) {
        let g = model.gait(self.gait);
        let heights = model.hip_height();
        let mut tc = TargetConstants::new(speed, g, heights[0]);
        for i in 0..NUM_LEGS {
            if i > 0 && heights[i] != heights[i - 1] {
                tc = TargetConstants::new(speed, g, heights[i]);
            }
            let phi = self.cpg.phase[i];
            cmd.hip_target[i] = cpg::hip_target(phi, g, &tc);
            cmd.stance[i] = g.in_stance(phi);
        }
    }
}

/// How far inside the friction cone the contact-aware distribution keeps each stance
/// force, relative to `body.friction`: well above the solver's tolerance (1e-13 of the
/// constraint's terms) over the least load a leg keeps (`contact_qp::UNLOADED`).
pub const FRICTION_MARGIN: f64 = 1e-6;

/// Refuses a policy's gait off `model`'s ladder.
#[inline]
pub(crate) fn check_choice(model: &Model, choice: GaitChoice) -> Result<(), StepError> {
    match choice {
        GaitChoice::Policy(g) if g.index() >= model.num_gaits() => {
            Err(StepError::GaitOutOfRange(g))
        }
        _ => Ok(()),
    }
}

/// Stage 1, trunk control: the PD wrench of (B.1)-(B.3) plus gravity, distributed over the legs
/// observed on the ground by the minimum-norm pseudo-inverse with the unilateral active
/// set. Needs no controller state: a robot can apply it before [`Controller::advance`].
pub fn efforts(model: &Model, obs: &Observation, speed: f64) -> Efforts {
    let mut out = ControlOutput::default();
    write_efforts(model, obs, speed, &mut out);
    let t = &out.telemetry;
    Efforts {
        tau: out.command.tau,
        force: t.force,
        active: t.active,
        joint_rate: t.joint_rate,
        wrench: t.wrench,
    }
}

/// Stage 1 writing into `out`: `command.tau` and the telemetry's forces, active set,
/// joint rates and wrench.
#[inline]
fn write_efforts(model: &Model, obs: &Observation, speed: f64, out: &mut ControlOutput) {
    let p = model.params();
    let (sin_psi, cos_psi) = attitude_sin_cos(obs.position[2]);
    let qd = Vector3::from(obs.velocity);
    let t = &mut out.telemetry;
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
            t.joint_rate[i] = [rate[0], rate[1], rate[2]];
            jac[i] = j;
            contact[i] = true;
        }
    }
    let mut rhs = pd_wrench(&p.control, &obs.position, &obs.velocity, speed);
    rhs[1] += p.body.mass * p.body.gravity;
    let d = match p.control.distribution {
        Distribution::MinNorm => distribute(&jac, contact, &rhs, p.control.ankle_torque),
        Distribution::ContactQp => {
            let limits = ContactLimits {
                min_vertical_force: p.control.min_vertical_force,
                // A hair inside the cone, so that rounding in the efforts never reads
                // as a slip in the step's strict check.
                friction: p.body.friction.map(|mu| mu * (1.0 - FRICTION_MARGIN)),
                half_foot: p.body.foot_length.map(|l| 0.5 * l),
                moment_scale: model.moment_scale(),
            };
            let q = distribute_qp(&jac, contact, &rhs, p.control.ankle_torque, &limits);
            t.constraints = q.active;
            q.efforts
        }
    };
    out.command.tau = d.tau;
    t.force = d.force;
    t.active = d.active;
    t.wrench = d.wrench;
    t.shortfall = [
        rhs[0] - d.wrench[0],
        rhs[1] - d.wrench[1],
        rhs[2] - d.wrench[2],
    ];
}
