//! The closed-form data behind Figs. 3, 4, 5, 6 and 8 (no simulation).
//!
//! Every function takes a validated [`Model`] and returns plain numbers, so that tests can
//! check the figures' content against the paper's formulas without reading SVG:
//! - Fig. 3: eq (1) `E(v, beta)` per gait, minima `(v0, 2 sqrt(K1 K2))`, threshold `E_sw`;
//! - Fig. 4: where adjacent gaits' curves cross (`v = sqrt(v0_i v0_{i+1})`) and where each
//!   curve meets `E_sw` (the rule's switch speeds `v0 / x_h` and `x_h v0`, docs/MODEL.md section 8);
//! - Fig. 5: eq (15) `Theta(v, beta)` per gait, with `Theta0` reached at every `v0`;
//! - Fig. 6: eq (16) `E(Theta)`, minimum at `Theta0`;
//! - Fig. 8: slices of the potential (17) through its minimum, for each duty factor.

use quadgait_core::cpg::{potential, target_minimum};
use quadgait_core::energy::switch_speed_ratios;
use quadgait_core::Model;
use std::f64::consts::{PI, TAU};

/// One curve of one gait.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitCurve {
    /// Gait name, for example `"walk"`.
    pub name: String,
    /// Duty factor beta, dimensionless.
    pub beta: f64,
    /// The curve's points `(x, y)`, in the units of the figure that uses it.
    pub points: Vec<(f64, f64)>,
}

/// `n` evenly spaced values from `lo` to `hi` inclusive (`n >= 2`).
pub fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// Data of Fig. 3: energy per distance against speed.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergySpeed {
    /// Per gait, points `(v, E)`: speed in m/s, eq (1) in J/m.
    pub curves: Vec<GaitCurve>,
    /// Per gait, the minimum `(v0, E_min)` of eq (2): m/s, J/m.
    pub minima: Vec<(f64, f64)>,
    /// The least energy `2 sqrt(K1 K2)`, J/m (the same for every gait).
    pub min_energy: f64,
    /// The switching threshold `E_sw`, J/m.
    pub switch_energy: f64,
}

/// Fig. 3 data: eq (1) for every gait of the ladder at `n` speeds in `(0, v_max]` m/s
/// (the first speed is `v_max / n`, since E is infinite at rest).
pub fn energy_speed(model: &Model, v_max: f64, n: usize) -> EnergySpeed {
    let speeds = grid(v_max / n.max(1) as f64, v_max, n);
    let mut curves = Vec::new();
    let mut minima = Vec::new();
    for (i, g) in model.params().gaits.gaits().iter().enumerate() {
        let points = speeds
            .iter()
            .map(|&v| (v, model.energy().energy(v, g.beta)))
            .collect();
        curves.push(GaitCurve {
            name: g.name.to_string(),
            beta: g.beta,
            points,
        });
        let v0 = optimal_speed(model, i);
        minima.push((v0, model.energy().energy(v0, g.beta)));
    }
    EnergySpeed {
        curves,
        minima,
        min_energy: model.energy().min_energy(),
        switch_energy: model.switch_energy(),
    }
}

/// Two adjacent gaits' energy curves crossing: the speed at which both cost the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Ladder index of the slower gait (the other is `lower + 1`).
    pub lower: usize,
    /// Speed of equal energy, m/s: `sqrt(v0_lower v0_upper)`.
    pub speed: f64,
    /// The common energy there, J/m.
    pub energy: f64,
}

/// The speeds at which one gait's curve meets `E_sw`: where the rule leaves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchBand {
    /// Ladder index of the gait.
    pub gait: usize,
    /// Speed of least energy v0, m/s.
    pub optimal_speed: f64,
    /// `v0 / x_h`, m/s: below it the rule moves one rung up (slower gait), if there is one.
    pub down_speed: f64,
    /// `x_h v0`, m/s: above it the rule moves one rung down (faster gait), if there is one.
    pub up_speed: f64,
    /// Whether a slower gait exists (else the gait is kept at any low speed).
    pub has_slower: bool,
    /// Whether a faster gait exists (else the gait is kept at any high speed).
    pub has_faster: bool,
}

