//! Multi-grid neighbor search (the seed's MGNS, its Algorithm 2): particles are binned into
//! size classes ("types"), each type gets its own grid sized by its largest radius, and each
//! pair of types is searched once, from the smaller type on the larger type's grid (a small
//! particle then visits only 27 large cells, a large particle never visits a fine grid).
//! Same-type pairs use the forward half stencil of the type's grid, as the single grid does.
//!
//! A type of fixed particles only (wall particles, which never pair with each other) searches
//! nothing: every moving particle searches its grid instead, whose cells are widened to the
//! largest cutoff a moving partner can have. A wall of thousands of particles then costs one
//! binning, not thousands of stencil walks over every grain grid.
//!
//! [`Cross::Down`] turns the cross-type search round (the hierarchical grid, [`super::hgrid`]):
//! each particle searches the grids of the *smaller* types, over the cells that meet the ball
//! of its reach. Over a wide size distribution that is the cheaper side: the many small
//! particles then walk no coarse grid at all, and a large particle's scan of a fine grid tests
//! about the partners in its reach, where a small particle's 27 coarse cells hold some fifty
//! times the volume it can touch.

use super::bins::{CellGrid, DenseBins, StencilRuns};
use super::{can_interact, BuildStats, CutoffRule, NeighborList, NeighborSearch};
use crate::chunks::CHUNK;
use crate::domain::Domain;
use crate::particles::Particles;
use glam::DVec3;
use rayon::prelude::*;

/// How particles are assigned to types.
#[derive(Clone, Debug, PartialEq)]
pub enum TypeMap {
    /// One type per species (the seed's static MGNS).
    PerSpecies,
    /// Types by radius: type k holds radii in [edges[k-1], edges[k]) (edges ascending).
    RadiusEdges(Vec<f64>),
    /// Radius edges chosen at each build from the radii by the hierarchical grid's count
    /// model ([`super::hgrid::levels`]).
    Levels,
}

/// Which side of a pair of types searches the other's grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Cross {
    /// The smaller type's particles walk the 27 cells around them on the larger type's grid
    /// (the seed's Algorithm 2).
    #[default]
    Up,
    /// The larger type's particles walk the cells within their reach on the smaller type's
    /// grid (the hierarchical grid's top-down search, Ogarko & Luding 2012).
    Down,
}

/// One type's grid.
#[derive(Debug)]
struct TypeGrid {
    /// Largest radius in the type (it sets the grid and the cutoffs).
    radius: f64,
    grid: CellGrid,
    bins: DenseBins,
    members: Vec<u32>,
    /// Positions, radii and ids of the members in bin order (`bins.sorted`): the pair loop
    /// reads them in sequence, where the particle arrays hold a type's cell scattered among
    /// the other types' particles.
    pos: Vec<DVec3>,
    radius_of: Vec<f64>,
    id: Vec<u32>,
}

/// Grids per type; pairs found from the smaller type's side.
#[derive(Debug)]
pub struct MultiGrid {
    rule: CutoffRule,
    types: TypeMap,
    cross: Cross,
    /// The radius edges of the last build (the map's own, or the levels chosen for it).
    edges: Vec<f64>,
    levels: super::hgrid::LevelChoice,
    /// The predicted work of the levels last chosen, in distance tests (NaN without levels).
    work: f64,
    /// The search of a hierarchy of one level: the single grid, without the per-type copies.
    single: super::SingleGrid,
    grids: Vec<TypeGrid>,
    /// Types in increasing radius (ties by index): a particle searches its own type's grid
    /// and the grids of every type after its own in this order.
    order: Vec<usize>,
    type_of: Vec<u16>,
    /// The search order is type after type (in `order`), each in its own grid's cell order, so
    /// consecutive particles share their cells on every grid and reuse its stencil runs, and
    /// read their own data in sequence from their grid's copies: searcher v is slot
    /// v − visit_start[k] of type order[k].
    visit_start: Vec<usize>,
    /// Per type: whether it holds a particle that moves (one without is a wall type).
    mobile: Vec<bool>,
    /// The non-empty types of fixed particles only, which moving particles search.
    walls: Vec<usize>,
    chunks: Vec<ChunkScratch>,
    /// The list assembly's sort scratch, kept between builds.
    sort: crate::bucket::SortScratch<u32>,
}

