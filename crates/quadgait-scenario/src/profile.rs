//! Speed commands: what forward speed (m/s) the trunk controller is asked for at time t.
//!
//! In a scenario file the `[speed]` table names its `profile` kind and that kind's keys:
//!
//! ```toml
//! [speed]                       # constant: one speed for the whole run
//! profile = "constant"
//! value = 1.0                   # m/s
//!
//! [speed]                       # steps: jumps at given times
//! profile = "steps"
//! initial = 1.0                 # m/s before the first step
//! steps = [{ time = 2.0, speed = 3.0 }]   # s, m/s; from `time` on the speed is `speed`
//!
//! [speed]                       # ramps: linear changes, holding in between
//! profile = "ramps"
//! initial = 0.5
//! ramps = [{ start = 2.0, end = 32.0, speed = 12.0 }]  # s, s, m/s reached at `end`
//!
//! [speed]                       # points: piecewise linear through (time, speed)
//! profile = "points"
//! points = [{ time = 0.0, speed = 0.5 }, { time = 30.0, speed = 12.0 }]
//! ```
//!
//! Before the first point (or step, or ramp) the speed is the initial one; after the last it
//! holds. Times are in seconds from the start of the run, strictly increasing; speeds are
//! finite and `>= 0`. [`SpeedProfile::validate`] checks all of that and names the key.

use quadgait_core::Shown;
use serde::{Deserialize, Serialize};

/// A `(time, speed)` pair: s, m/s. Used by `steps` (the speed from `time` on) and by
/// `points` (a corner of the piecewise-linear command).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedPoint {
    /// Time, s from the start of the run.
    pub time: f64,
    /// Speed, m/s.
    pub speed: f64,
}

/// A linear change of the speed command from its value at `start` to `speed` at `end`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    /// Time the ramp begins, s (the command holds its previous value until then).
    pub start: f64,
    /// Time the ramp ends, s (> `start`).
    pub end: f64,
    /// Speed reached at `end` and held afterwards, m/s.
    pub speed: f64,
}

/// The forward speed command of a run, m/s as a function of time in s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SpeedSpec", into = "SpeedSpec")]
pub enum SpeedProfile {
    /// One speed for the whole run, m/s.
    Constant {
        /// The speed, m/s.
        value: f64,
    },
    /// `initial` until the first step, then each step's speed from its time on.
    Steps {
        /// Speed before the first step, m/s.
        initial: f64,
        /// The steps, by strictly increasing time.
        steps: Vec<SpeedPoint>,
    },
    /// `initial`, then linear ramps, holding the speed between them.
    Ramps {
        /// Speed before the first ramp, m/s.
        initial: f64,
        /// The ramps, in order and not overlapping.
        ramps: Vec<Ramp>,
    },
    /// Piecewise linear through the points, constant before the first and after the last.
    Points {
        /// The corners, by strictly increasing time.
        points: Vec<SpeedPoint>,
    },
}

