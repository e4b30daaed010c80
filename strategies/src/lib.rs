//! Binning strategies for polydem's multi-grid neighbor search: pure math on a sample of the
//! particle size distribution, with no dependency on the engine, so that a new strategy is
//! one new file and one line in its registry ([`REGISTRY`]).
//!
//! The engine samples the radii of a region into a [`PsdSample`], asks a [`BinningStrategy`]
//! for a [`Binning`] (the type edges), and regrids when the [`CostModel`] predicts a gain from
//! the [`Counts`] of a neighbor build under that binning.

pub mod cost;
#[cfg(test)]
mod fixtures;
pub mod litmus;
pub mod sample;
pub mod settings;
pub mod strategy;

pub use cost::{CostModel, Counts};
pub use sample::{Binning, PsdSample, RadiusBin};
pub use settings::{Param, Registration, SettingError, Settings, Unset, Value};
pub use strategy::{by_name, BinningStrategy, NAMES, REGISTRY};

/// One size class (a particle "type") as seen by a binning strategy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeClass {
    /// The class radius (its largest radius: it sets the class's grid and cutoffs).
    pub radius: f64,
    /// Number of particles in the class.
    pub count: f64,
    /// Solids volume fraction of the class.
    pub volume_fraction: f64,
}

/// Pairs of a homogeneous region of volume `volume` whose "pair volume" is `pair_volume(a, b)`
/// for groups a and b of `(count, key)`: sum over a < b of N_a N_b / V * w(a, b), plus half of
/// N_a N_a / V * w(a, a). Every count of the crate (paper pairs, candidate tests, list entries)
/// has this shape; only the pair volume differs.
pub(crate) fn pair_sum<T: Copy>(groups: &[(f64, T)], volume: f64, pair_volume: impl Fn(T, T) -> f64) -> f64 {
    let mut sum = 0.0;
    for (i, &(na, a)) in groups.iter().enumerate() {
        sum += 0.5 * na * na * pair_volume(a, a);
        for &(nb, b) in &groups[i + 1..] {
            sum += na * nb * pair_volume(a, b);
        }
    }
    // an empty region has no pairs, whatever its volume
    if sum == 0.0 {
        0.0
    } else {
        sum / volume
    }
}