/// What one chunk of `visit` keeps from build to build.
#[derive(Debug, Default)]
struct ChunkScratch {
    /// The pairs found.
    pairs: Vec<(u32, u32)>,
    /// Per grid: the stencil runs last filled, with the key of the cell they are for.
    runs: Vec<(u64, StencilRuns)>,
}

impl MultiGrid {
    pub fn new(rule: CutoffRule, types: TypeMap) -> Self {
        Self::with_cross(rule, types, Cross::Up)
    }

    /// The hierarchical grid: levels from [`super::hgrid::levels`], searched top-down.
    pub fn hgrid() -> Self {
        Self::with_cross(CutoffRule::SizeAware, TypeMap::Levels, Cross::Down)
    }

    pub fn with_cross(rule: CutoffRule, types: TypeMap, cross: Cross) -> Self {
        Self {
            rule,
            types,
            cross,
            edges: Vec::new(),
            levels: Default::default(),
            work: f64::NAN,
            single: super::SingleGrid::new(CutoffRule::SizeAware),
            grids: Vec::new(),
            order: Vec::new(),
            type_of: Vec::new(),
            visit_start: Vec::new(),
            mobile: Vec::new(),
            walls: Vec::new(),
            chunks: Vec::new(),
            sort: Default::default(),
        }
    }

    /// Number of non-empty types at the last build.
    pub fn type_count(&self) -> usize {
        self.order.len()
    }

    /// The radius edges of the last build (empty for types per species).
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// The levels a hierarchy ([`TypeMap::Levels`]) chooses for these particles now, as radius
    /// edges (what its next build will use; any other map: its edges of the last build), and
    /// their predicted work in distance tests (NaN for any other map, or particles of one size).
    pub fn choose_levels(&mut self, p: &Particles, domain: &Domain, skin: f64) -> (&[f64], f64) {
        if self.types == TypeMap::Levels {
            self.work = self.levels.levels(p, domain, skin, &mut self.edges);
        }
        (&self.edges, self.work)
    }

    /// The predicted work of the levels of the last build or choice, in distance tests (NaN for
    /// any other map, or particles of one size).
    pub fn level_work(&self) -> f64 {
        self.work
    }

