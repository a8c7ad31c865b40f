//! The simulator: controller plus plant, one call per step (MuJoCo's `mj_step(m, d)`).
//!
//! Step order (docs/MODEL.md section 9): stance geometry is current from the previous step; the
//! controller computes the PD wrench and the active-set torques for the observed contacts,
//! advances the oscillators and targets, applies the switching rule and emits hip targets
//! and the contact schedule; the plant integrates the trunk, applies the swing lag and the
//! contact events and recomputes the stance geometry; then the energy integrals and the
//! diagnostics. The switching rule reads the speed observed at the start of the step.

use crate::controller::{ControlOutput, Controller, GaitChoice};
use crate::energy::EnergyTotals;
use crate::error::{ParamError, Rule, StepError};
use crate::events::{Event, Events, HaltReason};
use crate::gait::GaitIndex;
use crate::model::Model;
use crate::plant::Plant;
use crate::NUM_LEGS;
use core::fmt;

/// Everything that changes during a run (MuJoCo's `mjData`). `Clone` it to branch a run;
/// two equal `Data` stepped with the same model and commands stay bit-identical.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Data {
    /// Simulated time, s: `steps * dt`.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The controller's state.
    pub controller: Controller,
    /// The trunk and legs.
    pub plant: Plant,
    /// Measured energy integrals.
    pub energy: EnergyTotals,
    /// Set when the run has stopped; steps are refused until [`Data::new`] again.
    pub halted: Option<HaltReason>,
}

impl Data {
    /// The steady state of ladder gait `gait` at forward speed `speed` (m/s): phases
    /// locked, trunk at the target height and attitude, legs at their hip targets, feet
    /// placed for the legs the schedule puts in stance.
    pub fn new(model: &Model, gait: usize, speed: f64) -> Result<Self, ParamError> {
        let gait = model.gait_index(gait)?;
        if !speed.is_finite() {
            return Err(ParamError::new("speed", speed, Rule::Finite));
        }
        if !(0.0..=crate::MAX_SPEED).contains(&speed) {
            return Err(ParamError::new(
                "speed",
                speed,
                Rule::ClosedInterval {
                    lo: 0.0,
                    hi: crate::MAX_SPEED,
                },
            ));
        }
        let controller = Controller::locked(model, gait);
        let g = model.gait(gait);
        let mut theta = [0.0; NUM_LEGS];
        let mut contact = [false; NUM_LEGS];
        for i in 0..NUM_LEGS {
            let tc = crate::cpg::TargetConstants::new(speed, g, model.hip_height()[i]);
            let phi = controller.cpg().phase[i];
            theta[i] = crate::cpg::hip_target(phi, g, &tc);
            contact[i] = g.in_stance(phi);
        }
        let plant = Plant::new(model, speed, theta, contact);
        Ok(Self {
            time: 0.0,
            steps: 0,
            controller,
            plant,
            energy: EnergyTotals::default(),
            halted: None,
        })
    }

    /// The ladder index of the current gait.
    #[inline]
    pub fn gait(&self) -> GaitIndex {
        self.controller.gait()
    }

    /// The checks of [`Data::validate`] that need no model: the step count (at most
    /// [`MAX_STEPS`], field `steps`) and a halt that names a leg of the body (field
    /// `halted`). A deserialized state that passes them can be formatted and inspected.
    pub fn validate_fields(&self) -> Result<(), ParamError> {
        if self.steps > MAX_STEPS {
            return Err(ParamError::new(
                "steps",
                self.steps as f64,
                Rule::AtMost {
                    bound: MAX_STEPS as f64,
                },
            ));
        }
        if let Some(leg) = self.halted.and_then(|h| h.leg()) {
            if usize::from(leg) >= NUM_LEGS {
                return Err(ParamError::new(
                    "halted",
                    f64::from(leg),
                    Rule::Index { len: NUM_LEGS },
                ));
            }
        }
        Ok(())
    }

