//! The Rust side of the Gymnasium environments (`quadgait.gym`): a batch of episodes, each
//! a [`Member`] with its target speed profile, its reward and its end. One env is a batch
//! of one, so the vector env is n single envs bit for bit. The random draws of a reset
//! (targets, perturbations) are made in Python from each env's `np_random` and handed here.

use crate::batch::{self, steady_gait, Member, Outcome, OBS_SIZE};
use crate::convert::type_name;
use crate::errors::{Error, Result};
use crate::vec::{batch_models, floats_arg, size_arg};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadgait_core::{cpg, GaitChoice, HaltReason, Model};

/// Values in an environment's observation: the member's ([`batch::OBSERVATION`]) and the
/// target speed.
pub const ENV_OBS_SIZE: usize = OBS_SIZE + 1;

/// Values of a reset's perturbation: four phase offsets (rad), the relative change of the
/// forward speed, the vertical speed (m/s) and the pitch rate (rad/s).
pub const PERTURBATION_SIZE: usize = 7;

/// What the agent chooses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// The commanded speed (m/s); the energy rule switches gaits.
    Speed,
    /// The gait (ladder index), applied with the rule's kick and dwell; the speed command
    /// is the target.
    Gait,
}

/// The settings of a batch of episodes (the Python env's keyword arguments).
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// The task.
    pub task: Task,
    /// Simulation steps per env step.
    pub frame_skip: u32,
    /// Env steps of an episode before truncation.
    pub episode_steps: u64,
    /// Env steps per segment of the target profile: the target ramps linearly from one
    /// drawn value to the next over each segment.
    pub segment_steps: u64,
    /// Reward per env step while the body stands.
    pub healthy_reward: f64,
    /// Weight of the cost of transport of the step.
    pub energy_weight: f64,
    /// Weight of the squared speed error, per (m/s)^2.
    pub speed_weight: f64,
    /// Largest commanded speed of the speed task, m/s.
    pub max_speed: f64,
}

/// One episode.
#[derive(Clone, Debug)]
struct Episode {
    member: Member,
    /// Target speeds at the segment boundaries, m/s (one more than the segments).
    targets: Vec<f64>,
    /// Env steps taken in the episode.
    steps: u64,
}

impl Episode {
    /// The target speed of env step `k`, m/s: linear between the boundary values of its
    /// segment (held at the last value after the end).
    fn target(&self, cfg: &Config, k: u64) -> f64 {
        let seg = cfg.segment_steps.max(1);
        let last = self.targets.len() - 1;
        let i = (k / seg) as usize;
        if i >= last {
            return self.targets[last];
        }
        let (a, b) = (self.targets[i], self.targets[i + 1]);
        a + (b - a) * ((k % seg) as f64 / seg as f64)
    }
}

/// What one env step gives back for one episode.
#[derive(Clone, Copy, Debug, Default)]
struct EnvOutcome {
    inner: Outcome,
    target: f64,
    reward: f64,
    terminated: bool,
    truncated: bool,
}

/// The reward of one env step: the healthy reward while standing, minus the weighted cost
/// of transport `E / (m g v* t)` of the step (model energy E over body weight, the target
/// speed v*, at least 0.1 m/s, and the time stepped), minus the weighted squared speed
/// error at the step's end.
fn reward(cfg: &Config, model: &Model, o: &Outcome, target: f64) -> f64 {
    let body = &model.params().body;
    let cot = if o.elapsed > 0.0 {
        o.energy / (body.mass * body.gravity * target.max(0.1) * o.elapsed)
    } else {
        0.0
    };
    let err = o.obs[2] - target;
    let healthy = if o.halt.is_some() {
        0.0
    } else {
        cfg.healthy_reward
    };
    healthy - cfg.energy_weight * cot - cfg.speed_weight * err * err
}

/// A batch of episodes (`quadgait.gym`'s envs are thin Python over it).
#[pyclass(name = "_EnvBatch", module = "quadgait._core")]
pub struct PyEnvBatch {
    cfg: Config,
    episodes: Vec<Episode>,
    outcomes: Vec<EnvOutcome>,
}

