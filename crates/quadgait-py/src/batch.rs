//! Many simulations stepped in lockstep, spread over the cores (rayon): the Rust side of
//! `quadgait.VecSimulator` ([`crate::vec`]) and of the Gymnasium environments
//! ([`crate::env`]). No Python here: a batch steps with the GIL released.
//!
//! Each member is a model and a state stepped by the core's one step
//! ([`quadgait_core::step_choosing_into`]), so a member goes through the same states, bit
//! for bit, as a single `Simulator` given the same speeds, whatever the number of threads.

use quadgait_core::{
    step_choosing_into, Data, GaitChoice, HaltReason, Model, ParamError, StepReport, NUM_LEGS,
};
use rayon::prelude::*;

/// Number of values in one member's observation ([`OBSERVATION`]).
pub const OBS_SIZE: usize = 19;

/// The observation of one member, slot by slot: `(name, unit, description)`. Described
/// here once; `VecSimulator.observation_layout()` and the Gymnasium environments' docs
/// read it.
pub const OBSERVATION: [(&str, &str, &str); OBS_SIZE] = [
    ("height", "m", "trunk centre of mass height Y"),
    (
        "pitch",
        "rad",
        "trunk attitude psi, from the downward vertical (pi/2: level)",
    ),
    ("velocity_x", "m/s", "forward trunk speed X'"),
    ("velocity_y", "m/s", "vertical trunk speed Y'"),
    ("pitch_rate", "rad/s", "trunk pitch rate psi'"),
    (
        "phase_lf",
        "rad",
        "oscillator phase of leg LF, in [0, 2 pi)",
    ),
    (
        "phase_rf",
        "rad",
        "oscillator phase of leg RF, in [0, 2 pi)",
    ),
    (
        "phase_lh",
        "rad",
        "oscillator phase of leg LH, in [0, 2 pi)",
    ),
    (
        "phase_rh",
        "rad",
        "oscillator phase of leg RH, in [0, 2 pi)",
    ),
    (
        "d1",
        "rad",
        "phase-difference target D1 (right minus left), in [0, 2 pi)",
    ),
    (
        "d2",
        "rad",
        "phase-difference target D2 (fore minus ipsilateral hind), in [0, 2 pi)",
    ),
    ("gait", "1", "ladder index of the gait in force (0: walk)"),
    ("speed_command", "m/s", "the commanded forward speed"),
    (
        "energy_rate",
        "W",
        "rate of the model energy, eq (1) E(v, beta) v at the measured speed, over the last step",
    ),
    ("dwell", "s", "time left before the gait may switch again"),
    ("contact_lf", "1", "1 if leg LF is in stance, else 0"),
    ("contact_rf", "1", "1 if leg RF is in stance, else 0"),
    ("contact_lh", "1", "1 if leg LH is in stance, else 0"),
    ("contact_rh", "1", "1 if leg RH is in stance, else 0"),
];

/// Batches below this size are stepped on the calling thread: handing a batch to rayon's
/// pool and waking its threads costs about 8 us per call on the 2-core machine
/// (BENCHMARKS.md), which half of 48 steps of 0.35 us each pays for.
const PARALLEL_FROM: usize = 48;

/// One simulation of a batch.
#[derive(Clone, Debug)]
pub struct Member {
    /// Its model (members may have different parameters).
    pub model: Model,
    /// Its state.
    pub data: Data,
    /// The last commanded speed, m/s.
    pub speed: f64,
    /// The gait (ladder index) and speed it starts from at a reset.
    pub start: (usize, f64),
}

/// What one member's step of a batch reports (the values of its observation, then the
/// diagnostics the batch hands back as arrays).
#[derive(Clone, Copy, Debug, Default)]
pub struct Outcome {
    /// [`OBSERVATION`] after the step.
    pub obs: [f64; OBS_SIZE],
    /// Forward distance travelled since the start, m.
    pub distance: f64,
    /// Model energy spent in the step, J (the increment of `energy.model`).
    pub energy: f64,
    /// Time stepped, s (less than asked when the member halted).
    pub elapsed: f64,
    /// Why the member stopped, if it has.
    pub halt: Option<HaltReason>,
    /// True if the member switched gait during the step.
    pub switched: bool,
}

