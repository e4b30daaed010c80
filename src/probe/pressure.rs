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
