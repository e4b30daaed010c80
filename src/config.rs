//! The numerical settings of a run, derived and validated by the scene: what the simulation,
//! its stability guard and the tools around them all read, in a module of its own so that none
//! of them has to depend on the step loop to name them.

use crate::contact::ContactLaw;
use crate::integrate::Integrator;
use crate::neighbor::RebuildPolicy;
use glam::DVec3;

/// Numerical settings of a run (derived and validated by the scene).
#[derive(Clone, Debug)]
pub struct SimConfig {
    pub dt: f64,
    pub gravity: DVec3,
    pub integrator: Integrator,
    pub law: ContactLaw,
    pub skin: f64,
    pub rebuild: RebuildPolicy,
    /// Stop the run when an overlap exceeds this fraction of the smaller radius.
    pub max_overlap_ratio: f64,
    /// Measure the total energy every this many steps (the stability guard).
    pub energy_every: u64,
    /// Check the list against brute force at every step (debug; O(N²)).
    pub verify_neighbors: bool,
    /// Species names by index (for the guard's diagnoses).
    pub species: Vec<String>,
}
