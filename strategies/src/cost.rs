//! The work of one neighbor build under a binning (generalized Appendix A, size-aware search) and
//! the engine-calibrated linear model that turns it into seconds.

use crate::{pair_sum, Binning, PsdSample};
use nalgebra::{DMatrix, DVector};

/// Counts of one neighbor build under a binning, estimated for a homogeneous region.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counts {
    /// Distance tests: own grid with a half stencil, every larger type's grid with 27 cells.
    pub candidate_tests: f64,
    /// Pairs within r_i + r_j + skin.
    pub list_entries: f64,
    pub particles_binned: f64,
    /// Of those, the halo particles a box of per-box grids bins beside its own (0 on global
    /// grids): each costs its copy into the box beyond its binning.
    pub halo_binned: f64,
    /// (particle, grid) stencil walks: a particle visits its own grid and every larger one.
    pub stencil_visits: f64,
    pub grid_cells: f64,
    pub grids: f64,
}

impl Counts {
    pub fn estimate(sample: &PsdSample, b: &Binning) -> Counts {
        Counts { list_entries: sample.list_entries(), ..Counts::grid_work(sample, b) }
    }

    /// Everything but the list entries, which do not depend on the binning: what a search over
    /// binnings recomputes.
    pub(crate) fn grid_work(sample: &PsdSample, b: &Binning) -> Counts {
        let classes = sample.classes(b);
        let cells: Vec<(f64, f64)> =
            classes.iter().map(|c| (c.count, (2.0 * c.radius + sample.skin).powi(3))).collect();
        // classes ascend, so the second of a pair is the larger type, whose grid is searched: its
        // 27 cells for a smaller type, half of them (13.5) for its own
        let candidate_tests = pair_sum(&cells, sample.volume, |_, larger| 27.0 * larger);
        let grids = cells.len();
        Counts {
            candidate_tests,
            list_entries: 0.0,
            particles_binned: cells.iter().map(|c| c.0).sum(),
            halo_binned: 0.0,
            stencil_visits: cells.iter().enumerate().map(|(m, c)| c.0 * (grids - m) as f64).sum(),
            grid_cells: cells.iter().map(|c| sample.volume / c.1).sum(),
            grids: grids as f64,
        }
    }

    fn columns(&self) -> [f64; COLUMNS] {
        [
            self.candidate_tests,
            self.list_entries,
            self.particles_binned,
            self.halo_binned,
            self.stencil_visits,
            self.grid_cells,
            self.grids,
        ]
    }
}

/// Predicted seconds of one neighbor build: a linear model in the counts, calibrated by the engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostModel {
    pub per_test: f64,
    pub per_entry: f64,
    pub per_particle: f64,
    pub per_halo: f64,
    pub per_stencil: f64,
    pub per_cell: f64,
    pub per_grid: f64,
}

impl Default for CostModel {
    /// Nanosecond-scale guesses for a modern CPU core, until the engine has measured.
    fn default() -> Self {
        CostModel {
            per_test: 2e-9,
            per_entry: 3e-9,
            per_particle: 3e-8,
            per_halo: 1e-8,
            per_stencil: 2e-8,
            per_cell: 1e-9,
            per_grid: 1e-6,
        }
    }
}

/// The counts a build is predicted from (the fields of [`Counts`]).
pub const COLUMNS: usize = 7;

/// Weight of the prior's row per coefficient against one observation's relative residual.
pub const PRIOR_WEIGHT: f64 = 0.1;
/// Smallest Cholesky pivot of the unit-column Gram matrix for the data to determine the model.
const DETERMINED: f64 = 1e-10;

impl CostModel {
    pub fn predict(&self, c: &Counts) -> f64 {
        self.coefficients().iter().zip(c.columns()).map(|(k, x)| k * x).sum()
    }