    /// Assigns types and bins every type on its own grid.
    fn bin(&mut self, p: &Particles, domain: &Domain, skin: f64) {
        let n = p.len();
        match &self.types {
            TypeMap::PerSpecies => self.edges.clear(),
            TypeMap::RadiusEdges(e) => self.edges.clone_from(e),
            TypeMap::Levels => {} // chosen by `build`
        }
        self.type_of.clear();
        let edges = &self.edges;
        if self.types == TypeMap::PerSpecies {
            self.type_of.extend(p.species.iter().copied());
        } else {
            self.type_of.extend(p.radius.iter().map(|&r| edges.partition_point(|&e| e <= r) as u16));
        }
        let n_types = self.type_of.iter().map(|&t| t as usize + 1).max().unwrap_or(0);
        // each type's largest radius, whether it moves, and the largest moving radius (a wall
        // type's cells must hold its cutoff with any mover), in one pass
        let mut radius = vec![0.0f64; n_types];
        self.mobile.clear();
        self.mobile.resize(n_types, false);
        let mut r_moving = 0.0f64;
        for i in 0..n {
            let (t, r, moves) = (self.type_of[i] as usize, p.radius[i], p.inv_mass[i] > 0.0);
            radius[t] = radius[t].max(r);
            self.mobile[t] |= moves;
            if moves {
                r_moving = r_moving.max(r);
            }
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
                for t in 0..n_types {
                    let u = merged[t] as usize;
                    if u != t {
                        self.mobile[u] |= self.mobile[t];
                        self.mobile[t] = false;
                    }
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
                pos: Vec::new(),
                radius_of: Vec::new(),
                id: Vec::new(),
            });
        }
        for g in &mut self.grids {
            g.members.clear();
        }
        for i in 0..n {
            self.grids[self.type_of[i] as usize].members.push(i as u32);
        }
        let r_moving_type = (0..n_types).filter(|&t| self.mobile[t]).map(|t| radius[t]).fold(0.0, f64::max);
        for (t, g) in self.grids.iter_mut().enumerate() {
            g.radius = radius[t];
            let wall = !self.mobile[t] && !g.members.is_empty();
            let cell = match (self.rule, wall) {
                (CutoffRule::SizeAware, false) => 2.0 * g.radius + skin,
                (CutoffRule::Paper, false) => (2.0 * g.radius + skin).max(3.0 * g.radius),
                (CutoffRule::SizeAware, true) => g.radius + r_moving + skin,
                (CutoffRule::Paper, true) => (g.radius + r_moving + skin).max(1.5 * (g.radius + r_moving_type)),
            };
            g.grid = CellGrid::around(domain, &p.pos, Some(&g.members), cell);
            g.bins.fill(&g.grid, &p.pos, Some(&g.members));
            let sorted = &g.bins.sorted;
            g.pos.clear();
            g.pos.extend(sorted.iter().map(|&i| p.pos[i as usize]));
            g.radius_of.clear();
            g.radius_of.extend(sorted.iter().map(|&i| p.radius[i as usize]));
            g.id.clear();
            g.id.extend(sorted.iter().map(|&i| p.id[i as usize]));
        }
        self.walls = (0..n_types).filter(|&t| !self.mobile[t] && !self.grids[t].members.is_empty()).collect();
        self.order = (0..n_types).filter(|&t| self.mobile[t]).collect();
        let g = &self.grids;
        self.order.sort_by(|&a, &b| g[a].radius.total_cmp(&g[b].radius).then(a.cmp(&b)));
        self.visit_start.clear();
        self.visit_start.push(0);
        for &t in &self.order {
            self.visit_start.push(self.visit_start.last().copied().unwrap_or(0) + self.grids[t].members.len());
        }
    }
}

