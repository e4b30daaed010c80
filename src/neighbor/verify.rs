//! Debug mode (`neighbor.verify = true`, `polydem run --verify-neighbors`): an O(N²) check of
//! the list in use against every pair, to catch a strategy that misses pairs or a skin that is
//! too thin for the rebuild policy. For small scenes: it costs a brute-force pass per step.

use super::{can_interact, NeighborList};
use crate::domain::Domain;
use crate::particles::Particles;
use rayon::prelude::*;

/// A pair closer than r_i + r_j + `extra` that the list does not hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissedPair {
    /// Stable ids, lower first.
    pub ids: (u32, u32),
    /// Centre distance minus r_i + r_j (negative: overlapping).
    pub gap: f64,
}

/// The first pair (lowest ids) within r_i + r_j + `extra` that is missing from `list`, if any.
/// `extra` = skin right after a build (the list must hold every such pair), 0 on the other
/// steps (every touching pair must still be in it).
pub fn first_missed_pair(p: &Particles, domain: &Domain, list: &NeighborList, extra: f64) -> Option<MissedPair> {
    let n = p.len();
    (0..n)
        .into_par_iter()
        .filter_map(|i| {
            let mut worst: Option<MissedPair> = None;
            for j in 0..n {
                if p.id[j] <= p.id[i] || !can_interact(p, i, j) {
                    continue;
                }
                let sum = p.radius[i] + p.radius[j];
                let d = domain.min_image(p.pos[j] - p.pos[i]).length();
                if d < sum + extra && list.find(i as u32, j as u32).is_none() {
                    let m = MissedPair { ids: (p.id[i], p.id[j]), gap: d - sum };
                    if worst.is_none_or(|w| m.ids < w.ids) {
                        worst = Some(m);
                    }
                }
            }
            worst
        })
        .min_by(|a, b| a.ids.cmp(&b.ids))
}
