//! Neighbor-count estimates for single-grid and multi-grid search (seed paper, Appendix A,
//! with the mixed term as corrected in papers/dynamic-mgns/derivation.md), under the paper's cutoff rule.
//!
//! Assuming spatial homogeneity, a particle has 27 phi_l lambda_l³ neighbors of class l inside
//! a sphere of radius 3 R_max (lambda_l = R_max / R_l). Multi-grid search shrinks the search
//! sphere of each class pair to 1.5 (R_l + R_m). The bidisperse formulas are the seed's; the
//! sample-based ones generalize them to M classes with arbitrary edges
//! (papers/dynamic-mgns/derivation.md).

use crate::sample::sphere_volume;
use crate::{pair_sum, Binning, PsdSample, SizeClass};

/// Half of the 27 in V_n = 27 V_p: each pair is counted once.
const HALF_27: f64 = 13.5;

/// N_SG ≈ (27/2)(N_1 + N_2)(phi_1 + phi_2 lambda³) for classes (large, small).
pub fn single_grid_pairs(large: SizeClass, small: SizeClass) -> f64 {
    let lambda = large.radius / small.radius;
    HALF_27 * (large.count + small.count) * (large.volume_fraction + small.volume_fraction * lambda.powi(3))
}

/// N_MG ≈ (27/2)(N_1 phi_1 + N_2 phi_2 + 2 N_2 phi_1 ((lambda + 1)/(2 lambda))³).
pub fn multi_grid_pairs(large: SizeClass, small: SizeClass) -> f64 {
    let lambda = large.radius / small.radius;
    let mixed = ((lambda + 1.0) / (2.0 * lambda)).powi(3);
    HALF_27
        * (large.count * large.volume_fraction
            + small.count * small.volume_fraction
            + 2.0 * small.count * large.volume_fraction * mixed)
}

/// The seed's litmus ratio N_SG / N_MG (Eq. 3); the seed finds MG pays on CPUs above 4.
pub fn bidisperse_ratio(large: SizeClass, small: SizeClass) -> f64 {
    single_grid_pairs(large, small) / multi_grid_pairs(large, small)
}

/// N_SG: every pair within 3 R_max, found on one grid. One class of radius R_max is the
/// multi-grid estimate with no edges.
pub fn paper_pairs_single(sample: &PsdSample) -> f64 {
    paper_pairs_multi(sample, &Binning::single())
}

/// N_MG: pairs of classes l, m within 1.5 (R_l + R_m), R the class's largest radius; a particle
/// sees N_l / V (4/3) pi D_lm³ class-l neighbors.
pub fn paper_pairs_multi(sample: &PsdSample, b: &Binning) -> f64 {
    let classes: Vec<(f64, f64)> = sample.classes(b).iter().map(|c| (c.count, c.radius)).collect();
    pair_sum(&classes, sample.volume, |rl, rm| sphere_volume(1.5 * (rl + rm)))
}

/// Pairs closer than one `cutoff` for every pair (a single grid whose R_max is the scene's,
/// in a region that may hold only smaller particles).
pub fn pairs_within(sample: &PsdSample, cutoff: f64) -> f64 {
    pair_sum(&[(sample.count(), cutoff)], sample.volume, |c, _| sphere_volume(c))
}

/// N_SG / N_MG for any binning: Eq. (3) generalized (1 for an empty sample).
pub fn generalized_ratio(sample: &PsdSample, b: &Binning) -> f64 {
    let multi = paper_pairs_multi(sample, b);
    if multi > 0.0 {
        paper_pairs_single(sample) / multi
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    #[test]
    fn generalized_formulas_reduce_to_the_bidisperse_ones() {
        for lambda in [1.3, 2.0, 4.0, 8.0] {
            let s = fixtures::bidisperse(lambda);
            let b = Binning { edges: vec![fixtures::R_LARGE] };
            let [small, large] = s.classes(&b)[..] else { panic!("two classes") };
            // equal up to the rounding of the classes' summed particle volumes
            let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-9;
            assert!(close(paper_pairs_single(&s), single_grid_pairs(large, small)), "lambda {lambda}");
            assert!(close(paper_pairs_multi(&s, &b), multi_grid_pairs(large, small)), "lambda {lambda}");
            assert!(close(generalized_ratio(&s, &b), bidisperse_ratio(large, small)), "lambda {lambda}");
        }
    }

    #[test]
    fn pairs_within_three_r_max_are_the_single_grid_estimate() {
        let s = fixtures::bidisperse(4.0);
        let r_max = s.max_radius().expect("particles");
        assert!((pairs_within(&s, 3.0 * r_max) / paper_pairs_single(&s) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn more_classes_never_add_paper_pairs() {
        // each split shrinks some cutoffs and none grows
        let s = fixtures::lognormal(1);
        let mut edges = Vec::new();
        let mut last = paper_pairs_single(&s);
        for e in [fixtures::R_LARGE / 2.0, fixtures::R_LARGE / 4.0, fixtures::R_LARGE / 7.0] {
            edges.push(e);
            let b = s.binning(edges.iter().copied());
            let now = paper_pairs_multi(&s, &b);
            assert!(now < last, "{edges:?}");
            last = now;
        }
        assert_eq!(generalized_ratio(&crate::PsdSample::default(), &Binning::single()), 1.0);
    }

    fn class(radius: f64, count: f64, phi: f64) -> SizeClass {
        SizeClass { radius, count, volume_fraction: phi }
    }

    #[test]
    fn equal_sizes_give_ratio_one() {
        // same radius: counts proportional to volume fractions in one box
        let r = bidisperse_ratio(class(1.0, 200.0, 0.2), class(1.0, 100.0, 0.1));
        assert!((r - 1.0).abs() < 1e-12, "{r}");
    }

    #[test]
    fn seed_chute_estimate_is_about_five() {
        // seed §6: phi_1 ≈ phi_2 ≈ 0.5, N_1 = 237, N_2 = 15791, lambda = 2 → "≈ 5"
        let r = bidisperse_ratio(class(2.0, 237.0, 0.5), class(1.0, 15791.0, 0.5));
        assert!((4.0..6.0).contains(&r), "{r}");
    }

    #[test]
    fn ratio_grows_with_size_ratio() {
        let at = |lambda: f64| bidisperse_ratio(class(lambda, 1000.0, 0.2), class(1.0, 1000.0 * lambda.powi(3), 0.2));
        assert!(at(2.0) < at(4.0) && at(4.0) < at(8.0));
    }
}
