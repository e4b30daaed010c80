//! Calibrating the cost model on the running machine: the binnings a run's first builds try,
//! the translation of measured counts into the model's inputs, and the procedure behind
//! `polydem calibrate` (timed builds of every kind on given particles, and the fit of their
//! costs per counted operation, [`super::Calibration`]).

use super::calibration::{Calibration, FitQuality, BACKEND, FORMAT};
use crate::domain::Domain;
use crate::neighbor::{
    work_of_levels, BoxBinning, BoxCounts, BoxLayout, BoxedMultiGrid, BuildStats, CellGrid, Cross, CutoffRule,
    MultiGrid, NeighborList, NeighborSearch, SingleGrid, TypeMap,
};
use crate::particles::Particles;
use polydem_strategies::strategy::{Geometric, PerSpecies};
use polydem_strategies::{Binning, BinningStrategy, CostModel, Counts, PsdSample};
use std::time::Instant;

/// Binnings that vary the model's inputs without ever being slow: size levels of ratio 2
/// and √2 and one type per species. Coarser levels are no trial: a single grid over a
/// distribution of size ratio 3.5 already costs three normal builds (and a hundred at 8).
pub fn trial_binnings(global: &PsdSample) -> Vec<Vec<f64>> {
    let model = CostModel::default();
    let mut trials: Vec<Vec<f64>> = Vec::new();
    for edges in [
        Geometric { ratio: 2.0, max_types: 8 }.choose(global, &model).edges,
        Geometric { ratio: std::f64::consts::SQRT_2, max_types: 8 }.choose(global, &model).edges,
        PerSpecies.choose(global, &model).edges,
    ] {
        if !trials.contains(&edges) {
            trials.push(edges);
        }
    }
    trials
}

/// The counts of a global build with `edges` that follow from the radii and the binning alone
/// (particles binned, stencil visits, cells, grids; the tests and entries are the build's).
pub fn global_counts(global: &PsdSample, edges: &[f64], domain: &Domain, skin: f64) -> BoxCounts {
    let classes = global.classes(&Binning { edges: edges.to_vec() });
    let mut c = BoxCounts { grids: classes.len() as u64, ..BoxCounts::default() };
    for (m, class) in classes.iter().enumerate() {
        let n = class.count as u64;
        c.particles_binned += n;
        c.stencil_visits += n * (classes.len() - m) as u64;
        // the grid the global search builds for this class (or the single grid for one class)
        let members = if classes.len() == 1 { global.count() as usize } else { n as usize };
        c.grid_cells += CellGrid::new(domain, 2.0 * class.radius + skin, members).n_cells() as u64;
    }
    c
}

/// One timed list build of [`time_builds`]: the least seconds of its repeats.
#[derive(Clone, Debug)]
pub enum Timed {
    /// A bottom-up search with these edges, and its counts.
    Binned { edges: Vec<f64>, counts: Counts, seconds: f64 },
    /// The hierarchical grid on its own levels, and their predicted work (distance tests).
    Hierarchy { levels: Vec<f64>, work: f64, seconds: f64 },
    /// One box of a per-box build of `boxes` boxes, every box with these edges, and the box's
    /// counts.
    Boxed { edges: Vec<f64>, boxes: usize, counts: Counts, seconds: f64 },
    /// One box of a per-box build of `boxes` boxes, every box searched top-down on these
    /// levels: its counted work and the work the hierarchy's model predicts from the box's
    /// size histogram (distance tests), and its halo particles.
    BoxHierarchy { levels: Vec<f64>, boxes: usize, work: f64, predicted: f64, halo: f64, seconds: f64 },
}

impl Timed {
    pub fn seconds(&self) -> f64 {
        match self {
            Timed::Binned { seconds, .. }
            | Timed::Hierarchy { seconds, .. }
            | Timed::Boxed { seconds, .. }
            | Timed::BoxHierarchy { seconds, .. } => *seconds,
        }
    }
}

/// Largest predicted cost of a binned search, in units of the cheapest binning's, that is still
/// timed (a single grid over a wide size distribution can cost a hundred).
const TIMED_UP_TO: f64 = 8.0;