impl Member {
    /// A member in the steady state of ladder gait `gait` at `speed` (m/s).
    pub fn new(model: Model, gait: usize, speed: f64) -> Result<Self, ParamError> {
        let data = Data::new(&model, gait, speed)?;
        Ok(Self {
            model,
            data,
            speed,
            start: (gait, speed),
        })
    }

    /// Back to the steady state it started from (time 0).
    pub fn reset(&mut self) {
        let (g, v) = self.start;
        // The start was accepted by `Data::new` when the member was made.
        if let Ok(d) = Data::new(&self.model, g, v) {
            self.data = d;
            self.speed = v;
        }
    }

    /// `frame_skip` steps at `speed` (m/s) with the gait chosen by `choice`; stops early
    /// at a halt. A halted member is not stepped (its outcome says so).
    pub fn step(&mut self, speed: f64, choice: GaitChoice, frame_skip: u32) -> Outcome {
        let e0 = self.data.energy.model;
        let t0 = self.data.time;
        let mut report = StepReport::default();
        let mut switched = false;
        let mut halt = self.data.halted;
        if halt.is_none() {
            for _ in 0..frame_skip {
                // Speeds and choices are checked by the caller; a refused step is a halt.
                if let Err(e) =
                    step_choosing_into(&self.model, &mut self.data, speed, choice, &mut report)
                {
                    halt = self.data.halted.or(Some(match e {
                        quadgait_core::StepError::Halted(h) => h,
                        _ => HaltReason::NonFinite,
                    }));
                    break;
                }
                self.speed = speed;
                switched |= report
                    .events
                    .iter()
                    .any(|e| matches!(e, quadgait_core::Event::Switch(_)));
                if let Some(h) = report.halt() {
                    halt = Some(h);
                    break;
                }
            }
        }
        let mut out = Outcome {
            distance: self.data.energy.distance,
            energy: self.data.energy.model - e0,
            elapsed: self.data.time - t0,
            halt,
            switched,
            ..Outcome::default()
        };
        self.observe(&mut out.obs, out.energy, out.elapsed);
        out
    }

    /// Writes the [`OBSERVATION`] of the state, with the energy `energy` (J) spent over the
    /// last `elapsed` seconds.
    pub fn observe(&self, obs: &mut [f64; OBS_SIZE], energy: f64, elapsed: f64) {
        let d = &self.data;
        let p = &d.plant;
        let cpg = d.controller.cpg();
        obs[0] = p.position[1];
        obs[1] = p.position[2];
        obs[2] = p.velocity[0];
        obs[3] = p.velocity[1];
        obs[4] = p.velocity[2];
        obs[5..9].copy_from_slice(&cpg.phase);
        obs[9] = cpg.d1;
        obs[10] = cpg.d2;
        obs[11] = d.gait().index() as f64;
        obs[12] = self.speed;
        obs[13] = if elapsed > 0.0 { energy / elapsed } else { 0.0 };
        obs[14] = d.controller.dwell_steps() as f64 * self.model.params().dt;
        for i in 0..NUM_LEGS {
            obs[15 + i] = f64::from(u8::from(p.legs[i].contact));
        }
    }
}

