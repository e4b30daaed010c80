//! The dynamic MGNS controller (the seed's §6 future work): every K list builds it samples
//! the size distribution of every box, asks a [`BinningStrategy`] for each box's binning,
//! and regrids a box (like AMR regridding) only when its calibrated cost model predicts a
//! gain beyond a hysteresis threshold. When every box would use the same binning, or boxes
//! do not pay for their halos, the domain is searched as one box on global grids: the
//! solver skips what the scene does not need.
//!
//! A static binning (`neighbor.binning` with `multi-grid`) is the same machinery with one
//! decision at the first build.

pub mod calibrate;
pub mod calibration;
mod closed_loop;
mod hierarchy;
pub mod litmus;
mod sample;
mod snapshot;

pub use crate::neighbor::{write_decisions, ControllerReport, Decision, Scope, Why};
pub use calibration::Calibration;
pub use closed_loop::{Checked, Loop, Measured, Pending};
pub use hierarchy::{SearchKind, Switch};
pub use sample::{sample_boxes, BoxSamples};
pub use snapshot::ControllerSnapshot;

use crate::domain::Domain;
use crate::neighbor::{
    levels_of_histogram, BoxBinning, BoxCounts, BoxLayout, BoxedMultiGrid, BuildStats, Cross, CutoffRule, MultiGrid,
    NeighborList, NeighborSearch, SearchReport, SingleGrid, TypeMap,
};
use crate::particles::Particles;
use polydem_strategies::{Binning, BinningStrategy, CostModel, Counts, PsdSample, Registration, Settings};
use std::collections::VecDeque;
use std::time::Instant;

/// Default box edge in units of the largest cutoff 2 R_max + skin: halos then add about
/// (1 + 2/8)³ − 1 ≈ 95% of the box's particles at most (less for small ones, whose reach is
/// shorter), while boxes stay small enough to follow a layered or segregating scene.
pub const DEFAULT_BOX_CUTOFFS: f64 = 8.0;

/// A decision that changes nothing doubles the builds to the next, by default up to this many
/// times `every`: a steady scene is not resampled every `every` builds, a changing one is.
pub const DEFAULT_LONGEST_INTERVAL: u64 = 8;

/// Observations kept for refitting the cost model (the newest ones).
const MAX_OBSERVATIONS: usize = 4096;

/// How the controller works.
#[derive(Clone, Debug)]
pub struct ControllerConfig {
    pub strategy: &'static Registration,
    /// The strategy's checked settings; its `max_types` caps every binning it chooses.
    pub settings: Settings,
    /// Decide every this many list builds; 0 decides once, at the first build (static).
    pub every: u64,
    /// The most builds between decisions: a decision that changes nothing doubles the builds
    /// to the next, up to this (`every`: a fixed interval).
    pub every_max: u64,
    /// Regrid a box only when the predicted gain exceeds this fraction of its current cost.
    pub hysteresis: f64,
    /// Box edge (m); `None`: [`DEFAULT_BOX_CUTOFFS`] largest cutoffs; infinite: one box.
    pub box_size: Option<f64>,
    /// Log bins of the radius histogram each box is sampled into.
    pub histogram_bins: usize,
    /// Calibrate the cost model on the running machine: the first list builds of the run
    /// use a few trial binnings on global grids; every build's counts and time are then
    /// observations that refine the fit.
    pub calibrate: bool,
    /// Where per-box grids are used (`neighbor.controller.grids`).
    pub grids: GridChoice,
    /// Costs loaded from a calibration file: then the model is not fitted to wall-clock
    /// times, no trial is made, and every decision follows from counts (reproducible).
    pub calibration: Option<Calibration>,
}

/// Where the controller uses per-box grids.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GridChoice {
    /// Only where the cost model says they pay for their halos.
    #[default]
    Auto,
    /// Always, even where one global binning is predicted cheaper (for studies and tests of
    /// the per-box machinery).
    PerBox,
}

impl ControllerConfig {
    /// The dynamic controller running `strategy` per box.
    pub fn dynamic(strategy: &'static Registration, settings: Settings) -> Self {
        Self {
            strategy,
            settings,
            every: 10,
            every_max: DEFAULT_LONGEST_INTERVAL * 10,
            hysteresis: 0.10,
            box_size: None,
            histogram_bins: 32,
            calibrate: true,
            grids: GridChoice::Auto,
            calibration: None,
        }
    }

    /// One binning for the whole domain, chosen at the first build: calibrated only for a
    /// strategy that chooses by the cost model.
    pub fn fixed(strategy: &'static Registration, settings: Settings) -> Self {
        let calibrate = strategy.reads_cost;
        Self { every: 0, box_size: Some(f64::INFINITY), calibrate, ..Self::dynamic(strategy, settings) }
    }

    pub fn is_dynamic(&self) -> bool {
        self.every > 0
    }

