//! Checkpoint/restart: a run's whole state ([`SimState`]) written every N steps as
//! `OUT/checkpoint.bin`, atomically, so that a run killed at any moment continues from its
//! last checkpoint (`polydem run SCENE --restart OUT/checkpoint.bin`) to the same bits as a
//! run that never stopped. No random numbers are drawn during a run (only at scene build), so
//! there is no generator state to keep.

mod layout;

use crate::atomic_file::{self, Durability};
use crate::codec::{Reader, Writer};
use crate::error::SceneError;
use crate::scene::Built;
use crate::sim::SimState;
use std::path::Path;

/// The checkpoint's file name in the output folder (only the latest is kept).
pub const FILE_NAME: &str = "checkpoint.bin";

/// One checkpoint.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    /// [`crate::sim::Simulation::fingerprint`] of the scene it belongs to.
    pub fingerprint: u64,
    /// The scene's name (for messages).
    pub scene: String,
    /// Wall-clock seconds the run had taken when it was written (a restarted run's summary
    /// counts them too).
    pub wall_seconds: f64,
    pub state: SimState,
}

impl Checkpoint {
    /// The file's bytes: header, then the state.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.put(self);
        w.seal()
    }

    /// Reads the bytes of a checkpoint file; the error says what is wrong with it.
    pub fn decode(file: &[u8]) -> Result<Self, String> {
        let mut r = Reader::open(file)?;
        let c = r.get()?;
        r.finish()?;
        Ok(c)
    }

    /// Writes `path` so that a kill at any moment leaves either the previous file or the new
    /// one complete, and a machine crash too ([`Durability::Crash`]).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        atomic_file::write_bytes(path, Durability::Crash, &self.encode())
    }
}

/// Where a restarted run resumes.
#[derive(Clone, Copy, Debug)]
pub struct Resumed {
    pub fingerprint: u64,
    pub step: u64,
    pub wall_seconds: f64,
}

/// Restores the checkpoint at `path` into `built` (a fresh build of its scene), refusing a
/// file that is truncated or corrupted, or belongs to another scene, with a message under
/// `--restart` (bad input: nothing is written).
pub fn resume(path: &Path, built: &mut Built) -> Result<Resumed, SceneError> {
    let refuse = |why: String| SceneError::new("--restart", format!("cannot restart from `{}`: {why}", path.display()));
    let bytes = std::fs::read(path).map_err(|e| refuse(format!("cannot read it: {e}")))?;
    let c = Checkpoint::decode(&bytes).map_err(refuse)?;
    let scene = &built.plan.name;
    if c.fingerprint != built.sim.fingerprint() {
        return Err(refuse(format!(
            "it belongs to another scene (it was written by a run of `{}` with {} particles; this is `{scene}` \
             with {}), or this scene's physics or initial state changed since",
            c.scene,
            c.state.particles.len(),
            built.sim.particles().len()
        )));
    }
    if c.state.steps > built.plan.steps {
        return Err(refuse(format!(
            "it is at step {}, past this run's end at step {}: give --steps of at least {}",
            c.state.steps, built.plan.steps, c.state.steps
        )));
    }
    let resumed = Resumed { fingerprint: c.fingerprint, step: c.state.steps, wall_seconds: c.wall_seconds };
    built.sim.restore(c.state).map_err(refuse)?;
    Ok(resumed)
}
