//! User-given edges, kept where they split this region's particles.

use super::BinningStrategy;
use crate::{Binning, CostModel, PsdSample};

pub struct Fixed {
    pub edges: Vec<f64>,
}

impl BinningStrategy for Fixed {
    fn name(&self) -> &'static str {
        "fixed"
    }

    fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
        sample.binning(self.edges.iter().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{self, R_LARGE};

    #[test]
    fn keeps_edges_inside_the_range_only() {
        let s = fixtures::bidisperse(4.0);
        let fixed = Fixed { edges: vec![2.0 * R_LARGE, R_LARGE / 2.0, R_LARGE / 8.0, R_LARGE / 2.0] };
        let b = fixed.choose(&s, &CostModel::default());
        // only R_LARGE / 2 splits the sample; it moves to the floor of the large species' bin
        assert_eq!(b.edges.len(), 1);
        assert_eq!([b.type_of(R_LARGE / 4.0), b.type_of(R_LARGE)], [0, 1]);
    }
}
