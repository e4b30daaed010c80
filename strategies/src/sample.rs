//! What a strategy sees of a region (a radius histogram) and what it returns (the type edges).

use crate::{pair_sum, SizeClass};
use std::f64::consts::PI;

pub(crate) fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * PI * r.powi(3)
}

/// One histogram bin: enough per bin to give a class its grid (largest radius), its density
/// (count) and its volume fraction, and the list entries their mean radii.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RadiusBin {
    pub lo: f64,
    pub hi: f64,
    pub count: f64,
    /// Smallest and largest radius seen (min is infinite for an empty bin).
    pub min_radius: f64,
    pub max_radius: f64,
    pub radius_sum: f64,
    /// Sum of the particle volumes (4/3 pi r³).
    pub volume: f64,
}

impl RadiusBin {
    /// Mean radius (0 for an empty bin).
    pub fn mean_radius(&self) -> f64 {
        if self.count > 0.0 {
            self.radius_sum / self.count
        } else {
            0.0
        }
    }
}

/// The radius distribution of one region, as the engine samples it per box.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PsdSample {
    /// Region volume (m³) the sample was taken in.
    pub volume: f64,
    /// Verlet skin (m).
    pub skin: f64,
    /// Ascending, contiguous histogram bins (empty bins allowed).
    pub bins: Vec<RadiusBin>,
    /// (min, max) radius of each species present in the region.
    pub species: Vec<(f64, f64)>,
}

impl PsdSample {
    /// Log-spaced histogram of `n_bins` over [lo, hi] (lo < hi; lo == hi allowed -> one bin);
    /// radii outside are clamped into the end bins (their largest radius is still recorded).
    pub fn from_radii(
        radii: impl IntoIterator<Item = f64>,
        lo: f64,
        hi: f64,
        n_bins: usize,
        volume: f64,
        skin: f64,
        species: Vec<(f64, f64)>,
    ) -> Self {
        let log_spaced = lo > 0.0 && hi > lo && hi.is_finite();
        let n = if log_spaced { n_bins.max(1) } else { 1 };
        let edge = |k: usize| match k {
            0 => lo,
            k if k == n => hi,
            k => lo * (hi / lo).powf(k as f64 / n as f64),
        };
        let mut bins: Vec<RadiusBin> = (0..n)
            .map(|k| RadiusBin { lo: edge(k), hi: edge(k + 1), min_radius: f64::INFINITY, ..Default::default() })
            .collect();
        let per_log = n as f64 / (hi / lo).ln();
        for r in radii {
            let k = if !log_spaced || r <= lo {
                0
            } else if r >= hi {
                n - 1
            } else {
                let mut k = (((r / lo).ln() * per_log) as usize).min(n - 1);
                // the logarithm rounds: settle on the bin whose [lo, hi) really holds r, so that an
                // edge at a bin's `lo` puts every radius of that bin in the upper type
                while k + 1 < n && r >= bins[k + 1].lo {
                    k += 1;
                }
                while k > 0 && r < bins[k].lo {
                    k -= 1;
                }
                k
            };
            let bin = &mut bins[k];
            bin.count += 1.0;
            bin.min_radius = bin.min_radius.min(r);
            bin.max_radius = bin.max_radius.max(r);
            bin.radius_sum += r;
            bin.volume += sphere_volume(r);
        }
        PsdSample { volume, skin, bins, species }
    }

    pub(crate) fn occupied(&self) -> impl Iterator<Item = &RadiusBin> {
        self.bins.iter().filter(|b| b.count > 0.0)
    }

    pub fn count(&self) -> f64 {
        self.occupied().map(|b| b.count).sum()
    }

    /// The smallest radius sampled.
    pub fn min_radius(&self) -> Option<f64> {
        self.occupied().next().map(|b| b.min_radius)
    }

    pub fn max_radius(&self) -> Option<f64> {
        self.occupied().map(|b| b.max_radius).reduce(f64::max)
    }

    /// Non-empty classes of a binning, ascending. A bin goes whole to the type of its largest
    /// radius: exact for discrete species radii, where an edge sits at a species' radius.
    pub fn classes(&self, b: &Binning) -> Vec<SizeClass> {
        let mut classes = vec![SizeClass { radius: 0.0, count: 0.0, volume_fraction: 0.0 }; b.types()];
        for bin in self.occupied() {
            let class = &mut classes[b.type_of(bin.max_radius)];
            class.radius = class.radius.max(bin.max_radius);
            class.count += bin.count;
            class.volume_fraction += bin.volume / self.volume;
        }
        classes.retain(|c| c.count > 0.0);
        classes
    }

    /// Candidate edge positions: the `lo` of every non-empty bin except the first non-empty one
    /// (every binning the histogram can tell apart has its edges among these).
    pub fn candidate_edges(&self) -> Vec<f64> {
        self.occupied().skip(1).map(|b| b.lo).collect()
    }

