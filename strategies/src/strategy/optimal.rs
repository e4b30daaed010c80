//! The binning the cost model rates cheapest: for each type count up to `max_types`, Nelder-Mead
//! over the log-positions of the edges, started from the structured strategies, keeping the best
//! binning seen (the starts included, so it never rates worse than they do: `single`, `geometric`,
//! `equal-count`, and `per-species` where that has at most `max_types` types). Deterministic.

use super::{equal_count, geometric, BinningStrategy, EqualCount, Geometric, PerSpecies};
use crate::settings::Registration;
use crate::{Binning, CostModel, Counts, PsdSample};
use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::DVector;

pub(super) const REGISTRATION: Registration = Registration {
    name: "optimal",
    what: "the binning of least predicted cost (Nelder-Mead over the edges)",
    params: &[geometric::RATIO],
    reads_cost: true,
    build: |s| Box::new(Optimal { ratio: s.number(geometric::RATIO.name), max_types: s.max_types() }),
};

pub struct Optimal {
    /// For the `geometric` and `equal-count` binnings it must not lose to.
    pub ratio: f64,
    pub max_types: usize,
}

/// Iterations per Nelder-Mead run: the objective is piecewise constant on the histogram's bins,
/// so longer runs only walk plateaus.
const ITERATIONS: u64 = 60;
/// Spread of the simplex's costs (relative to the single grid's) at which a run stops.
const SPREAD: f64 = 1e-6;

impl BinningStrategy for Optimal {
    fn choose(&self, sample: &PsdSample, cost: &CostModel) -> Binning {
        let candidates = sample.candidate_edges();
        let (Some(lo), Some(hi)) = (sample.min_radius(), sample.max_radius()) else { return Binning::single() };
        if candidates.is_empty() || lo <= 0.0 {
            return Binning::single();
        }
        let search = Search::new(sample, cost, lo, hi);
        let mut best = (Binning::single(), search.predict(&Binning::single()));
        let mut keep = |b: Binning| {
            let c = search.predict(&b);
            if c < best.1 && b.types() <= self.max_types {
                best = (b, c);
            }
        };
        keep(PerSpecies.choose(sample, cost));
        keep(Geometric { ratio: self.ratio, max_types: self.max_types }.choose(sample, cost));
        keep(EqualCount { ratio: self.ratio, max_types: self.max_types }.choose(sample, cost));
        // more types than occupied bins cannot all be non-empty
        for types in 2..=self.max_types.min(candidates.len() + 1) {
            // log-uniform levels: geometric with the ratio that gives exactly `types` types
            let spread = (hi / lo).powf(1.0 / types as f64);
            let mut starts = vec![geometric::levels(sample, spread, types), equal_count::partition(sample, types)];
            if types == 2 {
                // cheap and exact for two types: every edge the histogram tells apart
                let rated = candidates.iter().map(|&e| (search.predict(&sample.binning([e])), e));
                let cheapest = rated.reduce(|a, b| if b.0 < a.0 { b } else { a });
                starts.extend(cheapest.map(|(_, e)| vec![e]));
            }
            for start in starts.into_iter().filter(|s| s.len() == types - 1) {
                keep(sample.binning(start.iter().copied()));
                if let Some(b) = search.nelder_mead(&start) {
                    keep(b);
                }
            }
        }
        best.0
    }
}

/// The objective: predicted build seconds of a binning (list entries computed once, they do not
/// depend on it), as a function of the edges' logarithms for Nelder-Mead.
#[derive(Clone, Copy)]
struct Search<'a> {
    sample: &'a PsdSample,
    cost: &'a CostModel,
    list_entries: f64,
    /// The single grid's cost, so that [`SPREAD`] is relative.
    scale: f64,
    log_lo: f64,
    log_hi: f64,
}

impl<'a> Search<'a> {
    fn new(sample: &'a PsdSample, cost: &'a CostModel, lo: f64, hi: f64) -> Self {
        let mut s =
            Search { sample, cost, list_entries: sample.list_entries(), scale: 1.0, log_lo: lo.ln(), log_hi: hi.ln() };
        let single = s.predict(&Binning::single());
        if single > 0.0 && single.is_finite() {
            s.scale = single;
        }
        s
    }

