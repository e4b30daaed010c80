//! `polydem calibrate`: the binning controller's costs per counted operation on this machine,
//! from list builds of built-in periodic gases timed with every kind of search, written as a
//! calibration file that runs load (`--calibration FILE`) to decide from counts alone.
//!
//! The gases span what the controller chooses between: one size, two sizes 2 and 4 apart,
//! and power-law distributions of size ratio 10 and 40, each at packing fractions 0.10 and
//! 0.25. Positions are uniform in the box (overlapping: a list build does not care, and the
//! counts it is fitted to are the build's own), in the Morton order a run keeps.

use crate::controller::calibrate::{fit, time_builds, Timed};
use crate::controller::Calibration;
use crate::domain::Domain;
use crate::error::SceneError;
use crate::neighbor::morton_order;
use crate::particles::{ParticleInit, Particles};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;
use std::f64::consts::PI;

/// The smallest radius of every gas (m); the skin is [`SKIN_RADII`] of it, the scenes' default.
const R_MIN: f64 = 1e-4;
const SKIN_RADII: f64 = 0.25;
/// The skin of every gas's list builds (m).
pub const SKIN: f64 = SKIN_RADII * R_MIN;

/// A built-in gas's size distribution.
#[derive(Clone, Copy, Debug)]
enum Sizes {
    One,
    /// Two radii `ratio` apart, equal volumes of each.
    Two {
        ratio: f64,
    },
    /// Number density ∝ r^−3 from R_MIN to `ratio` R_MIN.
    PowerLaw {
        ratio: f64,
    },
}

/// The gases timed: (name, sizes, packing fraction).
const GASES: [(&str, Sizes, f64); 8] = [
    ("mono-phi10", Sizes::One, 0.10),
    ("mono-phi25", Sizes::One, 0.25),
    ("bi2-phi25", Sizes::Two { ratio: 2.0 }, 0.25),
    ("bi4-phi25", Sizes::Two { ratio: 4.0 }, 0.25),
    ("pl10-phi10", Sizes::PowerLaw { ratio: 10.0 }, 0.10),
    ("pl10-phi25", Sizes::PowerLaw { ratio: 10.0 }, 0.25),
    ("pl40-phi10", Sizes::PowerLaw { ratio: 40.0 }, 0.10),
    ("pl40-phi25", Sizes::PowerLaw { ratio: 40.0 }, 0.25),
];

/// One timed build, as `--csv` writes it.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub gas: String,
    pub particles: usize,
    /// `hierarchy`, `binned` (global grids), `box` or `box-hierarchy` (one box of per-box grids, binned or
    /// searched top-down).
    pub search: &'static str,
    /// Grids (types or levels).
    pub grids: usize,
    /// Boxes of the per-box build a box row is one of (0: a global build).
    pub boxes: usize,
    pub measured_s: f64,
    pub predicted_s: f64,
}

/// The calibration and the builds it was fitted to.
pub struct Outcome {
    pub calibration: Calibration,
    pub rows: Vec<Row>,
}

/// Times every gas of `particles` particles (`repeats` builds each, the least kept) on the
/// current worker threads and fits the costs.
pub fn calibrate(particles: usize, repeats: usize) -> Result<Outcome, SceneError> {
    if particles < 1000 {
        return Err(SceneError::new("--particles", format!("must be at least 1000, got {particles}")));
    }
    if repeats == 0 {
        return Err(SceneError::new("--repeat", "must be at least 1"));
    }
    let mut timed: Vec<(&str, usize, Timed)> = Vec::new();
    for (name, p, domain) in gases(particles) {
        for t in time_builds(&p, &domain, SKIN, repeats) {
            timed.push((name, p.len(), t));
        }
    }
    let all: Vec<Timed> = timed.iter().map(|(_, _, t)| t.clone()).collect();
    let threads = rayon::current_num_threads();
    let calibration = fit(&all, threads, machine())
        .ok_or_else(|| SceneError::new("--particles", "gave no timed build the costs could be fitted to: try more"))?;
    let (cost, boxed) = (calibration.cost_model(), calibration.boxed_model());
    let rows = timed
        .into_iter()
        .map(|(gas, n, t)| {
            let (search, grids, boxes, predicted_s) = match &t {
                Timed::Binned { edges, counts, .. } => ("binned", edges.len() + 1, 0, cost.predict(counts)),
                Timed::Hierarchy { levels, work, .. } => {
                    ("hierarchy", levels.len() + 1, 0, calibration.hierarchy_per_unit * work)
                }
                Timed::Boxed { edges, boxes, counts, .. } => ("box", edges.len() + 1, *boxes, boxed.predict(counts)),
                Timed::BoxHierarchy { levels, boxes, work, halo, .. } => (
                    "box-hierarchy",
                    levels.len() + 1,
                    *boxes,
                    calibration.box_hierarchy_per_unit() * work + (boxed.per_particle + boxed.per_halo) * halo,
                ),
            };
            Row { gas: gas.into(), particles: n, search, grids, boxes, measured_s: t.seconds(), predicted_s }
        })
        .collect();
    Ok(Outcome { calibration, rows })
}