    /// Decides from counts and the loaded costs alone (a calibration file is loaded).
    fn predictive(&self) -> bool {
        self.calibration.is_some()
    }
}

/// The controller's grids, set up at the first build (they need the particles).
struct Grids {
    boxed: BoxedMultiGrid,
    /// Each box's binning, and whether it is searched bottom-up or as a hierarchy.
    edges: Vec<BoxBinning>,
    /// The binning of the global grids when they are in use.
    uniform: Option<Vec<f64>>,
    /// The binning last chosen for the domain as a whole, in use or not (the particle types
    /// of the output).
    global_edges: Vec<f64>,
    single: SingleGrid,
    multi: MultiGrid,
    /// The hierarchical grid, which a dynamic controller may search its global grids with.
    hgrid: MultiGrid,
    /// The counts of a global build that do not change between decisions (particles binned,
    /// stencil visits, cells, grids: they follow from the radii and the binning).
    uniform_counts: BoxCounts,
    /// The whole domain's size distribution (radii never change).
    global: PsdSample,
    range: (f64, f64),
}

impl Grids {
    /// Searches the domain on global grids with `edges`.
    fn set_uniform(&mut self, edges: Vec<f64>, domain: &Domain, skin: f64) {
        if self.uniform.as_ref() != Some(&edges) {
            self.multi = MultiGrid::new(CutoffRule::SizeAware, TypeMap::RadiusEdges(edges.clone()));
        }
        self.uniform_counts = calibrate::global_counts(&self.global, &edges, domain, skin);
        self.edges = vec![BoxBinning::binned(edges.clone()); self.edges.len()];
        self.global_edges = edges.clone();
        self.uniform = Some(edges);
    }
}

/// A neighbor search whose binning a strategy chooses and the controller adapts.
pub struct Controlled {
    config: ControllerConfig,
    strategy: Box<dyn BinningStrategy>,
    grids: Option<Grids>,
    cost: CostModel,
    observations: VecDeque<(Counts, f64)>,
    builds: u64,
    step: u64,
    decisions: Vec<Decision>,
    report: ControllerReport,
    /// Binnings of the calibration builds still to come (in reverse order).
    trials: Vec<Vec<f64>>,
    /// Whether the global grids are searched binned or as the hierarchical grid.
    kind: SearchKind,
    /// The closed loops of every box's binning, of the choice of per-box grids and of the
    /// global binning.
    loops: Vec<Loop>,
    scope_loop: Loop,
    global_loop: Loop,
    /// The recent global builds (binned or hierarchical).
    last_global: Vec<Measured>,
    /// Builds (after the trials) between the last decision and the next, and the build of
    /// the next.
    interval: u64,
    next_control: u64,
}

impl Controlled {
    pub fn new(mut config: ControllerConfig) -> Self {
        let strategy = (config.strategy.build)(&config.settings);
        let report = ControllerReport {
            strategy: config.strategy.name.into(),
            calibrated_for: config.calibration.as_ref().map(|c| {
                let threads = if c.threads == 1 { "1 thread".to_string() } else { format!("{} threads", c.threads) };
                format!("{}, {threads}, {}", c.backend, c.machine)
            }),
            ..Default::default()
        };
        let cost = config.calibration.as_ref().map_or_else(CostModel::default, Calibration::cost_model);
        config.calibrate &= config.calibration.is_none();
        Self {
            config,
            strategy,
            grids: None,
            cost,
            observations: VecDeque::new(),
            builds: 0,
            step: 0,
            decisions: Vec::new(),
            report,
            trials: Vec::new(),
            kind: SearchKind::default(),
            loops: Vec::new(),
            scope_loop: Loop::default(),
            global_loop: Loop::default(),
            last_global: Vec::new(),
            interval: 0,
            next_control: 0,
        }
    }

    /// Every decision so far, in order.
    pub fn decisions(&self) -> &[Decision] {
        &self.decisions
    }

    /// The radius edges of the domain-wide binning last chosen (the global grids' when they
    /// are in use); `None` before the first build.
    pub fn global_binning(&self) -> Option<&[f64]> {
        self.grids.as_ref().map(|g| g.global_edges.as_slice())
    }

    /// The report of the run so far.
    pub fn summary(&self) -> ControllerReport {
        let mut r = self.report.clone();
        r.builds = self.builds;
        r.cost_model = self.cost.coefficients();
        if let Some(g) = &self.grids {
            r.boxes = g.boxed.layout().n_boxes();
            r.box_dims = g.boxed.layout().dims;
            r.final_types = g.edges.iter().map(|e| e.edges.len() + 1).collect();
        }
        r
    }