    /// Non-negative least squares fit to (counts, measured seconds), in relative residuals so that
    /// large and small boxes weigh alike, regularized toward `prior`: one extra row per
    /// coefficient asks it to stay at the prior with weight [`PRIOR_WEIGHT`]. Many varied
    /// observations outweigh the prior; a few similar ones (every trial binning of a bidisperse
    /// scene looks alike) move only what they determine, instead of handing all the time to one
    /// count. None without a usable observation.
    pub fn fit(observations: &[(Counts, f64)], prior: &CostModel) -> Option<CostModel> {
        let rows: Vec<([f64; COLUMNS], f64)> = observations
            .iter()
            .map(|(c, t)| (c.columns(), *t))
            .filter(|(x, t)| *t > 0.0 && t.is_finite() && x.iter().all(|v| v.is_finite() && *v >= 0.0))
            .collect();
        if rows.is_empty() {
            return None;
        }
        let mut coefficients = prior.coefficients();
        // columns the data never touches and the prior sets to zero stay out of the solve
        let free: Vec<usize> =
            (0..COLUMNS).filter(|&j| coefficients[j] > 0.0 || rows.iter().any(|(x, _)| x[j] > 0.0)).collect();
        let anchored: Vec<usize> = (0..free.len()).filter(|&k| coefficients[free[k]] > 0.0).collect();
        // observation rows in relative residuals, then one prior row per anchored coefficient
        let design = DMatrix::from_fn(rows.len() + anchored.len(), free.len(), |i, k| match rows.get(i) {
            Some((x, t)) => x[free[k]] / t,
            None if anchored[i - rows.len()] == k => PRIOR_WEIGHT / coefficients[free[k]],
            None => 0.0,
        });
        let target = DVector::from_fn(design.nrows(), |i, _| if i < rows.len() { 1.0 } else { PRIOR_WEIGHT });
        let solution = nnls(&design, &target)?;
        for (&j, &k) in free.iter().zip(solution.iter()) {
            coefficients[j] = k;
        }
        Some(CostModel::from_coefficients(coefficients))
    }

    /// The coefficients in the order of [`Counts`]' fields.
    pub fn coefficients(&self) -> [f64; COLUMNS] {
        [
            self.per_test,
            self.per_entry,
            self.per_particle,
            self.per_halo,
            self.per_stencil,
            self.per_cell,
            self.per_grid,
        ]
    }

    fn from_coefficients(k: [f64; COLUMNS]) -> CostModel {
        let [per_test, per_entry, per_particle, per_halo, per_stencil, per_cell, per_grid] = k;
        CostModel { per_test, per_entry, per_particle, per_halo, per_stencil, per_cell, per_grid }
    }
}

/// min ||A x - y|| over x >= 0 for a handful of columns, exactly: the optimum is the
/// unconstrained least squares solution on its own support, so the best feasible one over all
/// supports is it. None when the columns are dependent.
fn nnls(a: &DMatrix<f64>, y: &DVector<f64>) -> Option<DVector<f64>> {
    let n = a.ncols();
    // unit columns keep the normal equations well scaled across counts of very different sizes
    let norms = DVector::from_iterator(n, a.column_iter().map(|c| c.norm()));
    if norms.iter().any(|&s| s == 0.0) {
        return None;
    }
    let mut unit = a.clone();
    for (mut c, s) in unit.column_iter_mut().zip(norms.iter()) {
        c /= *s;
    }
    let gram = unit.tr_mul(&unit);
    let rhs = unit.tr_mul(y);
    let all: Vec<usize> = (0..n).collect();
    solve_on(&gram, &rhs, &all)?;
    let residual = |x: &DVector<f64>| (&unit * x - y).norm_squared();
    let zero = DVector::zeros(n);
    let mut best = (zero.clone(), residual(&zero));
    for mask in 1u32..(1 << n) {
        let support: Vec<usize> = (0..n).filter(|&j| mask & (1 << j) != 0).collect();
        let Some(sub) = solve_on(&gram, &rhs, &support) else { continue };
        if sub.iter().any(|&v| v < 0.0) {
            continue;
        }
        let mut x = zero.clone();
        for (&j, &v) in support.iter().zip(sub.iter()) {
            x[j] = v;
        }
        let r = residual(&x);
        if r < best.1 {
            best = (x, r);
        }
    }
    Some(best.0.component_div(&norms))
}

