//! A calibration file (`polydem calibrate` writes it, `--calibration FILE` or
//! `neighbor.controller.calibration` loads it): the seconds each counted operation of a list
//! build costs on one machine and backend. A controller that loads one decides from counts
//! alone (no trial builds, no refit on wall-clock times, the hierarchy against the binned
//! search on predictions), so the same particles and the same file give the same decisions
//! in every run and at every thread count.

use polydem_strategies::CostModel;
use serde::{Deserialize, Serialize};

/// The format this build reads and writes.
pub const FORMAT: u32 = 1;

/// The backend this build's list builds run on.
pub const BACKEND: &str = "cpu";

/// Seconds per counted operation of a binned (bottom-up) build: [`CostModel`]'s terms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerOperation {
    /// A candidate distance test.
    pub test: f64,
    /// A list entry written.
    pub entry: f64,
    /// A particle binned (owned or halo).
    pub particle: f64,
    /// A halo particle, beyond its binning (its copy into the box).
    pub halo: f64,
    /// A (particle, grid) stencil walk.
    pub stencil: f64,
    /// A grid cell set up.
    pub cell: f64,
    /// A grid set up.
    pub grid: f64,
}

/// How well the fitted costs predict the builds they were fitted to.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitQuality {
    /// Timed builds fitted: binned on global grids, hierarchical, and boxes of per-box grids.
    pub binned_builds: usize,
    pub hierarchy_builds: usize,
    pub boxes: usize,
    /// Boxes searched top-down (as hierarchies) fitted.
    #[serde(default)]
    pub box_hierarchies: usize,
    /// Median and largest |predicted / measured − 1| over them.
    pub median_error: f64,
    pub max_error: f64,
}

/// One machine's and backend's costs of a list build.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    pub format: u32,
    /// Where the builds were timed: `cpu` (the only backend of this build).
    pub backend: String,
    /// Worker threads of the timed builds.
    pub threads: usize,
    /// What machine it was (CPU model and host name, as far as they are known).
    pub machine: String,
    /// The polydem version that wrote it.
    pub polydem: String,
    /// Seconds per counted operation of a binned search on global grids.
    pub binned: PerOperation,
    /// ... and of one box's search on per-box grids (its halo gathered, its grids over the box
    /// and the halo: each counted particle costs more).
    pub boxed: PerOperation,
    /// Seconds per unit of the hierarchical grid's predicted work (`neighbor::hgrid`'s
    /// counts, in distance tests).
    pub hierarchy_per_unit: f64,
    /// ... and of one box's search as a hierarchy, beyond its halo particles (which cost what
    /// a binned box's do), per unit of its counted work (what a build's counts give) and per
    /// unit of the work the model predicts from the box's sample (what a decision has: the
    /// model leaves out the halo's large particles' scans); absent: `hierarchy_per_unit`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub box_hierarchy_per_unit: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub box_hierarchy_per_predicted_unit: Option<f64>,
    pub fit: FitQuality,
}

impl Calibration {
    /// The cost model of global grids.
    pub fn cost_model(&self) -> CostModel {
        Self::model(&self.binned)
    }

    /// Seconds per unit of predicted work of one box searched as a hierarchy.
    pub fn box_hierarchy_per_unit(&self) -> f64 {
        self.box_hierarchy_per_unit.unwrap_or(self.hierarchy_per_unit)
    }

    /// ... per unit of the work predicted from its sample.
    pub fn box_hierarchy_per_predicted_unit(&self) -> f64 {
        self.box_hierarchy_per_predicted_unit.unwrap_or(self.hierarchy_per_unit)
    }

    /// The cost model of one box of per-box grids.
    pub fn boxed_model(&self) -> CostModel {
        Self::model(&self.boxed)
    }

    fn model(b: &PerOperation) -> CostModel {
        CostModel {
            per_test: b.test,
            per_entry: b.entry,
            per_particle: b.particle,
            per_halo: b.halo,
            per_stencil: b.stencil,
            per_cell: b.cell,
            per_grid: b.grid,
        }
    }

    pub fn per_operation(m: &CostModel) -> PerOperation {
        PerOperation {
            test: m.per_test,
            entry: m.per_entry,
            particle: m.per_particle,
            halo: m.per_halo,
            stencil: m.per_stencil,
            cell: m.per_cell,
            grid: m.per_grid,
        }
    }

    /// The first thing that makes it unusable here, as (key, what is wrong).
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.format != FORMAT {
            return Err((
                "format".into(),
                format!("is {}, this polydem reads format {FORMAT}: run `polydem calibrate` again", self.format),
            ));
        }
        if self.backend != BACKEND {
            return Err((
                "backend".into(),
                format!(
                    "is `{}`, but this run's list builds run on `{BACKEND}`: calibrate on the backend the run uses",
                    self.backend
                ),
            ));
        }
        for (table, b) in [("binned", &self.binned), ("boxed", &self.boxed)] {
            let costs = [
                ("test", b.test),
                ("entry", b.entry),
                ("particle", b.particle),
                ("stencil", b.stencil),
                ("cell", b.cell),
                ("grid", b.grid),
            ];
            for (key, v) in costs {
                if !(v.is_finite() && v >= 0.0) {
                    return Err((format!("{table}.{key}"), format!("must be a finite number of seconds ≥ 0, got {v}")));
                }
            }
            if costs.iter().all(|(_, v)| *v == 0.0) {
                return Err((table.into(), "costs nothing at all: run `polydem calibrate` again".into()));
            }
        }
        let units = [
            ("hierarchy_per_unit", Some(self.hierarchy_per_unit)),
            ("box_hierarchy_per_unit", self.box_hierarchy_per_unit),
            ("box_hierarchy_per_predicted_unit", self.box_hierarchy_per_predicted_unit),
        ];
        for (key, h) in units.iter().filter_map(|(k, h)| h.map(|h| (k, h))) {
            if !(h.is_finite() && h > 0.0) {
                return Err((key.to_string(), format!("must be a positive number of seconds, got {h}")));
            }
        }
        Ok(())
    }
}