    fn setup(&mut self, p: &Particles, domain: &Domain, skin: f64) -> Grids {
        let reach = 2.0 * p.max_radius() + skin;
        let edge = self.config.box_size.unwrap_or(DEFAULT_BOX_CUTOFFS * reach);
        let layout = BoxLayout::new(domain, edge, reach);
        let n = layout.n_boxes();
        self.loops = vec![Loop::default(); n];
        let range = (p.min_radius(), p.max_radius());
        let global = sample_boxes(p, &layout, range, self.config.histogram_bins, skin).global;
        let mut g = Grids {
            boxed: BoxedMultiGrid::new(layout),
            edges: vec![BoxBinning::default(); n],
            uniform: None,
            global_edges: Vec::new(),
            single: SingleGrid::new(CutoffRule::SizeAware),
            multi: MultiGrid::new(CutoffRule::SizeAware, TypeMap::RadiusEdges(Vec::new())),
            hgrid: MultiGrid::hgrid(),
            uniform_counts: BoxCounts::default(),
            global,
            range,
        };
        g.set_uniform(Vec::new(), domain, skin);
        g
    }

    /// Samples every box, chooses binnings and decides between per-box and global grids, each
    /// box and the choice of grids in its closed loop (`closed_loop`); true when the grids
    /// changed.
    fn control(&mut self, p: &Particles, domain: &Domain, skin: f64) -> bool {
        // binned searches measured (or predicted) 3x slower than the hierarchy in use: no binning,
        // global or per box, searched bottom-up as well, is worth choosing (sampling and an
        // optimizer call each), and boxes searched as hierarchies cost the global one plus
        // their halos; a retry of the binned search measures the last one chosen
        let kind = self.kind;
        if self.config.grids == GridChoice::Auto
            && kind.hierarchy
            && kind.binned_s.zip(kind.hierarchy_s).is_some_and(|(b, h)| b > hierarchy::RULED_OUT * h)
        {
            return false;
        }
        let t = Instant::now();
        let first = self.report.controls == 0;
        let (box_cost, every) = (self.box_cost(), self.config.every);
        let g = self.grids.as_ref().expect("grids are set up before the first control");
        let s = sample_boxes(p, g.boxed.layout(), g.range, self.config.histogram_bins, skin);
        if let Some(fit) = CostModel::fit(self.observations.make_contiguous(), &self.cost) {
            // (a loaded calibration keeps no observations: its costs stay as they are)
            self.cost = fit;
        }
        let (per_unit, (_, box_per_unit)) = (self.hierarchy_per_unit(), self.box_hierarchy_per_unit());
        let g = self.grids.as_mut().expect("set up");
        let (cost, h) = (self.cost, self.config.hysteresis);
        // a box may be searched as a hierarchy where the domain may (more than one size)
        let levels_allowed = self.config.is_dynamic() && g.range.1 > g.range.0 * (1.0 + 1e-9);
        // one box's build on per-box grids (its halo binned too), or its share of a global one
        let predict = |sample: &PsdSample, edges: &[f64], halo: u64| {
            let mut c = Counts::estimate(sample, &Binning { edges: edges.to_vec() });
            c.particles_binned += halo as f64;
            c.halo_binned = halo as f64;
            if halo > 0 {
                box_cost.predict(&c)
            } else {
                cost.predict(&c)
            }
        };
        // a box searched as a hierarchy: its levels' work, and its halo binned
        let bins = |sample: &PsdSample| sample.bins.iter().map(|b| (b.count, b.max_radius)).collect::<Vec<_>>();
        let halo_cost = |halo: u64| halo as f64 * (box_cost.per_particle + box_cost.per_halo);
        let predict_box = |sample: &PsdSample, binning: &BoxBinning, halo: u64| match binning.cross {
            Cross::Up => predict(sample, &binning.edges, halo),
            Cross::Down => box_per_unit * calibrate::level_units(sample, &binning.edges, skin) + halo_cost(halo),
        };
        // the strategy's binning capped at max_types types, whatever it returns: the lowest
        // edges stay, so the largest types (usually the fewest particles) merge, and every
        // type stays non-empty
        let (strategy, max_types) = (&self.strategy, self.config.settings.max_types());
        let choose = |sample: &PsdSample| {
            let mut edges = strategy.choose(sample, &cost).edges;
            edges.truncate(max_types - 1);
            edges
        };
        // the binning of the domain as one box, kept unless a new one gains more than h
        let was_per_box = g.uniform.is_none();
        let current_uniform = g.global_edges.clone();
        let proposed_uniform = choose(&s.global);
        let uniform_raw = |e: &[f64]| s.samples.iter().map(|b| predict(b, e, 0)).sum::<f64>();
        // the recent binned global builds measured against the model's prediction of them now
        let correction = self.global_loop.correct(!was_per_box, uniform_raw(&current_uniform));
        let uniform_held = self.global_loop.held();
        let uniform =
            if first || (!uniform_held && uniform_raw(&proposed_uniform) < (1.0 - h) * uniform_raw(&current_uniform)) {
                proposed_uniform.clone()
            } else {
                current_uniform.clone()
            };
        let mut rows = Vec::with_capacity(s.samples.len());
        let mut proposed = Vec::with_capacity(s.samples.len());
        let mut predictions = Vec::with_capacity(s.samples.len());
        let mut boxed_total = 0.0;
        let uniform_binning = BoxBinning::binned(uniform.clone());
        for (b, sample) in s.samples.iter().enumerate() {
            let l = &mut self.loops[b];
            let current = if was_per_box { &g.edges[b] } else { &uniform_binning };
            // the strategy's binning, or the box's own hierarchy where that is predicted cheaper
            let binned = BoxBinning::binned(choose(sample));
            let raw_binned = predict_box(sample, &binned, s.halo[b]);
            let levels = levels_allowed
                .then(|| levels_of_histogram(bins(sample).into_iter(), skin, sample.volume))
                .flatten()
                .map(|(edges, work)| {
                    (BoxBinning { edges, cross: Cross::Down }, box_per_unit * work.units() + halo_cost(s.halo[b]))
                })
                .filter(|l| l.1 < raw_binned);
            let (chosen, raw_after) = levels.unwrap_or((binned, raw_binned));
            let raw_before = predict_box(sample, current, s.halo[b]);
            // the box's recent builds measured against the model's prediction of them now
            let correction = l.correct(was_per_box, raw_before);
            let (before, after) = (raw_before * correction, raw_after * correction);
            let held = l.held();
            let regrid = !held && (first || after < (1.0 - h) * before);
            let edges = if regrid { chosen.clone() } else { current.clone() };
            boxed_total += if regrid { after } else { before };
            predictions.push(if regrid { after } else { before });
            rows.push(Decision {
                step: self.step,
                build: self.builds,
                scope: Scope::Box(b),
                particles: sample.count() as u64,
                halo: s.halo[b],
                regrid: was_per_box && edges != g.edges[b],
                why: if held {
                    Why::Held
                } else if edges != *current {
                    Why::Regrid
                } else {
                    Why::Kept
                },
                proposed_cross: chosen.cross,
                proposed: chosen.edges,
                cross: edges.cross,
                edges: edges.edges.clone(),
                predicted_before_s: before,
                predicted_after_s: after,
                measured_before_s: l.last().filter(|_| was_per_box).map(|m| m.0),
                measured_after_s: None,
                counted_before_s: l.last().filter(|_| was_per_box).map(|m| m.1),
                counted_after_s: None,
            });
            proposed.push(edges);
        }
        // per-box grids only where they pay for their halos: otherwise one global search, binned
        // or (where the domain may be searched so) the hierarchy
        let uniform_total = uniform_raw(&uniform) * correction;
        let hierarchy_total =
            if levels_allowed { per_unit * g.hgrid.choose_levels(p, domain, skin).1 } else { f64::INFINITY };
        let global_best = uniform_total.min(hierarchy_total);
        let all_equal = proposed.windows(2).all(|w| w[0] == w[1]);
        let per_box_held = self.scope_loop.held();
        // the boxes' corrections are in their own loops; the per-box search's own (the halos
        // gathered, the list assembled) in the scope's: its recent builds against the boxes' sum
        let boxes_measured = self.loops.iter().map(|l| l.last().map(|m| m.2)).sum::<Option<f64>>();
        let scope_correction =
            self.scope_loop.correct(was_per_box && boxes_measured.is_some(), boxes_measured.unwrap_or(0.0));
        let boxed_predicted = boxed_total * scope_correction;
        let pays = proposed.len() > 1 && !all_equal && boxed_predicted < (1.0 - h) * global_best;
        let forced = self.config.grids == GridChoice::PerBox;
        let use_boxes = forced || (pays && (was_per_box || !per_box_held));
        let mut regrids = 0;
        let row0 = self.decisions.len();
        for (b, (mut row, predicted)) in rows.into_iter().zip(predictions).enumerate() {
            if use_boxes {
                row.regrid = proposed[b] != g.edges[b];
                regrids += row.regrid as u64;
                // a regrid from a measured binning may go back to it
                let revert_to = (row.regrid && was_per_box)
                    .then(|| self.loops[b].last().map(|m| (g.edges[b].clone(), m.2)))
                    .flatten();
                self.loops[b].pending = Some(Pending::new(row0 + b, predicted, revert_to, every));
                if row.regrid {
                    // the recent builds measured the binning left
                    self.loops[b].forget();
                }
            } else {
                row.edges.clone_from(&uniform);
                row.cross = Cross::Up;
                row.regrid = false;
                if row.why != Why::Held {
                    row.why = Why::GlobalGrids;
                }
            }
            self.decisions.push(row);
        }
        let last = closed_loop::least(&self.last_global);
        let scope_row = self.decisions.len();
        let switched = use_boxes != was_per_box;
        let uniform_changed = !use_boxes && uniform != current_uniform;
        self.decisions.push(Decision {
            step: self.step,
            build: self.builds,
            scope: if use_boxes { Scope::PerBox } else { Scope::Global },
            particles: p.len() as u64,
            halo: s.halo.iter().sum(),
            proposed: proposed_uniform,
            proposed_cross: Cross::Up,
            edges: if use_boxes { Vec::new() } else { uniform.clone() },
            cross: Cross::Up,
            regrid: switched || uniform_changed,
            why: if switched || uniform_changed || first {
                Why::Regrid
            } else if (pays && per_box_held) || uniform_held {
                Why::Held
            } else {
                Why::Kept
            },
            predicted_before_s: global_best,
            predicted_after_s: boxed_predicted,
            measured_before_s: last.map(|m| m.0),
            measured_after_s: None,
            counted_before_s: last.map(|m| m.1),
            counted_after_s: None,
        });
        if switched {
            // the recent builds measured the search left
            if use_boxes {
                self.scope_loop.forget();
                self.loops.iter_mut().for_each(Loop::forget);
            } else {
                self.global_loop.forget();
            }
        }
        if use_boxes {
            // per-box grids chosen over a measured global search may go back to it
            let revert_to = (switched && !forced).then(|| last.map(|m| (uniform_binning.clone(), m.2))).flatten();
            self.scope_loop.pending = Some(Pending::new(scope_row, boxed_predicted, revert_to, every));
            g.edges = proposed;
            g.uniform = None;
            g.global_edges = uniform;
        } else {
            // a new global binning over a measured one may go back to it
            let revert_to = uniform_changed
                .then(|| self.global_loop.last().map(|m| (BoxBinning::binned(current_uniform.clone()), m.2)))
                .flatten();
            self.global_loop.pending = Some(Pending::new(scope_row, uniform_total, revert_to, every));
            if uniform_changed {
                // the recent builds measured the binning left
                self.global_loop.forget();
            }
            g.set_uniform(uniform, domain, skin);
        }
        self.report.regrids += regrids;
        self.report.controls += 1;
        self.report.overhead_s += t.elapsed().as_secs_f64();
        regrids > 0 || switched || uniform_changed
    }