    /// Checks a state that did not come from [`Data::new`] and [`step`] (deserialized, or
    /// edited) before it is stepped with `model`: the step count (at most [`MAX_STEPS`]),
    /// a halt that names a leg of the body, the clock (`time == steps * dt`, field
    /// `time`), the controller ([`Controller::validate`]), finite energy integrals
    /// (`energy.*`), and, unless halted, a plant the
    /// model can step from (no fall, finite values, positive stance lengths: fields
    /// `plant` and `plant.legs[i].length`). The error names the field and its value.
    pub fn validate(&self, model: &Model) -> Result<(), ParamError> {
        self.validate_fields()?;
        let clock = self.steps as f64 * model.params().dt;
        if self.time.to_bits() != clock.to_bits() {
            return Err(ParamError::new(
                "time",
                self.time,
                Rule::Clock { steps: self.steps },
            ));
        }
        self.controller.validate(model)?;
        let e = &self.energy;
        let totals = [
            ("energy.distance", e.distance),
            ("energy.muscle_hip", e.muscle_hip),
            ("energy.muscle_theta", e.muscle_theta),
            ("energy.basal", e.basal),
            ("energy.mechanical", e.mechanical),
            ("energy.model", e.model),
        ];
        for (field, v) in totals {
            if !v.is_finite() {
                return Err(ParamError::new(field, v, Rule::Finite));
            }
        }
        if self.halted.is_none() {
            if let Err(h) = self.plant.check(model) {
                return Err(ParamError::new("plant", f64::NAN, Rule::Halted(h)));
            }
            for (i, l) in self.plant.legs.iter().enumerate() {
                let positive = l.length > 0.0;
                if l.contact && !positive {
                    return Err(
                        ParamError::new("plant.legs.length", l.length, Rule::Positive).at(i),
                    );
                }
            }
        }
        Ok(())
    }
}

/// Most steps a state may have taken: 2^53, the last count whose `steps * dt` clock is
/// exact in f64 (285,000 years of model time at 1 ms).
pub const MAX_STEPS: u64 = 1 << 53;

/// Per-leg diagnostics of one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegDiagnostics {
    /// In contact at the start of the step.
    pub contact: bool,
    /// In contact and producing force (kept by the unilateral active set).
    pub active: bool,
    /// Actuator efforts `[T_h, T_k, T_a]`: N m, N, N m.
    pub tau: [f64; 3],
    /// Ground reaction `[F_X, F_Y]`, N.
    pub force: [f64; 2],
    /// Friction ratio `|F_X| / F_Y` the leg needs not to slip (the model assumes no slip);
    /// 0 for legs producing no vertical force.
    pub friction_ratio: f64,
    /// Hip target theta_d after the step, rad.
    pub hip_target: f64,
    /// Leg angle theta after the step, rad.
    pub theta: f64,
    /// Leg length r after the step, m.
    pub length: f64,
    /// Under `control.distribution = "contact_qp"`, the leg's binding limits (bits of
    /// [`crate::contact_qp::ActiveConstraint`]); 0 under "min_norm".
    pub constraints: u8,
}

/// What one step reports.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Diagnostics {
    /// Time at the end of the step, s.
    pub time: f64,
    /// Commanded forward speed, m/s.
    pub speed_command: f64,
    /// Speed the switching rule read, m/s.
    pub speed_read: f64,
    /// Eq (1) at that speed in the gait in force during the step, J/m.
    pub energy: f64,
    /// Eq (15) at that speed, rad.
    pub amplitude: f64,
    /// Ladder index of the gait after the step.
    pub gait: GaitIndex,
    /// What the legs did not produce of the PD wrench plus gravity compensation, N, N, N m
    /// (the controller's telemetry `shortfall`).
    pub shortfall: [f64; 3],
    /// Legs LF, RF, LH, RH.
    pub legs: [LegDiagnostics; NUM_LEGS],
}

/// Diagnostics and events of one step.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepReport {
    /// Values of this step.
    pub diagnostics: Diagnostics,
    /// Touch-downs, lift-offs, switches, and a halt if the run stopped.
    pub events: Events,
}

impl StepReport {
    /// The halt reason, if this step stopped the run.
    pub fn halt(&self) -> Option<HaltReason> {
        self.events.iter().find_map(|e| match e {
            Event::Halt(h) => Some(*h),
            _ => None,
        })
    }
}

