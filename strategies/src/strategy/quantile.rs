//! Equal particle counts per type: edges at the radius quantiles k / types. (The README's worked
//! example of adding a strategy.)

use super::BinningStrategy;
use crate::settings::Registration;
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "quantile",
    what: "max_types types of equal particle counts",
    params: &[],
    reads_cost: false,
    build: |s| Box::new(Quantile { types: s.max_types() }),
};

pub struct Quantile {
    pub types: usize,
}

impl BinningStrategy for Quantile {
    fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
        let (total, types) = (sample.count(), self.types.max(1) as f64);
        let mut edges = Vec::new();
        let mut below = 0.0;
        for bin in sample.bins.iter().filter(|b| b.count > 0.0) {
            // the first bin at or past the next quantile opens a type
            if below >= total * (edges.len() + 1) as f64 / types {
                edges.push(bin.lo);
            }
            below += bin.count;
        }
        sample.binning(edges)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    #[test]
    fn quarters_hold_about_a_quarter_each() {
        let s = fixtures::lognormal(1);
        let classes = s.classes(&Quantile { types: 4 }.choose(&s, &CostModel::default()));
        assert_eq!(classes.len(), 4);
        for c in classes {
            // one 32-bin histogram bin holds up to ~8% of this sample
            assert!((c.count / s.count() - 0.25).abs() < 0.1, "{c:?}");
        }
    }
}