/// Steps every member `i` by `step(i, member, outcome)` (members and outcomes of any
/// kind, paired by index), on the calling thread for small batches, else spread over
/// rayon's pool. Each member's result depends on that member alone, so the split does not
/// change a bit.
pub fn for_each<M: Send, O: Send, F>(members: &mut [M], outcomes: &mut [O], step: F)
where
    F: Fn(usize, &mut M, &mut O) + Sync,
{
    if members.len() < PARALLEL_FROM {
        for (i, (m, o)) in members.iter_mut().zip(outcomes.iter_mut()).enumerate() {
            step(i, m, o);
        }
    } else {
        let chunk = members
            .len()
            .div_ceil(rayon::current_num_threads().max(1) * 4);
        members
            .par_chunks_mut(chunk)
            .zip(outcomes.par_chunks_mut(chunk))
            .enumerate()
            .for_each(|(c, (ms, os))| {
                for (k, (m, o)) in ms.iter_mut().zip(os.iter_mut()).enumerate() {
                    step(c * chunk + k, m, o);
                }
            });
    }
}

/// The gait a start at `speed` (m/s) is steady in: the slowest gait of the ladder whose
/// predicted upward switch speed lies above it (the last gait otherwise).
pub fn steady_gait(model: &Model, speed: f64) -> usize {
    let n = model.num_gaits();
    (0..n)
        .find(|&g| {
            model
                .gait_index(g)
                .map(|gi| speed < model.predicted_switch_speeds(gi).0)
                .unwrap_or(false)
        })
        .unwrap_or(n - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadgait_core::Params;

    #[test]
    fn a_member_is_a_single_run_bit_for_bit_in_batches_of_any_size() {
        // The same speeds through `for_each` (threaded for 60 members) and through the
        // core's step one member at a time.
        let model = Model::new(Params::default()).unwrap();
        let speeds: Vec<f64> = (0..60).map(|i| 0.5 + 0.17 * i as f64).collect();
        assert!(speeds.len() >= PARALLEL_FROM);
        let mut members: Vec<Member> = speeds
            .iter()
            .map(|&v| Member::new(model.clone(), steady_gait(&model, v), v).unwrap())
            .collect();
        let mut singles: Vec<Data> = members.iter().map(|m| m.data).collect();
        let mut outcomes = vec![Outcome::default(); members.len()];
        let mut report = StepReport::default();
        for _ in 0..300 {
            for_each(&mut members, &mut outcomes, |i, m, o| {
                *o = m.step(speeds[i], GaitChoice::EnergyRule, 3);
            });
            for (d, &v) in singles.iter_mut().zip(&speeds) {
                for _ in 0..3 {
                    if d.halted.is_none() {
                        quadgait_core::step_into(&model, d, v, &mut report).unwrap();
                    }
                }
            }
        }
        for (m, d) in members.iter().zip(&singles) {
            assert_eq!(format!("{:?}", m.data), format!("{d:?}"));
        }
    }

    #[test]
    fn the_energy_rate_is_the_model_energy_over_the_time_stepped() {
        let model = Model::new(Params::default()).unwrap();
        let mut m = Member::new(model.clone(), 1, 3.0).unwrap();
        let o = m.step(3.0, GaitChoice::EnergyRule, 10);
        assert_eq!(o.elapsed, 10.0 * model.params().dt);
        // Eq (1) times the measured speed, integrated over 10 steps at about 3 m/s.
        let beta = model.gait(m.data.gait()).beta;
        let rate = model.energy().energy(3.0, beta) * 3.0;
        assert!(
            (o.obs[13] / rate - 1.0).abs() < 0.02,
            "{} vs {rate}",
            o.obs[13]
        );
        assert_eq!(o.obs[12], 3.0);
        assert_eq!(o.obs[11], 1.0);
    }

    #[test]
    fn steady_gaits_follow_the_predicted_switch_speeds() {
        let model = Model::new(Params::default()).unwrap();
        let up = |g| {
            model
                .predicted_switch_speeds(model.gait_index(g).unwrap())
                .0
        };
        assert_eq!(steady_gait(&model, 0.5), 0);
        assert_eq!(steady_gait(&model, up(0) * 1.01), 1);
        assert_eq!(steady_gait(&model, up(1) * 1.01), 2);
        assert_eq!(steady_gait(&model, 1e3), 2);
    }
}
