//! When to rebuild the neighbor list: once any particle has moved more than half the skin
//! since the last build (safe by construction), or every K steps (the seed's 25).

use crate::domain::Domain;
use crate::particles::Particles;
use glam::DVec3;
use rayon::prelude::*;

/// When the list is rebuilt, as a scene names it (`neighbor.rebuild`; `every` takes its step
/// count from `neighbor.every`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RebuildRule {
    #[default]
    Displacement,
    Every,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RebuildPolicy {
    /// Rebuild when max displacement > skin / 2.
    Displacement,
    /// Rebuild every K steps, without checking displacement.
    Every(u64),
}

impl RebuildPolicy {
    /// The policy of `rule`, with `every` steps between builds for [`RebuildRule::Every`];
    /// `None` for a step count of zero.
    pub fn new(rule: RebuildRule, every: u64) -> Option<Self> {
        match rule {
            RebuildRule::Displacement => Some(Self::Displacement),
            RebuildRule::Every => (every > 0).then_some(Self::Every(every)),
        }
    }
}

/// Tracks positions at the last build and counts rebuilds.
///
/// The displacement check is exact but rarely costs a pass: the integrator reports each
/// drift's largest step, whose sum bounds every particle's displacement; only when the bound
/// passes half the skin are the true displacements measured (and the bound reset to them).
#[derive(Clone, Debug)]
pub struct RebuildTracker {
    pub policy: RebuildPolicy,
    pub skin: f64,
    /// Part of the skin not available to displacement (kept for near contacts).
    pub reserve: f64,
    pub rebuilds: u64,
    /// Exact displacement passes made (for diagnostics).
    pub displacement_checks: u64,
    steps_since: u64,
    built_at: Vec<DVec3>,
    bound: f64,
}

impl RebuildTracker {
    pub fn new(policy: RebuildPolicy, skin: f64, reserve: f64) -> Self {
        Self {
            policy,
            skin,
            reserve,
            rebuilds: 0,
            displacement_checks: 0,
            steps_since: 0,
            built_at: Vec::new(),
            bound: 0.0,
        }
    }

    /// Rebuild once a particle moved this far: then no pair closer than its cutoff minus the
    /// reserve can be missing from the list.
    fn threshold(&self) -> f64 {
        0.5 * (self.skin - self.reserve)
    }

    /// Whether the list must be rebuilt before this step's forces.
    pub fn due(&mut self, p: &Particles, domain: &Domain) -> bool {
        if self.built_at.len() != p.len() {
            return true;
        }
        match self.policy {
            RebuildPolicy::Every(k) => self.steps_since >= k,
            RebuildPolicy::Displacement => {
                if self.bound <= self.threshold() {
                    return false;
                }
                self.displacement_checks += 1;
                self.bound = self.max_displacement(p, domain);
                self.bound > self.threshold()
            }
        }
    }

    /// Largest distance any particle has moved since the last build (a full pass).
    pub fn max_displacement(&self, p: &Particles, domain: &Domain) -> f64 {
        let chunks = p.pos.par_chunks(crate::chunks::CHUNK).zip(self.built_at.par_chunks(crate::chunks::CHUNK)).map(
            |(x, x0)| x.iter().zip(x0).map(|(a, b)| domain.min_image(*a - *b).length_squared()).fold(0.0, f64::max),
        );
        crate::team::reduce(chunks, 0.0, f64::max).sqrt()
    }

    /// Records that no particle moved more than `distance` in the last drift.
    pub fn moved_at_most(&mut self, distance: f64) {
        self.bound += distance;
    }

    /// Records a build at the current positions.
    pub fn built(&mut self, p: &Particles) {
        self.built_at.clear();
        self.built_at.extend_from_slice(&p.pos);
        self.steps_since = 0;
        self.bound = 0.0;
        self.rebuilds += 1;
    }

    /// Called once per completed step.
    /// Steps since the list was last built.
    pub fn steps_since_build(&self) -> u64 {
        self.steps_since
    }

    pub fn stepped(&mut self) {
        self.steps_since += 1;
    }
}