/// Advances `data` by one step of `model.params().dt` at commanded forward speed `speed`
/// (m/s). Never panics and never allocates. A refused step (bad speed, already halted)
/// leaves `data` untouched; a step that falls or diverges reports [`Event::Halt`] and
/// sets `data.halted`. Returns the step's report by value; [`step_into`] fills one the
/// caller keeps instead (what [`run`] does: no copy of the report per step).
pub fn step(model: &Model, data: &mut Data, speed: f64) -> Result<StepReport, StepError> {
    let mut report = StepReport::default();
    step_into(model, data, speed, &mut report)?;
    Ok(report)
}

/// [`step`] writing its report into `report` (every field of it: the diagnostics, and
/// the events, cleared first). A refused step leaves `report` untouched.
#[inline]
pub fn step_into(
    model: &Model,
    data: &mut Data,
    speed: f64,
    report: &mut StepReport,
) -> Result<(), StepError> {
    step_inner(model, data, speed, GaitChoice::EnergyRule, report, None)
}

/// [`step_into`] with the gait chosen by `choice` ([`GaitChoice::Policy`]: a policy's
/// gait in place of the energy rule, switched to with the rule's kick and dwell). Also
/// refuses a policy's gait off `model`'s ladder, leaving `data` and `report` untouched.
#[inline]
pub fn step_choosing_into(
    model: &Model,
    data: &mut Data,
    speed: f64,
    choice: GaitChoice,
    report: &mut StepReport,
) -> Result<(), StepError> {
    crate::controller::check_choice(model, choice)?;
    step_inner(model, data, speed, choice, report, None)
}

/// [`step`], also returning what the controller output in the step: the actuator
/// [`Command`](crate::Command) the plant was driven with and the telemetry. Replaying
/// these commands into a plant alone ([`step_plant`]) reproduces the run's plant states
/// bit for bit.
pub fn step_with_output(
    model: &Model,
    data: &mut Data,
    speed: f64,
) -> Result<(StepReport, ControlOutput), StepError> {
    let mut output = ControlOutput::default();
    let mut report = StepReport::default();
    step_inner(
        model,
        data,
        speed,
        GaitChoice::EnergyRule,
        &mut report,
        Some(&mut output),
    )?;
    Ok((report, output))
}

/// [`step_with_output`] writing into the caller's `report` and `output` (every field of
/// both). A refused step leaves them untouched.
#[inline]
pub fn step_with_output_into(
    model: &Model,
    data: &mut Data,
    speed: f64,
    report: &mut StepReport,
    output: &mut ControlOutput,
) -> Result<(), StepError> {
    step_inner(
        model,
        data,
        speed,
        GaitChoice::EnergyRule,
        report,
        Some(output),
    )
}

