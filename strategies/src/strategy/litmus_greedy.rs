//! The seed's litmus test (Eq. 3) applied greedily: split where the paper-cutoff neighbor count
//! drops most, while each split cuts it by more than the threshold.

use super::BinningStrategy;
use crate::litmus::paper_pairs_multi;
use crate::settings::{Param, Registration, Unset, Value};
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "litmus",
    what: "greedy splits while one cuts the paper-rule pair count by more than litmus_threshold (Eq. 3)",
    params: &[Param {
        name: "litmus_threshold",
        what: "factor N_MG(before) / N_MG(after) a split must exceed (the seed's CPU value 4)",
        unset: Unset::Default(Value::Number(4.0)),
        valid: |v| matches!(v, Value::Number(t) if t.is_finite() && *t >= 1.0),
        must: "must be at least 1",
    }],
    reads_cost: false,
    build: |s| Box::new(Litmus { threshold: s.number("litmus_threshold"), max_types: s.max_types() }),
};

pub struct Litmus {
    pub threshold: f64,
    pub max_types: usize,
}

impl BinningStrategy for Litmus {
    fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
        let candidates = sample.candidate_edges();
        let mut b = Binning::single();
        while b.types() < self.max_types {
            let now = paper_pairs_multi(sample, &b);
            // for the first split, now / after is generalized_ratio: the seed's Eq. (3)
            let best = candidates
                .iter()
                .filter(|e| !b.edges.contains(e))
                .map(|&e| {
                    let split = sample.binning(b.edges.iter().copied().chain([e]));
                    (now / paper_pairs_multi(sample, &split), split)
                })
                .reduce(|x, y| if y.0 > x.0 { y } else { x });
            match best {
                Some((ratio, split)) if ratio > self.threshold => b = split,
                _ => break,
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{self, R_LARGE};
    use crate::litmus::generalized_ratio;

    #[test]
    fn splits_lambda_four_not_lambda_one_point_three() {
        let litmus = Litmus { threshold: 4.0, max_types: 4 };
        let cost = CostModel::default();
        let four = fixtures::bidisperse(4.0);
        let b = litmus.choose(&four, &cost);
        // the edge opens the large species' bin: one class per species
        let classes = four.classes(&b);
        assert_eq!(classes.iter().map(|c| c.radius).collect::<Vec<_>>(), [R_LARGE / 4.0, R_LARGE]);
        assert!(generalized_ratio(&four, &b) > 4.0);
        assert_eq!(litmus.choose(&fixtures::bidisperse(1.3), &cost).types(), 1);
    }

    #[test]
    fn every_split_pays_something_so_threshold_one_fills_max_types() {
        let b = Litmus { threshold: 1.0, max_types: 4 }.choose(&fixtures::lognormal(1), &CostModel::default());
        assert_eq!(b.types(), 4);
    }
}