impl PyEnvBatch {
    fn index(&self, i: usize) -> Result<usize> {
        if i < self.episodes.len() {
            Ok(i)
        } else {
            Err(Error::value(
                "i",
                i as f64,
                format!(
                    "i must be an env index below {}, got {i}",
                    self.episodes.len()
                ),
            ))
        }
    }

    /// The action of episode `i` as a speed (m/s) and a gait choice; `field` names it.
    fn action(&self, i: usize, a: f64, field: &dyn Fn() -> String) -> Result<(f64, GaitChoice)> {
        let e = &self.episodes[i];
        match self.cfg.task {
            Task::Speed => {
                if !(0.0..=self.cfg.max_speed).contains(&a) {
                    let f = field();
                    return Err(Error::value(
                        f.clone(),
                        a,
                        format!(
                            "{f} must be a speed in [0, {}] m/s, got {a}",
                            self.cfg.max_speed
                        ),
                    ));
                }
                Ok((a, GaitChoice::EnergyRule))
            }
            Task::Gait => {
                let n = e.member.model.num_gaits();
                let g = if a.fract() == 0.0 && a >= 0.0 && a < n as f64 {
                    e.member.model.gait_index(a as usize).ok()
                } else {
                    None
                };
                let Some(g) = g else {
                    let f = field();
                    return Err(Error::value(
                        f.clone(),
                        a,
                        format!("{f} must be a gait index in 0..{n}, got {a}"),
                    ));
                };
                Ok((e.target(&self.cfg, e.steps), GaitChoice::Policy(g)))
            }
        }
    }

    fn obs_row(o: &EnvOutcome, row: &mut [f64]) {
        row[..OBS_SIZE].copy_from_slice(&o.inner.obs);
        row[OBS_SIZE] = o.target;
    }
}

/// One env step of episode `e` under `(speed, choice)`.
fn step_episode(cfg: &Config, e: &mut Episode, speed: f64, choice: GaitChoice) -> EnvOutcome {
    let target = e.target(cfg, e.steps);
    let inner = e.member.step(speed, choice, cfg.frame_skip);
    e.steps += 1;
    let r = reward(cfg, &e.member.model, &inner, target);
    let terminated = inner.halt.is_some();
    EnvOutcome {
        target: e.target(cfg, e.steps),
        reward: r,
        terminated,
        truncated: !terminated && e.steps >= cfg.episode_steps,
        inner,
    }
}

