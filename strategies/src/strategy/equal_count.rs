//! Ogarko & Luding's criterion: every grid holds about as many particles per cell, so that no
//! grid's stencil walks dominate. As many types as `geometric` would make.

use super::{geometric, BinningStrategy};
use crate::settings::Registration;
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "equal-count",
    what: "as many types as `geometric`, particles per cell as equal as can be (Ogarko & Luding)",
    params: &[geometric::RATIO],
    reads_cost: false,
    build: |s| Box::new(EqualCount { ratio: s.number(geometric::RATIO.name), max_types: s.max_types() }),
};

pub struct EqualCount {
    pub ratio: f64,
    pub max_types: usize,
}

impl BinningStrategy for EqualCount {
    fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
        let types = sample.binning(geometric::levels(sample, self.ratio, self.max_types)).types();
        sample.binning(partition(sample, types))
    }
}

/// Edges (among the candidates) cutting the occupied bins into at most `types` classes with the
/// smallest largest per-cell count N_l h_l³ / V: bisection on that bound, each class filled from
/// its largest radius down while it stays within the bound (fewest classes for a bound, since a
/// class's count only drops when it loses bins).
pub(crate) fn partition(sample: &PsdSample, types: usize) -> Vec<f64> {
    let bins: Vec<_> = sample.occupied().collect();
    let Some(top) = bins.last() else { return Vec::new() };
    // per cell, up to the common factor 1 / V
    let per_cell = |count: f64, radius: f64| count * (2.0 * radius + sample.skin).powi(3);
    let fill = |bound: f64| {
        let mut edges = Vec::new();
        let (mut count, mut radius) = (0.0, 0.0);
        for (i, bin) in bins.iter().enumerate().rev() {
            if count > 0.0 && per_cell(count + bin.count, radius) > bound {
                edges.push(bins[i + 1].lo);
                count = 0.0;
            }
            if count == 0.0 {
                radius = bin.max_radius;
            }
            count += bin.count;
        }
        edges.reverse();
        edges
    };
    // every class holds at least one bin; one class always fits
    let mut lo = bins.iter().map(|b| per_cell(b.count, b.max_radius)).fold(0.0, f64::max);
    let mut hi = per_cell(sample.count(), top.max_radius);
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if fill(mid).len() < types {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    fill(hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    /// The largest per-cell count of a binning's grids.
    fn worst(sample: &PsdSample, b: &Binning) -> f64 {
        let per_cell = |c: &crate::SizeClass| c.count * (2.0 * c.radius + sample.skin).powi(3) / sample.volume;
        sample.classes(b).iter().map(per_cell).fold(0.0, f64::max)
    }

    #[test]
    fn evens_out_per_cell_counts_better_than_geometric() {
        let s = fixtures::lognormal(1);
        let cost = CostModel::default();
        let geometric = geometric::Geometric { ratio: 2.0, max_types: 4 }.choose(&s, &cost);
        let equal = EqualCount { ratio: 2.0, max_types: 4 }.choose(&s, &cost);
        assert_eq!(equal.types(), geometric.types());
        assert_eq!(equal.types(), 4);
        assert!(worst(&s, &equal) < worst(&s, &geometric), "{equal:?} vs {geometric:?}");
        assert!(equal.edges.iter().all(|e| s.candidate_edges().contains(e)));
    }

    #[test]
    fn one_type_needs_no_edges() {
        assert!(partition(&fixtures::lognormal(1), 1).is_empty());
        assert!(partition(&PsdSample::default(), 3).is_empty());
    }
}
