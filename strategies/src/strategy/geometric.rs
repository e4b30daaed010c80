//! Levels growing by a constant size ratio from the smallest radius (MercuryDPM's exponential
//! hierarchy): cell sizes then grow by the same ratio from grid to grid.

use super::BinningStrategy;
use crate::settings::{Param, Registration, Unset, Value};
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "geometric",
    what: "levels r_min ratio^k below r_max (MercuryDPM-like), at most max_types types",
    params: &[RATIO],
    reads_cost: false,
    build: |s| Box::new(Geometric { ratio: s.number(RATIO.name), max_types: s.max_types() }),
};

/// The size ratio between levels, also of the strategies that size their type count by
/// `geometric`'s.
pub(super) const RATIO: Param = Param {
    name: "ratio",
    what: "size ratio between levels",
    unset: Unset::Default(Value::Number(2.0)),
    valid: |v| matches!(v, Value::Number(r) if r.is_finite() && *r > 1.0),
    must: "must be a size ratio above 1",
};

pub struct Geometric {
    pub ratio: f64,
    pub max_types: usize,
}

impl BinningStrategy for Geometric {
    fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
        sample.binning(levels(sample, self.ratio, self.max_types))
    }
}

/// r_min ratio^k for k >= 1 below r_max, for at most `max_types` types; before
/// [`PsdSample::binning`], so that `optimal` can start from exactly `max_types - 1` edges.
pub(crate) fn levels(sample: &PsdSample, ratio: f64, max_types: usize) -> Vec<f64> {
    let (Some(lo), Some(hi)) = (sample.min_radius(), sample.max_radius()) else { return Vec::new() };
    let mut edges = Vec::new();
    if lo > 0.0 && ratio > 1.0 && ratio.is_finite() {
        let mut e = lo * ratio;
        while e < hi && edges.len() + 1 < max_types {
            edges.push(e);
            e *= ratio;
        }
    }
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_to_ten_by_two() {
        let radii = [1.0, 1.5, 3.0, 5.0, 9.0, 10.0];
        let s = PsdSample::from_radii(radii, 1.0, 10.0, 32, 1.0, 0.1, vec![]);
        let geometric = |max_types| Geometric { ratio: 2.0, max_types }.choose(&s, &CostModel::default());
        // levels [1, 2), [2, 4), [4, 8), [8, 10]: the edges sit on the histogram's bin floors
        // (where every radius of a bin lands on the side the model gives the whole bin)
        let types = |b: Binning| radii.map(|r| b.type_of(r));
        assert_eq!(types(geometric(4)), [0, 0, 1, 2, 3, 3]);
        assert_eq!(types(geometric(2)), [0, 0, 1, 1, 1, 1]);
        assert_eq!(types(geometric(9)), [0, 0, 1, 2, 3, 3]);
        for e in geometric(4).edges {
            assert!(s.bins.iter().any(|b| b.lo == e), "{e} is no bin floor");
        }
    }
}
