//! Multi-grid search with a binning per box (the mechanism under the dynamic MGNS
//! controller): every box types its owned and halo particles by its own radius edges and
//! bins each type on a grid of its own over the box and its halo.
//!
//! Which particle finds a pair: order particles by (radius, id). A pair is found from its
//! smaller member, in that member's box, on the grid of the larger member's type there. The
//! one exception is a pair of owned particles of one type, found by the forward half
//! stencil as in the static search. Types are radius intervals, so a larger type holds only
//! larger particles; every pair is therefore found exactly once, whatever the neighboring
//! boxes' binnings, and a halo that reaches r_j + R_max + skin past the box holds every
//! partner an owned particle can have.
//!
//! A box may search its types top-down instead ([`Cross::Down`], the hierarchical grid's way):
//! each particle of a larger type, owned or halo, scans the smaller type's *owned* particles
//! within its reach. The pairs are the same ones (a smaller owned member, a larger member in
//! the box or its halo), found from the other side, so boxes of either kind tile the list.

use super::bins::{CellGrid, StencilRuns};
use super::boxes::BoxLayout;
use super::hgrid::LevelWork;
use super::{can_interact, BuildStats, Cross, NeighborList};
use crate::bucket::SortScratch;
use crate::chunks::CHUNK;
use crate::domain::Domain;
use crate::particles::Particles;
use glam::DVec3;
use rayon::prelude::*;

/// Counts of one box's build, the cost model's inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoxCounts {
    pub candidate_tests: u64,
    /// Owned plus halo particles binned.
    pub particles_binned: u64,
    /// Of those, the halo's.
    pub halo_binned: u64,
    /// Searching particles times the grids each searched.
    pub stencil_visits: u64,
    /// Cell rows scanned over the balls of a top-down search's reach (0 bottom-up).
    pub rows: u64,
    pub grid_cells: u64,
    pub grids: u64,
    /// List entries the box's owned particles found.
    pub pairs: u64,
    /// Wall-clock seconds of the box's binning and search.
    pub seconds: f64,
}

/// One box's search: the radius edges of its types (ascending; type k holds
/// [edges[k-1], edges[k])) and the side its types search each other from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoxBinning {
    pub edges: Vec<f64>,
    pub cross: Cross,
}

impl BoxBinning {
    /// Types by `edges`, searched bottom-up (the seed's multi-grid).
    pub fn binned(edges: Vec<f64>) -> Self {
        Self { edges, cross: Cross::Up }
    }
}

impl BoxCounts {
    /// The counts of a top-down build, as the hierarchy's model weighs them.
    pub fn level_work(&self) -> LevelWork {
        LevelWork {
            tests: self.candidate_tests as f64,
            rows: self.rows as f64,
            visits: self.stencil_visits as f64,
            cells: self.grid_cells as f64,
            grids: self.grids as f64,
            multi_particles: if self.grids > 1 { self.particles_binned as f64 } else { 0.0 },
        }
    }
}

/// One type's particles of one set (owned or halo), counting-sorted by cell, positions and
/// radii copied in that order so the pair loop reads memory in sequence.
#[derive(Debug, Default)]
struct Binned {
    start: Vec<u32>,
    pos: Vec<DVec3>,
    radius: Vec<f64>,
    id: Vec<u32>,
    index: Vec<u32>,
    /// Scratch of the sort, kept between builds.
    order: Vec<u32>,
    sort: SortScratch<u32>,
}

impl Binned {
    fn fill(&mut self, grid: &CellGrid, members: &[(u32, DVec3)], p: &Particles) {
        let items = |s: usize| {
            (s * CHUNK..((s + 1) * CHUNK).min(members.len()))
                .map(|k| (grid.linear(grid.coords(members[k].1)), k as u32))
        };
        crate::bucket::counting_sort(
            grid.n_cells(),
            members.len().div_ceil(CHUNK),
            items,
            &mut self.sort,
            &mut self.start,
            &mut self.order,
        );
        let sorted = || self.order.iter().map(|&k| members[k as usize]);
        self.pos.clear();
        self.pos.extend(sorted().map(|(_, x)| x));
        self.index.clear();
        self.index.extend(sorted().map(|(i, _)| i));
        self.radius.clear();
        self.radius.extend(self.index.iter().map(|&i| p.radius[i as usize]));
        self.id.clear();
        self.id.extend(self.index.iter().map(|&i| p.id[i as usize]));
    }

    fn len(&self) -> usize {
        self.pos.len()
    }

    /// Empties the set (a type left without members keeps no particle of an earlier build).
    fn clear(&mut self) {
        self.pos.clear();
        self.index.clear();
        self.radius.clear();
        self.id.clear();
    }
}

/// One type of one box.
#[derive(Debug)]
struct TypeSets {
    /// Largest radius of the type among the box's owned and halo particles.
    radius: f64,
    grid: CellGrid,
    owned: Binned,
    halo: Binned,
    /// Members before sorting: (particle index, position as this box sees it).
    owned_in: Vec<(u32, DVec3)>,
    halo_in: Vec<(u32, DVec3)>,
}

