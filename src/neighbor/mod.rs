//! Neighbor search: strategies that find every pair closer than its cutoff and write them
//! to a CSR [`NeighborList`]. A strategy only finds pairs; it never decides physics.
//!
//! Split as in LAMMPS: binning (counting sort of particles into cells, [`bins`]), a stencil
//! of cells to visit, and the pair build that filters candidates by the pair cutoff.

mod adaptive;
mod bins;
mod boxes;
mod brute_force;
mod hgrid;
mod list;
mod multi_grid;
mod rebuild;
mod report;
mod single_grid;
mod verify;

pub use adaptive::{BoxBinning, BoxCounts, BoxedMultiGrid};
pub use bins::{morton_order, CellGrid, DenseBins, StencilRuns};
pub use boxes::{BoxLayout, HaloImage};
pub use brute_force::BruteForce;
pub use hgrid::{levels_of_histogram, work_of_levels, LevelChoice, LevelWork};
pub use list::{NeighborList, MAX_PARTICLES};
pub use multi_grid::{Cross, MultiGrid, TypeMap};
pub use rebuild::{RebuildPolicy, RebuildRule, RebuildTracker};
pub use report::{write_decisions, ControllerReport, Decision, Scope, SearchReport, Why};
pub use single_grid::SingleGrid;
pub use verify::{first_missed_pair, MissedPair};

use crate::domain::Domain;
use crate::particles::Particles;

/// Counts reported by a list build.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildStats {
    /// Candidate pairs whose distance was tested.
    pub candidate_tests: u64,
    /// Pairs stored in the list.
    pub pairs: u64,
}

/// Which pairs a list must hold. `SizeAware`: r_i + r_j + skin (what LAMMPS does for granular
/// pairs); `Paper`: the seed's 3 R_max (single grid) or 1.5 (R_l + R_m) (multi-grid) for
/// every pair, never less than the size-aware cutoff.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CutoffRule {
    SizeAware,
    Paper,
}

/// A neighbor search strategy.
pub trait NeighborSearch: Send {
    /// The name used on the command line and in scenes.
    fn name(&self) -> &'static str;
    /// Rebuilds `list` with every pair (once, under the lower stable id) whose separation is
    /// below its cutoff. Pairs of two fixed particles are never listed: they cannot interact.
    fn build(&mut self, p: &Particles, domain: &Domain, skin: f64, list: &mut NeighborList) -> BuildStats;
    /// Told the step count before each build (an adaptive search logs its decisions by it).
    fn set_step(&mut self, _step: u64) {}
    /// What a search whose binning a controller chooses has to report; `None` for a plain one.
    fn report(&self) -> Option<SearchReport<'_>> {
        None
    }
    /// The search's own state, encoded, to resume it after a restart (a controller's
    /// binnings and cost model: speed, never results); `None` for a search without any.
    fn snapshot(&self) -> Option<Vec<u8>> {
        None
    }
    /// Resumes from the bytes of [`Self::snapshot`] of a search of the same name, with the
    /// restored particles; the error says why they do not fit.
    fn restore(&mut self, _state: &[u8], _p: &Particles, _domain: &Domain, _skin: f64) -> Result<(), String> {
        Ok(())
    }
}

/// Whether the pair may interact at all (two fixed particles never do).
#[inline(always)]
pub(crate) fn can_interact(p: &Particles, i: usize, j: usize) -> bool {
    p.inv_mass[i] > 0.0 || p.inv_mass[j] > 0.0
}

/// A plain strategy as the registry holds it: the name scenes and the command line use, and
/// how to build one. A new strategy is its file plus one line in [`REGISTRY`].
pub struct Registration {
    pub name: &'static str,
    pub build: fn() -> Box<dyn NeighborSearch>,
}

/// Every plain strategy (the binning controller's `dynamic` and `multi-grid` with a binning
/// are built by the scene from the controller's settings).
pub const REGISTRY: &[Registration] = &[
    Registration { name: "single-grid", build: || Box::new(SingleGrid::new(CutoffRule::SizeAware)) },
    Registration { name: "single-grid-paper", build: || Box::new(SingleGrid::new(CutoffRule::Paper)) },
    Registration { name: "multi-grid", build: || Box::new(MultiGrid::new(CutoffRule::SizeAware, TypeMap::PerSpecies)) },
    Registration {
        name: "multi-grid-paper",
        build: || Box::new(MultiGrid::new(CutoffRule::Paper, TypeMap::PerSpecies)),
    },
    Registration { name: "hgrid", build: || Box::new(MultiGrid::hgrid()) },
    Registration { name: "brute-force", build: || Box::new(BruteForce) },
];

/// Builds the strategy named `name` (as given on the command line or in a scene).
pub fn by_name(name: &str) -> Option<Box<dyn NeighborSearch>> {
    REGISTRY.iter().find(|r| r.name == name).map(|r| (r.build)())
}

/// Every name [`by_name`] accepts, in registry order.
pub fn names() -> impl Iterator<Item = &'static str> {
    REGISTRY.iter().map(|r| r.name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each registered strategy answers to its registry name (the summary and `bench` print
    /// `name()`), and the names are unique.
    #[test]
    fn every_registered_strategy_has_its_registry_name() {
        let mut seen = std::collections::BTreeSet::new();
        for r in REGISTRY {
            assert_eq!(by_name(r.name).expect("registered").name(), r.name);
            assert!(seen.insert(r.name), "`{}` registered twice", r.name);
        }
        assert!(by_name("dynamic").is_none() && by_name("nope").is_none());
    }
}
