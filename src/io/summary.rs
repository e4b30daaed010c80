//! The JSON summary written at the end of every run.

use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub scene: String,
    pub status: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub neighbor: String,
    pub threads: usize,
    pub steps: u64,
    pub dt: f64,
    pub sim_time: f64,
    pub wall_seconds: f64,
    pub stage_seconds: BTreeMap<String, f64>,
    pub particles: usize,
    pub neighbor_pairs: usize,
    pub candidate_tests: u64,
    pub contacts: usize,
    pub wall_contacts: usize,
    pub rebuilds: u64,
    pub kinetic_energy: f64,
    pub rotational_energy: f64,
    pub state_hash: String,
    /// The binning controller's account, for `multi-grid` with a binning and `dynamic`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<crate::neighbor::ControllerReport>,
    /// Each `[[probe]]`'s reading at the end.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<crate::probe::Reading>,
}
