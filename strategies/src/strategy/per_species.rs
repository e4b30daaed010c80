//! The seed's static MGNS: one type per species, species whose radius ranges overlap sharing one.

use super::BinningStrategy;
use crate::settings::Registration;
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "per-species",
    what: "one type per species, species whose radius ranges overlap sharing one (the seed's static MGNS)",
    params: &[],
    reads_cost: false,
    build: |_| Box::new(PerSpecies),
};

pub struct PerSpecies;

impl BinningStrategy for PerSpecies {
    fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
        let mut ranges: Vec<(f64, f64)> = sample.species.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
        ranges.sort_by(|x, y| x.1.total_cmp(&y.1));
        let mut merged: Vec<(f64, f64)> = Vec::new();
        for mut range in ranges {
            // a range reaching down into earlier ones shares radii with them
            while let Some(&(lo, hi)) = merged.last() {
                if range.0 > hi {
                    break;
                }
                range.0 = range.0.min(lo);
                merged.pop();
            }
            merged.push(range);
        }
        // each following range's smallest radius opens the next type
        sample.binning(merged.iter().skip(1).map(|r| r.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{self, R_LARGE};

    #[test]
    fn bidisperse_gets_one_edge_at_the_large_species() {
        let s = fixtures::bidisperse(4.0);
        let b = PerSpecies.choose(&s, &CostModel::default());
        // on the floor of the large species' histogram bin: every large radius above it
        assert_eq!(b.edges.len(), 1);
        assert_eq!([b.type_of(R_LARGE / 4.0), b.type_of(R_LARGE)], [0, 1]);
    }

    #[test]
    fn overlapping_species_merge() {
        let radii = [1.0, 1.5, 2.0, 2.5, 3.0, 6.0, 9.0];
        // [1, 2] swallows the nested [1.2, 1.4] and [2, 3] touches it at 2: one type up to 3
        let species = vec![(1.2, 1.4), (2.0, 1.0), (2.0, 3.0), (6.0, 9.0)];
        let s = PsdSample::from_radii(radii, 1.0, 9.0, 16, 1.0, 0.1, species);
        let b = PerSpecies.choose(&s, &CostModel::default());
        assert_eq!(b.edges.len(), 1);
        assert_eq!(radii.map(|r| b.type_of(r)), [0, 0, 0, 0, 0, 1, 1]);
        // [2.5, 9] reaches into [2, 3], which touches [1, 2]: one type
        let s = PsdSample { species: vec![(2.5, 9.0), (1.0, 2.0), (2.0, 3.0)], ..s };
        assert_eq!(PerSpecies.choose(&s, &CostModel::default()).edges, Vec::<f64>::new());
    }
}
