//! Stable counting sort into buckets (CSR): the one shape behind dense bins, neighbor-list
//! assembly and contact incidence. Items keep their order of appearance within a bucket, for
//! any thread count, which keeps every caller deterministic.

use crate::team::{self, Disjoint};
use rayon::prelude::*;

/// Buckets per group of the parallel sort: a group's cursors fit in L1.
const GROUP: usize = 1024;

/// The sort's scratch space, kept by the caller so the hot path does not allocate.
#[derive(Clone, Debug, Default)]
pub struct SortScratch<T> {
    /// Items per (block, group), then each block's next place per group.
    counts: Vec<u32>,
    /// Each group's first place, and the total at the end.
    group_first: Vec<u32>,
    /// The items grouped by bucket group, stably.
    staged: Vec<(u32, T)>,
}

/// Sorts the (bucket, value) items of `sources` sources into `out`, with bucket b's values in
/// `out[offsets[b]..offsets[b + 1]]`, in order of appearance (source after source): the same
/// output for any thread count. `items(s)` yields source s's items and is walked twice.
///
/// With one thread: count, prefix sum, place. With a team, each block counts its sources' items
/// per group of [`GROUP`] buckets, places them stably into its share of each group, and then
/// each group, in parallel, is counting-sorted on its own: a block never touches a whole
/// bucket array of its own, so memory stays O(buckets + items) for any thread count.
pub fn counting_sort<T, I>(
    buckets: usize,
    sources: usize,
    items: impl Fn(usize) -> I + Sync,
    scratch: &mut SortScratch<T>,
    offsets: &mut Vec<u32>,
    out: &mut Vec<T>,
) where
    T: Copy + Default + Send + Sync,
    I: Iterator<Item = (usize, T)>,
{
    assert!(buckets < u32::MAX as usize, "{buckets} buckets: more than a u32 addresses");
    let blocks = sources.div_ceil(team::block_len(sources)).max(1);
    if blocks == 1 {
        offsets.clear();
        offsets.resize(buckets + 1, 0);
        return serial(buckets, sources, &items, offsets, out);
    }
    // (every place of `offsets`, `staged` and `out` is written below: resizing without clearing
    // spares a memset of each per call)
    offsets.resize(buckets + 1, 0);
    let per = team::block_len(sources);
    let groups = buckets.div_ceil(GROUP).max(1);
    let block_sources = |b: usize| b * per..((b + 1) * per).min(sources);
    // 1. each block counts its items per group (a block's counters a whole number of cache
    // lines apart from the next block's: counting into one shared line made two threads slower)
    let stride = (groups + 16).next_multiple_of(16);
    let counts = &mut scratch.counts;
    counts.clear();
    counts.resize(blocks * stride, 0);
    team::for_each(counts.par_chunks_mut(stride).enumerate(), |(b, count)| {
        for s in block_sources(b) {
            items(s).for_each(|(k, _)| count[k / GROUP] += 1);
        }
    });
    // 2. each block's first place in each group: groups in order, blocks in order within
    let mut acc = 0u32;
    let group_first = &mut scratch.group_first;
    group_first.clear();
    for g in 0..groups {
        group_first.push(acc);
        for b in 0..blocks {
            let c = counts[b * stride + g];
            counts[b * stride + g] = acc;
            acc += c;
        }
    }
    group_first.push(acc);
    let total = acc as usize;
    // 3. each block places its items, stably, into its share of each group
    scratch.staged.resize(total, (0, T::default()));
    {
        let staged = Disjoint::new(&mut scratch.staged);
        team::for_each(counts.par_chunks_mut(stride).enumerate(), |(b, next)| {
            for s in block_sources(b) {
                for (k, v) in items(s) {
                    let at = &mut next[k / GROUP];
                    // SAFETY: block b's places in group g run from its first place, set in
                    // step 2, for as many items as it counted there in step 1; these ranges
                    // are disjoint across blocks and groups, so no place is written twice.
                    unsafe { staged.write(*at as usize, (k as u32, v)) };
                    *at += 1;
                }
            }
        });
    }
    // 4. each group sorts its own items by bucket: offsets of its buckets, then the values
    // (group g's items run from block 0's first place in it to the next group's)
    let first = |g: usize| scratch.group_first[g] as usize;
    out.resize(total, T::default());
    let staged = &scratch.staged;
    let (group_offsets, last) = offsets.split_at_mut(buckets);
    last[0] = total as u32;
    let out_parts = Disjoint::new(out);
    team::for_each(group_offsets.par_chunks_mut(GROUP).enumerate(), |(g, offs)| {
        let (lo, hi) = (first(g), first(g + 1));
        let base = g * GROUP;
        let mut cursor = [0u32; GROUP];
        for &(k, _) in &staged[lo..hi] {
            cursor[k as usize - base] += 1;
        }
        let mut at = lo as u32;
        for (o, c) in offs.iter_mut().zip(cursor.iter_mut()) {
            *o = at;
            at += *c;
            *c = *o;
        }
        for &(k, v) in &staged[lo..hi] {
            let c = &mut cursor[k as usize - base];
            // SAFETY: group g writes only places lo..hi (its buckets' share of `out`), which
            // no other group writes; within it each place once (a counting sort's cursors).
            unsafe { out_parts.write(*c as usize, v) };
            *c += 1;
        }
    });
}

