//! Multi-grid neighbor search (the seed's MGNS, its Algorithm 2): particles are binned into
//! size classes ("types"), each type gets its own grid sized by its largest radius, and each
//! pair of types is searched once, from the smaller type on the larger type's grid (a small
//! particle then visits only 27 large cells, a large particle never visits a fine grid).
//! Same-type pairs use the forward half stencil of the type's grid, as the single grid does.

use super::bins::{CellGrid, DenseBins, StencilRuns};
use super::{can_interact, BuildStats, CutoffRule, NeighborList, NeighborSearch};
use crate::contact::CHUNK;
use crate::domain::Domain;
use crate::particles::Particles;
use rayon::prelude::*;

/// How particles are assigned to types.
#[derive(Clone, Debug, PartialEq)]
pub enum TypeMap {
    /// One type per species (the seed's static MGNS).
    PerSpecies,
    /// Types by radius: type k holds radii in [edges[k-1], edges[k]) (edges ascending).
    RadiusEdges(Vec<f64>),
}

impl TypeMap {
    fn type_of(&self, species: u16, radius: f64) -> usize {
        match self {
            TypeMap::PerSpecies => species as usize,
            TypeMap::RadiusEdges(edges) => edges.partition_point(|&e| e <= radius),
        }
    }
}

/// One type's grid.
#[derive(Debug)]
struct TypeGrid {
    /// Largest radius in the type (it sets the grid and the cutoffs).
    radius: f64,
    grid: CellGrid,
    bins: DenseBins,
    members: Vec<u32>,
}

/// Grids per type; pairs found from the smaller type's side.
#[derive(Debug)]
pub struct MultiGrid {
    rule: CutoffRule,
    types: TypeMap,
    grids: Vec<TypeGrid>,
    /// Types in increasing radius (ties by index): a particle searches its own type's grid
    /// and the grids of every type after its own in this order.
    order: Vec<usize>,
    type_of: Vec<u16>,
    /// Each particle's position in its own type's sorted bin array.
    sorted_rank: Vec<u32>,
    chunks: Vec<Vec<(u32, u32)>>,
}

impl MultiGrid {
    pub fn new(rule: CutoffRule, types: TypeMap) -> Self {
        Self {
            rule,
            types,
            grids: Vec::new(),
            order: Vec::new(),
            type_of: Vec::new(),
            sorted_rank: Vec::new(),
            chunks: Vec::new(),
        }
    }

    /// Number of non-empty types at the last build.
    pub fn type_count(&self) -> usize {
        self.order.len()
    }

    /// Assigns types and bins every type on its own grid.
    fn bin(&mut self, p: &Particles, domain: &Domain, skin: f64) {
        let n = p.len();
        self.type_of.clear();
        self.type_of.extend((0..n).map(|i| self.types.type_of(p.species[i], p.radius[i]) as u16));
        let n_types = self.type_of.iter().map(|&t| t as usize + 1).max().unwrap_or(0);
        let mut radius = vec![0.0f64; n_types];
        for i in 0..n {
            let t = self.type_of[i] as usize;
            radius[t] = radius[t].max(p.radius[i]);
        }
        if self.types == TypeMap::PerSpecies {
            // species of the same size share one grid: two grids of one cell size would only
            // double the binning and the cross-type search
            let merged: Vec<u16> =
                (0..n_types).map(|t| (0..=t).find(|&u| radius[u] == radius[t]).unwrap_or(t) as u16).collect();
            if merged.iter().enumerate().any(|(t, &u)| u as usize != t) {
                for t in self.type_of.iter_mut() {
                    *t = merged[*t as usize];
                }
            }
        }
        // the grids' buffers are kept from build to build: large fresh allocations come back
        // from the kernel as zeroed pages, a cost per build that reuse avoids
        self.grids.truncate(n_types);
        while self.grids.len() < n_types {
            self.grids.push(TypeGrid {
                radius: 0.0,
                grid: CellGrid::new(domain, domain.length().max_element(), 1),
                bins: DenseBins::default(),
                members: Vec::new(),
            });
        }
        for g in &mut self.grids {
            g.members.clear();
        }
        for i in 0..n {
            self.grids[self.type_of[i] as usize].members.push(i as u32);
        }
        for (t, g) in self.grids.iter_mut().enumerate() {
            g.radius = radius[t];
            let cell = match self.rule {
                CutoffRule::SizeAware => 2.0 * g.radius + skin,
                CutoffRule::Paper => (2.0 * g.radius + skin).max(3.0 * g.radius),
            };
            g.grid = CellGrid::new(domain, cell, g.members.len());
            if !g.members.is_empty() {
                g.bins.fill(&g.grid, &p.pos, Some(&g.members));
            }
        }
        self.sorted_rank.clear();
        self.sorted_rank.resize(n, 0);
        for g in &self.grids {
            for (k, &i) in g.bins.sorted.iter().enumerate() {
                self.sorted_rank[i as usize] = k as u32;
            }
        }
        self.order = (0..n_types).filter(|&t| !self.grids[t].members.is_empty()).collect();
        let g = &self.grids;
        self.order.sort_by(|&a, &b| g[a].radius.total_cmp(&g[b].radius).then(a.cmp(&b)));
    }
}

