//! Statistics of timing repeats: the median, the minimum and a distribution-free interval for
//! the median from order statistics.
//!
//! The interval assumes only that the repeats are independent draws of one distribution. A t
//! interval of the mean would also assume the noise symmetric (near normal), and a shared
//! machine's noise is not: other work only ever slows a repeat down, so its times have a hard
//! floor and a long upper tail.

use serde::Serialize;
use statrs::distribution::{Binomial, DiscreteCDF};

/// The confidence the interval aims at; with fewer than 6 repeats no order-statistic interval
/// reaches it, and [`Summary::interval_confidence`] says what the widest one reaches.
pub const CONFIDENCE: f64 = 0.95;

/// The median of `xs` (the mean of the two middle values for an even count), `None` when empty.
pub fn median(xs: &[f64]) -> Option<f64> {
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(s[n / 2]),
        _ => Some(0.5 * (s[n / 2 - 1] + s[n / 2])),
    }
}

/// The order-statistic interval for the median of `n` samples: `(k, confidence)`, the interval
/// being the k-th smallest to the k-th largest sample (1-based). Its confidence is
/// P(k <= B <= n - k) = 1 - 2 P(B <= k - 1) for B ~ Binomial(n, 1/2), the chance that the true
/// median lies between them. `k` is the largest (the interval the narrowest) whose confidence is
/// at least `level`; when even `k = 1` (the minimum to the maximum) falls short, `k = 1` with
/// the confidence it does reach. `None` for `n = 0`.
pub fn median_interval_rank(n: usize, level: f64) -> Option<(usize, f64)> {
    let b = Binomial::new(0.5, u64::try_from(n).ok().filter(|&n| n > 0)?).ok()?;
    let confidence = |k: usize| 1.0 - 2.0 * b.cdf(k as u64 - 1);
    let widest = (1, confidence(1));
    Some((2..=n.div_ceil(2)).map(|k| (k, confidence(k))).take_while(|&(_, c)| c >= level).last().unwrap_or(widest))
}

/// Every repeat of one timing and what they say together (the default: no repeats yet).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// One value per repeat, in the order they ran (a drift shows as a trend).
    pub samples: Vec<f64>,
    pub median: f64,
    pub min: f64,
    /// `[low, high]`: the order-statistic interval for the median ([`median_interval_rank`]).
    pub interval: [f64; 2],
    /// The chance the interval holds the true median: [`CONFIDENCE`] or more when the repeats
    /// allow it (6 or more), else that of `[min, max]` (0.9375 for 5 repeats, 0 for 1).
    pub interval_confidence: f64,
}

impl Summary {
    /// The summary of `samples`, `None` when there are none.
    pub fn of(samples: Vec<f64>) -> Option<Summary> {
        let (k, interval_confidence) = median_interval_rank(samples.len(), CONFIDENCE)?;
        let mut sorted = samples.clone();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        Some(Summary {
            median: median(&sorted)?,
            min: sorted[0],
            interval: [sorted[k - 1], sorted[n - k]],
            interval_confidence,
            samples,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn median_of_odd_even_tied_and_empty() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[7.0]), Some(7.0));
        assert_eq!(median(&[4.0, 1.0]), Some(2.5));
        assert_eq!(median(&[5.0, 1.0, 4.0, 2.0, 3.0]), Some(3.0));
        assert_eq!(median(&[6.0, 1.0, 5.0, 2.0, 4.0, 3.0]), Some(3.5));
        assert_eq!(median(&[2.0, 2.0, 9.0, 2.0]), Some(2.0));
        assert_eq!(median(&[1.0, 3.0, 3.0, 8.0]), Some(3.0));
    }

    /// By hand: 1 - 2 P(B <= k - 1) with P(B <= 0) = 2^-n, and for n = 9, k = 2:
    /// 1 - 2 (1 + 9) / 512; for n = 20, k = 6: 1 - 2 (1 + 20 + 190 + 1140 + 4845 + 15504) / 2^20.
    #[test]
    fn interval_ranks_and_their_confidence() {
        assert_eq!(median_interval_rank(0, CONFIDENCE), None);
        let expect = [
            (1, 1, 0.0),
            (2, 1, 0.5),
            (3, 1, 0.75),
            (4, 1, 0.875),
            (5, 1, 0.9375),
            (6, 1, 0.968_75),
            (8, 1, 1.0 - 2.0 / 256.0),
            (9, 2, 1.0 - 20.0 / 512.0),
            (10, 2, 1.0 - 22.0 / 1024.0),
            (20, 6, 1.0 - 2.0 * 21700.0 / 1_048_576.0),
        ];
        for (n, k, c) in expect {
            let (got_k, got_c) = median_interval_rank(n, CONFIDENCE).unwrap();
            assert_eq!(got_k, k, "n = {n}");
            assert!(close(got_c, c), "n = {n}: {got_c} vs {c}");
        }
        // the next rank in would fall short: n = 9, k = 3 covers 1 - 2 (1 + 9 + 36) / 512 = 0.82
        assert_eq!(median_interval_rank(9, 0.8).unwrap().0, 3);
        assert_eq!(median_interval_rank(20, 0.8).unwrap().0, 7);
    }

    #[test]
    fn summary_of_repeats() {
        assert_eq!(Summary::of(Vec::new()), None);
        let one = Summary::of(vec![2.0]).unwrap();
        assert_eq!((one.median, one.min, one.interval), (2.0, 2.0, [2.0, 2.0]));
        assert!(close(one.interval_confidence, 0.0));
        let two = Summary::of(vec![3.0, 1.0]).unwrap();
        assert_eq!((two.median, two.min, two.interval), (2.0, 1.0, [1.0, 3.0]));
        assert!(close(two.interval_confidence, 0.5));
        // five repeats, in the order they ran, with a tie at the bottom
        let five = Summary::of(vec![1.3, 1.1, 1.9, 1.1, 1.2]).unwrap();
        assert_eq!(five.samples, vec![1.3, 1.1, 1.9, 1.1, 1.2]);
        assert_eq!((five.median, five.min, five.interval), (1.2, 1.1, [1.1, 1.9]));
        assert!(close(five.interval_confidence, 0.9375));
        // nine: the second smallest to the second largest
        let nine = Summary::of((1..=9).rev().map(f64::from).collect()).unwrap();
        assert_eq!((nine.median, nine.min, nine.interval), (5.0, 1.0, [2.0, 8.0]));
        assert!(nine.interval_confidence >= CONFIDENCE);
    }
}
