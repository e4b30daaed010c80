//! Samples shared by the tests: the seed's mixing layer and a lognormal bed.

use crate::sample::sphere_volume;
use crate::PsdSample;
use std::iter::repeat_n;

pub const R_LARGE: f64 = 200e-6;
pub const SKIN: f64 = 10e-6;
pub const BINS: usize = 32;
/// The mixing layer's solids fraction per layer: large particles fill two thirds of the box.
const PHI_LAYER: f64 = 0.35;

/// The seed's mixing layer as one homogeneous region: 500 large particles (R = 200 µm) at
/// phi 0.35 * 2/3 and small ones (R / lambda) at phi 0.35 / 3.
pub fn bidisperse(lambda: f64) -> PsdSample {
    let small = R_LARGE / lambda;
    let n_large = 500;
    let volume = n_large as f64 * sphere_volume(R_LARGE) / (PHI_LAYER * 2.0 / 3.0);
    let n_small = (PHI_LAYER / 3.0 * volume / sphere_volume(small)).round() as usize;
    let radii = repeat_n(R_LARGE, n_large).chain(repeat_n(small, n_small));
    PsdSample::from_radii(radii, small, R_LARGE, BINS, volume, SKIN, vec![(small, small), (R_LARGE, R_LARGE)])
}

/// One radius in a histogram spanning a decade, as a box of a polydisperse run would see it.
pub fn monodisperse() -> PsdSample {
    let volume = 2000.0 * sphere_volume(R_LARGE) / PHI_LAYER;
    PsdSample::from_radii(repeat_n(R_LARGE / 2.0, 2000), R_LARGE / 10.0, R_LARGE, BINS, volume, SKIN, vec![])
}

/// Lognormal radii, sigma 0.5 in ln r, truncated to a decade [R_LARGE / 10, R_LARGE] around its
/// median, about 20 000 * `scale` particles at phi 0.35 (deterministic: counts from the density).
pub fn lognormal(scale: usize) -> PsdSample {
    let (lo, hi) = (R_LARGE / 10.0, R_LARGE);
    let (a, b) = (lo.ln(), hi.ln());
    let (mu, sigma) = (0.5 * (a + b), 0.5);
    let steps = 400;
    let u = |k: usize| a + (b - a) * (k as f64 + 0.5) / steps as f64;
    let weight = |k: usize| (-(u(k) - mu).powi(2) / (2.0 * sigma * sigma)).exp();
    let total: f64 = (0..steps).map(weight).sum();
    let radii: Vec<f64> =
        (0..steps).flat_map(|k| repeat_n(u(k).exp(), scale * (20000.0 * weight(k) / total).round() as usize)).collect();
    let volume = radii.iter().map(|&r| sphere_volume(r)).sum::<f64>() / PHI_LAYER;
    PsdSample::from_radii(radii, lo, hi, BINS, volume, SKIN, vec![(lo, hi)])
}
