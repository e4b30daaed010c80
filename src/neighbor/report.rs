//! What an adaptive search reports: its summary at the end of a run and the decision log
//! (every choice the binning controller makes, with what it predicted and what the box
//! measured, as one CSV row). Plain data, so that the search's trait can hand it out without
//! naming the controller that fills it.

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

/// One decision.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub step: u64,
    /// List builds before this decision.
    pub build: u64,
    pub scope: Scope,
    pub particles: u64,
    pub halo: u64,
    /// The binning in force after the decision (empty for one type; for `PerBox`, none).
    pub edges: Vec<f64>,
    /// Box decisions: the predicted build seconds of the current binning and of the one in
    /// force after it. Global and per-box decisions: one global binning, then per-box grids.
    pub predicted_before_s: f64,
    pub predicted_after_s: f64,
    /// Whether the decision changed the grids.
    pub regrid: bool,
    /// The box's measured seconds at the last per-box build, when there was one.
    pub measured_s: Option<f64>,
}

pub const HEADER: &str =
    "step,build,scope,box,particles,halo,types,edges,predicted_before_s,predicted_after_s,regrid,measured_s";

/// Writes the decisions as CSV (edges separated by `;`).
pub fn write_decisions(out: &mut impl Write, decisions: &[Decision]) -> std::io::Result<()> {
    writeln!(out, "{HEADER}")?;
    for d in decisions {
        let (scope, b) = match d.scope {
            Scope::Box(b) => ("box", b.to_string()),
            Scope::Global => ("global", String::new()),
            Scope::PerBox => ("per-box", String::new()),
            Scope::Hierarchy => ("hierarchy", String::new()),
            Scope::Binned => ("binned", String::new()),
        };
        let edges: Vec<String> = d.edges.iter().map(|e| format!("{e:e}")).collect();
        let types = if d.scope == Scope::PerBox { String::new() } else { (d.edges.len() + 1).to_string() };
        writeln!(
            out,
            "{},{},{scope},{b},{},{},{types},{},{:e},{:e},{},{}",
            d.step,
            d.build,
            d.particles,
            d.halo,
            edges.join(";"),
            d.predicted_before_s,
            d.predicted_after_s,
            d.regrid,
            d.measured_s.map(|t| format!("{t:e}")).unwrap_or_default()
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
    pub cost_model: [f64; 6],
    /// What the loaded calibration file was timed on (backend, threads, machine); `None`:
    /// calibrated on this run's own builds.
    pub calibrated_for: Option<String>,
}

/// What [`super::NeighborSearch::report`] hands out: the summary, the decisions so far, and the
/// radius edges of the domain-wide binning last chosen (the particle types of the output;
/// `None` before the first build).
pub struct SearchReport<'a> {
    pub summary: ControllerReport,
    pub decisions: &'a [Decision],
    pub global_binning: Option<&'a [f64]>,
}