#[pymethods]
impl PyEnvBatch {
    /// `n` episodes of `task` ("speed" or "gait") with `params` (one `Params`, a list of
    /// `n`, or None), and the settings of `Config` (times in s, turned into env steps).
    #[new]
    #[pyo3(signature = (n, task, params, *, frame_skip, episode_duration, segment_duration,
                        healthy_reward, energy_weight, speed_weight, max_speed))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        n: &Bound<'_, PyAny>,
        task: &str,
        params: Option<&Bound<'_, PyAny>>,
        frame_skip: i64,
        episode_duration: f64,
        segment_duration: f64,
        healthy_reward: f64,
        energy_weight: f64,
        speed_weight: f64,
        max_speed: f64,
    ) -> Result<Self> {
        let n = size_arg(n, "num_envs")?;
        let task = match task {
            "speed" => Task::Speed,
            "gait" => Task::Gait,
            other => {
                return Err(Error::invalid(
                    "task",
                    format!("task must be \"speed\" or \"gait\", got {other:?}"),
                ))
            }
        };
        if !(1..=1_000_000).contains(&frame_skip) {
            return Err(Error::value(
                "frame_skip",
                frame_skip as f64,
                format!("frame_skip must be an int in [1, 1000000], got {frame_skip}"),
            ));
        }
        let models = batch_models(params, n, "QuadrupedEnv")?;
        let dt = models[0].params().dt;
        if models
            .iter()
            .any(|m| m.params().dt.to_bits() != dt.to_bits())
        {
            return Err(Error::invalid(
                "params",
                "the envs of a vector env need one dt (their params differ in dt)",
            ));
        }
        let env_dt = dt * frame_skip as f64;
        let positive = |field: &str, v: f64| -> Result<f64> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(Error::value(
                    field,
                    v,
                    format!("{field} must be a finite time > 0 s, got {v}"),
                ))
            }
        };
        let episode_steps = (positive("episode_duration", episode_duration)? / env_dt)
            .round()
            .max(1.0);
        let segment_steps = (positive("segment_duration", segment_duration)? / env_dt)
            .round()
            .max(1.0);
        if episode_steps > 1e15 {
            return Err(Error::value(
                "episode_duration",
                episode_duration,
                format!(
                    "episode_duration must be at most 1e15 env steps, got {episode_duration} s"
                ),
            ));
        }
        for (field, v) in [
            ("healthy_reward", healthy_reward),
            ("energy_weight", energy_weight),
            ("speed_weight", speed_weight),
        ] {
            if !v.is_finite() {
                return Err(Error::value(
                    field,
                    v,
                    format!("{field} must be finite, got {v}"),
                ));
            }
        }
        if !(max_speed > 0.0 && max_speed <= quadgait_core::MAX_SPEED) {
            return Err(Error::value(
                "max_speed",
                max_speed,
                format!(
                    "max_speed must be in (0, {}] m/s, got {max_speed}",
                    quadgait_core::MAX_SPEED
                ),
            ));
        }
        let cfg = Config {
            task,
            frame_skip: frame_skip as u32,
            episode_steps: episode_steps as u64,
            segment_steps: segment_steps as u64,
            healthy_reward,
            energy_weight,
            speed_weight,
            max_speed,
        };
        let mut episodes = Vec::with_capacity(n);
        for model in models {
            episodes.push(Episode {
                member: Member::new(model, 0, 1.0)?,
                targets: vec![1.0],
                steps: 0,
            });
        }
        Ok(Self {
            cfg,
            outcomes: vec![EnvOutcome::default(); n],
            episodes,
        })
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.episodes.len()
    }

    /// Target speeds a reset takes: the segment boundaries of an episode.
    #[getter]
    fn num_targets(&self) -> u64 {
        self.cfg.episode_steps.div_ceil(self.cfg.segment_steps) + 1
    }

    /// Env steps of an episode.
    #[getter]
    fn episode_steps(&self) -> u64 {
        self.cfg.episode_steps
    }

    /// Number of gaits of env `i`'s ladder.
    fn num_gaits(&self, i: usize) -> Result<usize> {
        Ok(self.episodes[self.index(i)?].member.model.num_gaits())
    }

    /// Length of an observation row.
    #[staticmethod]
    fn observation_size() -> usize {
        ENV_OBS_SIZE
    }

    /// Starts episode `i` with the target speeds `targets` (m/s, at the segment boundaries) and the
    /// perturbation `perturbation` (see [`PERTURBATION_SIZE`]): the steady state of the
    /// gait the first target is steady in, at that speed, perturbed. Returns the
    /// observation row.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        targets: &Bound<'py, PyAny>,
        perturbation: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyArray1<f64>>> {
        let i = self.index(i)?;
        let count = self.num_targets() as usize;
        let targets = floats_arg(targets, "targets", count)?;
        crate::vec::check_speeds(&targets, "targets")?;
        let p = floats_arg(perturbation, "perturbation", PERTURBATION_SIZE)?;
        if let Some((k, v)) = p.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::value(
                format!("perturbation[{k}]"),
                *v,
                format!("perturbation[{k}] must be finite, got {v}"),
            ));
        }
        let e = &mut self.episodes[i];
        let model = e.member.model.clone();
        let v0 = targets[0];
        let mut m = Member::new(model, steady_gait(&e.member.model, v0), v0)?;
        let mut c = *m.data.controller.cpg();
        for (k, ph) in c.phase.iter_mut().enumerate() {
            *ph = cpg::wrap(*ph + p[k]);
        }
        m.data.controller.set_cpg(c)?;
        let vel = &mut m.data.plant.velocity;
        vel[0] *= 1.0 + p[4];
        vel[1] += p[5];
        vel[2] += p[6];
        m.data.validate(&m.model)?;
        e.member = m;
        e.targets = targets;
        e.steps = 0;
        let o = &mut self.outcomes[i];
        *o = EnvOutcome {
            target: e.targets[0],
            ..EnvOutcome::default()
        };
        e.member.observe(&mut o.inner.obs, 0.0, 0.0);
        let mut row = [0.0; ENV_OBS_SIZE];
        Self::obs_row(o, &mut row);
        Ok(PyArray1::from_slice(py, &row))
    }

    /// One env step of env 0 (a single env): `action` a speed (m/s) or a gait index.
    /// Returns Gymnasium's `(observation, reward, terminated, truncated, info)`, `info`
    /// as [`PyEnvBatch::info_dict`] (built here: one call per step from Python).
    fn step1<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyTuple>> {
        let a = scalar_action(action)?;
        let (speed, choice) = self.action(0, a, &|| "action".to_string())?;
        if let Some(h) = self.episodes[0].member.data.halted {
            return Err(Error::Step(quadgait_core::StepError::Halted(h)));
        }
        let o = step_episode(&self.cfg, &mut self.episodes[0], speed, choice);
        self.outcomes[0] = o;
        let mut row = [0.0; ENV_OBS_SIZE];
        Self::obs_row(&o, &mut row);
        let obs = PyArray1::from_slice(py, &row);
        Ok(PyTuple::new(
            py,
            [
                obs.into_any(),
                pyo3::types::PyFloat::new(py, o.reward).into_any(),
                pyo3::types::PyBool::new(py, o.terminated)
                    .to_owned()
                    .into_any(),
                pyo3::types::PyBool::new(py, o.truncated)
                    .to_owned()
                    .into_any(),
                self.info_dict(py, 0)?.into_any(),
            ],
        )?)
    }

    /// Env `i`'s `info`: `time` (s), `gait` (ladder index), `switched` (the last step
    /// switched gait), `distance` (m since the episode's start), `halted` (why the
    /// episode terminated, or None).
    fn info_dict<'py>(&self, py: Python<'py>, i: usize) -> Result<Bound<'py, PyDict>> {
        let i = self.index(i)?;
        let m = &self.episodes[i].member;
        let o = &self.outcomes[i].inner;
        let d = PyDict::new(py);
        d.set_item(intern!(py, "time"), m.data.time)?;
        d.set_item(intern!(py, "gait"), m.data.gait().index())?;
        d.set_item(intern!(py, "switched"), o.switched)?;
        d.set_item(intern!(py, "distance"), m.data.energy.distance)?;
        d.set_item(
            intern!(py, "halted"),
            m.data.halted.map(|h: HaltReason| h.to_string()),
        )?;
        Ok(d)
    }

    /// One env step of every env: `actions` an array of shape (n,) (speeds in m/s, or gait
    /// indices), `skip` an optional bool array of envs not to step (reset just before, as
    /// Gymnasium's next-step autoreset does: their row is the reset observation, reward 0,
    /// not terminated nor truncated). Returns `(observations (n, k), rewards (n,),
    /// terminated (n,), truncated (n,), ended (n,), any_ended)`: `ended` is terminated or
    /// truncated (the envs the next step resets), `any_ended` whether any is.
    #[pyo3(signature = (actions, skip = None))]
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        skip: Option<&Bound<'py, PyAny>>,
    ) -> Result<(
        Bound<'py, PyAny>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        bool,
    )> {
        let n = self.episodes.len();
        let a = floats_arg(actions, "actions", n)?;
        let skip: Vec<bool> = match skip {
            Some(s) if !s.is_none() => {
                let arr = s.cast::<PyArray1<bool>>().map_err(|_| {
                    Error::type_error(
                        "skip",
                        format!("skip must be a bool array, got {}", type_name(s)),
                    )
                })?;
                let v = arr
                    .to_vec()
                    .map_err(|e| Error::invalid("skip", e.to_string()))?;
                if v.len() != n {
                    return Err(Error::invalid(
                        "skip",
                        format!("skip must have shape ({n},)"),
                    ));
                }
                v
            }
            _ => vec![false; n],
        };
        let mut plan = Vec::with_capacity(n);
        for i in 0..n {
            if skip[i] {
                plan.push(None);
                continue;
            }
            if let Some(h) = self.episodes[i].member.data.halted {
                return Err(Error::invalid(
                    format!("actions[{i}]"),
                    format!("env {i} has ended ({h}); reset it before stepping"),
                ));
            }
            plan.push(Some(self.action(i, a[i], &|| format!("actions[{i}]"))?));
        }
        let cfg = self.cfg;
        let outcomes = &mut self.outcomes;
        let episodes = &mut self.episodes;
        py.detach(|| {
            batch::for_each(episodes, outcomes, |i, e, o| match plan[i] {
                Some((speed, choice)) => *o = step_episode(&cfg, e, speed, choice),
                None => {
                    o.reward = 0.0;
                    o.terminated = false;
                    o.truncated = false;
                }
            });
        });
        let mut obs = vec![0.0; n * ENV_OBS_SIZE];
        for (o, row) in self.outcomes.iter().zip(obs.chunks_mut(ENV_OBS_SIZE)) {
            Self::obs_row(o, row);
        }
        let obs = Array2::from_shape_vec((n, ENV_OBS_SIZE), obs)
            .map_err(|e| Error::invalid("", format!("observation shape: {e}")))?
            .into_pyarray(py)
            .into_any();
        let ended = self.outcomes.iter().map(|o| o.terminated || o.truncated);
        Ok((
            obs,
            PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.reward)),
            PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.terminated)),
            PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.truncated)),
            PyArray1::from_iter(py, ended.clone()),
            ended.into_iter().any(|e| e),
        ))
    }

    /// The energy rule as a policy for the gait task: per env, the gait (ladder index) the
    /// paper's rule would switch to in the next simulation step, else the gait in force.
    /// It reads the speed the rule reads (the measured forward speed, or the command with
    /// `switching.speed_source = "commanded"`) and its dwell (the step's CPG advance
    /// counts the dwell down before the rule looks). With `frame_skip = 1`, a gait env
    /// driven by it is, bit for bit, a speed env commanded with the target speed.
    fn rule_actions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let cfg = &self.cfg;
        PyArray1::from_iter(
            py,
            self.episodes.iter().map(|e| {
                let m = &e.member;
                let d = &m.data;
                let g = d.gait();
                let p = m.model.params();
                let read = match p.switching.speed_source {
                    quadgait_core::SpeedSource::Measured => d.plant.velocity[0],
                    quadgait_core::SpeedSource::Commanded => e.target(cfg, e.steps),
                };
                let next = (d.controller.dwell_steps() <= 1 && p.switching.enabled)
                    .then(|| quadgait_core::switching::evaluate(&m.model, g, read).next)
                    .flatten();
                next.unwrap_or(g).index() as i64
            }),
        )
    }

    /// The observations of every env now, shape (n, k).
    fn observations<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        let n = self.episodes.len();
        let mut obs = vec![0.0; n * ENV_OBS_SIZE];
        for (o, row) in self.outcomes.iter().zip(obs.chunks_mut(ENV_OBS_SIZE)) {
            Self::obs_row(o, row);
        }
        Ok(Array2::from_shape_vec((n, ENV_OBS_SIZE), obs)
            .map_err(|e| Error::invalid("", format!("observation shape: {e}")))?
            .into_pyarray(py)
            .into_any())
    }

    /// Env `i`'s simulator state as a `Simulator.get_state()` vector.
    fn get_state<'py>(&self, py: Python<'py>, i: usize) -> Result<Bound<'py, PyArray1<f64>>> {
        let i = self.index(i)?;
        let m = &self.episodes[i].member;
        Ok(PyArray1::from_vec(
            py,
            crate::state::to_vector(&m.data, Some(m.speed))?,
        ))
    }
}

/// A single env's action: a number, or an array of one number (a Box action).
fn scalar_action(a: &Bound<'_, PyAny>) -> Result<f64> {
    if let Ok(f) = a.cast_exact::<pyo3::types::PyFloat>() {
        return Ok(f.value());
    }
    if let Ok(arr) = a.cast::<PyArray1<f64>>() {
        if let Ok(r) = arr.try_readonly() {
            if let Ok(&[v]) = r.as_slice() {
                return Ok(v);
            }
        }
    }
    if a.is_instance_of::<pyo3::types::PyBool>() || a.is_instance_of::<pyo3::types::PyString>() {
        return Err(Error::type_error(
            "action",
            format!("action must be a number, got {}", type_name(a)),
        ));
    }
    if let Ok(v) = a.extract::<f64>() {
        return Ok(v);
    }
    let v = floats_arg(a, "action", 1)?;
    Ok(v[0])
}
