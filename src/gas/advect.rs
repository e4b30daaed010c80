//! The explicit part of the momentum equation on the MAC grid: second-order upwind (MUSCL,
//! van Leer limiter) advection of the eps-weighted momentum in flux form, and viscosity.
//!
//! For component c on its face control volume, per unit mass of gas:
//!
//! ```text
//! du/dt = −(1/eps_f) div(eps u u) + mu/(rho eps_f) lap u
//! ```
//!
//! (divided by the face void fraction eps_f because the conserved quantity is eps rho u).
//! The flux through a control-volume face is (transport mass flux, the mean of the two eps u
//! face values it spans) × (u reconstructed upwind with a limited slope), so it telescopes:
//! momentum is conserved to round-off, and a uniform velocity gives identical fluxes on both
//! sides (it stays uniform exactly). The viscous stress is mu (grad u) (constant mu; the
//! grad(div u) part, nonzero only where eps varies, is left out).

use super::grid::Grid;
use rayon::prelude::*;
use std::ops::Range;

/// van Leer's limited slope from the two one-sided differences: their harmonic mean when they
/// agree in sign, zero at an extremum (no new extrema: TVD).
#[inline(always)]
fn van_leer(a: f64, b: f64) -> f64 {
    if a * b > 0.0 {
        2.0 * a * b / (a + b)
    } else {
        0.0
    }
}

/// The value carried across a face between `u0` and `u1` by a flux `w`, reconstructed from the
/// upwind side (`um`, `u2` the next values out on each side).
#[inline(always)]
fn upwind(w: f64, um: f64, u0: f64, u1: f64, u2: f64) -> f64 {
    if w > 0.0 {
        u0 + 0.5 * van_leer(u0 - um, u1 - u0)
    } else if w < 0.0 {
        u1 - 0.5 * van_leer(u1 - u0, u2 - u1)
    } else {
        0.5 * (u0 + u1)
    }
}

/// The velocity field and face void fractions the operator reads.
pub struct Flow<'a> {
    pub grid: &'a Grid,
    pub u: &'a [Vec<f64>; 3],
    /// eps at the faces of each component.
    pub eps: &'a [Vec<f64>; 3],
    /// Kinematic viscosity mu/rho (m²/s).
    pub nu: f64,
}

impl Flow<'_> {
    /// Momentum flux of component c through the +a face of the control volume at p.
    #[inline(always)]
    fn flux(&self, c: usize, a: usize, p: usize) -> f64 {
        let (u, s) = (&self.u[c], self.grid.stride[a]);
        let w = if a == c {
            0.5 * (self.eps[c][p] * u[p] + self.eps[c][p + s] * u[p + s])
        } else {
            let sc = self.grid.stride[c];
            let ua = &self.u[a];
            0.5 * (self.eps[a][p + s] * ua[p + s] + self.eps[a][p + s - sc] * ua[p + s - sc])
        };
        w * upwind(w, u[p - s], u[p], u[p + s], u[p + 2 * s])
    }

    /// du_c/dt from advection and viscosity at entry p.
    #[inline(always)]
    fn rate(&self, c: usize, p: usize) -> f64 {
        let u = &self.u[c];
        let (mut adv, mut lap) = (0.0, 0.0);
        for a in 0..3 {
            let (s, h) = (self.grid.stride[a], self.grid.h[a]);
            adv += (self.flux(c, a, p) - self.flux(c, a, p - s)) / h;
            lap += (u[p + s] - 2.0 * u[p] + u[p - s]) / (h * h);
        }
        (self.nu * lap - adv) / self.eps[c][p]
    }

    /// Writes du_c/dt + `force` at the `active` entries of component c into `out` (ghosts
    /// filled beforehand). Planes run in parallel; each entry is computed on its own, so the
    /// result does not depend on the thread count.
    pub fn tendency(&self, c: usize, active: &[Range<isize>; 3], force: f64, out: &mut [f64]) {
        let g = self.grid;
        let plane = g.stride[2];
        crate::team::for_each(out.par_chunks_mut(plane).enumerate(), |(kp, chunk)| {
            let k = g.coord(kp * plane)[2];
            if !active[2].contains(&k) {
                return;
            }
            for j in active[1].clone() {
                for i in active[0].clone() {
                    let p = g.at(i, j, k);
                    chunk[p - kp * plane] = self.rate(c, p) + force;
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limiter_is_tvd_and_second_order_on_smooth_data() {
        assert_eq!(van_leer(1.0, -1.0), 0.0);
        assert_eq!(van_leer(2.0, 2.0), 2.0);
        // smooth monotone data: the upwind face value is exact for a linear profile
        assert_eq!(upwind(1.0, 0.0, 1.0, 2.0, 3.0), 1.5);
        assert_eq!(upwind(-1.0, 0.0, 1.0, 2.0, 3.0), 1.5);
        // at an extremum: first-order upwind (no overshoot)
        assert_eq!(upwind(1.0, 0.0, 1.0, 0.0, 1.0), 1.0);
    }
}