    /// The cost model of one box of per-box grids: the calibration's, or the one fitted to
    /// every build.
    fn box_cost(&self) -> CostModel {
        self.config.calibration.as_ref().map_or(self.cost, Calibration::boxed_model)
    }

    /// Seconds per unit of a hierarchy's predicted work (distance tests): the calibration's,
    /// or the fitted cost of a distance test.
    fn hierarchy_per_unit(&self) -> f64 {
        self.config.calibration.as_ref().map_or(self.cost.per_test, |c| c.hierarchy_per_unit)
    }

    /// ... of one box searched as a hierarchy, per unit of its counted work and of the work
    /// predicted from its sample.
    fn box_hierarchy_per_unit(&self) -> (f64, f64) {
        self.config.calibration.as_ref().map_or((self.cost.per_test, self.cost.per_test), |c| {
            (c.box_hierarchy_per_unit(), c.box_hierarchy_per_predicted_unit())
        })
    }

    /// Of a build's (wall-clock, counted) seconds, the one the loops compare.
    fn compared(&self) -> impl Fn((f64, f64)) -> f64 + Copy {
        let predictive = self.config.predictive();
        move |(wall, counted)| if predictive { counted } else { wall }
    }
}

/// Keeps measured counts and times (of every box of a per-box build, or of a global build)
/// for the next refit.
fn observe<'a>(observations: &mut VecDeque<(Counts, f64)>, counts: impl Iterator<Item = &'a BoxCounts>) {
    for c in counts {
        if c.seconds > 0.0 && c.particles_binned > 0 {
            observations.push_back((calibrate::counts(c), c.seconds));
        }
    }
    while observations.len() > MAX_OBSERVATIONS {
        observations.pop_front();
    }
}

