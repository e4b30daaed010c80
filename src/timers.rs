//! Per-stage wall-clock timers, so every run reports where its time went.

use std::time::{Duration, Instant};

/// The stages of a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Neighbor,
    Contact,
    /// The gas phase and its coupling to the particles (only with a `[gas]` table).
    Gas,
    Integrate,
    Output,
}

impl Stage {
    pub const ALL: [Stage; 5] = [Stage::Neighbor, Stage::Contact, Stage::Gas, Stage::Integrate, Stage::Output];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Neighbor => "neighbor",
            Stage::Contact => "contact",
            Stage::Gas => "gas",
            Stage::Integrate => "integrate",
            Stage::Output => "output",
        }
    }
}

/// Accumulated time per stage.
#[derive(Clone, Debug, Default)]
pub struct StageTimers {
    total: [Duration; 5],
}

impl StageTimers {
    /// Runs `f`, adding its duration to `stage`.
    #[inline]
    pub fn time<R>(&mut self, stage: Stage, f: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = f();
        self.total[stage as usize] += t.elapsed();
        r
    }

    pub fn add(&mut self, stage: Stage, d: Duration) {
        self.total[stage as usize] += d;
    }

    pub fn seconds(&self, stage: Stage) -> f64 {
        self.total[stage as usize].as_secs_f64()
    }

    /// (name, seconds) for every stage.
    pub fn report(&self) -> Vec<(&'static str, f64)> {
        Stage::ALL.iter().map(|&s| (s.name(), self.seconds(s))).collect()
    }
}
