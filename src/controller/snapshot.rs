//! The controller's state across a checkpoint: per-box binnings, the cost model and its
//! observations, build counts, pending trial builds and the decision log, so that a restarted
//! run goes on deciding where it stopped. None of it changes results, only speed.

use super::{Controlled, ControllerReport, Decision, Loop, SearchKind};
use crate::domain::Domain;
use crate::neighbor::BoxBinning;
use crate::particles::Particles;
use polydem_strategies::{CostModel, Counts};

/// Each box's binning and the global binning in use (none: per-box grids).
pub type Binnings = (Vec<BoxBinning>, Option<Vec<f64>>);

/// Everything [`Controlled`] learned during a run.
#[derive(Clone, Debug)]
pub struct ControllerSnapshot {
    /// The binnings, once the first build has set the grids up.
    pub grids: Option<Binnings>,
    pub cost: CostModel,
    pub observations: Vec<(Counts, f64)>,
    pub builds: u64,
    pub step: u64,
    pub decisions: Vec<Decision>,
    pub report: ControllerReport,
    /// Calibration binnings still to come (in reverse order).
    pub trials: Vec<Vec<f64>>,
    /// Binned or hierarchical global search, and what each measured.
    pub kind: SearchKind,
    /// The closed loops: per box, of the choice of per-box grids, of the global binning.
    pub loops: Vec<Loop>,
    pub scope_loop: Loop,
    pub global_loop: Loop,
    pub last_global: Vec<super::Measured>,
    /// Builds between decisions now, and the build of the next.
    pub interval: u64,
    pub next_control: u64,
}

impl Controlled {
    pub fn snapshot(&self) -> ControllerSnapshot {
        ControllerSnapshot {
            grids: self.grids.as_ref().map(|g| (g.edges.clone(), g.uniform.clone())),
            cost: self.cost,
            observations: self.observations.iter().copied().collect(),
            builds: self.builds,
            step: self.step,
            decisions: self.decisions.clone(),
            report: self.report.clone(),
            trials: self.trials.clone(),
            kind: self.kind,
            loops: self.loops.clone(),
            scope_loop: self.scope_loop.clone(),
            global_loop: self.global_loop.clone(),
            last_global: self.last_global.clone(),
            interval: self.interval,
            next_control: self.next_control,
        }
    }

    /// Resumes from `s` with the particles at the restart (the grids are set up from them,
    /// as at a first build). Fails when the box layout differs from the snapshot's (a changed
    /// `neighbor.skin` or `neighbor.controller.box_size`).
    pub fn restore(&mut self, s: ControllerSnapshot, p: &Particles, domain: &Domain, skin: f64) -> Result<(), String> {
        let valid = |e: &Vec<f64>| e.iter().all(|x| x.is_finite()) && e.windows(2).all(|w| w[0] < w[1]);
        self.grids = match s.grids {
            None => None,
            Some((edges, uniform)) => {
                let mut g = self.setup(p, domain, skin);
                if edges.len() != g.edges.len() {
                    return Err(format!(
                        "its neighbor controller had {} boxes, this run has {}: restart with the neighbor.skin and \
                         neighbor.controller.box_size of the run that wrote it",
                        edges.len(),
                        g.edges.len()
                    ));
                }
                if !(edges.iter().all(|b| valid(&b.edges)) && uniform.iter().all(valid) && s.trials.iter().all(valid)) {
                    return Err("malformed: its neighbor controller's binnings are not ascending radii".into());
                }
                match uniform {
                    Some(e) => g.set_uniform(e, domain, skin),
                    None => {
                        g.edges = edges;
                        g.uniform = None;
                    }
                }
                Some(g)
            }
        };
        self.cost = s.cost;
        self.observations = s.observations.into();
        self.builds = s.builds;
        self.step = s.step;
        self.decisions = s.decisions;
        // the calibration loaded now, if any, is the one that decides from here on
        self.report = ControllerReport { calibrated_for: self.report.calibrated_for.take(), ..s.report };
        self.trials = s.trials;
        self.kind = s.kind;
        if self.grids.is_some() && s.loops.len() != self.loops.len() {
            return Err("malformed: its neighbor controller's loops do not match its boxes".into());
        }
        let pending_ok = |l: &Loop| l.pending.as_ref().is_none_or(|p| p.decision < self.decisions.len());
        if !(s.loops.iter().all(pending_ok) && pending_ok(&s.scope_loop) && pending_ok(&s.global_loop)) {
            return Err("malformed: its neighbor controller's loops wait on decisions it does not have".into());
        }
        self.loops = s.loops;
        self.scope_loop = s.scope_loop;
        self.global_loop = s.global_loop;
        self.last_global = s.last_global;
        (self.interval, self.next_control) = (s.interval, s.next_control);
        Ok(())
    }
}