impl NeighborSearch for MultiGrid {
    fn name(&self) -> &'static str {
        match (self.cross, self.rule) {
            (Cross::Down, _) => "hgrid",
            (Cross::Up, CutoffRule::SizeAware) => "multi-grid",
            (Cross::Up, CutoffRule::Paper) => "multi-grid-paper",
        }
    }

    fn build(&mut self, p: &Particles, domain: &Domain, skin: f64, list: &mut NeighborList) -> BuildStats {
        let n = p.len();
        if self.types == TypeMap::Levels {
            self.work = self.levels.levels(p, domain, skin, &mut self.edges);
            if self.edges.is_empty() {
                return self.single.build(p, domain, skin, list);
            }
        }
        self.bin(p, domain, skin);
        let searchers = self.visit_start.last().copied().unwrap_or(0);
        let n_chunks = searchers.div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, Default::default);
        let (grids, order, rule, cross) = (&self.grids, &self.order, self.rule, self.cross);
        let (visit_start, walls) = (&self.visit_start, &self.walls);
        let chunks = self.chunks.par_iter_mut().enumerate().map(|(c, ChunkScratch { pairs, runs: cache })| {
            pairs.clear();
            cache.clear();
            cache.resize_with(grids.len(), || (u64::MAX, StencilRuns::default()));
            let mut tests = 0u64;
            let range = c * CHUNK..((c + 1) * CHUNK).min(searchers);
            let mut rank = visit_start.partition_point(|&v| v <= range.start) - 1;
            for v in range {
                while v >= visit_start[rank + 1] {
                    rank += 1;
                }
                let (s, slot) = (order[rank], v - visit_start[rank]);
                let own = &grids[s];
                let i = own.bins.sorted[slot] as usize;
                let (xi, ri, idi) = (own.pos[slot], own.radius_of[slot], own.id[slot]);
                let paper_cut = |tg: &TypeGrid| match rule {
                    CutoffRule::SizeAware => 0.0,
                    CutoffRule::Paper => 1.5 * (tg.radius + grids[s].radius),
                };
                let q = Query { i, x: xi, r: ri, id: idi, skin };
                let wall_grids: &[usize] = if walls.is_empty() || p.inv_mass[i] == 0.0 { &[] } else { walls };
                // the grids walked by their 27-cell stencil, and those scanned over the ball
                let (stencil_grids, ball_grids) = match cross {
                    Cross::Up => (&order[rank..], &order[..0]),
                    Cross::Down => (&order[rank..=rank], &order[..rank]),
                };
                for &l in stencil_grids.iter().chain(wall_grids) {
                    let tg = &grids[l];
                    // Same type on a grid that allows it: the rest of the own cell and the
                    // forward half stencil (each pair once). Otherwise all 27 cells, and for
                    // the same type only partners with a greater id.
                    let half = l == s && tg.grid.half_stencil_ok();
                    let Some(at) = tg.grid.reach(xi) else {
                        continue; // beyond the grid's members by more than a cell
                    };
                    let cell = tg.grid.linear(at);
                    let (key, runs) = &mut cache[l];
                    if *key != (cell as u64) << 1 | half as u64 {
                        *key = (cell as u64) << 1 | half as u64;
                        if half {
                            runs.fill_forward(&tg.grid, &tg.bins.start, at);
                        } else {
                            runs.fill(&tg.grid, &tg.bins.start, at);
                        }
                    }
                    let own_rest = if half { (slot as u32 + 1, tg.bins.start[cell + 1]) } else { (0, 0) };
                    let cut = paper_cut(tg);
                    for r in std::iter::once(&own_rest).chain(&runs.runs[..runs.len]) {
                        for k in r.0 as usize..r.1 as usize {
                            tests += q.test(p, domain, tg, k, half || l != s || tg.id[k] > idi, cut, pairs);
                        }
                    }
                }
                for &l in ball_grids {
                    // a smaller type: every member within r_i + (its largest radius) + skin
                    let tg = &grids[l];
                    let cut = paper_cut(tg);
                    let rho = (ri + tg.radius + skin).max(cut);
                    tg.grid.for_each_run_in_ball(&tg.bins.start, xi, rho, |a, b| {
                        (a..b).for_each(|k| tests += q.test(p, domain, tg, k, true, cut, pairs))
                    });
                }
            }
            tests
        });
        let tests: u64 = crate::team::reduce(chunks, 0, |a, b| a + b);
        let found: Vec<&Vec<(u32, u32)>> = self.chunks.iter().map(|c| &c.pairs).collect();
        list.assemble_pairs(n, &found, &mut self.sort);
        BuildStats { candidate_tests: tests, pairs: list.pairs() as u64 }
    }
}

/// The searching particle of a pair test.
struct Query {
    i: usize,
    x: DVec3,
    r: f64,
    id: u32,
    skin: f64,
}

impl Query {
    /// Tests the partner in slot k of grid `tg` (when `fresh`: otherwise the pair is another
    /// particle's to find) and keeps it within its cutoff, under the lower stable id. Returns
    /// the tests made (0 or 1). A function, not a closure, so that it is inlined into both loops.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn test(
        &self,
        p: &Particles,
        domain: &Domain,
        tg: &TypeGrid,
        k: usize,
        fresh: bool,
        paper_cut: f64,
        pairs: &mut Vec<(u32, u32)>,
    ) -> u64 {
        let cut = (self.r + tg.radius_of[k] + self.skin).max(paper_cut);
        let d = domain.min_image(tg.pos[k] - self.x);
        if fresh & (d.length_squared() < cut * cut) {
            let j = tg.bins.sorted[k] as usize;
            if can_interact(p, self.i, j) {
                let (i, idj) = (self.i, tg.id[k]);
                pairs.push(if self.id < idj { (i as u32, j as u32) } else { (j as u32, i as u32) });
            }
        }
        fresh as u64
    }
}