impl SpeedProfile {
    /// The commanded speed at time `t` (s), m/s. Defined for every `t`, also before 0 and
    /// after the end; a step takes effect at its own time (`t >= time`).
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Self::Constant { value } => *value,
            Self::Steps { initial, steps } => {
                // Number of steps whose time is <= t.
                let n = steps.partition_point(|s| s.time <= t);
                if n == 0 {
                    *initial
                } else {
                    steps[n - 1].speed
                }
            }
            Self::Ramps { initial, ramps } => {
                // Ramps that have begun by t.
                let n = ramps.partition_point(|r| r.start <= t);
                if n == 0 {
                    return *initial;
                }
                let r = &ramps[n - 1];
                if t >= r.end {
                    return r.speed;
                }
                let from = if n >= 2 { ramps[n - 2].speed } else { *initial };
                lerp(r.start, from, r.end, r.speed, t)
            }
            Self::Points { points } => {
                let n = points.partition_point(|p| p.time <= t);
                match (n, points.len()) {
                    (_, 0) => 0.0,
                    (0, _) => points[0].speed,
                    (n, len) if n == len => points[len - 1].speed,
                    (n, _) => {
                        let (a, b) = (&points[n - 1], &points[n]);
                        lerp(a.time, a.speed, b.time, b.speed, t)
                    }
                }
            }
        }
    }

    /// The profile's kind as written in the file's `profile` key.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Constant { .. } => "constant",
            Self::Steps { .. } => "steps",
            Self::Ramps { .. } => "ramps",
            Self::Points { .. } => "points",
        }
    }

    /// Largest speed the profile ever commands, m/s.
    pub fn max_speed(&self) -> f64 {
        let it: Box<dyn Iterator<Item = f64>> = match self {
            Self::Constant { value } => Box::new(core::iter::once(*value)),
            Self::Steps { initial, steps } => {
                Box::new(core::iter::once(*initial).chain(steps.iter().map(|s| s.speed)))
            }
            Self::Ramps { initial, ramps } => {
                Box::new(core::iter::once(*initial).chain(ramps.iter().map(|r| r.speed)))
            }
            Self::Points { points } => Box::new(points.iter().map(|p| p.speed)),
        };
        it.fold(0.0, f64::max)
    }

    /// Checks the profile: at least one step/ramp/point, times finite, `>= 0` and strictly
    /// increasing (ramps: `start < end`, not overlapping), speeds finite and `>= 0`. The
    /// error names the key under `[speed]` (for example `speed.steps[1].time`) and its value.
    pub fn validate(&self) -> Result<(), ProfileError> {
        match self {
            Self::Constant { value } => speed_ok("speed.value".into(), *value),
            Self::Steps { initial, steps } => {
                speed_ok("speed.initial".into(), *initial)?;
                points_ok("steps", steps)
            }
            Self::Points { points } => points_ok("points", points),
            Self::Ramps { initial, ramps } => {
                speed_ok("speed.initial".into(), *initial)?;
                if ramps.is_empty() {
                    return Err(ProfileError::new(
                        "speed.ramps",
                        "must hold at least one ramp, got an empty list",
                    ));
                }
                let mut prev_end = f64::NEG_INFINITY;
                for (i, r) in ramps.iter().enumerate() {
                    let key = |k: &str| format!("speed.ramps[{i}].{k}");
                    time_ok(key("start"), r.start)?;
                    time_ok(key("end"), r.end)?;
                    speed_ok(key("speed"), r.speed)?;
                    if r.end <= r.start {
                        return Err(ProfileError::new(
                            key("end"),
                            format!("must be > start = {}, got {}", Shown(r.start), Shown(r.end)),
                        ));
                    }
                    if r.start < prev_end {
                        return Err(ProfileError::new(
                            key("start"),
                            format!(
                                "must be >= the previous ramp's end = {} (ramps in order, not overlapping), got {}",
                                Shown(prev_end),
                                Shown(r.start)
                            ),
                        ));
                    }
                    prev_end = r.end;
                }
                Ok(())
            }
        }
    }
}

fn lerp(t0: f64, v0: f64, t1: f64, v1: f64, t: f64) -> f64 {
    let s = (t - t0) / (t1 - t0);
    v0 + (v1 - v0) * s
}

/// An invalid speed profile: the key under `[speed]` and what is wrong with its value.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileError {
    /// Dotted key path, for example `speed.steps[1].time`.
    pub key: String,
    /// What is wrong, including the value, for example `must be >= 0, got -1`.
    pub message: String,
}

impl ProfileError {
    fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl core::fmt::Display for ProfileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} {}", self.key, self.message)
    }
}

/// The one wording of an invalid speed, as every front end says it:
/// `speed.value must be in [0, 1000] m/s, got -1`.
fn speed_ok(key: String, v: f64) -> Result<(), ProfileError> {
    if (0.0..=quadgait_core::MAX_SPEED).contains(&v) {
        Ok(())
    } else {
        Err(ProfileError::new(
            key,
            format!(
                "must be in [0, {}] m/s, got {}",
                quadgait_core::MAX_SPEED,
                Shown(v)
            ),
        ))
    }
}

fn time_ok(key: String, t: f64) -> Result<(), ProfileError> {
    if !t.is_finite() {
        Err(ProfileError::new(
            key,
            format!("must be a finite time in s, got {}", Shown(t)),
        ))
    } else if t < 0.0 {
        Err(ProfileError::new(
            key,
            format!("must be >= 0 s, got {}", Shown(t)),
        ))
    } else {
        Ok(())
    }
}

fn points_ok(what: &str, points: &[SpeedPoint]) -> Result<(), ProfileError> {
    if points.is_empty() {
        return Err(ProfileError::new(
            format!("speed.{what}"),
            format!(
                "must hold at least one {}, got an empty list",
                what.trim_end_matches('s')
            ),
        ));
    }
    let mut prev = f64::NEG_INFINITY;
    for (i, p) in points.iter().enumerate() {
        time_ok(format!("speed.{what}[{i}].time"), p.time)?;
        speed_ok(format!("speed.{what}[{i}].speed"), p.speed)?;
        if p.time <= prev {
            return Err(ProfileError::new(
                format!("speed.{what}[{i}].time"),
                format!(
                    "must be > the previous time {} (times strictly increasing), got {}",
                    Shown(prev),
                    Shown(p.time)
                ),
            ));
        }
        prev = p.time;
    }
    Ok(())
}

/// The profile kinds of the `profile` key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Kind {
    Constant,
    Steps,
    Ramps,
    Points,
}

