//! Errors of the core: small `Copy` values that name the offending field and value.

use core::fmt;

/// Which rule a parameter broke.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Rule {
    /// The value is NaN or infinite.
    Finite,
    /// The value must be strictly positive.
    Positive,
    /// The value must be zero or positive.
    NonNegative,
    /// The value must lie in the open interval `(lo, hi)`.
    OpenInterval {
        /// Lower bound (excluded).
        lo: f64,
        /// Upper bound (excluded).
        hi: f64,
    },
    /// The value must lie in the closed interval `[lo, hi]`.
    ClosedInterval {
        /// Lower bound (included).
        lo: f64,
        /// Upper bound (included).
        hi: f64,
    },
    /// The value must be strictly greater than `bound`.
    Above {
        /// The bound (excluded).
        bound: f64,
    },
    /// The value must be strictly smaller than the previous rung's value `prev`
    /// (the ladder is ordered by decreasing duty factor).
    BelowPrevious {
        /// The previous rung's duty factor.
        prev: f64,
    },
    /// The ladder must hold between 1 and [`crate::MAX_GAITS`] gaits; `value` is the count.
    LadderSize,
    /// An index (for example the initial gait) is outside the ladder; `value` is the index.
    Index {
        /// Number of gaits on the ladder.
        len: usize,
    },
    /// A value must be non-zero (for example a hip offset).
    NonZero,
    /// The value must be at most `bound`.
    AtMost {
        /// The bound (included).
        bound: f64,
    },
    /// A gait name that is not on the ladder (the value is meaningless).
    UnknownGait,
    /// The value must be at least `bound`.
    AtLeast {
        /// The bound (included).
        bound: f64,
    },
    /// A state's time must be its step count times `dt` (the one clock).
    Clock {
        /// The state's step count.
        steps: u64,
    },
    /// A plant the model cannot step from: it has fallen or holds non-finite values.
    Halted(crate::events::HaltReason),
    /// A constant derived from this field (and others) is not finite or not positive;
    /// `value` is the field's value.
    Derived,
}

/// An invalid parameter: which field, the value it had, and the rule it broke.
///
/// `Display` renders it as one line, for example `body.mass must be > 0, got -3`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ParamError {
    /// Dotted path of the field, for example `"body.mass"` or `"gaits.beta"`.
    pub field: &'static str,
    /// Index of the element for array fields (`body.hip_offset[2]`, `gaits[1].beta`).
    pub index: Option<usize>,
    /// The offending value.
    pub value: f64,
    /// The rule it broke.
    pub rule: Rule,
}

impl ParamError {
    /// An error for `field` (a dotted path of the core's own names) with `value`.
    pub const fn new(field: &'static str, value: f64, rule: Rule) -> Self {
        Self {
            field,
            index: None,
            value,
            rule,
        }
    }

    /// The same error for element `index` of an array field.
    pub const fn at(mut self, index: usize) -> Self {
        self.index = Some(index);
        self
    }
}

impl ParamError {
    /// The field as a key path with its element, for display: `body.mass`,
    /// `body.hip_offset[2]`, `gaits[1].beta`.
    pub fn path(&self) -> FieldPath<'_> {
        FieldPath(self)
    }
}

/// Display of a [`ParamError`]'s field with its element (see [`ParamError::path`]).
pub struct FieldPath<'a>(&'a ParamError);

impl fmt::Display for FieldPath<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.0;
        let Some(i) = e.index else {
            return f.write_str(e.field);
        };
        // The element index goes after the array segment (`gaits`, `legs`) wherever it is
        // in the path, else at the end: `gaits[1].beta`, `plant.legs[2].length`,
        // `body.hip_offset[2]`.
        let mut start = 0;
        for segment in e.field.split('.') {
            let end = start + segment.len();
            if matches!(segment, "gaits" | "legs") {
                return write!(f, "{}[{i}]{}", &e.field[..end], &e.field[end..]);
            }
            start = end + 1;
        }
        write!(f, "{}[{i}]", e.field)
    }
}

/// A number as a message shows it: as Rust writes it (`-3`, `0.5`, `1000000`), but in
/// exponent form beyond 1e16 or below 1e-6 in magnitude (`1e308`, `5e-324`), where the
/// plain form runs to hundreds of digits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shown(pub f64);

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = libm::fabs(v);
        if v.is_finite() && (a >= 1e16 || (a > 0.0 && a < 1e-6)) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// A bound as a message shows it beside the offending value: as [`Shown`] when that has at