    /// NaN-free, so that comparisons and the simplex's ordering stay meaningful.
    fn predict(&self, b: &Binning) -> f64 {
        let c = self.cost.predict(&Counts { list_entries: self.list_entries, ..Counts::grid_work(self.sample, b) });
        if c.is_nan() {
            f64::INFINITY
        } else {
            c
        }
    }

    /// Each coordinate clamped into the sample's radius range; order and duplicates are sorted
    /// out by [`PsdSample::binning`].
    fn binning(&self, x: &DVector<f64>) -> Binning {
        self.sample.binning(x.iter().map(|v| v.clamp(self.log_lo, self.log_hi).exp()))
    }

    fn nelder_mead(&self, start: &[f64]) -> Option<Binning> {
        let x0 = DVector::from_iterator(start.len(), start.iter().map(|e| e.ln()));
        // a step of half the mean spacing of the edges, pointing into the range
        let step = 0.5 * (self.log_hi - self.log_lo) / (x0.len() + 1) as f64;
        let mut simplex = vec![x0.clone()];
        for i in 0..x0.len() {
            let mut x = x0.clone();
            x[i] += if x[i] + step <= self.log_hi { step } else { -step };
            simplex.push(x);
        }
        let solver = NelderMead::new(simplex).with_sd_tolerance(SPREAD).ok()?;
        let result = Executor::new(*self, solver).configure(|s| s.max_iters(ITERATIONS)).run().ok()?;
        result.state().get_best_param().map(|x| self.binning(x))
    }
}

impl CostFunction for Search<'_> {
    type Param = DVector<f64>;
    type Output = f64;

    fn cost(&self, x: &DVector<f64>) -> Result<f64, Error> {
        Ok(self.predict(&self.binning(x)) / self.scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;
    use crate::strategy::by_name;
    use std::time::Instant;

    fn rated(sample: &PsdSample, name: &str) -> f64 {
        let r = by_name(name).unwrap();
        let b = (r.build)(&r.settings([]).unwrap()).choose(sample, &CostModel::default());
        CostModel::default().predict(&Counts::estimate(sample, &b))
    }

    fn samples() -> Vec<(&'static str, PsdSample)> {
        vec![
            ("bidisperse 2", fixtures::bidisperse(2.0)),
            ("bidisperse 4", fixtures::bidisperse(4.0)),
            ("bidisperse 8", fixtures::bidisperse(8.0)),
            ("lognormal", fixtures::lognormal(1)),
            ("monodisperse", fixtures::monodisperse()),
        ]
    }

    #[test]
    fn never_rated_worse_than_the_structured_strategies() {
        for (what, s) in samples() {
            let optimal = rated(&s, "optimal");
            for other in ["single", "per-species", "geometric", "equal-count", "litmus", "quantile"] {
                assert!(optimal <= rated(&s, other), "{what}: optimal {optimal} > {other} {}", rated(&s, other));
            }
        }
    }

    #[test]
    fn splits_only_where_it_pays() {
        let types = |s: &PsdSample| Optimal { ratio: 2.0, max_types: 4 }.choose(s, &CostModel::default()).types();
        assert_eq!(types(&fixtures::monodisperse()), 1);
        assert_eq!(types(&fixtures::bidisperse(1.2)), 1);
        assert!(types(&fixtures::bidisperse(8.0)) >= 2);
        // a decade of lognormal radii pays for several grids
        assert!(types(&fixtures::lognormal(1)) >= 3);
    }

    #[test]
    fn takes_a_few_milliseconds() {
        let s = fixtures::lognormal(1);
        let optimal = Optimal { ratio: 2.0, max_types: 4 };
        let first = optimal.choose(&s, &CostModel::default());
        let start = Instant::now();
        let calls = 20;
        for _ in 0..calls {
            assert_eq!(optimal.choose(&s, &CostModel::default()), first, "deterministic");
        }
        let per_call = start.elapsed().as_secs_f64() / calls as f64;
        eprintln!("optimal: {:.3} ms per call (32 bins, max_types 4)", per_call * 1e3);
        // a sanity bound, not a benchmark
        assert!(per_call < 0.05, "{per_call} s");
    }
}
