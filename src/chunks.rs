//! The parallel work split every per-particle stage shares: fixed chunks of particles, so that
//! no result depends on the thread count (`team` hands them to threads in contiguous blocks).

/// Particles per parallel work item. Fixed, so results never depend on the thread count.
pub const CHUNK: usize = 1024;
