//! Compressed sparse row neighbor list: the neighbors of particle i are
//! `neighbors[offsets[i]..offsets[i + 1]]`. Each pair is stored once, under the particle
//! with the lower stable id, so the pair's canonical frame is known without a comparison.

use crate::bucket::SortScratch;
use crate::chunks::CHUNK;
use crate::team::{self, Disjoint};
use rayon::prelude::*;

/// Most particles a list can address.
pub const MAX_PARTICLES: usize = u32::MAX as usize;

/// A half neighbor list in CSR form (storage indices). The fields are private and every way
/// to fill them checks that each index is a particle of the set the list was built for, so an
/// index read from a list is always below [`Self::particles`]: the contact stage's one
/// `unsafe` read relies on it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NeighborList {
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    /// The owner of each entry (`owners[e] = i` for e in `range(i)`): lets the contact filter
    /// run one flat loop over entries, free of the per-particle loop exits that mispredict
    /// when particles have one or two neighbors each.
    owners: Vec<u32>,
}

impl NeighborList {
    /// Number of particles the list was built for.
    pub fn particles(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `offsets[i]..offsets[i + 1]` are the entries of particle i (`particles() + 1` values).
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// The partner of each entry.
    pub fn neighbors(&self) -> &[u32] {
        &self.neighbors
    }

    /// The owner of each entry.
    pub fn owners(&self) -> &[u32] {
        &self.owners
    }

    /// Number of stored pairs.
    pub fn pairs(&self) -> usize {
        self.neighbors.len()
    }

    #[inline(always)]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// The entry index of pair (i, j) when stored under i.
    pub fn find(&self, i: u32, j: u32) -> Option<usize> {
        let r = self.range(i as usize);
        self.neighbors[r.clone()].iter().position(|&x| x == j).map(|k| r.start + k)
    }

    /// Every pair as (min, max) storage indices, sorted: for comparing strategies.
    pub fn sorted_pairs(&self) -> Vec<(u32, u32)> {
        let mut v: Vec<(u32, u32)> = (0..self.particles())
            .flat_map(|i| self.neighbors[self.range(i)].iter().map(move |&j| ((i as u32).min(j), (i as u32).max(j))))
            .collect();
        v.sort_unstable();
        v
    }

    /// Builds the list from (owner, partner) pairs in any owner order (a counting sort by
    /// owner; within an owner, pairs keep their order of appearance, chunk after chunk).
    pub(crate) fn assemble_pairs<C: AsRef<[(u32, u32)]> + Sync>(
        &mut self,
        n: usize,
        chunks: &[C],
        scratch: &mut SortScratch<u32>,
    ) {
        let items = |s: usize| chunks[s].as_ref().iter().map(|&(i, j)| (i as usize, j));
        crate::bucket::counting_sort(n, chunks.len(), items, scratch, &mut self.offsets, &mut self.neighbors);
        self.fill_owners();
    }

    /// Concatenates per-chunk segments (each a run of consecutive particles) into one list.
    pub(crate) fn assemble(&mut self, n: usize, chunks: &[(Vec<u32>, Vec<u32>)]) {
        self.offsets.clear();
        self.offsets.reserve(n + 1);
        self.offsets.push(0);
        self.neighbors.clear();
        for (counts, nbrs) in chunks {
            let mut acc = self.neighbors.len() as u32;
            for &c in counts {
                acc += c;
                self.offsets.push(acc);
            }
            self.neighbors.extend_from_slice(nbrs);
        }
        debug_assert_eq!(self.offsets.len(), n + 1);
        self.fill_owners();
    }

    /// Sets the owners from the offsets and checks every partner index against the particle
    /// count: a strategy that stored anything else is a bug, stopped here rather than read
    /// out of bounds later (one pass over the entries, a small share of a build).
    fn fill_owners(&mut self) {
        let n = self.particles();
        let largest =
            team::reduce(self.neighbors.par_chunks(CHUNK).map(|c| c.iter().copied().max()), None, Option::max);
        if let Some(j) = largest.filter(|&j| j as usize >= n) {
            panic!("a neighbor build stored partner {j} for a set of {n} particles");
        }
        self.owners.clear();
        self.owners.resize(self.neighbors.len(), 0);
        let (offsets, owners) = (&self.offsets, Disjoint::new(&mut self.owners));
        team::for_each((0..n.div_ceil(CHUNK)).into_par_iter(), |c| {
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                for e in offsets[i]..offsets[i + 1] {
                    // SAFETY: entry e belongs to particle i alone (offsets ascend), and particle
                    // i to chunk c alone: no other block writes it.
                    unsafe { owners.write(e as usize, i as u32) };
                }
            }
        });
    }
}