/// Data of Fig. 4: equal-energy speeds.
#[derive(Clone, Debug, PartialEq)]
pub struct EqualEnergy {
    /// The curves of Fig. 3.
    pub curves: EnergySpeed,
    /// Where adjacent gaits' curves cross, slowest pair first.
    pub crossings: Vec<Crossing>,
    /// Per gait, where its curve meets `E_sw`.
    pub bands: Vec<SwitchBand>,
}

/// Fig. 4 data: Fig. 3's curves plus their crossings and the switch speeds.
///
/// Adjacent curves cross where `K1 rho_a v + K2/(rho_a v) = K1 rho_b v + K2/(rho_b v)`,
/// that is `v = sqrt(K2/K1) / sqrt(rho_a rho_b) = sqrt(v0_a v0_b)`.
pub fn equal_energy(model: &Model, v_max: f64, n: usize) -> EqualEnergy {
    let curves = energy_speed(model, v_max, n);
    let gaits = model.params().gaits.gaits();
    let mut crossings = Vec::new();
    for (i, g) in gaits.iter().enumerate().take(gaits.len().saturating_sub(1)) {
        let v = (optimal_speed(model, i) * optimal_speed(model, i + 1)).sqrt();
        crossings.push(Crossing {
            lower: i,
            speed: v,
            energy: model.energy().energy(v, g.beta),
        });
    }
    let (up, down) = switch_speed_ratios(model.params().switching.ratio);
    let bands = (0..gaits.len())
        .map(|i| {
            let v0 = optimal_speed(model, i);
            SwitchBand {
                gait: i,
                optimal_speed: v0,
                down_speed: down * v0,
                up_speed: up * v0,
                has_slower: i > 0,
                has_faster: i + 1 < gaits.len(),
            }
        })
        .collect();
    EqualEnergy {
        curves,
        crossings,
        bands,
    }
}

/// Data of Fig. 5: stance amplitude against speed.
#[derive(Clone, Debug, PartialEq)]
pub struct AmplitudeSpeed {
    /// Per gait, points `(v, Theta)`: m/s, degrees (eq 15).
    pub curves: Vec<GaitCurve>,
    /// Per gait, `(v0, Theta(v0))`: m/s, degrees; every one equals `Theta0`.
    pub optimal_points: Vec<(f64, f64)>,
    /// `Theta0`, degrees.
    pub optimal_amplitude_deg: f64,
}

/// Fig. 5 data: eq (15) for every gait at `n` speeds in `[0, v_max]` m/s.
pub fn amplitude_speed(model: &Model, v_max: f64, n: usize) -> AmplitudeSpeed {
    let speeds = grid(0.0, v_max, n);
    let mut curves = Vec::new();
    let mut optimal_points = Vec::new();
    for (i, g) in model.params().gaits.gaits().iter().enumerate() {
        curves.push(GaitCurve {
            name: g.name.to_string(),
            beta: g.beta,
            points: speeds
                .iter()
                .map(|&v| (v, model.energy().amplitude(v, g.beta).to_degrees()))
                .collect(),
        });
        let v0 = optimal_speed(model, i);
        optimal_points.push((v0, model.energy().amplitude(v0, g.beta).to_degrees()));
    }
    AmplitudeSpeed {
        curves,
        optimal_points,
        optimal_amplitude_deg: model.optimal_amplitude().to_degrees(),
    }
}

/// Data of Fig. 6: energy against amplitude.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyAmplitude {
    /// Points `(Theta, E)` of eq (16): degrees, J/m.
    pub curve: Vec<(f64, f64)>,
    /// Per gait, points `(Theta(v), E(v))` from eqs (15) and (1) at the same speeds: they
    /// fall on [`EnergyAmplitude::curve`] whatever the duty factor.
    pub gait_points: Vec<GaitCurve>,
    /// `(Theta0, E_min)`: degrees, J/m.
    pub minimum: (f64, f64),
    /// `E_sw`, J/m.
    pub switch_energy: f64,
    /// The amplitudes where eq (16) equals `E_sw`, degrees: below the first the rule moves
    /// to a slower gait, above the second to a faster one.
    pub switch_amplitudes_deg: (f64, f64),
}