/// Everything one box keeps from build to build.
#[derive(Debug, Default)]
struct BoxGrids {
    types: Vec<TypeSets>,
    owned: Vec<(u32, DVec3)>,
    halo: Vec<(u32, DVec3)>,
    pairs: Vec<(u32, u32)>,
    counts: BoxCounts,
}

/// Per-box multi-grid search over a [`BoxLayout`].
#[derive(Debug)]
pub struct BoxedMultiGrid {
    layout: BoxLayout,
    boxes: Vec<BoxGrids>,
    /// The list assembly's sort scratch, kept between builds.
    sort: SortScratch<u32>,
}

impl BoxedMultiGrid {
    pub fn new(layout: BoxLayout) -> Self {
        let boxes = (0..layout.n_boxes()).map(|_| BoxGrids::default()).collect();
        Self { layout, boxes, sort: SortScratch::default() }
    }

    pub fn layout(&self) -> &BoxLayout {
        &self.layout
    }

    /// The counts of every box at the last build.
    pub fn box_counts(&self) -> impl ExactSizeIterator<Item = &BoxCounts> {
        self.boxes.iter().map(|b| &b.counts)
    }

    /// Builds `list` with every pair closer than r_i + r_j + skin, box `b` searching as
    /// `binnings[b]` says. The boxes must have been laid out for a reach of at least
    /// 2 R_max + skin.
    pub fn build(
        &mut self,
        p: &Particles,
        domain: &Domain,
        skin: f64,
        binnings: &[BoxBinning],
        list: &mut NeighborList,
    ) -> BuildStats {
        assert_eq!(binnings.len(), self.boxes.len(), "one binning per box");
        let n = p.len();
        let r_max = p.max_radius();
        for b in &mut self.boxes {
            b.owned.clear();
            b.halo.clear();
        }
        let layout = &self.layout;
        for i in 0..n {
            let x = p.pos[i];
            let c = layout.coords(x);
            self.boxes[layout.index(c)].owned.push((i as u32, x));
            let reach = p.radius[i] + r_max + skin;
            layout.for_each_halo(x, c, reach, |h| self.boxes[h.box_index].halo.push((i as u32, x + h.shift)));
        }
        let halo_width = 2.0 * r_max + skin;
        self.boxes.par_iter_mut().zip(binnings).enumerate().for_each(|(b, (bx, binning))| {
            let t = std::time::Instant::now();
            let (lo, hi) = layout.bounds(b);
            let region = extended(domain, lo, hi, halo_width);
            bx.bin(p, &region, skin, &binning.edges);
            bx.search(p, skin, binning.cross);
            bx.counts.seconds = t.elapsed().as_secs_f64();
        });
        let chunks: Vec<&Vec<(u32, u32)>> = self.boxes.iter().map(|b| &b.pairs).collect();
        list.assemble_pairs(n, &chunks, &mut self.sort);
        let tests = self.boxes.iter().map(|b| b.counts.candidate_tests).sum();
        BuildStats { candidate_tests: tests, pairs: list.pairs() as u64 }
    }
}

/// A box grown by the halo width, clipped to the domain on walled axes (particles pressed
/// past a wall land in the edge cells).
fn extended(domain: &Domain, lo: DVec3, hi: DVec3, w: f64) -> Domain {
    let pick = |a: usize, v: f64, bound: f64, lower: bool| {
        if domain.periodic[a] {
            v
        } else if lower {
            v.max(bound)
        } else {
            v.min(bound)
        }
    };
    let (lo, hi) = (lo - DVec3::splat(w), hi + DVec3::splat(w));
    let lo = DVec3::from([0, 1, 2].map(|a| pick(a, lo[a], domain.lo[a], true)));
    let hi = DVec3::from([0, 1, 2].map(|a| pick(a, hi[a], domain.hi[a], false)));
    Domain::new(lo, hi, [false; 3])
}

impl BoxGrids {
    /// Types the box's owned and halo particles by `edges` and bins every type.
    fn bin(&mut self, p: &Particles, region: &Domain, skin: f64, edges: &[f64]) {
        let n_types = edges.len() + 1;
        let type_of = |i: u32| edges.partition_point(|&e| e <= p.radius[i as usize]);
        self.types.truncate(n_types);
        while self.types.len() < n_types {
            self.types.push(TypeSets {
                radius: 0.0,
                grid: CellGrid::with_budget(region, region.length().max_element(), 1),
                owned: Binned::default(),
                halo: Binned::default(),
                owned_in: Vec::new(),
                halo_in: Vec::new(),
            });
        }
        for ts in &mut self.types {
            ts.owned_in.clear();
            ts.halo_in.clear();
            ts.radius = 0.0;
        }
        for &m in &self.owned {
            let ts = &mut self.types[type_of(m.0)];
            ts.owned_in.push(m);
            ts.radius = ts.radius.max(p.radius[m.0 as usize]);
        }
        for &m in &self.halo {
            let ts = &mut self.types[type_of(m.0)];
            ts.halo_in.push(m);
            ts.radius = ts.radius.max(p.radius[m.0 as usize]);
        }
        let mut counts = BoxCounts::default();
        for ts in &mut self.types {
            let members = ts.owned_in.len() + ts.halo_in.len();
            if members == 0 {
                ts.owned.clear();
                ts.halo.clear();
                continue;
            }
            // a box's grid needs no cell floor: a few cells per member bound its cost
            ts.grid = CellGrid::with_budget(region, 2.0 * ts.radius + skin, 4 * members + 27);
            ts.owned.fill(&ts.grid, &ts.owned_in, p);
            ts.halo.fill(&ts.grid, &ts.halo_in, p);
            counts.particles_binned += members as u64;
            counts.halo_binned += ts.halo_in.len() as u64;
            counts.grid_cells += ts.grid.n_cells() as u64;
            counts.grids += 1;
        }
        self.counts = counts;
    }

