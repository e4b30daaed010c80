//! The simulation box: bounds and which axes wrap around.

use glam::DVec3;

/// An axis-aligned box; periodic axes wrap positions and use minimum-image separations.
///
/// Positions are kept wrapped into [lo, hi) on periodic axes at every step, so no result
/// depends on when the neighbor list happens to be rebuilt.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    pub lo: DVec3,
    pub hi: DVec3,
    pub periodic: [bool; 3],
    /// Per axis: the period (0 on walled axes), half of it (infinite on walled axes), and
    /// the wrap bounds (infinite on walled axes): the hot loops need no per-axis branches.
    period: DVec3,
    half_period: DVec3,
    wrap_lo: DVec3,
    wrap_hi: DVec3,
}

impl Domain {
    pub fn new(lo: DVec3, hi: DVec3, periodic: [bool; 3]) -> Self {
        let pick = |v: DVec3, other: f64| DVec3::from([0, 1, 2].map(|a| if periodic[a] { v[a] } else { other }));
        let len = hi - lo;
        Self {
            lo,
            hi,
            periodic,
            period: pick(len, 0.0),
            half_period: pick(0.5 * len, f64::INFINITY),
            wrap_lo: pick(lo, f64::NEG_INFINITY),
            wrap_hi: pick(hi, f64::INFINITY),
        }
    }

    pub fn length(&self) -> DVec3 {
        self.hi - self.lo
    }

    pub fn volume(&self) -> f64 {
        let l = self.length();
        l.x * l.y * l.z
    }

    /// Minimum-image separation along periodic axes, for separations of positions wrapped
    /// into the box (|d| < L): d − L when d > L/2, d + L when d < −L/2, else d exactly.
    /// Branch-free (masks, no bool-to-float conversions) and symmetric (−d maps to −result).
    #[inline(always)]
    pub fn min_image(&self, d: DVec3) -> DVec3 {
        let step = |d: f64, l: f64, h: f64| d - (masked(l, d > h) + masked(-l, d < -h));
        DVec3::new(
            step(d.x, self.period.x, self.half_period.x),
            step(d.y, self.period.y, self.half_period.y),
            step(d.z, self.period.z, self.half_period.z),
        )
    }

    /// Maps a position back into [lo, hi) along periodic axes.
    #[inline(always)]
    pub fn wrap(&self, mut x: DVec3) -> DVec3 {
        let l = self.length();
        for a in 0..3 {
            if self.periodic[a] {
                let (lo, len) = (self.lo[a], l[a]);
                let mut v = x[a];
                if v < lo || v >= lo + len {
                    v -= len * ((v - lo) / len).floor();
                    // floor can land exactly on lo + len through rounding
                    if v >= lo + len {
                        v -= len;
                    }
                    if v < lo {
                        v = lo;
                    }
                }
                x[a] = v;
            }
        }
        x
    }

    /// Wraps a position that moved less than one box length in one step, branch-free:
    /// x − L when x ≥ hi, x + L when x < lo; cheap enough for every particle every step.
    #[inline(always)]
    pub fn wrap_step(&self, x: DVec3) -> DVec3 {
        let step = |x: f64, l: f64, lo: f64, hi: f64| x - (masked(l, x >= hi) + masked(-l, x < lo));
        DVec3::new(
            step(x.x, self.period.x, self.wrap_lo.x, self.wrap_hi.x),
            step(x.y, self.period.y, self.wrap_lo.y, self.wrap_hi.y),
            step(x.z, self.period.z, self.wrap_lo.z, self.wrap_hi.z),
        )
    }

    /// Whether a point lies inside the box along every non-periodic axis.
    pub fn contains(&self, x: DVec3) -> bool {
        (0..3).all(|a| self.periodic[a] || (x[a] >= self.lo[a] && x[a] <= self.hi[a]))
    }
}

/// `v` if `keep`, else +0.0, by a bit mask (x − 0.0 = x exactly, so unshifted separations and
/// positions are returned bit for bit).
#[inline(always)]
fn masked(v: f64, keep: bool) -> f64 {
    f64::from_bits(v.to_bits() & 0u64.wrapping_sub(keep as u64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_image_picks_the_nearest_copy() {
        let d = Domain::new(DVec3::ZERO, DVec3::splat(1.0), [true, false, true]);
        let s = d.min_image(DVec3::new(0.9, 0.9, -0.7));
        assert!((s.x + 0.1).abs() < 1e-15);
        assert_eq!(s.y, 0.9);
        assert!((s.z - 0.3).abs() < 1e-15);
    }

    #[test]
    fn wrap_maps_into_half_open_box() {
        let d = Domain::new(DVec3::splat(-1.0), DVec3::splat(1.0), [true; 3]);
        let w = d.wrap(DVec3::new(1.0, -1.5, 3.25));
        assert_eq!(w, DVec3::new(-1.0, 0.5, -0.75));
    }
}