impl NeighborSearch for Controlled {
    fn name(&self) -> &'static str {
        if self.config.is_dynamic() {
            "dynamic"
        } else {
            "multi-grid"
        }
    }

    fn set_step(&mut self, step: u64) {
        self.step = step;
    }

    fn report(&self) -> Option<SearchReport<'_>> {
        Some(SearchReport {
            summary: self.summary(),
            decisions: &self.decisions,
            global_binning: self.global_binning(),
        })
    }

    fn snapshot(&self) -> Option<Vec<u8>> {
        let mut w = crate::codec::Writer::default();
        w.put(&Controlled::snapshot(self));
        Some(w.into_inner())
    }

    fn restore(&mut self, state: &[u8], p: &Particles, domain: &Domain, skin: f64) -> Result<(), String> {
        let mut r = crate::codec::Reader::new(state);
        let s = r.get()?;
        r.finish()?;
        Controlled::restore(self, s, p, domain, skin)
    }

    fn build(&mut self, p: &Particles, domain: &Domain, skin: f64, list: &mut NeighborList) -> BuildStats {
        if self.grids.is_none() {
            let t = Instant::now();
            let grids = self.setup(p, domain, skin);
            if self.config.calibrate {
                self.trials = calibrate::trial_binnings(&grids.global);
                self.trials.reverse();
            }
            self.grids = Some(grids);
            self.report.overhead_s += t.elapsed().as_secs_f64();
        }
        let g = self.grids.as_mut().expect("set up");
        // a dynamic controller may search a polydisperse domain's global grids as the hierarchy
        let hierarchy_allowed = self.config.is_dynamic() && g.range.1 > g.range.0 * (1.0 + 1e-9);
        let auto = self.config.grids == GridChoice::Auto;
        let predictive = self.config.predictive();
        // the predicted seconds of a global build with this binning (the cost model as fitted so far)
        let (global, cost) = (&g.global, self.cost);
        let predict = |edges: &[f64]| cost.predict(&Counts::estimate(global, &Binning { edges: edges.to_vec() }));
        if hierarchy_allowed && auto && self.builds == 0 && !predictive {
            // the hierarchy's first build comes first, so that no trial it rules out is made
            self.kind.hierarchy = true;
        }
        let first_hierarchy = hierarchy_allowed && auto && self.kind.hierarchy_s.is_none() && self.kind.hierarchy;
        let mut trial = None;
        if !first_hierarchy {
            while let Some(t) = self.trials.pop() {
                let ruled_out =
                    hierarchy_allowed && self.kind.hierarchy_s.is_some_and(|h| predict(&t) > hierarchy::RULED_OUT * h);
                if !ruled_out {
                    trial = Some(t);
                    break;
                }
            }
        }
        let calibrating = if first_hierarchy {
            self.report.trial_builds += 1;
            false
        } else if let Some(trial) = trial {
            // a calibration build: a real build of the run, on global grids with a trial binning
            g.set_uniform(trial, domain, skin);
            self.report.trial_builds += 1;
            true
        } else {
            let since = self.builds - self.report.trial_builds;
            if since == 0 || (self.config.every > 0 && since >= self.next_control) {
                let mut changed = self.control(p, domain, skin);
                if predictive && hierarchy_allowed && auto {
                    changed |= self.choose_kind(p, domain, skin);
                }
                // a decision that changed nothing doubles the interval to the next, up to
                // every_max builds; a change restores it
                let every = self.config.every;
                self.interval = if changed || since == 0 {
                    every
                } else {
                    (2 * self.interval).min(self.config.every_max.max(every))
                };
                self.next_control = since + self.interval;
            }
            false
        };
        let t = Instant::now();
        let per_unit = self.hierarchy_per_unit();
        let g = self.grids.as_mut().expect("set up");
        let hierarchy = hierarchy_allowed && self.kind.hierarchy && !calibrating;
        let stats = match &g.uniform {
            Some(_) if hierarchy => g.hgrid.build(p, domain, skin, list),
            Some(e) if e.is_empty() => g.single.build(p, domain, skin, list),
            Some(_) => g.multi.build(p, domain, skin, list),
            None => {
                let stats = g.boxed.build(p, domain, skin, &g.edges, list);
                self.report.boxed_builds += 1;
                if !predictive {
                    // boxes searched as hierarchies are no observation of the bottom-up model
                    let binned = g.boxed.box_counts().zip(&g.edges).filter(|(_, e)| e.cross == Cross::Up);
                    observe(&mut self.observations, binned.map(|(c, _)| c));
                }
                stats
            }
        };
        let seconds = t.elapsed().as_secs_f64();
        if g.uniform.is_none() {
            self.close_boxed(seconds, domain, skin);
        } else {
            let counted = if hierarchy {
                // the cost model counts a bottom-up search: the hierarchy's time is no observation of it
                self.report.hierarchy_builds += 1;
                per_unit * g.hgrid.level_work()
            } else {
                let c = BoxCounts {
                    candidate_tests: stats.candidate_tests,
                    pairs: stats.pairs,
                    seconds,
                    ..g.uniform_counts
                };
                if !predictive {
                    observe(&mut self.observations, std::iter::once(&c));
                }
                cost.predict(&calibrate::counts(&c))
            };
            if self.last_global.len() == closed_loop::MEASURED {
                self.last_global.remove(0);
            }
            self.last_global.push((seconds, counted, self.compared()((seconds, counted))));
            if !calibrating {
                self.close_global(seconds, counted, hierarchy, domain, skin);
            }
            if calibrating && self.kind.hierarchy_s.is_some_and(|h| seconds > hierarchy::RULED_OUT * h) {
                // a trial binning measured far slower than the hierarchy: so would the others be
                self.trials.clear();
            }
            if hierarchy_allowed && !calibrating && !predictive {
                let left = (self.kind.binned_s, self.kind.hierarchy_s);
                let g = self.grids.as_mut().expect("set up");
                let uniform = g.uniform.as_deref().unwrap_or(&[]);
                let predicted = cost.predict(&Counts::estimate(&g.global, &Binning { edges: uniform.to_vec() }));
                let switch = self.kind.measured(seconds, self.config.hysteresis, Some(predicted));
                if switch != Switch::Stay {
                    let (binned, hier) = (left.0.unwrap_or(f64::NAN), left.1.unwrap_or(f64::NAN));
                    let (binned, hier) = if hierarchy { (binned, seconds) } else { (seconds, hier) };
                    let why = if switch == Switch::Try { Why::Trial } else { Why::Reverted };
                    self.kind_decision(p, domain, skin, (binned, hier), Some(seconds), why);
                }
            }
        }
        self.report.build_s += seconds;
        self.builds += 1;
        stats
    }
}

