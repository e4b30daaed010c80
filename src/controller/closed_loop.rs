//! The closed loop around a decision, like AMR regridding with an error estimator: at each
//! decision, the recent measured builds against the model's prediction of them (for the
//! binning in force, from the sample now) correct the predictions of every binning considered
//! (per box, for the choice of per-box grids, for the global binning); after a decision the
//! loop skips one build (it sizes the new grids' buffers) and takes the least of the next
//! [`MEASURED`] as what the decision got; a regrid that got worse than what it replaced (by
//! the hysteresis) is reverted, and a box whose predictions keep missing, or that reverted,
//! sits out a number of decisions that doubles each time.
//!
//! What is compared is the builds' wall-clock time (their least, which this VM's slow spells
//! move least), or, with a calibration file, their counted work in calibrated seconds (then
//! every step of the loop is a function of counts, and the same in every run).

use crate::neighbor::BoxBinning;
/// A prediction off by more than this fraction of the measurement is a miss.
pub const MISS: f64 = 0.3;
/// Misses in a row after which a box backs off.
const MISSES_TO_BACK_OFF: u32 = 2;
/// The longest back-off, in decisions: 2^6.
const LONGEST_HOLD: u32 = 6;
/// Builds after a decision that the loop does not measure: the first, which sizes the new
/// grids' buffers (allocation and cold caches made it up to twice the next build's time).
pub const SKIP: u32 = 1;
/// Builds whose least is a measurement, before a decision and after it.
pub const MEASURED: usize = 3;

/// A build's (wall-clock seconds, counted seconds, the one of them the loop compares).
pub type Measured = (f64, f64, f64);

/// A decision waiting for its measured builds.
#[derive(Clone, Debug, PartialEq)]
pub struct Pending {
    /// Its row in the decision log.
    pub decision: usize,
    /// The corrected prediction of the build the decision used.
    pub predicted: f64,
    /// For a regrid: the binning it replaced and that binning's measured cost (what the
    /// loop compares), to go back to if the new one measures worse.
    pub revert_to: Option<(BoxBinning, f64)>,
    /// Builds still to pass before the measured ones.
    pub skip: u32,
    /// The measured builds so far, and how many make the measurement.
    pub seen: Vec<Measured>,
    pub window: usize,
}

impl Pending {
    /// A decision of a controller that decides every `every` builds (0: once): its builds
    /// skipped and measured fit between it and the next ([`SKIP`] and [`MEASURED`] where
    /// they can, at least one measured).
    pub fn new(decision: usize, predicted: f64, revert_to: Option<(BoxBinning, f64)>, every: u64) -> Self {
        let room = if every == 0 { u64::MAX } else { every };
        let skip = (SKIP as u64).min(room - 1) as u32;
        let window = (room - skip as u64).clamp(1, MEASURED as u64) as usize;
        Self { decision, predicted, revert_to, skip, seen: Vec::new(), window }
    }
}

/// What the loop made of a decision once its builds were measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    /// The decision's row in the log.
    pub decision: usize,
    /// The least of its measured builds.
    pub got: Measured,
    /// The binning to go back to, and what it had measured.
    pub revert: Option<(BoxBinning, f64)>,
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
    /// The last [`MEASURED`] builds, oldest first.
    pub recent: Vec<Measured>,
    pub pending: Option<Pending>,
}

impl Default for Loop {
    fn default() -> Self {
        Self { correction: 1.0, misses: 0, hold: 0, reverts: 0, recent: Vec::new(), pending: None }
    }
}

/// The build of least compared cost.
pub fn least(builds: &[Measured]) -> Option<Measured> {
    builds.iter().copied().min_by(|a, b| a.2.total_cmp(&b.2))
}

impl Loop {
    /// At a decision: whether this one is sat out (counting the back-off down).
    pub fn held(&mut self) -> bool {
        let held = self.hold > 0;
        self.hold = self.hold.saturating_sub(1);
        held
    }

    /// The least of the recent builds.
    pub fn last(&self) -> Option<Measured> {
        least(&self.recent)
    }

    /// At a decision: the correction from the recent builds and the model's prediction of
    /// them now (`raw`), when `measured` (they were of the binning in force); else unchanged.
    pub fn correct(&mut self, measured: bool, raw: f64) -> f64 {
        if let Some(m) = self.last().map(|m| m.2).filter(|&m| measured && m > 0.0 && m.is_finite() && raw > 0.0) {
            self.correction = m / raw;
        }
        self.correction
    }

    /// Forgets the recent builds (the search they measured is gone).
    pub fn forget(&mut self) {
        self.recent.clear();
    }