/// The `[speed]` table as written: the kind plus every kind's keys, so that serde reports
/// unknown keys and wrong types with their exact path; the conversion to [`SpeedProfile`]
/// checks that the keys present are the ones the kind uses.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpeedSpec {
    profile: Kind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    initial: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    steps: Option<Vec<SpeedPoint>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ramps: Option<Vec<Ramp>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points: Option<Vec<SpeedPoint>>,
}

impl TryFrom<SpeedSpec> for SpeedProfile {
    type Error = String;

    fn try_from(s: SpeedSpec) -> Result<Self, String> {
        let name = match s.profile {
            Kind::Constant => "constant",
            Kind::Steps => "steps",
            Kind::Ramps => "ramps",
            Kind::Points => "points",
        };
        let given: [(&str, bool); 5] = [
            ("value", s.value.is_some()),
            ("initial", s.initial.is_some()),
            ("steps", s.steps.is_some()),
            ("ramps", s.ramps.is_some()),
            ("points", s.points.is_some()),
        ];
        let uses: &[&str] = match s.profile {
            Kind::Constant => &["value"],
            Kind::Steps => &["initial", "steps"],
            Kind::Ramps => &["initial", "ramps"],
            Kind::Points => &["points"],
        };
        for (key, present) in given {
            if present && !uses.contains(&key) {
                return Err(format!(
                    "key `{key}` is not used by profile = \"{name}\" (it takes {})",
                    list(uses)
                ));
            }
        }
        for key in uses {
            let present = given.iter().any(|(k, p)| k == key && *p);
            if !present {
                return Err(format!(
                    "profile = \"{name}\" needs the key `{key}` (it takes {})",
                    list(uses)
                ));
            }
        }
        Ok(match s.profile {
            Kind::Constant => Self::Constant {
                value: s.value.unwrap_or_default(),
            },
            Kind::Steps => Self::Steps {
                initial: s.initial.unwrap_or_default(),
                steps: s.steps.unwrap_or_default(),
            },
            Kind::Ramps => Self::Ramps {
                initial: s.initial.unwrap_or_default(),
                ramps: s.ramps.unwrap_or_default(),
            },
            Kind::Points => Self::Points {
                points: s.points.unwrap_or_default(),
            },
        })
    }
}

fn list(keys: &[&str]) -> String {
    keys.iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(" and ")
}

