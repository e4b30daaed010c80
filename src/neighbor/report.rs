//! What an adaptive search reports: its summary at the end of a run and the decision log
//! (every choice the binning controller makes, with what it predicted and what the box
//! measured, as one CSV row). Plain data, so that the search's trait can hand it out without
//! naming the controller that fills it.

use super::Cross;
use std::io::Write;

/// What a decision is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// One box's binning.
    Box(usize),
    /// The domain searched as one box on global grids (per-box grids did not pay).
    Global,
    /// Per-box grids chosen over one global binning.
    PerBox,
    /// The global grids searched as the hierarchical grid from the next build on (measured
    /// seconds of a build: of the binned search left, then of the hierarchy, NaN if never).
    Hierarchy,
    /// The global grids searched binned (bottom-up) again (the seconds: of the hierarchy,
    /// then of the binned search).
    Binned,
}

/// Why a decision left the grids as they are after it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Why {
    /// The proposal took effect (for a box: on per-box grids).
    Regrid,
    /// The proposal is what was in force, or gains less than the hysteresis.
    Kept,
    /// The box (or the per-box grids) sits this decision out: its last regrid measured worse
    /// than what it replaced, or its predictions kept missing (backing off).
    Held,
    /// The last regrid measured worse than what it replaced: back to that.
    Reverted,
    /// A box's proposal, not in force: the domain is searched on global grids.
    GlobalGrids,
    /// The first build of a kind of search not measured before (the hierarchy, or binned).
    Trial,
}

impl Why {
    pub fn name(self) -> &'static str {
        match self {
            Why::Regrid => "regrid",
            Why::Kept => "kept",
            Why::Held => "held",
            Why::Reverted => "reverted",
            Why::GlobalGrids => "global-grids",
            Why::Trial => "trial",
        }
    }
}

/// One decision.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub step: u64,
    /// List builds before this decision.
    pub build: u64,
    pub scope: Scope,
    pub particles: u64,
    pub halo: u64,
    /// What was proposed: a box's binning by the strategy, the domain's one global binning,
    /// the hierarchy's levels (empty for one type).
    pub proposed: Vec<f64>,
    /// How the proposal searches across its types: bottom-up (binned) or top-down (the
    /// hierarchy's way, which a box may choose too).
    pub proposed_cross: Cross,
    /// The binning in force after the decision (a box under global grids: theirs; for
    /// `PerBox`, none), and how it searches.
    pub edges: Vec<f64>,
    pub cross: Cross,
    /// Whether the decision changed the grids, and why it did or did not.
    pub regrid: bool,
    pub why: Why,
    /// Box decisions: the predicted build seconds of the binning in force before and of the
    /// proposal (the model's, times the box's correction from its measured builds). Global and
    /// per-box decisions: of one global binning, then of per-box grids. Hierarchy and binned:
    /// of the kind left, then of the kind chosen.
    pub predicted_before_s: f64,
    pub predicted_after_s: f64,
    /// Measured wall-clock seconds of the last build before the decision and of the first
    /// after it (of the box, or of the whole build), when it had them.
    pub measured_before_s: Option<f64>,
    pub measured_after_s: Option<f64>,
    /// The same builds' counted work in seconds: their counts (tests, entries, particles,
    /// stencil walks, cells, grids) times the calibrated costs. With a calibration file these
    /// are what the loop compares, and are the same in every run.
    pub counted_before_s: Option<f64>,
    pub counted_after_s: Option<f64>,
}

pub const HEADER: &str =
    "step,build,scope,box,particles,halo,proposed_types,proposed_edges,proposed_search,types,edges,\
                          search,regrid,why,\
                          predicted_before_s,predicted_after_s,measured_before_s,measured_after_s,counted_before_s,\
                          counted_after_s";

/// Writes the decisions as CSV (edges separated by `;`).
pub fn write_decisions(out: &mut impl Write, decisions: &[Decision]) -> std::io::Result<()> {
    writeln!(out, "{HEADER}")?;
    let edges = |e: &[f64]| e.iter().map(|e| format!("{e:e}")).collect::<Vec<_>>().join(";");
    let seconds = |t: Option<f64>| t.map(|t| format!("{t:e}")).unwrap_or_default();
    let search = |c: Cross| if c == Cross::Down { "hierarchy" } else { "binned" };
    for d in decisions {
        let (scope, b) = match d.scope {
            Scope::Box(b) => ("box", b.to_string()),
            Scope::Global => ("global", String::new()),
            Scope::PerBox => ("per-box", String::new()),
            Scope::Hierarchy => ("hierarchy", String::new()),
            Scope::Binned => ("binned", String::new()),
        };
        let per_box = d.scope == Scope::PerBox;
        let types = if per_box { String::new() } else { (d.edges.len() + 1).to_string() };
        writeln!(
            out,
            "{},{},{scope},{b},{},{},{},{},{},{types},{},{},{},{},{:e},{:e},{},{},{},{}",
            d.step,
            d.build,
            d.particles,
            d.halo,
            d.proposed.len() + 1,
            edges(&d.proposed),
            search(d.proposed_cross),
            edges(&d.edges),
            if per_box { "" } else { search(d.cross) },
            d.regrid,
            d.why.name(),
            d.predicted_before_s,
            d.predicted_after_s,
            seconds(d.measured_before_s),
            seconds(d.measured_after_s),
            seconds(d.counted_before_s),
            seconds(d.counted_after_s),
        )?;
    }
    Ok(())
}

/// What the controller reports at the end of a run.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ControllerReport {
    pub strategy: String,
    pub boxes: usize,
    pub box_dims: [usize; 3],
    pub controls: u64,
    pub regrids: u64,
    /// Builds on per-box grids (the rest used global grids).
    pub boxed_builds: u64,
    pub builds: u64,
    /// Seconds spent sampling, choosing and regridding (the controller's overhead).
    pub overhead_s: f64,
    /// The first list builds, made on global grids with trial binnings to calibrate the cost
    /// model (real builds of the run, not extra ones).
    pub trial_builds: u64,
    /// Seconds in list builds (trial builds included).
    pub build_s: f64,
    /// Global builds searched as the hierarchical grid.
    pub hierarchy_builds: u64,
    /// Types of each box's binning at the end.
    pub final_types: Vec<usize>,
    /// Its coefficients in the order of `Counts`' fields.
    pub cost_model: [f64; 7],
    /// What the loaded calibration file was timed on (backend, threads, machine); `None`:
    /// calibrated on this run's own builds.
    pub calibrated_for: Option<String>,
}

impl ControllerReport {
    /// The account of what happened since `earlier` (a report of the same run): its counts and
    /// seconds as differences, its state (boxes, types, costs) as now.
    pub fn since(&self, earlier: &ControllerReport) -> ControllerReport {
        ControllerReport {
            controls: self.controls - earlier.controls,
            regrids: self.regrids - earlier.regrids,
            boxed_builds: self.boxed_builds - earlier.boxed_builds,
            builds: self.builds - earlier.builds,
            overhead_s: self.overhead_s - earlier.overhead_s,
            trial_builds: self.trial_builds - earlier.trial_builds,
            build_s: self.build_s - earlier.build_s,
            hierarchy_builds: self.hierarchy_builds - earlier.hierarchy_builds,
            ..self.clone()
        }
    }
}

/// What [`super::NeighborSearch::report`] hands out: the summary, the decisions so far, and the
/// radius edges of the domain-wide binning last chosen (the particle types of the output;
/// `None` before the first build).
pub struct SearchReport<'a> {
    pub summary: ControllerReport,
    pub decisions: &'a [Decision],
    pub global_binning: Option<&'a [f64]>,
}
