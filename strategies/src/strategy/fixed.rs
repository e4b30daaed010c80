//! User-given edges, kept where they split this region's particles.

use super::BinningStrategy;
use crate::settings::{Param, Registration, Unset, Value};
use std::borrow::Cow;
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "fixed",
    what: "the radius edges `edges`, kept where they split the region's particles",
    params: &[Param {
        name: "edges",
        what: "radius edges (m) between the types",
        unset: Unset::Required { example: Value::List(Cow::Borrowed(&[2e-4])) },
        valid: |v| {
            matches!(v, Value::List(e) if e.iter().all(|x| x.is_finite() && *x > 0.0) && e.windows(2).all(|w| w[0] < w[1]))
        },
        must: "must be a list of positive radii (m) in strictly ascending order",
    }],
    reads_cost: false,
    build: |s| Box::new(Fixed { edges: s.list("edges").to_vec() }),
};

pub struct Fixed {
    pub edges: Vec<f64>,
}

impl BinningStrategy for Fixed {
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

    #[test]
    fn an_edge_that_splits_no_particles_goes() {
        // inside the histogram's range, below every radius
        let b = Fixed { edges: vec![R_LARGE / 3.0] }.choose(&fixtures::monodisperse(), &CostModel::default());
        assert_eq!(b.types(), 1);
    }
}