    /// A measured build. Once a pending decision's builds are measured: counts a miss of its
    /// prediction, and says whether to revert (a regrid that measured worse than what it
    /// replaced by more than `hysteresis`).
    pub fn measured(&mut self, build: Measured, hysteresis: f64) -> Option<Checked> {
        if self.recent.len() == MEASURED {
            self.recent.remove(0);
        }
        self.recent.push(build);
        let p = self.pending.as_mut()?;
        if p.skip > 0 {
            p.skip -= 1;
            return None;
        }
        p.seen.push(build);
        if p.seen.len() < p.window {
            return None;
        }
        let p = self.pending.take()?;
        let got = least(&p.seen)?;
        let mut checked = Checked { decision: p.decision, got, revert: None };
        if !(got.2 > 0.0 && got.2.is_finite()) {
            return Some(checked);
        }
        let missed = (p.predicted / got.2 - 1.0).abs() > MISS;
        self.misses = if missed { self.misses + 1 } else { 0 };
        if let Some((edges, before)) = p.revert_to {
            if got.2 > (1.0 + hysteresis) * before {
                self.reverts += 1;
                self.hold = 1 << self.reverts.min(LONGEST_HOLD);
                checked.revert = Some((edges, before));
                return Some(checked);
            }
        }
        if self.misses >= MISSES_TO_BACK_OFF {
            self.hold = 1 << self.misses.min(LONGEST_HOLD);
        }
        Some(checked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pending decision whose skipped build has passed.
    fn pending(predicted: f64, revert_to: Option<(BoxBinning, f64)>) -> Option<Pending> {
        Some(Pending { skip: 0, ..Pending::new(7, predicted, revert_to, 10) })
    }

    /// Measures `times` (wall = counted = compared); the last call's answer.
    fn measure(l: &mut Loop, times: &[f64]) -> Option<Checked> {
        times.iter().map(|&t| l.measured((t, t, t), 0.1)).last().flatten()
    }

    #[test]
    fn the_least_of_three_builds_checks_a_decision_and_a_worse_regrid_is_reverted_and_held() {
        let mut l = Loop::default();
        // nothing measured: no correction
        assert_eq!(l.correct(true, 2.0), 1.0);
        // predicted 1, measured 2.5, 2, 3: the least, 2, is a miss
        l.pending = pending(1.0, None);
        assert_eq!(measure(&mut l, &[2.5, 2.0]), None);
        let c = measure(&mut l, &[3.0]).expect("three builds measured");
        assert_eq!((c.decision, c.got, c.revert), (7, (2.0, 2.0, 2.0), None));
        assert_eq!((l.misses, l.hold), (1, 0));
        // the model predicting 1 for the recent builds now: corrected by their least, 2
        assert_eq!(l.correct(true, 1.0), 2.0);
        assert_eq!(l.correct(false, 1.0), 2.0, "builds of another binning correct nothing");
        // only the last three builds are recent
        measure(&mut l, &[9.0, 9.0, 9.0]);
        assert_eq!(l.last(), Some((9.0, 9.0, 9.0)));
        // a regrid measured 3 where the binning it replaced measured 2: back to it, held 2
        l.pending = pending(3.0, Some((BoxBinning::binned(vec![1.0]), 2.0)));
        let c = measure(&mut l, &[3.0, 3.0, 3.0]).unwrap();
        assert_eq!(c.revert, Some((BoxBinning::binned(vec![1.0]), 2.0)));
        assert_eq!((l.reverts, l.hold, l.misses), (1, 2, 0));
        assert!(l.held() && l.held() && !l.held());
        // within the hysteresis: kept
        l.pending = pending(2.0, Some((BoxBinning::binned(vec![1.0]), 2.0)));
        assert_eq!(measure(&mut l, &[2.1, 2.1, 2.1]).unwrap().revert, None);
        // the second revert holds 4
        l.pending = pending(2.0, Some((BoxBinning::binned(vec![]), 1.0)));
        assert!(measure(&mut l, &[2.0, 2.0, 2.0]).unwrap().revert.is_some());
        assert_eq!(l.hold, 4);
    }

    #[test]
    fn the_first_build_after_a_decision_is_not_measured() {
        let mut l = Loop {
            pending: Some(Pending::new(3, 1.0, Some((BoxBinning::binned(vec![]), 1.0)), 10)),
            ..Loop::default()
        };
        // a slow first build (buffers sized) is skipped: the next three are fine
        assert_eq!(measure(&mut l, &[5.0]), None);
        assert_eq!(l.pending.as_ref().map(|p| (p.skip, p.seen.len())), Some((0, 0)));
        assert_eq!(measure(&mut l, &[1.0, 1.0, 1.0]).unwrap().revert, None);
    }

    #[test]
    fn a_controller_deciding_often_measures_what_fits_before_its_next_decision() {
        let shape = |every| {
            let p = Pending::new(0, 1.0, None, every);
            (p.skip, p.window)
        };
        assert_eq!(
            [shape(0), shape(10), shape(4), shape(3), shape(2), shape(1)],
            [(1, 3), (1, 3), (1, 3), (1, 2), (1, 1), (0, 1)]
        );
        // deciding at every build: the build right after a decision is its measurement
        let mut l =
            Loop { pending: Some(Pending::new(0, 1.0, Some((BoxBinning::binned(vec![]), 1.0)), 1)), ..Loop::default() };
        assert_eq!(measure(&mut l, &[5.0]).and_then(|c| c.revert), Some((BoxBinning::binned(vec![]), 1.0)));
    }

    #[test]
    fn predictions_that_keep_missing_back_off() {
        let mut l = Loop::default();
        for (k, hold) in [(0, 0), (1, 4), (2, 8)] {
            // the model keeps predicting a tenth of the time, whatever the correction says
            l.pending = pending(1.0, None);
            let t = 10.0 * (k + 1) as f64;
            measure(&mut l, &[t, t, t]);
            assert_eq!(l.hold, hold, "after {} misses", l.misses);
        }
    }
}
