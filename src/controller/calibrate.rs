//! Calibrating the cost model on the running machine: the binnings the start-up
//! micro-benchmark times, and the translation of measured counts into the model's inputs.

use crate::neighbor::BoxCounts;
use polydem_strategies::strategy::{Geometric, PerSpecies};
use polydem_strategies::{BinningStrategy, CostModel, Counts, PsdSample};

/// Binnings that vary the model's inputs without ever being slow: size levels of ratio 2
/// and √2 and one type per species. Coarser levels are no trial: a single grid over a
/// distribution of size ratio 3.5 already costs three normal builds (and a hundred at 8).
pub fn trial_binnings(global: &PsdSample) -> Vec<Vec<f64>> {
    let model = CostModel::default();
    let mut trials: Vec<Vec<f64>> = Vec::new();
    for edges in [
        Geometric { ratio: 2.0, max_types: 8 }.choose(global, &model).edges,
        Geometric { ratio: std::f64::consts::SQRT_2, max_types: 8 }.choose(global, &model).edges,
        PerSpecies.choose(global, &model).edges,
    ] {
        if !trials.contains(&edges) {
            trials.push(edges);
        }
    }
    trials
}

/// A box's measured counts as the cost model's inputs.
pub fn counts(c: &BoxCounts) -> Counts {
    Counts {
        candidate_tests: c.candidate_tests as f64,
        list_entries: c.pairs as f64,
        particles_binned: c.particles_binned as f64,
        stencil_visits: c.stencil_visits as f64,
        grid_cells: c.grid_cells as f64,
        grids: c.grids as f64,
    }
}

/// The model's coefficients in the order of [`Counts`]' fields (for reports).
pub fn coefficients(m: &CostModel) -> [f64; 6] {
    [m.per_test, m.per_entry, m.per_particle, m.per_stencil, m.per_cell, m.per_grid]
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_strategies::Binning;

    #[test]
    fn a_monodisperse_scene_has_one_trial() {
        let s = PsdSample::from_radii([1.0; 10], 1.0, 1.0, 32, 100.0, 0.1, vec![(1.0, 1.0)]);
        assert_eq!(trial_binnings(&s), vec![Binning::single().edges]);
    }
}