/// The one step of [`step`], [`step_into`] and [`step_with_output`]: the controller's output
/// is copied out only when asked for (returning it by value cost [`step`] about 170
/// instructions), and one body serves all, so the controller's update stays inlined
/// into it.
#[inline(always)]
fn step_inner(
    model: &Model,
    data: &mut Data,
    speed: f64,
    choice: GaitChoice,
    report: &mut StepReport,
    keep: Option<&mut ControlOutput>,
) -> Result<(), StepError> {
    if let Some(h) = data.halted {
        return Err(StepError::Halted(h));
    }
    if !(0.0..=crate::MAX_SPEED).contains(&speed) {
        return Err(StepError::InvalidSpeed(speed));
    }
    if data.gait().index() >= model.num_gaits() {
        return Err(StepError::GaitOutOfRange(data.gait()));
    }
    let obs = data.plant.observe();
    // The controller writes into the caller's output when one is kept (no copy of it).
    let mut local = ControlOutput::default();
    let out = match keep {
        Some(k) => {
            *k = ControlOutput::default();
            k
        }
        None => &mut local,
    };
    data.controller
        .update_valid_into(model, &obs, speed, choice, out);
    let (cmd, tel) = (&out.command, &out.telemetry);

    report.events.clear();
    if let Some(sw) = tel.switch {
        let _ = report.events.push(Event::Switch(sw));
    }
    let x_before = data.plant.position[0];
    let outcome = data
        .plant
        .advance(model, cmd, &tel.wrench, &mut report.events);
    data.steps = data.steps.saturating_add(1);
    // A multiple of dt, not a running sum: the k-th step ends at exactly k dt, the one
    // clock every front end reads (a speed profile switches on the same step everywhere).
    data.time = data.steps as f64 * model.params().dt;

    // Energy integrals, with the rates and efforts of this step, in the gait in force at
    // its start (the one left if the step switched).
    let gait = tel.switch.map_or(data.gait(), |s| s.from);
    let swing_rate = outcome.unwrap_or([0.0; NUM_LEGS]);
    let dx = data.plant.position[0] - x_before;
    data.energy.accumulate(
        model,
        model.gait(gait).beta,
        &obs,
        cmd,
        tel,
        &swing_rate,
        dx,
    );

    let d = &mut report.diagnostics;
    d.time = data.time;
    d.speed_command = speed;
    d.speed_read = tel.speed_read;
    d.energy = tel.energy;
    d.amplitude = tel.amplitude;
    d.gait = tel.gait;
    d.shortfall = tel.shortfall;
    for i in 0..NUM_LEGS {
        let f = tel.force[i];
        d.legs[i] = LegDiagnostics {
            contact: obs.legs[i].contact,
            active: tel.active[i],
            tau: cmd.tau[i],
            force: f,
            friction_ratio: if tel.active[i] && f[1] > 0.0 {
                libm::fabs(f[0]) / f[1]
            } else {
                0.0
            },
            hip_target: cmd.hip_target[i],
            theta: data.plant.legs[i].theta,
            length: data.plant.legs[i].length,
            constraints: tel.constraints[i],
        };
    }

    // A fall or divergence of the plant first; then diagnostics or energy totals that
    // became non-finite; then, with a finite friction coefficient, a slip.
    let halt = outcome
        .err()
        .or_else(|| (!all_finite(d, &data.energy)).then_some(HaltReason::NonFinite))
        .or_else(|| slip(model, &d.legs));
    if let Some(h) = halt {
        data.halted = Some(h);
        let _ = report.events.push(Event::Halt(h));
    }
    Ok(())
}

/// Advances a plant alone by one step of `model.params().dt` under `cmd`, the command of
/// a controller of the caller's own: the efforts `cmd.tau` act through the legs in contact
/// ([`Plant::efforts_wrench`]; efforts of swing legs have no effect, nor ankle torques
/// without `control.ankle_torque`), then [`Plant::advance`], then the slip check of
/// [`step`] when `body.friction` is set. Events are appended to `events`; a fall, a
/// divergence or a slip is returned in `Err` (the plant is left as the step ended).
/// Driven with the commands of a [`step`] run from the same start, the plant goes through
/// the same states bit for bit. No energy integrals: they need the controller's telemetry.
pub fn step_plant(
    model: &Model,
    plant: &mut Plant,
    cmd: &crate::Command,
    events: &mut Events,
) -> Result<(), HaltReason> {
    let (wrench, force) = plant.efforts_wrench(model, &cmd.tau);
    let contact = plant.legs.map(|l| l.contact);
    plant.advance(model, cmd, &wrench, events)?;
    let mut legs = [LegDiagnostics::default(); NUM_LEGS];
    for i in 0..NUM_LEGS {
        let f = force[i];
        legs[i].friction_ratio = if contact[i] && f[1] > 0.0 {
            libm::fabs(f[0]) / f[1]
        } else {
            0.0
        };
    }
    let sum: f64 = force.iter().map(|f| f[0] + f[1]).sum();
    if sum * 0.0 != 0.0 {
        return Err(HaltReason::NonFinite);
    }
    match slip(model, &legs) {
        Some(h) => Err(h),
        None => Ok(()),
    }
}

/// Whether the step's diagnostics and energy integrals are finite. The plant has checked
/// its own state (theta, r, the trunk); the energy integrals take in every effort and joint
/// rate of the step (the mechanical work sums |tau dq| of every active leg), so a
/// non-finite effort or rate shows there; the ground forces and eq (15) are checked
/// directly. (Eq (1) itself is +infinity at a standstill by definition.) One sum times 0
/// is 0 when every term is finite and NaN otherwise (it could overflow only for terms near
/// f64::MAX, far outside what the parameter ranges allow).
fn all_finite(d: &Diagnostics, e: &EnergyTotals) -> bool {
    let mut sum = e.muscle_hip + e.muscle_theta + e.basal + e.mechanical + e.model;
    sum += e.distance + d.amplitude;
    for l in &d.legs {
        sum += l.force[0] + l.force[1];
    }
    sum * 0.0 == 0.0
}