impl Controlled {
    /// With a loaded calibration: searches the global grids as the hierarchy or binned,
    /// whichever the costs predict faster (beyond the hysteresis of the kind in use).
    fn choose_kind(&mut self, p: &Particles, domain: &Domain, skin: f64) -> bool {
        let (Some(cal), Some(g)) = (&self.config.calibration, self.grids.as_mut()) else { return false };
        let Some(uniform) = &g.uniform else { return false };
        let binned = self.cost.predict(&Counts::estimate(&g.global, &Binning { edges: uniform.clone() }));
        let hier = cal.hierarchy_per_unit * g.hgrid.choose_levels(p, domain, skin).1;
        let switched = self.kind.predicted(hier, binned, self.config.hysteresis) != Switch::Stay;
        if switched {
            self.kind_decision(p, domain, skin, (binned, hier), None, Why::Regrid);
        }
        switched
    }

    /// Logs a switch of the global search's kind (to the kind now in `self.kind`), with the
    /// seconds of each kind, binned then hierarchical, measured or predicted.
    fn kind_decision(
        &mut self,
        p: &Particles,
        domain: &Domain,
        skin: f64,
        (binned, hier): (f64, f64),
        measured: Option<f64>,
        why: Why,
    ) {
        let g = self.grids.as_mut().expect("set up");
        let to_hierarchy = self.kind.hierarchy;
        let edges =
            if to_hierarchy { g.hgrid.choose_levels(p, domain, skin).0.to_vec() } else { g.global_edges.clone() };
        self.decisions.push(Decision {
            step: self.step,
            build: self.builds + measured.is_some() as u64,
            scope: if to_hierarchy { Scope::Hierarchy } else { Scope::Binned },
            particles: p.len() as u64,
            halo: 0,
            proposed: edges.clone(),
            proposed_cross: if to_hierarchy { Cross::Down } else { Cross::Up },
            edges,
            cross: if to_hierarchy { Cross::Down } else { Cross::Up },
            regrid: true,
            why,
            predicted_before_s: if to_hierarchy { binned } else { hier },
            predicted_after_s: if to_hierarchy { hier } else { binned },
            measured_before_s: measured,
            measured_after_s: None,
            counted_before_s: None,
            counted_after_s: None,
        });
    }

