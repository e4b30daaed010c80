//! The generalized litmus test checked against a scene: list entries of the paper's cutoff
//! rules predicted from the size distribution (papers/dynamic-mgns/derivation.md), for
//! comparison with the entries a single and a multi-grid build really store.
//!
//! The seed's Appendix A takes the domain as homogeneous. In a layered or segregated scene
//! the local densities matter: the per-box prediction counts, for a particle in box b, the
//! neighbors of each class in every box b' that its cutoff sphere reaches, weighted by the
//! mean share of the sphere that lies in b' (a box-convolved density).

use super::sample::sample_boxes;
use crate::domain::Domain;
use crate::neighbor::BoxLayout;
use crate::particles::Particles;
use polydem_strategies::litmus::{pairs_within, paper_pairs_multi};
use polydem_strategies::strategy::PerSpecies;
use polydem_strategies::{Binning, BinningStrategy, CostModel, PsdSample};
use serde::Serialize;
use std::f64::consts::PI;

/// Boxes along the longest axis of the domain for the per-box prediction: fine enough to
/// follow layers a sixth of the domain thick, coarse enough to hold many particles each.
pub const PREDICTION_BOXES: f64 = 6.0;

/// Predicted list entries under the paper's cutoff rules (one type per species).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LitmusPrediction {
    pub boxes: usize,
    /// Every pair within 3 R_max, from box-convolved densities.
    pub single_grid: f64,
    /// Class pairs within 1.5 (R_l + R_m), from box-convolved densities.
    pub multi_grid: f64,
    /// The same for the domain taken as homogeneous (the seed's assumption).
    pub single_grid_homogeneous: f64,
    pub multi_grid_homogeneous: f64,
}

pub fn predict(p: &Particles, domain: &Domain, skin: f64) -> LitmusPrediction {
    let layout = BoxLayout::new(domain, domain.length().max_element() / PREDICTION_BOXES, 0.0);
    let range = (p.min_radius(), p.max_radius());
    let s = sample_boxes(p, &layout, range, 32, skin);
    let binning = PerSpecies.choose(&s.global, &CostModel::default());
    let radii: Vec<f64> = s.global.classes(&binning).iter().map(|c| c.radius).collect();
    // per box, the count of each class
    let counts: Vec<Vec<f64>> = s.samples.iter().map(|b| class_counts(b, &binning, radii.len())).collect();
    let total: Vec<f64> = counts.iter().map(|c| c.iter().sum()).collect();
    let cut = 3.0 * range.1;
    let mut single_grid = 0.5 * convolved(&layout, domain, &total, &total, cut);
    let mut multi_grid = 0.0;
    for l in 0..radii.len() {
        let nl: Vec<f64> = counts.iter().map(|c| c[l]).collect();
        for m in l..radii.len() {
            let nm: Vec<f64> = counts.iter().map(|c| c[m]).collect();
            let share = if l == m { 0.5 } else { 1.0 };
            multi_grid += share * convolved(&layout, domain, &nl, &nm, 1.5 * (radii[l] + radii[m]));
        }
    }
    if s.samples.iter().all(|b| b.count() == 0.0) {
        (single_grid, multi_grid) = (0.0, 0.0);
    }
    LitmusPrediction {
        boxes: layout.n_boxes(),
        single_grid,
        multi_grid,
        single_grid_homogeneous: pairs_within(&s.global, cut),
        multi_grid_homogeneous: paper_pairs_multi(&s.global, &binning),
    }
}

/// Counts per class of a box's histogram (a bin goes to the class of its largest radius, as
/// the strategies assign it).
fn class_counts(b: &PsdSample, binning: &Binning, classes: usize) -> Vec<f64> {
    let mut c = vec![0.0; classes];
    for bin in b.bins.iter().filter(|x| x.count > 0.0) {
        c[binning.type_of(bin.max_radius).min(classes - 1)] += bin.count;
    }
    c
}

/// Σ_b a_b Σ_b' (c_b' / V_b') w(b' − b) V(d): ordered (a, c) pairs closer than d, with w the
/// mean share of a sphere of radius d, centred anywhere in box b, that lies in box b'. The
/// sphere is taken as the cube of its volume, so the share factorizes over the axes.
fn convolved(layout: &BoxLayout, domain: &Domain, a: &[f64], c: &[f64], d: f64) -> f64 {
    let sphere = 4.0 / 3.0 * PI * d.powi(3);
    let half = 0.5 * sphere.cbrt();
    let kernels: Vec<Vec<(i64, f64)>> = (0..3).map(|ax| axis_kernel(layout.size[ax], half)).collect();
    let dims = layout.dims.map(|n| n as i64);
    let v = layout.box_volume();
    let mut sum = 0.0;
    for b in 0..a.len() {
        if a[b] == 0.0 {
            continue;
        }
        let bc = [b as i64 % dims[0], (b as i64 / dims[0]) % dims[1], b as i64 / (dims[0] * dims[1])];
        let mut seen = 0.0;
        for &(kz, wz) in &kernels[2] {
            for &(ky, wy) in &kernels[1] {
                for &(kx, wx) in &kernels[0] {
                    let at = |ax: usize, k: i64| {
                        let x = bc[ax] + k;
                        if (0..dims[ax]).contains(&x) {
                            Some(x)
                        } else if domain.periodic[ax] {
                            Some(x.rem_euclid(dims[ax]))
                        } else {
                            None
                        }
                    };
                    if let (Some(x), Some(y), Some(z)) = (at(0, kx), at(1, ky), at(2, kz)) {
                        seen += wx * wy * wz * c[((z * dims[1] + y) * dims[0] + x) as usize];
                    }
                }
            }
        }
        sum += a[b] * seen / v * sphere;
    }
    sum
}

/// Along one axis of box edge h: for each box offset k, the mean share of the interval
/// [x − s, x + s] that lies in box k, for x uniform in box 0 (midpoint rule, 64 points).
fn axis_kernel(h: f64, s: f64) -> Vec<(i64, f64)> {
    let reach = (s / h).ceil() as i64 + 1;
    let samples = 64;
    (-reach..=reach)
        .map(|k| {
            let (lo, hi) = (k as f64 * h, (k + 1) as f64 * h);
            let share: f64 = (0..samples)
                .map(|q| {
                    let x = (q as f64 + 0.5) / samples as f64 * h;
                    ((x + s).min(hi) - (x - s).max(lo)).max(0.0) / (2.0 * s)
                })
                .sum::<f64>()
                / samples as f64;
            (k, share)
        })
        .filter(|&(_, w)| w > 0.0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_kernel_shares_sum_to_one() {
        for (h, s) in [(1.0, 0.2), (1.0, 1.7), (0.3, 2.0)] {
            let total: f64 = axis_kernel(h, s).iter().map(|k| k.1).sum();
            assert!((total - 1.0).abs() < 1e-12, "h {h} s {s}: {total}");
        }
    }
}