/// most 6 significant digits (`0.5`, `1000`, `9.81`), else rounded to the fewest significant
/// digits, from 4 up, that keep it on the same side of the value (`must be > 1.155, got 1.15`
/// rather than `1.1547005383792515`; `3.707`, not `3.7070000000000003`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShownBound {
    /// The bound.
    pub bound: f64,
    /// The value compared with it.
    pub value: f64,
}

impl fmt::Display for ShownBound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use core::fmt::Write;
        let b = self.bound;
        let mut full: heapless::String<48> = heapless::String::new();
        if write!(full, "{}", Shown(b)).is_err() || !b.is_finite() || b == 0.0 {
            return write!(f, "{}", Shown(b));
        }
        let digits = full
            .split(['e', 'E'])
            .next()
            .unwrap_or("")
            .chars()
            .filter(char::is_ascii_digit)
            .skip_while(|&c| c == '0')
            .count();
        let exp = libm::floor(libm::log10(libm::fabs(b))) as i32;
        if digits <= 6 || !(-6..16).contains(&exp) {
            return f.write_str(&full);
        }
        for p in 4..=16i32 {
            let decimals = p - 1 - exp;
            let scale = libm::pow(10.0, decimals as f64);
            let r = libm::round(b * scale) / scale;
            let same_side =
                (r > self.value) == (b > self.value) && (r == self.value) == (b == self.value);
            if same_side {
                return write!(f, "{:.*}", decimals.max(0) as usize, r);
            }
        }
        f.write_str(&full)
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path())?;
        let v = Shown(self.value);
        let bound = |bound: f64| ShownBound {
            bound,
            value: self.value,
        };
        match self.rule {
            Rule::Finite => write!(f, " must be finite, got {v}"),
            Rule::Positive => write!(f, " must be > 0, got {v}"),
            Rule::NonNegative => write!(f, " must be >= 0, got {v}"),
            Rule::OpenInterval { lo, hi } => {
                write!(f, " must be in ({}, {}), got {v}", bound(lo), bound(hi))
            }
            Rule::ClosedInterval { lo, hi } => {
                write!(f, " must be in [{}, {}], got {v}", bound(lo), bound(hi))
            }
            Rule::Above { bound: b } => write!(f, " must be > {}, got {v}", bound(b)),
            Rule::BelowPrevious { prev } => write!(
                f,
                " must be < {prev} (the previous rung: the ladder is ordered by decreasing duty factor), got {v}"
            ),
            Rule::LadderSize => {
                write!(f, " must hold 1 to {} gaits, got {v}", crate::MAX_GAITS)
            }
            Rule::Index { len } => write!(f, " must be an index below {len}, got {v}"),
            Rule::NonZero => write!(f, " must be non-zero, got {v}"),
            Rule::AtMost { bound: b } => write!(f, " must be <= {}, got {v}", bound(b)),
            Rule::UnknownGait => f.write_str(" must name a gait of the ladder"),
            Rule::AtLeast { bound: b } => write!(f, " must be >= {}, got {v}", bound(b)),
            Rule::Clock { steps } => {
                write!(f, " must be steps * dt (steps = {steps}), got {v}")
            }
            Rule::Halted(h) => write!(f, " is not a state the model can step from: {h}"),
            Rule::Derived => write!(
                f,
                " = {v} makes a derived constant of the model non-finite or zero"
            ),
        }
    }
}

impl core::error::Error for ParamError {}

/// Why a step was refused. A refused step leaves the state untouched.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum StepError {
    /// The commanded speed (m/s) is not in [0, [`crate::MAX_SPEED`]] (NaN included).
    InvalidSpeed(f64),
    /// The simulation has already stopped (fall or non-finite state); reset it first.
    Halted(crate::events::HaltReason),
    /// The state holds a gait index that is not on the model's ladder (a state restored
    /// from another model, or edited by hand).
    GaitOutOfRange(crate::gait::GaitIndex),
    /// The controller was given an observation it cannot act on (see
    /// `Observation::validate`): the field and its value.
    InvalidObservation(ParamError),
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidSpeed(v) => write!(
                f,
                "speed must be in [0, {}] m/s, got {}",
                crate::MAX_SPEED,
                Shown(*v)
            ),
            Self::Halted(why) => write!(f, "the simulation has stopped ({why}); reset it first"),
            Self::GaitOutOfRange(g) => {
                write!(f, "controller.gait {g} is not on the model's ladder")
            }
            Self::InvalidObservation(e) => write!(f, "observation: {e}"),
        }
    }
}

impl core::error::Error for StepError {}
