//! One grid: the baseline every other strategy must beat.

use super::BinningStrategy;
use crate::{Binning, CostModel, PsdSample};

pub struct Single;

impl BinningStrategy for Single {
    fn name(&self) -> &'static str {
        "single"
    }

    fn choose(&self, _: &PsdSample, _: &CostModel) -> Binning {
        Binning::single()
    }
}