impl NeighborSearch for MultiGrid {
    fn name(&self) -> &'static str {
        match self.rule {
            CutoffRule::SizeAware => "multi-grid",
            CutoffRule::Paper => "multi-grid-paper",
        }
    }

    fn build(&mut self, p: &Particles, domain: &Domain, skin: f64, list: &mut NeighborList) -> BuildStats {
        let n = p.len();
        self.bin(p, domain, skin);
        let mut rank = vec![usize::MAX; self.grids.len()];
        for (k, &t) in self.order.iter().enumerate() {
            rank[t] = k;
        }
        let n_chunks = n.div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, Vec::new);
        let (grids, order, type_of, rule) = (&self.grids, &self.order, &self.type_of, self.rule);
        let sorted_rank = &self.sorted_rank;
        let tests: u64 = self
            .chunks
            .par_iter_mut()
            .enumerate()
            .with_min_len(crate::contact::block_len(n_chunks))
            .map(|(c, pairs)| {
                pairs.clear();
                let mut tests = 0u64;
                let mut runs = StencilRuns::default();
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let s = type_of[i] as usize;
                    let (xi, ri, idi) = (p.pos[i], p.radius[i], p.id[i]);
                    for &l in &order[rank[s]..] {
                        let tg = &grids[l];
                        let paper_cut = match rule {
                            CutoffRule::SizeAware => 0.0,
                            CutoffRule::Paper => 1.5 * (tg.radius + grids[s].radius),
                        };
                        // Same type on a grid that allows it: the rest of the own cell and the
                        // forward half stencil (each pair once). Otherwise all 27 cells, and for
                        // the same type only partners with a greater id.
                        let half = l == s && tg.grid.half_stencil_ok();
                        let own_rest = if half {
                            runs.fill_forward(&tg.grid, &tg.bins.start, tg.grid.coords(xi));
                            (sorted_rank[i] + 1, tg.bins.start[tg.bins.cell_of[i] as usize + 1])
                        } else {
                            runs.fill(&tg.grid, &tg.bins.start, tg.grid.coords(xi));
                            (0, 0)
                        };
                        for r in std::iter::once(&own_rest).chain(&runs.runs[..runs.len]) {
                            for &j in &tg.bins.sorted[r.0 as usize..r.1 as usize] {
                                let j = j as usize;
                                let idj = p.id[j];
                                let fresh = half || l != s || idj > idi;
                                tests += fresh as u64;
                                let cut = (ri + p.radius[j] + skin).max(paper_cut);
                                let d = domain.min_image(p.pos[j] - xi);
                                if fresh & (d.length_squared() < cut * cut) && can_interact(p, i, j) {
                                    pairs.push(if idi < idj { (i as u32, j as u32) } else { (j as u32, i as u32) });
                                }
                            }
                        }
                    }
                }
                tests
            })
            .sum();
        list.assemble_pairs(n, &self.chunks);
        BuildStats { candidate_tests: tests, pairs: list.pairs() as u64 }
    }
}
