//! Stopping a run on request: the first SIGINT or SIGTERM asks the run driver to stop after
//! the step it is in and write its checkpoint, rows and summary (a run that can be continued,
//! to the same bits); a second one ends the process at once by that signal's default action,
//! as a kill would (the last checkpoint stays).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// Whether, and by which signal, the run was asked to stop.
#[derive(Clone, Debug, Default)]
pub struct Interrupt {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

/// The signals that ask a run to stop, with the names and exit codes (128 + number) a shell
/// gives them.
const SIGNALS: [(i32, &str); 2] = [(signal_hook::consts::SIGINT, "SIGINT"), (signal_hook::consts::SIGTERM, "SIGTERM")];

impl Interrupt {
    /// One that never fires (a run driven from code).
    pub fn never() -> Self {
        Self::default()
    }

    /// Catches SIGINT and SIGTERM for the rest of the process: the first sets the flag, a
    /// second one ends the process at once.
    pub fn on_signals() -> std::io::Result<Self> {
        let me = Self::default();
        for (signal, _) in SIGNALS {
            // in this order: the second signal finds the flag the first one set
            signal_hook::flag::register_conditional_default(signal, Arc::clone(&me.requested))?;
            signal_hook::flag::register_usize(signal, Arc::clone(&me.signal), signal as usize)?;
            signal_hook::flag::register(signal, Arc::clone(&me.requested))?;
        }
        Ok(me)
    }

    pub fn requested(&self) -> bool {
        self.requested.load(Ordering::Relaxed)
    }

    /// The signal's name and the exit code it gives (128 + its number), once requested.
    pub fn signal(&self) -> Option<(&'static str, u8)> {
        let n = self.signal.load(Ordering::SeqCst);
        let (signal, name) = SIGNALS.into_iter().find(|&(s, _)| s as usize == n)?;
        Some((name, 128 + signal as u8))
    }
}
