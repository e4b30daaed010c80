//! `polydem bench`: the same scene run with several neighbor strategies from the same
//! initial state, interleaved, reporting time per step, its split and the list statistics.

use crate::error::SceneError;
use crate::scene::{Overrides, Scene};
use crate::timers::Stage;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// One strategy's result (the best of the repetitions; counts are identical across them).
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub neighbor: String,
    pub particles: usize,
    pub steps: u64,
    pub threads: usize,
    pub repeats: usize,
    /// Best wall time per step over the repetitions.
    pub seconds_per_step: f64,
    /// Median wall time per step over the repetitions.
    pub median_seconds_per_step: f64,
    pub ns_per_particle_step: f64,
    /// Stage times of the best repetition, per step.
    pub stage_seconds: BTreeMap<String, f64>,
    /// List entries at the end.
    pub neighbor_pairs: usize,
    /// Candidate pair tests over the run.
    pub candidate_tests: u64,
    pub rebuilds: u64,
    pub contacts: usize,
    pub state_hash: String,
}

/// Runs `steps` steps of the scene for each strategy, `repeats` times, interleaved
/// (strategy a, b, ..., a, b, ...) so that machine noise hits all strategies alike.
pub fn bench(scene: &Scene, neighbors: &[String], steps: u64, repeats: usize) -> Result<Vec<BenchResult>, SceneError> {
    let repeats = repeats.max(1);
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); neighbors.len()];
    let mut best: Vec<Option<BenchResult>> = vec![None; neighbors.len()];
    for _ in 0..repeats {
        for (k, name) in neighbors.iter().enumerate() {
            let built =
                scene.build(&Overrides { steps: Some(steps), neighbor: Some(name.clone()), ..Default::default() })?;
            let mut sim = built.sim;
            let start = Instant::now();
            if let Err(e) = sim.advance(steps) {
                return Err(SceneError::new("bench", format!("the run with `{name}` failed: {e}")));
            }
            let wall = start.elapsed().as_secs_f64();
            let per = wall / steps.max(1) as f64;
            times[k].push(per);
            if best[k].as_ref().is_none_or(|b| per < b.seconds_per_step) {
                let mut stage_seconds = BTreeMap::new();
                for s in [Stage::Neighbor, Stage::Contact, Stage::Integrate] {
                    stage_seconds.insert(s.name().to_string(), sim.timers.seconds(s) / steps.max(1) as f64);
                }
                best[k] = Some(BenchResult {
                    neighbor: sim.neighbor_name().to_string(),
                    particles: sim.particles.len(),
                    steps,
                    threads: rayon::current_num_threads(),
                    repeats,
                    seconds_per_step: per,
                    median_seconds_per_step: 0.0,
                    ns_per_particle_step: per / sim.particles.len().max(1) as f64 * 1e9,
                    stage_seconds,
                    neighbor_pairs: sim.neighbor_pairs(),
                    candidate_tests: sim.counters.candidate_tests,
                    rebuilds: sim.rebuilds(),
                    contacts: sim.contacts(),
                    state_hash: sim.state_hash(),
                });
            }
        }
    }
    Ok(best
        .into_iter()
        .zip(times)
        .map(|(b, mut t)| {
            let mut b = b.expect("every strategy ran at least once");
            t.sort_by(f64::total_cmp);
            b.median_seconds_per_step = t[t.len() / 2];
            b
        })
        .collect())
}