    /// Finds the pairs of the box's owned particles (see the module notes for who finds what).
    fn search(&mut self, p: &Particles, skin: f64, cross: Cross) {
        self.pairs.clear();
        let (types, pairs) = (&self.types, &mut self.pairs);
        let mut runs = StencilRuns::default();
        let (mut tests, mut visits, mut rows) = (0u64, 0u64, 0u64);
        let all = |_: f64, _: u32| true;
        let filled = |t: &&TypeSets| t.owned.len() + t.halo.len() > 0;
        for (s, ts) in types.iter().enumerate() {
            let larger: Vec<&TypeSets> = types[s + 1..].iter().filter(filled).collect();
            visits += ts.owned.len() as u64;
            for k in 0..ts.owned.len() {
                let q =
                    Query { x: ts.owned.pos[k], r: ts.owned.radius[k], id: ts.owned.id[k], i: ts.owned.index[k], skin };
                let mut out = Found { p, tests: &mut tests, pairs };
                // own type, owned: the rest of the own cell and the forward half stencil
                let c = ts.grid.coords(q.x);
                let cell = ts.grid.linear(c);
                out.scan(&ts.owned, (k as u32 + 1, ts.owned.start[cell + 1]), &q, all);
                runs.fill_forward(&ts.grid, &ts.owned.start, c);
                for &r in &runs.runs[..runs.len] {
                    out.scan(&ts.owned, r, &q, all);
                }
                // own type, halo: the whole stencil, partners after this particle in the order
                runs.fill(&ts.grid, &ts.halo.start, c);
                let after = |rj: f64, idj: u32| rj > q.r || (rj == q.r && idj > q.id);
                for &r in &runs.runs[..runs.len] {
                    out.scan(&ts.halo, r, &q, after);
                }
                if cross == Cross::Down {
                    continue;
                }
                // larger types: every partner
                visits += larger.len() as u64;
                for tl in &larger {
                    let c = tl.grid.coords(q.x);
                    for set in [&tl.owned, &tl.halo] {
                        runs.fill(&tl.grid, &set.start, c);
                        for &r in &runs.runs[..runs.len] {
                            out.scan(set, r, &q, all);
                        }
                    }
                }
            }
            if cross == Cross::Up || ts.owned.len() == 0 {
                continue;
            }
            // top-down: every larger particle, owned or halo, scans this type's owned ones
            // within its reach
            for tl in &larger {
                for set in [&tl.owned, &tl.halo] {
                    visits += set.len() as u64;
                    for k in 0..set.len() {
                        let q = Query { x: set.pos[k], r: set.radius[k], id: set.id[k], i: set.index[k], skin };
                        let mut out = Found { p, tests: &mut tests, pairs };
                        let rho = q.r + ts.radius + skin;
                        ts.grid.for_each_run_in_ball(&ts.owned.start, q.x, rho, |a, b| {
                            rows += 1;
                            out.scan(&ts.owned, (a as u32, b as u32), &q, all);
                        });
                    }
                }
            }
        }
        self.counts.candidate_tests = tests;
        self.counts.stencil_visits = visits;
        self.counts.rows = rows;
        self.counts.pairs = pairs.len() as u64;
    }
}

/// The searching particle.
struct Query {
    x: DVec3,
    r: f64,
    id: u32,
    i: u32,
    skin: f64,
}

/// Where a search puts what it finds.
struct Found<'a> {
    p: &'a Particles,
    tests: &'a mut u64,
    pairs: &'a mut Vec<(u32, u32)>,
}

impl Found<'_> {
    /// Tests the partners `range` of `set` that `accept` lets through.
    #[inline(always)]
    fn scan(&mut self, set: &Binned, range: (u32, u32), q: &Query, accept: impl Fn(f64, u32) -> bool) {
        for j in range.0 as usize..range.1 as usize {
            let (rj, idj) = (set.radius[j], set.id[j]);
            if !accept(rj, idj) {
                continue;
            }
            *self.tests += 1;
            let cut = q.r + rj + q.skin;
            let jj = set.index[j];
            if (set.pos[j] - q.x).length_squared() < cut * cut && can_interact(self.p, q.i as usize, jj as usize) {
                self.pairs.push(if q.id < idj { (q.i, jj) } else { (jj, q.i) });
            }
        }
    }
}