/// Times list builds of `p` (in the order given: sort it first, as a run does) with the
/// hierarchy, and with binnings of size levels a factor 2, √2 and 4 apart and one grid on
/// global grids and on per-box grids of 2, 3 and 4 boxes an axis (as far as the reach allows),
/// binned and (over more than one size) searched top-down on the hierarchy's levels. After one
/// untimed round, `repeats` rounds time every search once each, interleaved, so that a slow
/// spell of the machine falls on every kind alike; each keeps its least build (per box: the
/// boxes of the least build). A binning the default model predicts [`TIMED_UP_TO`] times
/// slower than the cheapest is not timed.
pub fn time_builds(p: &Particles, domain: &Domain, skin: f64, repeats: usize) -> Vec<Timed> {
    let reach = 2.0 * p.max_radius() + skin;
    let layout = BoxLayout::new(domain, f64::INFINITY, reach);
    let global = super::sample_boxes(p, &layout, (p.min_radius(), p.max_radius()), 32, skin).global;
    let mut layouts: Vec<BoxLayout> = Vec::new();
    for per_axis in [2.0, 3.0, 4.0] {
        let layout = BoxLayout::new(domain, domain.length().max_element() / per_axis, reach);
        if layout.n_boxes() > 1 && layouts.iter().all(|l| l.dims != layout.dims) {
            layouts.push(layout);
        }
    }
    let mut jobs: Vec<Job> = Vec::new();
    let boxes_of = |binning: BoxBinning, jobs: &mut Vec<Job>| {
        for layout in &layouts {
            let binnings = vec![binning.clone(); layout.n_boxes()];
            jobs.push(Job::boxes(BoxedMultiGrid::new(layout.clone()), binnings));
        }
    };
    if p.max_radius() > p.min_radius() * (1.0 + 1e-9) {
        let mut h = MultiGrid::hgrid();
        let (levels, work) = h.choose_levels(p, domain, skin);
        let (levels, work) = (levels.to_vec(), work);
        jobs.push(Job::global(Box::new(h), What::Hierarchy { levels: levels.clone(), work }));
        // boxes searched top-down on the domain's levels
        boxes_of(BoxBinning { edges: levels, cross: Cross::Down }, &mut jobs);
    }
    let model = CostModel::default();
    let mut binnings: Vec<Vec<f64>> = vec![Vec::new()];
    for ratio in [2.0, std::f64::consts::SQRT_2, 4.0] {
        let edges = Geometric { ratio, max_types: 8 }.choose(&global, &model).edges;
        if !binnings.contains(&edges) {
            binnings.push(edges);
        }
    }
    let predicted: Vec<f64> =
        binnings.iter().map(|e| model.predict(&Counts::estimate(&global, &Binning { edges: e.clone() }))).collect();
    let cheapest = predicted.iter().copied().fold(f64::INFINITY, f64::min);
    for (edges, &predicted) in binnings.iter().zip(&predicted) {
        if predicted > TIMED_UP_TO * cheapest {
            continue;
        }
        let search: Box<dyn NeighborSearch> = if edges.is_empty() {
            Box::new(SingleGrid::new(CutoffRule::SizeAware))
        } else {
            Box::new(MultiGrid::new(CutoffRule::SizeAware, TypeMap::RadiusEdges(edges.clone())))
        };
        jobs.push(Job::global(search, What::Binned(edges.clone())));
        boxes_of(BoxBinning::binned(edges.clone()), &mut jobs);
    }
    let mut list = NeighborList::default();
    for round in 0..=repeats.max(1) {
        for job in &mut jobs {
            job.time(p, domain, skin, &mut list, round > 0);
        }
    }
    let mut timed = Vec::new();
    for job in jobs {
        match job {
            Job::Global { what: What::Hierarchy { levels, work }, best, .. } => {
                timed.push(Timed::Hierarchy { levels, work, seconds: best })
            }
            Job::Global { what: What::Binned(edges), best, stats, .. } => {
                let c = BoxCounts {
                    candidate_tests: stats.candidate_tests,
                    pairs: stats.pairs,
                    ..global_counts(&global, &edges, domain, skin)
                };
                timed.push(Timed::Binned { edges, counts: counts(&c), seconds: best });
            }
            Job::Boxes { search, binnings, counts: boxes, .. } => {
                let (b, n) = (&binnings[0], binnings.len());
                let samples = (b.cross == Cross::Down).then(|| {
                    super::sample_boxes(p, search.layout(), (p.min_radius(), p.max_radius()), 32, skin).samples
                });
                for (k, c) in boxes.iter().enumerate().filter(|(_, c)| c.particles_binned > 0 && c.seconds > 0.0) {
                    let edges = b.edges.clone();
                    timed.push(match &samples {
                        None => Timed::Boxed { edges, boxes: n, counts: counts(c), seconds: c.seconds },
                        Some(samples) => {
                            let (work, halo) = (c.level_work().units(), c.halo_binned as f64);
                            let predicted = level_units(&samples[k], &edges, skin);
                            Timed::BoxHierarchy { levels: edges, boxes: n, work, predicted, halo, seconds: c.seconds }
                        }
                    });
                }
            }
        }
    }
    timed
}