    /// After a per-box build: every box's loop (a box whose regrid measured worse goes back),
    /// then the loop of the choice of per-box grids (back to the global grids when they
    /// measured faster).
    fn close_boxed(&mut self, seconds: f64, domain: &Domain, skin: f64) {
        let (compared, cost, h, per_unit) =
            (self.compared(), self.box_cost(), self.config.hysteresis, self.box_hierarchy_per_unit().0);
        let (at, every) = ((self.step, self.builds), self.config.every);
        let g = self.grids.as_mut().expect("set up");
        let mut counted_total = 0.0;
        let mut reverts = Vec::new();
        for (b, m) in g.boxed.box_counts().enumerate() {
            let counted = match g.edges[b].cross {
                Cross::Up => cost.predict(&calibrate::counts(m)),
                Cross::Down => {
                    per_unit * m.level_work().units() + m.halo_binned as f64 * (cost.per_particle + cost.per_halo)
                }
            };
            counted_total += counted;
            let build = (m.seconds, counted, compared((m.seconds, counted)));
            if let Some(c) = self.loops[b].measured(build, h) {
                record(&mut self.decisions, &c);
                if let Some(to) = c.revert {
                    reverts.push((b, to, c.got, m.particles_binned));
                }
            }
        }
        for (b, (edges, before), got, binned) in reverts {
            // the binning gone back to should cost what it measured
            self.loops[b].pending = Some(Pending::new(self.decisions.len(), before, None, every));
            self.loops[b].forget();
            self.decisions.push(revert(at, Scope::Box(b), binned, edges.clone(), got));
            g.edges[b] = edges;
            self.interval = every;
        }
        let total = (seconds, counted_total, compared((seconds, counted_total)));
        if let Some(c) = self.scope_loop.measured(total, h) {
            record(&mut self.decisions, &c);
            if let Some((binning, before)) = c.revert {
                let particles = g.global.count() as u64;
                self.global_loop.pending = Some(Pending::new(self.decisions.len(), before, None, every));
                self.global_loop.forget();
                self.loops.iter_mut().for_each(Loop::forget);
                g.set_uniform(binning.edges.clone(), domain, skin);
                self.decisions.push(revert(at, Scope::Global, particles, binning, c.got));
            }
        }
    }

