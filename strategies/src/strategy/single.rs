//! One grid: the baseline every other strategy must beat.

use super::BinningStrategy;
use crate::settings::Registration;
use crate::{Binning, CostModel, PsdSample};

pub(super) const REGISTRATION: Registration = Registration {
    name: "single",
    what: "one grid: the baseline every other strategy must beat",
    params: &[],
    reads_cost: false,
    build: |_| Box::new(Single),
};

pub struct Single;

impl BinningStrategy for Single {
    fn choose(&self, _: &PsdSample, _: &CostModel) -> Binning {
        Binning::single()
    }
}
