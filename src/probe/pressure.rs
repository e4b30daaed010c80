//! A `pressure` probe: the gas pressure averaged over a cross-section of the domain at given
//! heights along an axis, linear between the cell-centre layers on either side (held at the
//! first and last layer's value beyond their centres). Two planes give the pressure drop
//! across a bed, and a slow change of the inlet velocity gives its (de)fluidization curve.

use crate::gas::GasStage;
use serde::Serialize;
use std::io::Write;

#[derive(Clone, Debug, PartialEq)]
pub struct PressureProbe {
    pub name: String,
    pub axis: usize,
    /// The planes' positions along `axis` (m).
    pub at: Vec<f64>,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PressureReading {
    pub name: String,
    pub at: Vec<f64>,
    /// Mean pressure (Pa) on each plane.
    pub pressure: Vec<f64>,
}

impl PressureProbe {
    pub fn header(&self) -> String {
        let mut h = String::from("step,time");
        for k in 0..self.at.len() {
            h.push_str(&format!(",p{k}"));
        }
        h.push_str(&format!(",dp_0_{}", self.at.len() - 1));
        h
    }

    /// Reads 0 Pa on every plane without a gas stage.
    pub fn read(&self, gas: Option<&GasStage>) -> PressureReading {
        let pressure = match gas {
            Some(g) => self.at.iter().map(|&z| plane_mean(g, self.axis, z)).collect(),
            None => vec![0.0; self.at.len()],
        };
        PressureReading { name: self.name.clone(), at: self.at.clone(), pressure }
    }
}

/// The cross-section mean pressure at `z` along `axis`.
fn plane_mean(g: &GasStage, axis: usize, z: f64) -> f64 {
    let grid = g.grid();
    let n = grid.n[axis];
    let s = ((z - grid.lo[axis]) / grid.h[axis] - 0.5).clamp(0.0, (n - 1) as f64);
    let k0 = (s.floor() as usize).min(n - 1);
    let k1 = (k0 + 1).min(n - 1);
    let w = s - k0 as f64;
    let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut sum = 0.0;
    for j in 0..grid.n[c] as isize {
        for i in 0..grid.n[b] as isize {
            let cell = |k: usize| {
                let mut x = [0isize; 3];
                x[axis] = k as isize;
                x[b] = i;
                x[c] = j;
                g.pressure(x)
            };
            sum += (1.0 - w) * cell(k0) + w * cell(k1);
        }
    }
    sum / (grid.n[b] * grid.n[c]) as f64
}

impl PressureReading {
    pub fn write_row(&self, out: &mut impl Write, step: u64, time: f64) -> std::io::Result<()> {
        write!(out, "{step},{time:e}")?;
        for p in &self.pressure {
            write!(out, ",{p:e}")?;
        }
        writeln!(out, ",{:e}", self.pressure[0] - self.pressure[self.pressure.len() - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::PressureProbe;
    use crate::gas::boundary::Face;
    use crate::gas::drag::DragLaw;
    use crate::gas::tests::{config, particle};
    use crate::gas::GasStage;
    use crate::particles::{flags, ParticleInit, Particles};
    use glam::DVec3;

    /// Ergun's packed bed: a fixed lattice of 0.9 mm spheres (eps ≈ 0.62 in the bed) in a 1-cell
    /// column, at superficial velocities from 1 cm/s (viscous) to 1 m/s (Re_p 60, the inertial
    /// term a third of the drop), with the bed clear of the inlet and resting on it (the inlet
    /// gives the superficial velocity whatever the void fraction next to it); −dp/dz in the bed,
    /// read by a `pressure` probe, against 150 eps_s² mu U/(eps³ d²) + 1.75 eps_s rho U²/(eps³ d)
    /// at the bed's void fraction.
    #[test]
    fn ergun_packed_bed_pressure_drop_over_a_range_of_velocities() {
        let (d, h) = (0.9e-3, 2e-3);
        let mut worst = 0.0f64;
        // the bed's bottom (m) and the first and last cell wholly inside it, clear of its ends
        for (z0, ka, kb) in [(0.0205, 14, 26), (0.0, 3, 16)] {
            for u_sup in [0.01, 0.05, 0.2, 0.5, 1.0] {
                let cfg = config(
                    [0.0; 3],
                    [h, h, 0.08],
                    [1, 1, 40],
                    [
                        [Face::Periodic, Face::Periodic],
                        [Face::Periodic, Face::Periodic],
                        [Face::inlet([0.0, 0.0, u_sup], 0.0), Face::Outlet { pressure: 0.0 }],
                    ],
                );
                let mut gas = GasStage::new(cfg);
                let mut ps = Particles::default();
                for k in 0..40 {
                    for j in 0..2 {
                        for i in 0..2 {
                            let x = DVec3::new(
                                0.5e-3 + 1e-3 * i as f64,
                                0.5e-3 + 1e-3 * j as f64,
                                z0 + 0.5e-3 + 1e-3 * k as f64,
                            );
                            ps.push(&ParticleInit { flags: flags::FIXED, ..particle(0.5 * d, 2500.0, x, DVec3::ZERO) });
                        }
                    }
                }
                let mut force = vec![DVec3::ZERO; ps.len()];
                let mut previous = f64::NAN;
                for n in 0.. {
                    let dt = gas.max_dt();
                    let s = gas.couple(&ps, DragLaw::Ergun, dt, &mut force);
                    assert!(s.converged, "{s:?}");
                    // steady: the drop across the bed still changing by less than 1e-9 of itself
                    let dp = gas.pressure([0, 0, ka + 1]) - gas.pressure([0, 0, kb - 1]);
                    if n >= 30 && (dp - previous).abs() < 1e-9 * dp.abs() {
                        break;
                    }
                    assert!(n < 5000, "no steady state at U = {u_sup}: {previous} -> {dp}");
                    previous = dp;
                }
                // bed interior: cells ka..=kb hold a uniform void fraction
                let eps = gas.void_fraction([0, 0, (ka + kb) / 2]);
                for k in ka..=kb {
                    assert!((gas.void_fraction([0, 0, k]) - eps).abs() < 1e-12, "eps not uniform in the bed");
                }
                // planes on the centres of cells ka + 1 and kb − 1, and halfway between cells m, m + 1
                let (za, zb, m) = ((ka + 1) as f64 + 0.5, (kb - 1) as f64 + 0.5, (ka + kb) / 2);
                let probe = PressureProbe { name: "dp".into(), axis: 2, at: vec![za * h, (m + 1) as f64 * h, zb * h] };
                let r = probe.read(Some(&gas));
                assert_eq!(r.pressure[0], gas.pressure([0, 0, ka + 1]));
                let mid = 0.5 * (gas.pressure([0, 0, m]) + gas.pressure([0, 0, m + 1]));
                assert!((r.pressure[1] - mid).abs() < 1e-9 * r.pressure[0].abs(), "{} vs {mid}", r.pressure[1]);
                let dpdz = (r.pressure[0] - r.pressure[2]) / ((zb - za) * h);
                let (mu, rho, es) = (1.8e-5, 1.2, 1.0 - eps);
                let ergun = 150.0 * es * es * mu * u_sup / (eps.powi(3) * d * d)
                    + 1.75 * es * rho * u_sup * u_sup / (eps.powi(3) * d);
                let err = (dpdz - ergun).abs() / ergun;
                worst = worst.max(err);
                println!(
            "Ergun bed from z = {z0} m at U = {u_sup} m/s: eps {eps:.4}, -dp/dz {dpdz:.2} Pa/m vs Ergun {ergun:.2} \
             Pa/m ({:.3}%)",
            100.0 * err
        );
                assert!(err < 0.02, "pressure drop {dpdz} vs {ergun} at U = {u_sup}");
                let div = gas.relative_divergence();
                assert!(div < 1e-10, "divergence {div:e}");
            }
        }
        println!("Ergun bed: worst {:.3}%", 100.0 * worst);
    }
}