/// Cholesky solve of the normal equations restricted to `support`; None on a pivot at or
/// below [`DETERMINED`] (nalgebra refuses only non-positive ones), where the data leaves
/// the coefficients on the support undetermined.
fn solve_on(gram: &DMatrix<f64>, rhs: &DVector<f64>, support: &[usize]) -> Option<DVector<f64>> {
    let chol = gram.select_rows(support).select_columns(support).cholesky()?;
    // the factor's diagonal holds the square roots of the pivots
    if chol.l_dirty().diagonal().iter().any(|&l| l * l <= DETERMINED) {
        return None;
    }
    Some(chol.solve(&rhs.select_rows(support)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    #[test]
    fn estimate_scales_linearly_with_n_at_fixed_density() {
        let one = fixtures::lognormal(1);
        let two = fixtures::lognormal(2);
        let b = Binning { edges: vec![fixtures::R_LARGE / 5.0, fixtures::R_LARGE / 2.0] };
        let (c1, c2) = (Counts::estimate(&one, &b), Counts::estimate(&two, &b));
        assert_eq!(c1.grids, 3.0);
        assert_eq!(c2.grids, c1.grids, "the grid count does not scale");
        for (x1, x2) in c1.columns().iter().zip(c2.columns()).take(6).filter(|c| *c.0 != 0.0 || c.1 != 0.0) {
            assert!(*x1 > 0.0 && (x2 / x1 - 2.0).abs() < 1e-9, "{x1} {x2}");
        }
    }

    #[test]
    fn estimate_matches_hand_counts_for_two_types() {
        // two radii, one particle each per unit volume: every term written out
        let s = PsdSample::from_radii([1.0, 3.0], 1.0, 3.0, 2, 1.0, 0.5, vec![]);
        let c = Counts::estimate(&s, &Binning { edges: vec![3.0] });
        let (h1, h2) = (2.5f64.powi(3), 6.5f64.powi(3));
        assert!((c.candidate_tests - (13.5 * h1 + 13.5 * h2 + 27.0 * h2)).abs() < 1e-9);
        let v = |d: f64| 4.0 / 3.0 * std::f64::consts::PI * d.powi(3);
        assert!((c.list_entries - (0.5 * v(2.5) + 0.5 * v(6.5) + v(4.5))).abs() < 1e-9);
        assert_eq!((c.particles_binned, c.stencil_visits, c.grids), (2.0, 3.0, 2.0));
        assert!((c.grid_cells - (1.0 / h1 + 1.0 / h2)).abs() < 1e-12);
    }

    fn synthetic(k: usize) -> Counts {
        // deterministic, independent spreads of every column (a factor 0.2 to 5, from a hash)
        let f = |a: f64, b: f64| {
            let h = ((k as f64 * a + b) * 12.9898).sin() * 43758.5453;
            0.2 * 25f64.powf(h - h.floor())
        };
        Counts {
            candidate_tests: 1e7 * f(0.7, 0.1),
            list_entries: 2e6 * f(1.3, 0.5),
            particles_binned: 1e5 * f(2.1, 0.9),
            halo_binned: 3e4 * f(1.9, 0.3),
            stencil_visits: 2e5 * f(0.4, 1.7),
            grid_cells: 5e5 * f(3.3, 0.2),
            grids: 1.0 + (k % 4) as f64,
        }
    }

    #[test]
    fn fit_recovers_known_coefficients_from_many_varied_observations() {
        let truth = CostModel {
            per_test: 1.5e-9,
            per_entry: 4e-9,
            per_particle: 2.5e-8,
            per_halo: 1.5e-8,
            per_stencil: 1e-8,
            per_cell: 3e-9,
            per_grid: 2e-6,
        };
        let obs: Vec<(Counts, f64)> = (0..400).map(|k| (synthetic(k), truth.predict(&synthetic(k)))).collect();
        let fit = CostModel::fit(&obs, &CostModel::default()).expect("observations");
        // the counts that carry the time are recovered; per_cell and per_grid carry under 1%
        // of it here, so the prior's pull (worth a few observations) keeps them near it
        for (a, b) in fit.coefficients().iter().zip(truth.coefficients()).take(5) {
            assert!((a / b - 1.0).abs() < 0.05, "{fit:?}");
        }
        for (c, t) in &obs {
            assert!((fit.predict(c) / t - 1.0).abs() < 0.02);
        }
    }

    #[test]
    fn fit_never_goes_negative() {
        let prior = CostModel::default();
        let truth = CostModel { per_cell: 0.0, ..prior };
        let obs: Vec<(Counts, f64)> = (0..400)
            .map(|k| {
                let c = synthetic(k);
                // a negative cell cost in the data: NNLS clips it to zero
                (c, truth.predict(&c) - 1e-10 * c.grid_cells)
            })
            .collect();
        let fit = CostModel::fit(&obs, &prior).expect("observations");
        assert!(fit.per_cell >= 0.0 && fit.per_cell < prior.per_cell, "{fit:?}");
        assert!((fit.per_test / truth.per_test - 1.0).abs() < 0.05, "{fit:?}");
    }

    #[test]
    fn few_similar_observations_move_only_what_they_determine() {
        let prior = CostModel::default();
        // three near-identical builds that took twice what the prior predicts: the fit must
        // scale its prediction up, not hand all the time to one count and zero the others
        let obs: Vec<(Counts, f64)> = (0..3)
            .map(|k| {
                let c = Counts { grid_cells: 5e5 * (1.0 + 0.01 * k as f64), ..synthetic(0) };
                (c, 2.0 * prior.predict(&c))
            })
            .collect();
        let fit = CostModel::fit(&obs, &prior).expect("observations");
        for (c, t) in &obs {
            let r = fit.predict(c) / t;
            assert!((0.7..1.1).contains(&r), "predicts {r} of the measured time: {fit:?}");
        }
        for (a, b) in fit.coefficients().iter().zip(prior.coefficients()) {
            assert!(*a > 0.3 * b && *a < 5.0 * b, "a coefficient ran off: {fit:?}");
        }
        assert_eq!(CostModel::fit(&[], &prior), None);
    }
}