/// The work the hierarchy's model predicts for a box's sample on these levels (distance tests).
pub fn level_units(sample: &PsdSample, levels: &[f64], skin: f64) -> f64 {
    let bins = sample.bins.iter().map(|b| (b.count, b.max_radius));
    work_of_levels(bins, levels, skin, sample.volume).units()
}

/// What a global search of [`time_builds`] is.
enum What {
    Hierarchy { levels: Vec<f64>, work: f64 },
    Binned(Vec<f64>),
}

/// One search [`time_builds`] times, and the least build it measured so far.
enum Job {
    Global { search: Box<dyn NeighborSearch>, what: What, best: f64, stats: BuildStats },
    Boxes { search: BoxedMultiGrid, binnings: Vec<BoxBinning>, best: f64, counts: Vec<BoxCounts> },
}

impl Job {
    fn global(search: Box<dyn NeighborSearch>, what: What) -> Self {
        Job::Global { search, what, best: f64::INFINITY, stats: BuildStats::default() }
    }

    fn boxes(search: BoxedMultiGrid, binnings: Vec<BoxBinning>) -> Self {
        Job::Boxes { search, binnings, best: f64::INFINITY, counts: Vec::new() }
    }

    /// One build; kept when `timed` and the least so far.
    fn time(&mut self, p: &Particles, domain: &Domain, skin: f64, list: &mut NeighborList, timed: bool) {
        let t = Instant::now();
        match self {
            Job::Global { search, best, stats, .. } => {
                let s = search.build(p, domain, skin, list);
                let seconds = t.elapsed().as_secs_f64();
                if timed && seconds < *best {
                    (*best, *stats) = (seconds, s);
                }
            }
            Job::Boxes { search, binnings, best, counts } => {
                search.build(p, domain, skin, binnings, list);
                let seconds = t.elapsed().as_secs_f64();
                if timed && seconds < *best {
                    *best = seconds;
                    counts.clear();
                    counts.extend(search.box_counts().copied());
                }
            }
        }
    }
}