/// Fig. 6 data: eq (16) at `n` amplitudes in `(0, theta_max_deg]` degrees, and for each
/// gait `per_gait` points `(Theta(v), E(v))` from eqs (15) and (1) at speeds chosen so that
/// the gaits' amplitudes interleave (gait `i` of `m` at `(k + (i+1)/(m+1)) theta_max /
/// per_gait`, `k = 0..per_gait`), which keeps every gait's markers visible.
pub fn energy_amplitude(
    model: &Model,
    theta_max_deg: f64,
    n: usize,
    per_gait: usize,
) -> EnergyAmplitude {
    let e = &model.energy();
    let thetas = grid(theta_max_deg / n.max(1) as f64, theta_max_deg, n);
    let curve = thetas
        .iter()
        .map(|&t| (t, e.energy_from_amplitude(t.to_radians())))
        .collect();
    let gaits = model.params().gaits.gaits();
    let m = gaits.len() as f64;
    let step = theta_max_deg / per_gait.max(1) as f64;
    let gait_points = gaits
        .iter()
        .enumerate()
        .map(|(i, g)| GaitCurve {
            name: g.name.to_string(),
            beta: g.beta,
            points: (0..per_gait)
                .map(|k| {
                    let theta = (k as f64 + (i as f64 + 1.0) / (m + 1.0)) * step;
                    let v = e.speed_from_amplitude(theta.to_radians(), g.beta);
                    (e.amplitude(v, g.beta).to_degrees(), e.energy(v, g.beta))
                })
                .collect(),
        })
        .collect();
    // tan(Theta) = T_sw / (2 Y_d) * x sqrt(K2/K1) with x + 1/x = 2 ratio.
    let (up, down) = switch_speed_ratios(model.params().switching.ratio);
    let scale = e.swing_time / (2.0 * e.height) * (e.k2 / e.k1).sqrt();
    let t0 = model.optimal_amplitude();
    EnergyAmplitude {
        curve,
        gait_points,
        minimum: (t0.to_degrees(), e.energy_from_amplitude(t0)),
        switch_energy: model.switch_energy(),
        switch_amplitudes_deg: (
            (scale * down).atan().to_degrees(),
            (scale * up).atan().to_degrees(),
        ),
    }
}

/// One gait's slices of the potential (17).
#[derive(Clone, Debug, PartialEq)]
pub struct PotentialSlices {
    /// Gait name.
    pub name: String,
    /// Duty factor beta.
    pub beta: f64,
    /// Points `(D1 / pi, P(D1, D2*))`: D1 in units of pi rad, P dimensionless, with D2 at
    /// its minimum `D2* = 2 pi beta`.
    pub d1: Vec<(f64, f64)>,
    /// Points `(D2 / pi, P(D1*, D2))` with D1 at its minimum.
    pub d2: Vec<(f64, f64)>,
    /// The minimum `(D1*, D2*)`, rad, in [0, 2 pi).
    pub minimum: (f64, f64),
    /// P at the minimum.
    pub minimum_value: f64,
}

/// Fig. 8 data: for every gait, (17) along D1 and along D2 through its minimum, `n`
/// points over `[0, 2 pi]`. The potential is separable, so these slices are the paper's
/// two terms up to a constant.
pub fn potential_slices(model: &Model, n: usize) -> Vec<PotentialSlices> {
    let beta0 = model.params().cpg.beta0;
    let ds = grid(0.0, TAU, n);
    model
        .params()
        .gaits
        .gaits()
        .iter()
        .map(|g| {
            let (d1s, d2s) = target_minimum(g.beta, beta0);
            PotentialSlices {
                name: g.name.to_string(),
                beta: g.beta,
                d1: ds
                    .iter()
                    .map(|&d| (d / PI, potential(d, d2s, g.beta, beta0)))
                    .collect(),
                d2: ds
                    .iter()
                    .map(|&d| (d / PI, potential(d1s, d, g.beta, beta0)))
                    .collect(),
                minimum: (d1s, d2s),
                minimum_value: potential(d1s, d2s, g.beta, beta0),
            }
        })
        .collect()
}

/// Speed of least energy v0 of ladder gait `i`, m/s (NaN off the ladder).
pub(crate) fn optimal_speed(model: &Model, i: usize) -> f64 {
    model
        .gait_index(i)
        .map_or(f64::NAN, |g| model.optimal_speed(g))
}