/// [`counting_sort`] on one thread.
fn serial<T, I>(buckets: usize, sources: usize, items: &impl Fn(usize) -> I, offsets: &mut [u32], out: &mut Vec<T>)
where
    T: Copy + Default,
    I: Iterator<Item = (usize, T)>,
{
    for s in 0..sources {
        items(s).for_each(|(b, _)| offsets[b + 1] += 1);
    }
    // running sum in a register: the loop-carried dependency through memory would cost a
    // store-to-load forward per bucket
    let mut acc = 0;
    for o in offsets.iter_mut() {
        acc += *o;
        *o = acc;
    }
    out.clear();
    out.resize(offsets[buckets] as usize, T::default());
    // offsets[b] is bucket b's cursor while placing, and ends as bucket b + 1's start: shifted
    // back at the end
    for s in 0..sources {
        for (b, v) in items(s) {
            out[offsets[b] as usize] = v;
            offsets[b] += 1;
        }
    }
    offsets.copy_within(0..buckets, 1);
    offsets[0] = 0;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_hold_their_items_in_order_of_appearance() {
        let items = [(2usize, 'a'), (0, 'b'), (2, 'c'), (1, 'd'), (0, 'e')];
        let (mut scratch, mut off, mut out) = (SortScratch::default(), Vec::new(), Vec::new());
        counting_sort(4, 5, |s| std::iter::once(items[s]), &mut scratch, &mut off, &mut out);
        assert_eq!(off, vec![0, 2, 3, 5, 5]);
        assert_eq!(out, vec!['b', 'e', 'd', 'a', 'c']);
    }

    #[test]
    fn any_thread_count_gives_the_serial_sort() {
        // buckets over several groups, empty buckets and sources, a bucket in every group
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        for (buckets, sources) in [(1, 1), (7, 3), (3000, 40), (5000, 1), (2049, 333)] {
            let lens: Vec<usize> = (0..sources).map(|s| if s % 5 == 3 { 0 } else { next() % 50 }).collect();
            let data: Vec<Vec<(usize, u64)>> =
                lens.iter().map(|&l| (0..l).map(|_| (next() % buckets, next() as u64)).collect()).collect();
            let sort = |threads: usize| {
                let (mut scratch, mut off, mut out) = (SortScratch::default(), Vec::new(), Vec::new());
                rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool").install(|| {
                    counting_sort(buckets, sources, |s| data[s].iter().copied(), &mut scratch, &mut off, &mut out)
                });
                (off, out)
            };
            let (off1, out1) = sort(1);
            // against the definition: each bucket's values in order of appearance
            let flat: Vec<(usize, u64)> = data.iter().flatten().copied().collect();
            for b in 0..buckets {
                let want: Vec<u64> = flat.iter().filter(|x| x.0 == b).map(|x| x.1).collect();
                assert_eq!(&out1[off1[b] as usize..off1[b + 1] as usize], &want[..], "bucket {b}");
            }
            for threads in [2, 3, 7] {
                assert_eq!(sort(threads), (off1.clone(), out1.clone()), "{buckets} buckets, {threads} threads");
            }
        }
    }
}
