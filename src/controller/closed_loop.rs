//! The closed loop around a decision, like AMR regridding with an error estimator: the second
//! build after a decision (the first fills the new grids' buffers) measures what it predicted, the measured over predicted ratio
//! corrects later predictions (per box, and for the global grids), a regrid that measured
//! worse than what it replaced is reverted, and a box whose predictions keep missing, or that
//! reverted, sits out a number of decisions that doubles each time.
//!
//! What is measured is the build's wall-clock time, or, with a calibration file, its counted
//! work in calibrated seconds (then every step of the loop is a function of counts, and the
//! same in every run).

/// A prediction off by more than this fraction of the measurement is a miss.
pub const MISS: f64 = 0.3;
/// Misses in a row after which a box backs off.
const MISSES_TO_BACK_OFF: u32 = 2;
/// The longest back-off, in decisions: 2^6.
const LONGEST_HOLD: u32 = 6;

/// A decision waiting for its first measured build.
#[derive(Clone, Debug, PartialEq)]
pub struct Pending {
    /// Its row in the decision log.
    pub decision: usize,
    /// The corrected prediction of the build the decision used.
    pub predicted: f64,
    /// For a regrid: the binning it replaced and that binning's measured cost (what the
    /// loop compares), to go back to if the new one measures worse.
    pub revert_to: Option<(Vec<f64>, f64)>,
    /// Builds still to pass before the one measured.
    pub skip: u32,
}

/// Builds after a decision that the loop does not measure: the first, which sizes the new
/// grids' buffers (allocation and cold caches made it up to twice the next build's time).
pub const SKIP: u32 = 1;

impl Pending {
    pub fn new(decision: usize, predicted: f64, revert_to: Option<(Vec<f64>, f64)>) -> Self {
        Self { decision, predicted, revert_to, skip: SKIP }
    }
}

/// The loop of one decision maker (a box, the choice of per-box grids, the global binning).
#[derive(Clone, Debug, PartialEq)]
pub struct Loop {
    /// Measured over the model's prediction at the last decision; 1 before any measurement.
    pub correction: f64,
    /// Checks in a row whose corrected prediction missed by more than [`MISS`].
    pub misses: u32,
    /// Decisions still to sit out.
    pub hold: u64,
    pub reverts: u32,
    /// Wall-clock and counted seconds of the last measured build.
    pub last: Option<(f64, f64)>,
    pub pending: Option<Pending>,
}

impl Default for Loop {
    fn default() -> Self {
        Self { correction: 1.0, misses: 0, hold: 0, reverts: 0, last: None, pending: None }
    }
}

impl Loop {
    /// At a decision: whether this one is sat out (counting the back-off down).
    pub fn held(&mut self) -> bool {
        let held = self.hold > 0;
        self.hold = self.hold.saturating_sub(1);
        held
    }

    /// At a decision: the correction from the last measured build (`compared`: what the loop
    /// reads of it) and the model's prediction of that build now (`raw`); unchanged without
    /// either.
    pub fn correct(&mut self, compared: Option<f64>, raw: f64) -> f64 {
        if let Some(m) = compared.filter(|&m| m > 0.0 && m.is_finite() && raw > 0.0) {
            self.correction = m / raw;
        }
        self.correction
    }

    /// A measured build (`wall`, `counted` seconds; `compared`: the one the loop reads). With a
    /// decision pending and its builds to skip passed: counts a miss of its prediction, and
    /// returns the binning to revert to, with its measured cost, when a regrid measured worse
    /// than what it replaced by more than `hysteresis`.
    pub fn measured(&mut self, wall: f64, counted: f64, compared: f64, hysteresis: f64) -> Option<(Vec<f64>, f64)> {
        self.last = Some((wall, counted));
        if let Some(p) = self.pending.as_mut().filter(|p| p.skip > 0) {
            p.skip -= 1;
            return None;
        }
        let p = self.pending.take()?;
        if !(compared > 0.0 && compared.is_finite()) {
            return None;
        }
        let missed = (p.predicted / compared - 1.0).abs() > MISS;
        self.misses = if missed { self.misses + 1 } else { 0 };
        if let Some((edges, before)) = p.revert_to {
            if compared > (1.0 + hysteresis) * before {
                self.reverts += 1;
                self.hold = 1 << self.reverts.min(LONGEST_HOLD);
                return Some((edges, before));
            }
        }
        if self.misses >= MISSES_TO_BACK_OFF {
            self.hold = 1 << self.misses.min(LONGEST_HOLD);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pending(predicted: f64, revert_to: Option<(Vec<f64>, f64)>) -> Option<Pending> {
        Some(Pending { skip: 0, ..Pending::new(0, predicted, revert_to) })
    }

    #[test]
    fn a_measurement_corrects_the_model_and_a_worse_regrid_is_reverted_and_held() {
        let mut l = Loop::default();
        // nothing measured: no correction
        assert_eq!(l.correct(None, 2.0), 1.0);
        // predicted 1, measured 2: a miss; the model predicting 1 for it corrects by 2
        l.pending = pending(1.0, None);
        assert_eq!(l.measured(2.0, 2.0, 2.0, 0.1), None);
        assert_eq!((l.misses, l.hold), (1, 0));
        assert_eq!(l.correct(l.last.map(|m| m.1), 1.0), 2.0);
        // corrected prediction right: no miss; nothing pending, nothing changes but the last
        l.pending = pending(2.0, None);
        assert_eq!(l.measured(2.1, 2.1, 2.1, 0.1), None);
        assert_eq!(l.misses, 0);
        assert_eq!(l.measured(9.0, 9.0, 9.0, 0.1), None);
        assert_eq!(l.last, Some((9.0, 9.0)));
        // a regrid measured 3 where the binning it replaced measured 2: back to it, held 2
        l.pending = pending(3.0, Some((vec![1.0], 2.0)));
        assert_eq!(l.measured(3.0, 3.0, 3.0, 0.1), Some((vec![1.0], 2.0)));
        assert_eq!((l.reverts, l.hold), (1, 2));
        assert!(l.held() && l.held() && !l.held());
        // within the hysteresis: kept
        l.pending = pending(2.0, Some((vec![1.0], 2.0)));
        assert_eq!(l.measured(2.1, 2.1, 2.1, 0.1), None);
        // the second revert holds 4
        l.pending = pending(2.0, Some((vec![], 1.0)));
        assert_eq!(l.measured(2.0, 2.0, 2.0, 0.1), Some((vec![], 1.0)));
        assert_eq!(l.hold, 4);
    }

    #[test]
    fn the_first_build_after_a_decision_is_not_measured() {
        let mut l = Loop { pending: Some(Pending::new(3, 1.0, Some((vec![], 1.0)))), ..Loop::default() };
        assert_eq!(l.measured(5.0, 5.0, 5.0, 0.1), None);
        assert_eq!((l.last.is_some(), l.pending.as_ref().map(|p| p.skip)), (true, Some(0)));
        assert_eq!(l.measured(5.0, 5.0, 5.0, 0.1), Some((vec![], 1.0)));
    }

    #[test]
    fn predictions_that_keep_missing_back_off() {
        let mut l = Loop::default();
        for (k, hold) in [(0, 0), (1, 4), (2, 8)] {
            // the model keeps predicting a tenth of the time, whatever the correction says
            l.pending = pending(1.0, None);
            l.measured(10.0 * (k + 1) as f64, 0.0, 10.0 * (k + 1) as f64, 0.1);
            assert_eq!(l.hold, hold, "after {} misses", l.misses);
        }
    }
}