/// The slip halt of a step in which a stance leg needs a friction ratio above
/// `body.friction` (none while the friction is unlimited): the leg that needs the most.
fn slip(model: &Model, legs: &[LegDiagnostics; NUM_LEGS]) -> Option<HaltReason> {
    let mu = model.params().body.friction?;
    let (leg, ratio) = legs.iter().enumerate().fold((0, 0.0), |(bi, br), (i, l)| {
        if l.friction_ratio > br {
            (i, l.friction_ratio)
        } else {
            (bi, br)
        }
    });
    (ratio > mu).then_some(HaltReason::Slip {
        leg: leg as u8,
        ratio,
    })
}

/// A model and its data in one value, for scripts and examples.
#[derive(Clone, Debug)]
pub struct Simulator {
    /// The validated model.
    pub model: Model,
    /// The state.
    pub data: Data,
}

impl Simulator {
    /// Validates `params` and starts in the ladder gait named `gait` at `speed` (m/s).
    pub fn new(params: crate::Params, gait: &str, speed: f64) -> Result<Self, ParamError> {
        let model = Model::new(params)?;
        let index = model.params().gaits.index_of(gait).ok_or(ParamError::new(
            "gait",
            f64::NAN,
            Rule::UnknownGait,
        ))?;
        let data = Data::new(&model, index, speed)?;
        Ok(Self { model, data })
    }

    /// One step at commanded speed `speed`, m/s.
    #[inline]
    pub fn step(&mut self, speed: f64) -> Result<StepReport, StepError> {
        step(&self.model, &mut self.data, speed)
    }

    /// Steps until `duration` (s) more has passed (rounded to whole steps) or the run
    /// halts, with the speed command given by `speed(t)`; calls `on_step` after each step.
    /// Returns the halt, if any. A thin wrapper over [`run`].
    pub fn run_for(
        &mut self,
        duration: f64,
        mut speed: impl FnMut(f64) -> f64,
        on_step: impl FnMut(&Data, &StepReport),
    ) -> Result<Option<HaltReason>, StepError> {
        let n = libm::round(duration / self.model.params().dt) as u64;
        run(
            &self.model,
            &mut self.data,
            n,
            |t| Ok::<f64, core::convert::Infallible>(speed(t)),
            on_step,
        )
        .map_err(StepError::from)
    }
}

/// Why [`run`] stopped before its last step without a halt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RunError<E> {
    /// The step was refused (bad speed, halted state, gait off the ladder); `data` is as it
    /// was before that step, so `data.time` is the time of the refused step.
    Step(StepError),
    /// The speed command failed (for example a Python callable raised).
    Speed(E),
}

impl From<RunError<core::convert::Infallible>> for StepError {
    /// A run whose speed command cannot fail can only stop on a refused step.
    fn from(e: RunError<core::convert::Infallible>) -> Self {
        match e {
            RunError::Step(s) => s,
            RunError::Speed(never) => match never {},
        }
    }
}

impl<E: fmt::Display> fmt::Display for RunError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Step(e) => e.fmt(f),
            Self::Speed(e) => e.fmt(f),
        }
    }
}

/// The one run loop of the project: up to `steps` steps of `data`, each at the speed
/// `speed(data.time)` (m/s) read at the start of the step, calling `on_step` with the state
/// after the step and its report. Stops early at a halt, which it returns. Every front end
/// (the CLI, `run_scenario`, Python `Simulator.run`, sweeps, figures) steps through it, so
/// a speed profile is read on the same clock, and switches on the same step, everywhere.
pub fn run<E>(
    model: &Model,
    data: &mut Data,
    steps: u64,
    mut speed: impl FnMut(f64) -> Result<f64, E>,
    mut on_step: impl FnMut(&Data, &StepReport),
) -> Result<Option<HaltReason>, RunError<E>> {
    let mut report = StepReport::default();
    for _ in 0..steps {
        let v = speed(data.time).map_err(RunError::Speed)?;
        step_into(model, data, v, &mut report).map_err(RunError::Step)?;
        on_step(data, &report);
        if let Some(h) = report.halt() {
            return Ok(Some(h));
        }
    }
    Ok(None)
}