impl From<SpeedProfile> for SpeedSpec {
    fn from(p: SpeedProfile) -> Self {
        let mut s = SpeedSpec {
            profile: Kind::Constant,
            value: None,
            initial: None,
            steps: None,
            ramps: None,
            points: None,
        };
        match p {
            SpeedProfile::Constant { value } => s.value = Some(value),
            SpeedProfile::Steps { initial, steps } => {
                s.profile = Kind::Steps;
                s.initial = Some(initial);
                s.steps = Some(steps);
            }
            SpeedProfile::Ramps { initial, ramps } => {
                s.profile = Kind::Ramps;
                s.initial = Some(initial);
                s.ramps = Some(ramps);
            }
            SpeedProfile::Points { points } => {
                s.profile = Kind::Points;
                s.points = Some(points);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(time: f64, speed: f64) -> SpeedPoint {
        SpeedPoint { time, speed }
    }

    #[test]
    fn zero_speeds_and_times_are_allowed_negative_or_non_finite_ones_named() {
        assert!(SpeedProfile::Constant { value: 0.0 }.validate().is_ok());
        let steps = |t: f64, v: f64| SpeedProfile::Steps {
            initial: 1.0,
            steps: vec![p(t, v)],
        };
        assert!(steps(0.0, 0.0).validate().is_ok());
        for (t, v, key) in [
            (-0.5, 1.0, "speed.steps[0].time"),
            (f64::NAN, 1.0, "speed.steps[0].time"),
            (1.0, -1e-9, "speed.steps[0].speed"),
            (1.0, f64::INFINITY, "speed.steps[0].speed"),
        ] {
            let err = steps(t, v).validate().unwrap_err().to_string();
            assert!(err.starts_with(key), "({t}, {v}): {err}");
        }
    }

    #[test]
    fn a_profile_names_the_keys_it_takes() {
        let err = |text: &str| {
            toml::from_str::<SpeedProfile>(text)
                .unwrap_err()
                .to_string()
        };
        let e = err("profile = \"constant\"\nvalue = 1.0\ninitial = 2.0");
        assert!(
            e.contains("key `initial` is not used by profile = \"constant\" (it takes `value`)"),
            "{e}"
        );
        let e = err("profile = \"steps\"\ninitial = 1.0");
        assert!(
            e.contains(
                "profile = \"steps\" needs the key `steps` (it takes `initial` and `steps`)"
            ),
            "{e}"
        );
        // Every key it takes, and nothing else, is fine.
        assert!(toml::from_str::<SpeedProfile>("profile = \"points\"\npoints = []").is_ok());
    }

    #[test]
    fn ramps_may_touch_but_not_overlap() {
        let r = |start: f64, end: f64| Ramp {
            start,
            end,
            speed: 2.0,
        };
        let touching = SpeedProfile::Ramps {
            initial: 1.0,
            ramps: vec![r(1.0, 2.0), r(2.0, 3.0)],
        };
        assert!(touching.validate().is_ok());
        let overlapping = SpeedProfile::Ramps {
            initial: 1.0,
            ramps: vec![r(1.0, 2.0), r(1.5, 3.0)],
        };
        let err = overlapping.validate().unwrap_err().to_string();
        assert!(err.starts_with("speed.ramps[1].start"), "{err}");
    }

    #[test]
    fn kind_is_the_tag_the_file_was_written_with() {
        for text in [
            "profile = \"constant\"\nvalue = 1.0",
            "profile = \"steps\"\ninitial = 1.0\nsteps = [{ time = 1, speed = 2 }]",
            "profile = \"ramps\"\ninitial = 1.0\nramps = [{ start = 1, end = 2, speed = 2 }]",
            "profile = \"points\"\npoints = [{ time = 0, speed = 1 }]",
        ] {
            let prof: SpeedProfile = toml::from_str(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            let tag = text.split('"').nth(1).unwrap();
            assert_eq!(prof.kind(), tag);
        }
    }

    #[test]
    fn constant_is_constant() {
        let c = SpeedProfile::Constant { value: 2.5 };
        for t in [-1.0, 0.0, 3.0, 1e9] {
            assert_eq!(c.at(t), 2.5);
        }
    }

    #[test]
    fn steps_take_effect_at_their_time() {
        let s = SpeedProfile::Steps {
            initial: 1.0,
            steps: vec![p(2.0, 3.0), p(5.0, 0.5)],
        };
        assert_eq!(s.at(0.0), 1.0);
        assert_eq!(s.at(1.999_999), 1.0);
        assert_eq!(s.at(2.0), 3.0);
        assert_eq!(s.at(4.9), 3.0);
        assert_eq!(s.at(5.0), 0.5);
        assert_eq!(s.at(100.0), 0.5);
    }

    #[test]
    fn ramps_interpolate_and_hold() {
        let r = SpeedProfile::Ramps {
            initial: 0.5,
            ramps: vec![
                Ramp {
                    start: 2.0,
                    end: 12.0,
                    speed: 10.5,
                },
                Ramp {
                    start: 14.0,
                    end: 24.0,
                    speed: 0.5,
                },
            ],
        };
        assert_eq!(r.at(0.0), 0.5);
        assert_eq!(r.at(2.0), 0.5);
        assert!((r.at(7.0) - 5.5).abs() < 1e-12); // half way: 0.5 + 10 / 2
        assert_eq!(r.at(12.0), 10.5);
        assert_eq!(r.at(13.0), 10.5);
        assert!((r.at(19.0) - 5.5).abs() < 1e-12);
        assert_eq!(r.at(30.0), 0.5);
        assert_eq!(r.max_speed(), 10.5);
    }

    #[test]
    fn points_are_piecewise_linear() {
        let q = SpeedProfile::Points {
            points: vec![p(1.0, 2.0), p(3.0, 6.0), p(4.0, 6.0)],
        };
        assert_eq!(q.at(0.0), 2.0);
        assert_eq!(q.at(1.0), 2.0);
        assert!((q.at(2.0) - 4.0).abs() < 1e-12);
        assert_eq!(q.at(3.5), 6.0);
        assert_eq!(q.at(9.0), 6.0);
    }

    #[test]
    fn validation_names_the_key_and_value() {
        let e = SpeedProfile::Steps {
            initial: 1.0,
            steps: vec![p(2.0, 3.0), p(1.0, 1.0)],
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.key, "speed.steps[1].time");
        assert!(e.message.contains("got 1"), "{e}");

        let e = SpeedProfile::Points { points: vec![] }
            .validate()
            .unwrap_err();
        assert_eq!(e.key, "speed.points");
        assert!(e.message.contains("empty"), "{e}");

        let e = SpeedProfile::Constant { value: -1.0 }
            .validate()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "speed.value must be in [0, 1000] m/s, got -1"
        );

        let e = SpeedProfile::Constant { value: f64::NAN }
            .validate()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "speed.value must be in [0, 1000] m/s, got NaN"
        );

        let e = SpeedProfile::Ramps {
            initial: 1.0,
            ramps: vec![Ramp {
                start: 3.0,
                end: 3.0,
                speed: 2.0,
            }],
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.key, "speed.ramps[0].end");
    }
}
