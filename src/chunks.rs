//! The parallel work split every per-particle stage shares: fixed chunks of particles, so that
//! no result depends on the thread count (`team` hands them to threads in contiguous blocks).

/// Particles per parallel work item. Fixed, so results never depend on the thread count.
pub const CHUNK: usize = 1024;

/// Contacts per parallel work item of the pair pass and the incidence sort. Fixed like
/// [`CHUNK`], but smaller: a scene has far fewer contacts than particles (1 in 30 in a dilute
/// gas), and particle-sized chunks left a 20k-particle gas's pair pass in one chunk, on one
/// thread.
pub const PAIR_CHUNK: usize = 256;
