//! `run.json`, the manifest of a run folder: the scene that runs there (its name, the
//! fingerprint its checkpoints carry, its seeds), each session that wrote there (polydem's
//! version and commit, the command line, when it started and at which step), and every file
//! the run has written or begun to write, relative to the folder. A file is listed before it
//! is written, so that whatever a kill interrupts, the list names every file of the run:
//! `--overwrite` removes exactly those.

use crate::atomic_file::{self, Durability};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// The manifest's file name in the run folder.
pub const FILE_NAME: &str = "run.json";

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub scene: String,
    /// [`crate::sim::Simulation::fingerprint`] of the scene, as 16 hex digits: a restart into
    /// this folder must continue a run of the same scene.
    pub fingerprint: String,
    /// The `seed` of every generated `[[init]]` block, in order.
    pub seeds: Vec<u64>,
    /// The first session started the run; each restart into the folder adds one.
    pub sessions: Vec<Session>,
    /// The run's files, relative to the folder, `/`-separated.
    pub files: BTreeSet<String>,
    /// Files of an overwritten run that this one keeps until it has written its own (the
    /// checkpoint: a run killed before its first checkpoint leaves the old one to restart from).
    #[serde(default, skip_serializing_if = "BTreeSet::is_empty")]
    pub kept: BTreeSet<String>,
    /// Rows a restart found lost (a time series cut short or deleted before it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gaps: Vec<Gap>,
}

/// One process that ran the scene in the folder.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Session {
    /// polydem's version and the git commit it was built from ("unknown" outside git).
    pub version: String,
    pub commit: String,
    pub command_line: Vec<String>,
    /// UTC, RFC 3339.
    pub started: String,
    /// The step it started at (a restart's checkpoint step; 0 for the first).
    pub from_step: u64,
    /// Its `output.interval`: the rows a restart expects to find in the time series.
    pub output_interval: u64,
}

/// Rows of `file` after step `after` (none: from the start) up to `to` that a restart at step
/// `restart` found missing.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Gap {
    pub file: String,
    pub after: Option<u64>,
    pub to: u64,
    pub restart: u64,
}

impl Session {
    /// This process, starting at `from_step` with rows every `output_interval` steps.
    pub fn now(from_step: u64, output_interval: u64) -> Self {
        let started = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
        Session {
            version: env!("CARGO_PKG_VERSION").into(),
            commit: env!("POLYDEM_COMMIT").into(),
            command_line: std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect(),
            started: rfc3339(started),
            from_step,
            output_interval,
        }
    }
}

impl Manifest {
    /// Reads `dir/run.json`: `None` when there is none, the reason when it cannot be read.
    pub fn read(dir: &Path) -> Option<Result<Self, String>> {
        let bytes = match std::fs::read(dir.join(FILE_NAME)) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
            r => r,
        };
        Some(bytes.map_err(|e| e.to_string()).and_then(|b| serde_json::from_slice(&b).map_err(|e| e.to_string())))
    }

    /// Writes `dir/run.json` atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let json = serde_json::to_string_pretty(self).expect("the manifest serializes") + "\n";
        atomic_file::write_bytes(&dir.join(FILE_NAME), Durability::Process, json.as_bytes())
    }
}

/// `secs` after the Unix epoch as an RFC 3339 UTC time (`2023-11-14T22:13:20Z`), by Howard
/// Hinnant's `civil_from_days`.
fn rfc3339(secs: u64) -> String {
    let (days, s) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let (era, doe) = (z.div_euclid(146_097), z.rem_euclid(146_097));
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", s / 3600, s / 60 % 60, s % 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn rfc3339_dates() {
        assert_eq!(super::rfc3339(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::rfc3339(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::rfc3339(1_700_000_000), "2023-11-14T22:13:20Z");
        assert_eq!(super::rfc3339(4_107_542_399), "2100-02-28T23:59:59Z");
    }
}
