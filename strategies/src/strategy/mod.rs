//! The binning strategies, one per file, and [`by_name`], the registry the engine picks them from.

mod equal_count;
mod fixed;
mod geometric;
mod litmus_greedy;
mod optimal;
mod per_species;
mod quantile;
mod single;

pub use equal_count::EqualCount;
pub use fixed::Fixed;
pub use geometric::Geometric;
pub use litmus_greedy::Litmus;
pub use optimal::Optimal;
pub use per_species::PerSpecies;
pub use quantile::Quantile;
pub use single::Single;

use crate::{Binning, CostModel, PsdSample};

/// Chooses the types of one region from its size distribution.
pub trait BinningStrategy: Send + Sync {
    /// The registry name.
    fn name(&self) -> &'static str;
    /// Strictly ascending edges, every type non-empty for this sample. `cost` is the engine's
    /// current model; only cost-driven strategies read it.
    fn choose(&self, sample: &PsdSample, cost: &CostModel) -> Binning;
}

/// Everything a strategy may be configured with; each reads its own fields.
#[derive(Clone, Debug, PartialEq)]
pub struct StrategyParams {
    pub max_types: usize,
    /// The edges of `fixed`.
    pub edges: Vec<f64>,
    /// N_MG(before) / N_MG(after) a split must exceed for `litmus` (the seed's CPU value 4).
    pub litmus_threshold: f64,
    /// Size ratio between the levels of `geometric` (and the type count of `equal-count`).
    pub ratio: f64,
}

impl Default for StrategyParams {
    fn default() -> Self {
        StrategyParams { max_types: 4, edges: Vec::new(), litmus_threshold: 4.0, ratio: 2.0 }
    }
}

pub const NAMES: &[&str] =
    &["single", "per-species", "fixed", "geometric", "equal-count", "litmus", "optimal", "quantile"];

/// The registry: a new strategy is one file and one line here (and its name in [`NAMES`]).
pub fn by_name(name: &str, p: &StrategyParams) -> Option<Box<dyn BinningStrategy>> {
    Some(match name {
        "single" => Box::new(Single),
        "per-species" => Box::new(PerSpecies),
        "fixed" => Box::new(Fixed { edges: p.edges.clone() }),
        "geometric" => Box::new(Geometric { ratio: p.ratio, max_types: p.max_types }),
        "equal-count" => Box::new(EqualCount { ratio: p.ratio, max_types: p.max_types }),
        "litmus" => Box::new(Litmus { threshold: p.litmus_threshold, max_types: p.max_types }),
        "optimal" => Box::new(Optimal { ratio: p.ratio, max_types: p.max_types }),
        "quantile" => Box::new(Quantile { types: p.max_types }),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    fn all(params: &StrategyParams) -> Vec<Box<dyn BinningStrategy>> {
        NAMES.iter().map(|n| by_name(n, params).expect("registered")).collect()
    }

    #[test]
    fn registry_matches_names() {
        for (s, n) in all(&StrategyParams::default()).iter().zip(NAMES) {
            assert_eq!(s.name(), *n);
        }
        assert!(by_name("nope", &StrategyParams::default()).is_none());
    }

    #[test]
    fn every_strategy_gives_ascending_non_empty_types_on_any_sample() {
        let cost = CostModel::default();
        let samples = [
            PsdSample::default(),
            PsdSample::from_radii([], 1.0, 2.0, 8, 1.0, 0.1, vec![]),
            PsdSample::from_radii([1.0; 5], 1.0, 1.0, 8, 1.0, 0.1, vec![(1.0, 1.0)]),
            PsdSample::from_radii([1.0, 2.0], 1.0, 2.0, 8, 0.0, 0.0, vec![(2.0, 1.0)]),
            fixtures::bidisperse(4.0),
            fixtures::lognormal(1),
        ];
        for max_types in [0, 1, 4, 6] {
            let params = StrategyParams { max_types, edges: vec![3e-5, 1e-4, 1e-4, 1.5], ..Default::default() };
            for s in all(&params) {
                for sample in &samples {
                    let b = s.choose(sample, &cost);
                    assert!(b.edges.windows(2).all(|w| w[0] < w[1]), "{} {b:?}", s.name());
                    assert_eq!(sample.binning(b.edges.iter().copied()), b, "{} leaves a type empty", s.name());
                }
            }
        }
    }

    #[test]
    fn monodisperse_gives_one_type_everywhere() {
        let cost = CostModel::default();
        // fixed's edges lie inside the histogram's range but split no particles
        let params = StrategyParams { edges: vec![fixtures::R_LARGE / 3.0], ..Default::default() };
        for s in all(&params) {
            assert_eq!(s.choose(&fixtures::monodisperse(), &cost).types(), 1, "{}", s.name());
        }
    }
}
