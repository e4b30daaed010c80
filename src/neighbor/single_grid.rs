//! Single-grid neighbor search (the seed's SGNS): one cell grid sized by the largest cutoff,
//! every particle tests the 27 surrounding cells.

use super::bins::{CellGrid, DenseBins, StencilRuns};
use super::{can_interact, BuildStats, CutoffRule, NeighborList, NeighborSearch};
use crate::chunks::CHUNK;
use crate::domain::Domain;
use crate::particles::Particles;
use rayon::prelude::*;

/// One grid for all particles.
#[derive(Debug)]
pub struct SingleGrid {
    rule: CutoffRule,
    bins: DenseBins,
    chunks: Vec<(Vec<u32>, Vec<u32>)>,
    pairs: Vec<Vec<(u32, u32)>>,
    sort: crate::bucket::SortScratch<u32>,
}

impl SingleGrid {
    pub fn new(rule: CutoffRule) -> Self {
        Self { rule, bins: DenseBins::default(), chunks: Vec::new(), pairs: Vec::new(), sort: Default::default() }
    }
}

impl NeighborSearch for SingleGrid {
    fn name(&self) -> &'static str {
        match self.rule {
            CutoffRule::SizeAware => "single-grid",
            CutoffRule::Paper => "single-grid-paper",
        }
    }

    fn build(&mut self, p: &Particles, domain: &Domain, skin: f64, list: &mut NeighborList) -> BuildStats {
        let n = p.len();
        let r_max = p.max_radius();
        // Paper rule: every pair uses D = 3 R_max (never below the size-aware cutoff).
        let paper_cut = match self.rule {
            CutoffRule::SizeAware => 0.0,
            CutoffRule::Paper => 3.0 * r_max,
        };
        let cell = (2.0 * r_max + skin).max(paper_cut);
        let grid = CellGrid::around(domain, &p.pos, None, cell);
        self.bins.fill(&grid, &p.pos, None);
        let n_chunks = n.div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, Default::default);
        let bins = &self.bins;
        let tests: u64 = if grid.half_stencil_ok() {
            self.pairs.resize_with(n_chunks, Vec::new);
            let chunks = self.pairs.par_iter_mut().enumerate().map(|(c, pairs)| {
                let ranks = c * CHUNK..((c + 1) * CHUNK).min(n);
                forward_pairs(p, domain, &grid, bins, ranks, skin, paper_cut, pairs)
            });
            let tests = crate::team::reduce(chunks, 0, |a, b| a + b);
            list.assemble_pairs(n, &self.pairs, &mut self.sort);
            tests
        } else {
            let chunks = self.chunks.par_iter_mut().enumerate().map(|(c, (counts, nbrs))| {
                let owners = c * CHUNK..((c + 1) * CHUNK).min(n);
                pairs_of_owners(p, domain, &grid, bins, owners, skin, paper_cut, counts, nbrs)
            });
            let tests = crate::team::reduce(chunks, 0, |a, b| a + b);
            list.assemble(n, &self.chunks);
            tests
        };
        BuildStats { candidate_tests: tests, pairs: list.pairs() as u64 }
    }
}

/// The pair build over a run of positions in the sorted bin array (cell order): each
/// particle against the rest of its cell and the forward half stencil, so each pair is
/// tested once; pairs are emitted under the lower stable id. Returns the candidates tested.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn forward_pairs(
    p: &Particles,
    domain: &Domain,
    grid: &CellGrid,
    bins: &DenseBins,
    ranks: std::ops::Range<usize>,
    skin: f64,
    paper_cut: f64,
    pairs: &mut Vec<(u32, u32)>,
) -> u64 {
    pairs.clear();
    let mut tests = 0u64;
    let mut runs = StencilRuns::default();
    let mut last_cell = u32::MAX;
    for k in ranks {
        let i = bins.sorted[k] as usize;
        let cell = bins.cell_of[i];
        if cell != last_cell {
            runs.fill_forward(grid, &bins.start, grid.coords(p.pos[i]));
            last_cell = cell;
        }
        let (xi, ri, idi) = (p.pos[i], p.radius[i], p.id[i]);
        let own_rest = (k as u32 + 1, bins.start[cell as usize + 1]);
        for r in std::iter::once(&own_rest).chain(&runs.runs[..runs.len]) {
            for &j in &bins.sorted[r.0 as usize..r.1 as usize] {
                let j = j as usize;
                tests += 1;
                let cut = (ri + p.radius[j] + skin).max(paper_cut);
                let d = domain.min_image(p.pos[j] - xi);
                if d.length_squared() < cut * cut && can_interact(p, i, j) {
                    pairs.push(if idi < p.id[j] { (i as u32, j as u32) } else { (j as u32, i as u32) });
                }
            }
        }
    }
    tests
}

/// The pair build for a run of owner particles: every partner with a greater stable id in
/// the 27 surrounding cells that lies within the pair cutoff. Returns the candidates tested.
///
/// The stencil is walked as up to 9 runs of the sorted bin array (the three cells of an
/// x-row are adjacent there), recomputed only when the owner's cell changes.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn pairs_of_owners(
    p: &Particles,
    domain: &Domain,
    grid: &CellGrid,
    bins: &DenseBins,
    owners: std::ops::Range<usize>,
    skin: f64,
    paper_cut: f64,
    counts: &mut Vec<u32>,
    nbrs: &mut Vec<u32>,
) -> u64 {
    counts.clear();
    nbrs.clear();
    let mut tests = 0u64;
    let mut runs = StencilRuns::default();
    let mut last_cell = usize::MAX;
    for i in owners {
        let (xi, ri, idi) = (p.pos[i], p.radius[i], p.id[i]);
        let c = grid.coords(xi);
        let cell = grid.linear(c);
        if cell != last_cell {
            runs.fill(grid, &bins.start, c);
            last_cell = cell;
        }
        let before = nbrs.len();
        for r in &runs.runs[..runs.len] {
            for &j in &bins.sorted[r.0 as usize..r.1 as usize] {
                let j = j as usize;
                // one well-predicted branch: the id filter (a coin flip) and the distance
                // test are combined without short-circuit
                let cut = (ri + p.radius[j] + skin).max(paper_cut);
                let d = domain.min_image(p.pos[j] - xi);
                let later = p.id[j] > idi;
                tests += later as u64;
                if later & (d.length_squared() < cut * cut) && can_interact(p, i, j) {
                    nbrs.push(j as u32);
                }
            }
        }
        counts.push((nbrs.len() - before) as u32);
    }
    tests
}
