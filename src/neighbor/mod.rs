//! Neighbor search: strategies that find every pair closer than its cutoff and write them
//! to a CSR [`NeighborList`]. A strategy only finds pairs; it never decides physics.
//!
//! Split as in LAMMPS: binning (counting sort of particles into cells, [`bins`]), a stencil
//! of cells to visit, and the pair build that filters candidates by the pair cutoff.

mod adaptive;
mod bins;
mod boxes;
mod brute_force;
mod list;
mod multi_grid;
mod rebuild;
mod single_grid;
mod verify;

pub use adaptive::{BoxCounts, BoxedMultiGrid};
pub use bins::{cell_order, CellGrid, DenseBins, StencilRuns};
pub use boxes::{BoxLayout, HaloImage};
pub use brute_force::BruteForce;
pub use list::{NeighborList, MAX_PARTICLES};
pub use multi_grid::{MultiGrid, TypeMap};
pub use rebuild::{RebuildPolicy, RebuildTracker};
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
    /// The controller, for a search whose binning one chooses.
    fn controlled(&self) -> Option<&crate::controller::Controlled> {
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

/// Builds the strategy named `name` (as given on the command line or in a scene).
pub fn by_name(name: &str) -> Option<Box<dyn NeighborSearch>> {
    match name {
        "single-grid" => Some(Box::new(SingleGrid::new(CutoffRule::SizeAware))),
        "single-grid-paper" => Some(Box::new(SingleGrid::new(CutoffRule::Paper))),
        "multi-grid" => Some(Box::new(MultiGrid::new(CutoffRule::SizeAware, TypeMap::PerSpecies))),
        "multi-grid-paper" => Some(Box::new(MultiGrid::new(CutoffRule::Paper, TypeMap::PerSpecies))),
        "brute-force" => Some(Box::new(BruteForce)),
        _ => None,
    }
}

/// Every strategy name `by_name` accepts.
pub const NAMES: &[&str] = &["single-grid", "single-grid-paper", "multi-grid", "multi-grid-paper", "brute-force"];