/// The built-in gases of `n` particles each: (name, particles, domain), searched with [`SKIN`]
/// (also the PSD list-build benchmark's, `benches/neighbor.rs`).
pub fn gases(n: usize) -> Vec<(&'static str, Particles, Domain)> {
    GASES
        .iter()
        .enumerate()
        .map(|(k, &(name, sizes, phi))| {
            let (p, domain) = gas(sizes, phi, n, k as u64);
            (name, p, domain)
        })
        .collect()
}

/// A periodic cube of `n` particles of these sizes at packing fraction `phi`, sorted along a
/// Morton curve.
fn gas(sizes: Sizes, phi: f64, n: usize, seed: u64) -> (Particles, Domain) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0xca1b ^ seed);
    let radii: Vec<f64> = (0..n)
        .map(|_| {
            let u: f64 = rng.random();
            match sizes {
                Sizes::One => R_MIN,
                // equal volumes: a share 1 / (1 + ratio³) of the particles is large
                Sizes::Two { ratio } => {
                    if u * (1.0 + ratio.powi(3)) < 1.0 {
                        ratio * R_MIN
                    } else {
                        R_MIN
                    }
                }
                // inverse CDF of n(r) ∝ r^−3 on [R_MIN, ratio R_MIN]
                Sizes::PowerLaw { ratio } => R_MIN / (1.0 - u * (1.0 - ratio.powi(-2))).sqrt(),
            }
        })
        .collect();
    let volume: f64 = radii.iter().map(|r| 4.0 / 3.0 * PI * r.powi(3)).sum::<f64>() / phi;
    let side = volume.cbrt();
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(side), [true; 3]);
    let mut p = Particles::default();
    for radius in radii {
        let position = DVec3::new(rng.random(), rng.random(), rng.random()) * side;
        p.push(&ParticleInit {
            species: 0,
            radius,
            density: 2500.0,
            position,
            velocity: DVec3::ZERO,
            omega: DVec3::ZERO,
            flags: 0,
        });
    }
    let perm = morton_order(&p.pos, &domain, 2.0 * R_MIN * (1.0 + SKIN_RADII / 2.0));
    p.permute(&perm);
    (p, domain)
}

/// The calibration as its file's text: a comment saying what it is, then TOML.
pub fn file_text(c: &Calibration) -> String {
    let body = toml::to_string(c).expect("a calibration is plain numbers and strings");
    format!(
        "# polydem calibration: seconds per counted operation of a list build (`polydem calibrate`).\n\
         # Load it with `polydem run SCENE --calibration FILE` or neighbor.controller.calibration.\n{body}"
    )
}

/// The CPU model and host name, as far as this system tells them.
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").map(|h| h.trim().to_string()).unwrap_or_default();
    if host.is_empty() {
        cpu
    } else {
        format!("{cpu} ({host})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gases_fill_their_packing_fraction_with_their_sizes() {
        for (_, sizes, phi) in GASES {
            let (p, domain) = gas(sizes, phi, 4000, 1);
            let filled: f64 = p.radius.iter().map(|r| 4.0 / 3.0 * PI * r.powi(3)).sum();
            let v = domain.length();
            assert!((filled / (v.x * v.y * v.z) / phi - 1.0).abs() < 1e-9);
            let (lo, hi) = (p.min_radius(), p.max_radius());
            match sizes {
                Sizes::One => assert_eq!(lo, hi),
                Sizes::Two { ratio } => assert_eq!(hi / lo, ratio),
                Sizes::PowerLaw { ratio } => {
                    assert!(lo >= R_MIN && hi <= ratio * R_MIN * (1.0 + 1e-12) && hi > 0.5 * ratio * R_MIN)
                }
            }
        }
    }
}
