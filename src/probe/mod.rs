//! Probes: what a run measures at every output step besides the time series, each into its
//! own `probe-<name>.csv` (the last reading also goes into the run summary).
//!
//! - `bins`: mass and mass fraction per species in collection bins (chutes);
//! - `segregation`: mean heights of two species and the segregation index s of Goldschmidt
//!   (fluidized beds);
//! - `pressure`: cross-section mean gas pressure on planes (pressure drop across a bed).

mod bins;
mod pressure;
mod segregation;

pub use bins::{BinsProbe, BinsReading};
pub use pressure::{PressureProbe, PressureReading};
pub use segregation::{SegregationProbe, SegregationReading};

use crate::sim::Simulation;
use serde::Serialize;
use std::io::Write;

/// One probe of a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Probe {
    Bins(BinsProbe),
    Segregation(SegregationProbe),
    Pressure(PressureProbe),
}

/// One reading of a [`Probe`].
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Reading {
    Bins(BinsReading),
    Segregation(SegregationReading),
    Pressure(PressureReading),
}

impl Probe {
    pub fn name(&self) -> &str {
        match self {
            Probe::Bins(p) => &p.name,
            Probe::Segregation(p) => &p.name,
            Probe::Pressure(p) => &p.name,
        }
    }

    /// The header of the probe's CSV; `free` names the species that are not wall particles.
    pub fn header(&self, free: &[(u16, String)]) -> String {
        match self {
            Probe::Bins(_) => BinsReading::header(&free.iter().map(|(_, n)| n.clone()).collect::<Vec<_>>()),
            Probe::Segregation(_) => SegregationReading::HEADER.to_string(),
            Probe::Pressure(p) => p.header(),
        }
    }

    /// The columns of its CSV that hold readings (not the step, time or a bin's index and
    /// edges): those a replicate batch takes statistics of.
    pub fn value_columns(&self, free: &[(u16, String)]) -> Vec<String> {
        let header = self.header(free);
        let keys = ["step", "time", "bin", "lo", "hi"];
        let fields = crate::csv::records(&header).next().and_then(Result::ok).map(|r| r.fields).unwrap_or_default();
        fields.into_iter().filter(|f| !keys.contains(&f.as_ref())).map(|f| f.into_owned()).collect()
    }

    /// How many bins it reads (one row each per step), for a bins probe.
    pub fn bin_count(&self) -> Option<usize> {
        match self {
            Probe::Bins(p) => Some(p.edges.len() - 1),
            Probe::Segregation(_) | Probe::Pressure(_) => None,
        }
    }

    /// The reading now (a pressure probe reads 0 Pa everywhere in a simulation without gas,
    /// which a scene never builds).
    pub fn read(&self, sim: &Simulation, free: &[(u16, String)]) -> Reading {
        match self {
            Probe::Bins(p) => Reading::Bins(p.read(sim.particles(), free)),
            Probe::Segregation(p) => Reading::Segregation(p.read(sim.particles())),
            Probe::Pressure(p) => Reading::Pressure(p.read(sim.gas().map(|g| &g.gas))),
        }
    }
}

impl Reading {
    /// The reading's CSV rows at `step` and `time`.
    pub fn write_rows(&self, out: &mut impl Write, step: u64, time: f64) -> std::io::Result<()> {
        match self {
            Reading::Bins(r) => r.write_rows(out, step, time),
            Reading::Segregation(r) => r.write_row(out, step, time),
            Reading::Pressure(r) => r.write_row(out, step, time),
        }
    }
}