    /// The tidy binning of these edges (any order; non-finite ones ignored), the form every
    /// strategy returns, so that its type count is its grid count. Each edge moves down to the
    /// floor (`lo`) of the first occupied bin whose largest radius reaches it, the boundary the
    /// model puts there (a bin goes whole to the type of its largest radius). An edge is dropped
    /// where it would leave a type of this sample empty: at or below the first occupied bin's
    /// largest radius, above the largest radius sampled, or with no occupied bin between it
    /// and the edge kept before it.
    pub fn binning(&self, edges: impl IntoIterator<Item = f64>) -> Binning {
        let mut edges: Vec<f64> = edges.into_iter().filter(|e| e.is_finite()).collect();
        edges.sort_by(f64::total_cmp);
        edges.dedup();
        let occupied: Vec<&RadiusBin> = self.occupied().collect();
        let keys: Vec<f64> = occupied.iter().map(|b| b.max_radius).collect();
        let mut kept = Vec::new();
        let mut below = 0; // occupied bins already in a kept type
        for e in edges {
            let upto = keys.partition_point(|&r| r < e);
            if upto > below && upto < keys.len() {
                // the model gives a bin whole to the type of its largest radius: the edge goes to
                // the floor of the first bin above it, a boundary every box's histogram shares,
                // so that every radius a box bins (its halo's too, which its sample does not
                // hold) lands on the side the model gave its bin; an edge inside a bin's radii
                // would make the lower type's grid as coarse as the upper one's
                kept.push(occupied[upto].lo);
                below = upto;
            }
        }
        Binning { edges: kept }
    }

    /// List entries under the size-aware cutoff r_i + r_j + skin, from the bins' mean radii. The
    /// cutoff does not involve the types, so neither does this: it is computed once per sample.
    pub(crate) fn list_entries(&self) -> f64 {
        let groups: Vec<(f64, f64)> = self.occupied().map(|b| (b.count, b.mean_radius())).collect();
        pair_sum(&groups, self.volume, |a, b| sphere_volume(a + b + self.skin))
    }
}

/// Type edges: type k holds radii in `[edges[k-1], edges[k])`, so an edge radius goes up.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Binning {
    /// Strictly ascending.
    pub edges: Vec<f64>,
}

impl Binning {
    pub fn single() -> Self {
        Self::default()
    }

    pub fn type_of(&self, r: f64) -> usize {
        self.edges.partition_point(|&e| e <= r)
    }

    /// M = edges + 1 (a type may be empty for a sample it was not made from).
    pub fn types(&self) -> usize {
        self.edges.len() + 1
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_radius_gets_the_type_the_model_gives_its_bin() {
        // two species and a spread one, so that edges fall inside occupied bins
        let radii: Vec<f64> = (0..400).map(|k| if k % 4 == 0 { 1.0 } else { 4.0 + 4.0 * (k as f64 / 400.0) }).collect();
        let s = PsdSample::from_radii(radii.iter().copied(), 1.0, 8.0, 32, 1.0, 0.1, vec![]);
        for raw in [vec![4.02], vec![2.0, 5.5], vec![4.4, 4.5, 6.1], vec![7.9]] {
            let b = s.binning(raw.clone());
            for &r in &radii {
                let bin = s.bins.iter().find(|x| x.count > 0.0 && r >= x.min_radius && r <= x.max_radius).unwrap();
                assert_eq!(b.type_of(r), b.type_of(bin.max_radius), "edges {raw:?} -> {:?}, radius {r}", b.edges);
            }
        }
    }

    use super::*;

    #[test]
    fn histogram_bins_clamps_and_keeps_boundaries() {
        let s = PsdSample::from_radii([0.5, 1.0, 2.0, 4.0, 8.0, 20.0], 1.0, 16.0, 4, 1.0, 0.0, vec![]);
        let counts: Vec<f64> = s.bins.iter().map(|b| b.count).collect();
        // bins [1,2) [2,4) [4,8) [8,16]: a radius at a bin's lo lands in that bin
        assert_eq!(counts, [2.0, 1.0, 1.0, 2.0]);
        assert_eq!(s.bins[3].max_radius, 20.0);
        let close = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(close(&s.bins.iter().map(|b| b.lo).collect::<Vec<_>>(), &[1.0, 2.0, 4.0, 8.0]));
        // exact: the clamped 0.5 is the smallest radius seen
        assert_eq!(s.min_radius(), Some(0.5));
        assert_eq!(s.max_radius(), Some(20.0));
        assert!(close(&s.candidate_edges(), &[2.0, 4.0, 8.0]));
        let one = PsdSample::from_radii([3.0, 3.0], 3.0, 3.0, 32, 1.0, 0.0, vec![]);
        assert_eq!(one.bins.len(), 1);
        assert_eq!(one.count(), 2.0);
        assert!(one.candidate_edges().is_empty());
    }

    #[test]
    fn binning_drops_edges_that_empty_a_type() {
        let s = PsdSample::from_radii([1.0, 3.0, 9.0], 1.0, 16.0, 4, 1.0, 0.0, vec![]);
        // 0.5 and 20 lie outside, 2.5 leaves [2, 2.5) empty, 2 duplicates
        let b = s.binning([20.0, 2.0, 2.5, 0.5, 2.0, 8.0]);
        assert_eq!(b.edges, [2.0, 8.0]);
        assert_eq!(s.binning([9.5]).edges, Vec::<f64>::new());
        assert_eq!(PsdSample::default().binning([1.0, 2.0]), Binning::single());
        let classes = s.classes(&b);
        assert_eq!(classes.iter().map(|c| c.count).collect::<Vec<_>>(), [1.0, 1.0, 1.0]);
        assert_eq!(b.type_of(8.0), 2);
    }
}
