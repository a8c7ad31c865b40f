//! The gait ladder: gaits as data, ordered by decreasing duty factor.
//!
//! A gait of the paper is `(beta, D1, D2)`. Only the duty factor `beta` is chosen; the phase
//! differences `D1`, `D2` are not stored: they are the minima of the potential (17), which
//! depend on `beta` (see [`crate::cpg`]). The ladder is a table, not three hard-coded
//! branches: the switching rule moves one rung at a time.

use crate::error::{ParamError, Rule};

/// Most gaits a ladder can hold (fixed capacity: the core never allocates).
pub const MAX_GAITS: usize = 8;

/// Longest gait name, in bytes.
pub const MAX_GAIT_NAME: usize = 16;

/// A rung of the ladder: the one gait-index type of the project (states, events,
/// diagnostics, errors). Serialized as a plain integer. [`crate::Model::gait_index`]
/// gives one checked against a ladder; a deserialized one is checked where it enters
/// (`Data::validate`, `step`, `Controller::update`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct GaitIndex(u8);

impl GaitIndex {
    /// The rung as a `usize`, for indexing.
    #[inline]
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    /// The rung `i` if it is below [`MAX_GAITS`] (not checked against any ladder).
    #[inline]
    pub const fn new(i: usize) -> Option<Self> {
        if i < MAX_GAITS {
            Some(Self(i as u8))
        } else {
            None
        }
    }

    /// The next rung up (a faster gait), unchecked against any ladder.
    #[inline]
    pub(crate) const fn up(self) -> Self {
        Self(self.0 + 1)
    }

    /// The next rung down; `self` must not be rung 0.
    #[inline]
    pub(crate) const fn down(self) -> Self {
        Self(self.0 - 1)
    }
}

impl core::fmt::Display for GaitIndex {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        self.0.fmt(f)
    }
}

impl PartialEq<usize> for GaitIndex {
    #[inline]
    fn eq(&self, other: &usize) -> bool {
        self.index() == *other
    }
}

impl From<GaitIndex> for usize {
    #[inline]
    fn from(g: GaitIndex) -> usize {
        g.index()
    }
}

/// A gait name, stored inline (at most [`MAX_GAIT_NAME`] bytes of UTF-8).
pub type GaitName = heapless::String<MAX_GAIT_NAME>;

crate::section! {
    /// One rung of the ladder.
    #[derive(Clone, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
    pub struct Gait: "gaits" {
        /// Name shown in reports, for example "walk"; at most 16 bytes.
        pub name: GaitName,
        /// Duty factor beta: the fraction of a cycle each leg is on the ground, in
        /// [0.01, 0.99] (`MIN_BETA`, `MAX_BETA`).
        pub beta: f64,
    }
}

/// Smallest accepted duty factor: below it eq (1)'s basal term K2 / (rho v) and the
/// energy integrals grow without bound.
pub const MIN_BETA: f64 = 0.01;
/// Largest accepted duty factor: above it the period T_sw / (1 - beta) exceeds 100 swing
/// times.
pub const MAX_BETA: f64 = 0.99;

impl Gait {
    /// A gait from a name (truncated to [`MAX_GAIT_NAME`] bytes) and a duty factor.
    pub fn new(name: &str, beta: f64) -> Self {
        let mut n = GaitName::new();
        for c in name.chars() {
            if n.push(c).is_err() {
                break;
            }
        }
        Self { name: n, beta }
    }

    /// `rho = beta / (1 - beta)`, the ratio that scales speed in eq (1).
    #[inline]
    pub fn rho(&self) -> f64 {
        self.beta / (1.0 - self.beta)
    }
}

/// The gaits the switching rule can choose from, ordered by strictly decreasing duty
/// factor (index 0 is the slowest gait). Default: walk 0.75, trot 0.5, gallop 0.25.
///
/// With the default `D1 = 0`, `D2 = pi/2` minima at `beta = 0.25`, the paper's "gallop" is
/// mechanically a bound: fore pair, hind pair, flight.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct GaitLadder {
    gaits: heapless::Vec<Gait, MAX_GAITS>,
}

impl Default for GaitLadder {
    fn default() -> Self {
        Self::from_gaits(&[
            Gait::new("walk", 0.75),
            Gait::new("trot", 0.5),
            Gait::new("gallop", 0.25),
        ])
        .expect("the default ladder fits")
    }
}

impl GaitLadder {
    /// A ladder from a slice of gaits. Fails only when there are more than [`MAX_GAITS`];
    /// the values are checked by [`GaitLadder::validate`].
    pub fn from_gaits(gaits: &[Gait]) -> Result<Self, ParamError> {
        let mut v = heapless::Vec::new();
        for g in gaits {
            v.push(g.clone())
                .map_err(|_| ParamError::new("gaits", gaits.len() as f64, Rule::LadderSize))?;
        }
        Ok(Self { gaits: v })
    }

    /// The gaits, slowest (highest duty factor) first.
    #[inline]
    pub fn gaits(&self) -> &[Gait] {
        &self.gaits
    }

    /// Number of rungs.
    #[inline]
    pub fn len(&self) -> usize {
        self.gaits.len()
    }

    /// `true` when the ladder holds no gait (never true for a validated ladder).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.gaits.is_empty()
    }

    /// The gait at `index`, if any.
    #[inline]
    pub fn get(&self, index: usize) -> Option<&Gait> {
        self.gaits.get(index)
    }

    /// The gaits' names, in ladder order (the one place a front end gets them from).
    pub fn names(&self) -> impl Iterator<Item = &str> + '_ {
        self.gaits.iter().map(|g| g.name.as_str())
    }

    /// Index of the gait called `name`, if any.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.gaits.iter().position(|g| g.name.as_str() == name)
    }

    /// Checks every rung: at least one gait, duty factors finite, in (0, 1) and strictly
    /// decreasing.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.gaits.is_empty() {
            return Err(ParamError::new("gaits", 0.0, Rule::LadderSize));
        }
        let mut prev = f64::INFINITY;
        for (i, g) in self.gaits.iter().enumerate() {
            let b = g.beta;
            if !b.is_finite() {
                return Err(ParamError::new("gaits.beta", b, Rule::Finite).at(i));
            }
            if !(MIN_BETA..=MAX_BETA).contains(&b) {
                return Err(ParamError::new(
                    "gaits.beta",
                    b,
                    Rule::ClosedInterval {
                        lo: MIN_BETA,
                        hi: MAX_BETA,
                    },
                )
                .at(i));
            }
            if b >= prev {
                return Err(ParamError::new("gaits.beta", b, Rule::BelowPrevious { prev }).at(i));
            }
            prev = b;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gait_index_is_its_rung_in_every_form() {
        for i in 0..MAX_GAITS {
            let g = GaitIndex::new(i).unwrap();
            assert_eq!(g.index(), i);
            assert_eq!(usize::from(g), i);
            assert!(g == i && g != i + 1);
        }
        assert_eq!(GaitIndex::new(MAX_GAITS), None);
        let g = GaitIndex::new(2).unwrap();
        assert_eq!((g.up().index(), g.down().index()), (3, 1));
    }
}
