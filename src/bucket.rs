//! Stable counting sort into buckets (CSR): the one shape behind dense bins, neighbor-list
//! assembly and contact incidence. Items keep their order of appearance within a bucket,
//! which keeps every caller deterministic.

/// Sorts `items` (bucket, value) into `out`, with bucket b's values in
/// `out[offsets[b]..offsets[b + 1]]`. `items` is walked twice (count, then place).
/// `cursor` is scratch space, kept by the caller so the hot path does not allocate.
pub fn counting_sort<T: Copy + Default, I: Iterator<Item = (usize, T)>>(
    buckets: usize,
    items: impl Fn() -> I,
    offsets: &mut Vec<u32>,
    cursor: &mut Vec<u32>,
    out: &mut Vec<T>,
) {
    offsets.clear();
    offsets.resize(buckets + 1, 0);
    for (b, _) in items() {
        offsets[b + 1] += 1;
    }
    // running sum in a register: the loop-carried dependency through memory would cost a
    // store-to-load forward per bucket
    let mut acc = 0;
    for o in offsets.iter_mut() {
        acc += *o;
        *o = acc;
    }
    cursor.clear();
    cursor.extend_from_slice(&offsets[..buckets]);
    out.clear();
    out.resize(offsets[buckets] as usize, T::default());
    for (b, v) in items() {
        out[cursor[b] as usize] = v;
        cursor[b] += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_hold_their_items_in_order_of_appearance() {
        let items = [(2usize, 'a'), (0, 'b'), (2, 'c'), (1, 'd'), (0, 'e')];
        let (mut off, mut cur, mut out) = (Vec::new(), Vec::new(), Vec::new());
        counting_sort(4, || items.iter().copied(), &mut off, &mut cur, &mut out);
        assert_eq!(off, vec![0, 2, 3, 5, 5]);
        assert_eq!(out, vec!['b', 'e', 'd', 'a', 'c']);
    }
}