/// Fits the costs per counted operation to timed builds: the binned ones by the cost model's
/// fit (relative residuals, non-negative), the hierarchy's one cost per unit of predicted
/// work by least squares in relative residuals. None without a binned build.
pub fn fit(timed: &[Timed], threads: usize, machine: String) -> Option<Calibration> {
    let (mut binned, mut boxes, mut hierarchy) = (Vec::new(), Vec::new(), Vec::new());
    let (mut box_hierarchy, mut box_predicted) = (Vec::new(), Vec::new());
    for t in timed {
        match t {
            Timed::Binned { counts, seconds, .. } => binned.push((*counts, *seconds)),
            Timed::Boxed { counts, seconds, .. } => boxes.push((*counts, *seconds)),
            Timed::Hierarchy { work, seconds, .. } if *work > 0.0 => hierarchy.push((*work, 0.0, *seconds)),
            Timed::BoxHierarchy { work, predicted, halo, seconds, .. } if *work > 0.0 && *predicted > 0.0 => {
                box_hierarchy.push((*work, *halo, *seconds));
                box_predicted.push((*predicted, *halo, *seconds));
            }
            Timed::Hierarchy { .. } | Timed::BoxHierarchy { .. } => {}
        }
    }
    let cost = CostModel::fit(&binned, &CostModel::default())?;
    // without a box timed (no domain wide enough for two), the global costs stand in
    let boxed = CostModel::fit(&boxes, &cost).unwrap_or(cost);
    // a box's hierarchy pays for its halo particles as a binned box does
    let per_halo = boxed.per_particle + boxed.per_halo;
    let per_unit = per_unit_fit(&hierarchy, 0.0).unwrap_or(cost.per_test);
    let box_per_unit = per_unit_fit(&box_hierarchy, per_halo);
    let box_per_predicted = per_unit_fit(&box_predicted, per_halo);
    let predicted_box = |w: f64, halo: f64| box_per_unit.unwrap_or(per_unit) * w + per_halo * halo;
    let mut errors: Vec<f64> = binned
        .iter()
        .map(|(c, t)| cost.predict(c) / t - 1.0)
        .chain(hierarchy.iter().map(|(w, _, t)| per_unit * w / t - 1.0))
        .chain(boxes.iter().map(|(c, t)| boxed.predict(c) / t - 1.0))
        .chain(box_hierarchy.iter().map(|&(w, halo, t)| predicted_box(w, halo) / t - 1.0))
        .map(f64::abs)
        .collect();
    errors.sort_by(f64::total_cmp);
    Some(Calibration {
        format: FORMAT,
        backend: BACKEND.into(),
        threads,
        machine,
        polydem: env!("CARGO_PKG_VERSION").into(),
        binned: Calibration::per_operation(&cost),
        boxed: Calibration::per_operation(&boxed),
        hierarchy_per_unit: per_unit,
        box_hierarchy_per_unit: box_per_unit,
        box_hierarchy_per_predicted_unit: box_per_predicted,
        fit: FitQuality {
            binned_builds: binned.len(),
            hierarchy_builds: hierarchy.len(),
            boxes: boxes.len(),
            box_hierarchies: box_hierarchy.len(),
            median_error: crate::stats::median(&errors).unwrap_or(0.0),
            max_error: errors.last().copied().unwrap_or(0.0),
        },
    })
}

/// The cost k of a unit of work that fits (work, halo particles, seconds) best in relative
/// residuals, each build's halo costing `per_halo` a particle: min Σ (k w/t' − 1)² with
/// t' = t − per_halo · halo (at least a tenth of t), so k = Σ (w/t') / Σ (w/t')². None
/// without a build.
fn per_unit_fit(builds: &[(f64, f64, f64)], per_halo: f64) -> Option<f64> {
    let (a, b) = builds.iter().fold((0.0, 0.0), |(a, b), &(w, halo, t)| {
        let x = w / (t - per_halo * halo).max(0.1 * t);
        (a + x, b + x * x)
    });
    (b > 0.0).then(|| a / b)
}

/// A box's measured counts as the cost model's inputs.
pub fn counts(c: &BoxCounts) -> Counts {
    Counts {
        candidate_tests: c.candidate_tests as f64,
        list_entries: c.pairs as f64,
        particles_binned: c.particles_binned as f64,
        halo_binned: c.halo_binned as f64,
        stencil_visits: c.stencil_visits as f64,
        grid_cells: c.grid_cells as f64,
        grids: c.grids as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_strategies::Binning;

    #[test]
    fn a_monodisperse_scene_has_one_trial() {
        let s = PsdSample::from_radii([1.0; 10], 1.0, 1.0, 32, 100.0, 0.1, vec![(1.0, 1.0)]);
        assert_eq!(trial_binnings(&s), vec![Binning::single().edges]);
    }
}
