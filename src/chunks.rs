//! The parallel work split every per-particle stage shares: fixed chunks of particles (so that
//! no result depends on the thread count) handed to threads in contiguous blocks (so that each
//! thread keeps the same particles in cache from stage to stage).

/// Particles per parallel work item. Fixed, so results never depend on the thread count.
pub const CHUNK: usize = 1024;

/// Chunks per rayon task for per-particle stages: one contiguous block per thread, so every
/// stage hands a thread the same particles and they stay in its cache (work stealing over
/// single chunks made two threads slower than one). Grouping chunks changes no result.
pub fn block_len(n_chunks: usize) -> usize {
    n_chunks.div_ceil(rayon::current_num_threads()).max(1)
}
