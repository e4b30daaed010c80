//! Whether the dynamic controller searches its global grids as the binned multi-grid its
//! strategy chose or as the hierarchical grid (`hgrid`: its own levels, searched top-down),
//! decided in a closed loop on measured build times: the kind not in use is tried for one
//! build when it has never been measured and again after a back-off that grows with how
//! much it lost, and a trial that is not faster by the hysteresis is reverted at once. Over a
//! wide size distribution the hierarchy is many times faster than any binning searched
//! bottom-up; over two sizes the two are alike, and nothing is lost by asking.
//!
//! A binned search the cost model predicts [`RULED_OUT`] times slower than the hierarchy
//! measured is not tried at all (a single grid over a size ratio of 40 costs a hundred
//! hierarchy builds): its prediction stands in for a measurement, and is renewed whenever
//! the controller chooses another binning.

/// Builds between two trials of the kind not in use, times how much slower it measured.
const RETRY_BUILDS: u64 = 50;
/// A binned search predicted this many times slower than the hierarchy is not tried.
pub const RULED_OUT: f64 = 3.0;

/// The state of the choice.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SearchKind {
    /// The global builds use the hierarchical grid.
    pub hierarchy: bool,
    /// The last measured seconds of a global build of each kind.
    pub binned_s: Option<f64>,
    pub hierarchy_s: Option<f64>,
    /// The kind in use was switched to for a trial that its next build decides.
    pub trial: bool,
    /// Global builds since the kind not in use was last measured.
    pub since: u64,
    /// `binned_s` is the cost model's prediction, not a measurement.
    pub binned_predicted: bool,
}

/// What a measured build did to the choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// Nothing changed.
    Stay,
    /// The next build tries the other kind.
    Try,
    /// The trial measured no faster: back to the other kind.
    Revert,
}

impl SearchKind {
    /// Records the seconds of a global build of the kind in use and decides the next one's;
    /// `binned_prediction`: the predicted seconds of the binned search, when known.
    pub fn measured(&mut self, seconds: f64, hysteresis: f64, binned_prediction: Option<f64>) -> Switch {
        if !self.hierarchy {
            self.binned_predicted = false;
        } else if self.binned_s.is_none() || self.binned_predicted {
            if let Some(b) = binned_prediction.filter(|&b| b > RULED_OUT * seconds) {
                self.binned_s = Some(b);
                self.binned_predicted = true;
            } else if self.binned_predicted {
                // the binning chosen since is predicted to compete: measure it
                self.binned_s = None;
                self.binned_predicted = false;
            }
        }
        let (mine, other) = if self.hierarchy {
            (&mut self.hierarchy_s, self.binned_s)
        } else {
            (&mut self.binned_s, self.hierarchy_s)
        };
        *mine = Some(seconds);
        let trial = std::mem::take(&mut self.trial);
        match other {
            Some(o) if trial && seconds >= (1.0 - hysteresis) * o => {
                self.hierarchy = !self.hierarchy;
                self.since = 0;
                Switch::Revert
            }
            Some(_) if trial => {
                self.since = 0;
                Switch::Stay
            }
            Some(o) => {
                self.since += 1;
                let back_off = RETRY_BUILDS as f64 * (o / seconds).max(1.0);
                if self.since as f64 >= back_off {
                    self.switch_for_trial()
                } else {
                    Switch::Stay
                }
            }
            None => self.switch_for_trial(),
        }
    }

    /// Decides the kind from predicted seconds of a global build of each (a loaded
    /// calibration's): the other kind when it is faster by the hysteresis, the faster one at
    /// the first call. `Try` when the kind changed.
    pub fn predicted(&mut self, hierarchy_s: f64, binned_s: f64, hysteresis: f64) -> Switch {
        let first = self.hierarchy_s.is_none() && self.binned_s.is_none();
        (self.hierarchy_s, self.binned_s, self.binned_predicted) = (Some(hierarchy_s), Some(binned_s), true);
        let (mine, other) = if self.hierarchy { (hierarchy_s, binned_s) } else { (binned_s, hierarchy_s) };
        let margin = if first { 1.0 } else { 1.0 - hysteresis };
        if other < margin * mine {
            self.hierarchy = !self.hierarchy;
            Switch::Try
        } else {
            Switch::Stay
        }
    }

    fn switch_for_trial(&mut self) -> Switch {
        self.hierarchy = !self.hierarchy;
        self.trial = true;
        self.since = 0;
        Switch::Try
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_faster_kind_stays_and_a_slower_trial_is_reverted() {
        let mut k = SearchKind::default();
        // binned measured first: the hierarchy is tried at once, and kept when faster
        assert_eq!(k.measured(10.0, 0.1, None), Switch::Try);
        assert!(k.hierarchy && k.trial);
        assert_eq!(k.measured(2.0, 0.1, None), Switch::Stay);
        assert!(k.hierarchy && !k.trial);
        // the binned kind (5x slower) is tried again after 50 x 5 builds, and reverted
        for _ in 0..249 {
            assert_eq!(k.measured(2.0, 0.1, None), Switch::Stay);
        }
        assert_eq!(k.measured(2.0, 0.1, None), Switch::Try);
        assert!(!k.hierarchy);
        assert_eq!(k.measured(9.0, 0.1, None), Switch::Revert);
        assert!(k.hierarchy && !k.trial);
        // a trial within the hysteresis is no gain: reverted too
        let mut k = SearchKind::default();
        k.measured(10.0, 0.1, None);
        assert_eq!(k.measured(9.5, 0.1, None), Switch::Revert);
        assert!(!k.hierarchy);
    }

    #[test]
    fn predicted_costs_choose_the_faster_kind_with_hysteresis_after_the_first() {
        let mut k = SearchKind::default();
        // the first call takes the faster, however close
        assert_eq!(k.predicted(0.99, 1.0, 0.1), Switch::Try);
        assert!(k.hierarchy && !k.trial);
        // then the binned search must win by the hysteresis
        assert_eq!(k.predicted(1.0, 0.95, 0.1), Switch::Stay);
        assert!(k.hierarchy);
        assert_eq!(k.predicted(1.0, 0.85, 0.1), Switch::Try);
        assert!(!k.hierarchy && k.binned_s == Some(0.85) && k.hierarchy_s == Some(1.0));
        assert_eq!(k.predicted(1.0, 1.05, 0.1), Switch::Stay);
        assert!(!k.hierarchy);
    }

    #[test]
    fn a_binned_search_predicted_far_slower_is_not_tried_until_a_binning_competes() {
        // the hierarchy first: a binned search predicted 100x slower stands as measured
        let mut k = SearchKind { hierarchy: true, ..Default::default() };
        assert_eq!(k.measured(1.0, 0.1, Some(100.0)), Switch::Stay);
        assert!(k.hierarchy && k.binned_predicted && k.binned_s == Some(100.0));
        // a binning predicted within 3x of the hierarchy: measured at the next build
        assert_eq!(k.measured(1.0, 0.1, Some(2.0)), Switch::Try);
        assert!(!k.hierarchy && k.trial);
        assert_eq!(k.measured(1.5, 0.1, Some(2.0)), Switch::Revert);
        assert!(k.hierarchy && !k.binned_predicted && k.binned_s == Some(1.5));
    }
}