    /// After a global build (`hierarchy`: searched as the hierarchy, which the global
    /// binning's loop does not measure): the global binning's loop (a new binning that
    /// measured worse goes back).
    fn close_global(&mut self, seconds: f64, counted: f64, hierarchy: bool, domain: &Domain, skin: f64) {
        if hierarchy {
            self.global_loop.pending = None;
            return;
        }
        let build = (seconds, counted, self.compared()((seconds, counted)));
        let every = self.config.every;
        let Some(c) = self.global_loop.measured(build, self.config.hysteresis) else { return };
        record(&mut self.decisions, &c);
        if let Some((edges, before)) = c.revert {
            let g = self.grids.as_mut().expect("set up");
            let particles = g.global.count() as u64;
            g.set_uniform(edges.edges.clone(), domain, skin);
            self.global_loop.pending = Some(Pending::new(self.decisions.len(), before, None, every));
            self.global_loop.forget();
            self.decisions.push(revert((self.step, self.builds), Scope::Global, particles, edges, c.got));
        }
    }
}

/// Writes what the loop measured after a decision into its row.
fn record(decisions: &mut [Decision], c: &Checked) {
    let d = &mut decisions[c.decision];
    (d.measured_after_s, d.counted_after_s) = (Some(c.got.0), Some(c.got.1));
}

/// The log row of going back to `edges` after the build `at` (step, builds before it)
/// measured (wall-clock, counted) seconds with the binning left.
fn revert(at: (u64, u64), scope: Scope, particles: u64, to: BoxBinning, (wall, counted, _): Measured) -> Decision {
    Decision {
        step: at.0,
        build: at.1 + 1,
        scope,
        particles,
        halo: 0,
        proposed: to.edges.clone(),
        proposed_cross: to.cross,
        edges: to.edges,
        cross: to.cross,
        regrid: true,
        why: Why::Reverted,
        predicted_before_s: f64::NAN,
        predicted_after_s: f64::NAN,
        measured_before_s: Some(wall),
        measured_after_s: None,
        counted_before_s: Some(counted),
        counted_after_s: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::ParticleInit;
    use glam::DVec3;
    use polydem_strategies::Value;

    /// A strategy that ignores `max_types`: a type per radius its sample tells apart.
    struct EveryEdge;

    impl BinningStrategy for EveryEdge {
        fn choose(&self, sample: &PsdSample, _: &CostModel) -> Binning {
            sample.binning(sample.candidate_edges())
        }
    }

    static EVERY_EDGE: Registration =
        Registration { name: "every-edge", what: "", params: &[], reads_cost: false, build: |_| Box::new(EveryEdge) };

    #[test]
    fn the_engine_caps_every_binning_at_max_types() {
        // six radii a factor 1.5 apart on a lattice wider than the largest diameter
        let mut p = Particles::default();
        for k in 0..216 {
            let at = DVec3::new((k % 6) as f64, (k / 6 % 6) as f64, (k / 36) as f64) * 0.02 + 0.01;
            let radius = 1e-3 * 1.5f64.powi((k % 5 + k / 6 % 2) as i32);
            p.push(&ParticleInit {
                species: 0,
                radius,
                density: 2500.0,
                position: at,
                velocity: DVec3::ZERO,
                omega: DVec3::ZERO,
                flags: 0,
            });
        }
        let domain = Domain::new(DVec3::ZERO, DVec3::splat(0.12), [false; 3]);
        let configs: [fn(_, _) -> ControllerConfig; 2] = [ControllerConfig::fixed, ControllerConfig::dynamic];
        for config in configs {
            let settings = EVERY_EDGE.settings([("max_types", Value::Number(3.0))]).unwrap();
            let config = ControllerConfig { box_size: Some(0.04), calibrate: false, ..config(&EVERY_EDGE, settings) };
            let mut c = Controlled::new(config);
            // a dynamic controller's first build is the hierarchy's, its first decision the next
            for _ in 0..2 {
                c.build(&p, &domain, 1e-4, &mut NeighborList::default());
            }
            // uncapped, the domain would get six types
            assert_eq!(c.global_binning().map(<[f64]>::len), Some(2));
            assert!(c.decisions().iter().all(|d| d.edges.len() <= 2), "{:?}", c.decisions());
        }
    }
}
